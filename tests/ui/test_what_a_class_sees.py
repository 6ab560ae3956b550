"""What a class sees at 80x24: the cliff's and a 12 x 12 lake's boards drawn, not a note of the size
they need."""

from __future__ import annotations

from helpers import FakeClock, wait_for

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.teaching.lesson import Materials, load_pages
from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.widgets.taxi_grid import TaxiGrid

SMALL = (80, 24)
#: A drawn lake as large as a map may be (``lake_maps.check_map``), holes in two rows.
LAKE = ["S" + "F" * 11, *["F" * 12] * 2, "FFFHFFFFHFFF", *["F" * 12] * 3, "FHFFFFHFFFFF", *["F" * 12] * 3,
        "F" * 11 + "G"]


def drawn(grid: TaxiGrid) -> str:
    return "\n".join(line.text for line in grid.lines)


def assert_whole(grid: TaxiGrid, rows: int) -> None:
    """The grid is drawn (frame, start with the agent on it, goal), every row of cells on screen."""
    text = drawn(grid)
    assert "needs" not in text and "S@" in text and "G" in text, text
    assert sum("┆" in line for line in text.splitlines()) >= rows, text


async def test_the_cliff_and_a_12x12_lake_are_drawn_at_80x24(make_app, optimal_qtable):
    """(The side-by-side cliff at 80x24 is checked with the race's own test, which waits for its runs.)"""
    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        lesson = LessonScreen(load_pages(lesson="cliff"), materials=Materials(table=optimal_qtable, comparison={}, hyper=[]),
                              clock=FakeClock())
        await app.push_screen(lesson)
        await wait_for(pilot, lambda: lesson.board is not None and bool(lesson.query(TaxiGrid)), "page 1's board")
        await pilot.pause()
        assert_whole(lesson.query_one(TaxiGrid), 4)
        lake = DriveSession(EnvConfig("FrozenLake-v1", {"desc": LAKE}), 0)
        drive = DriveScreen(lake, train_if_missing=False)
        await app.push_screen(drive)
        await wait_for(pilot, lambda: bool(drive.query(TaxiGrid)), "the lake's board")
        await pilot.pause()
        assert drive.min_size[0] <= SMALL[0] and drive.min_size[1] <= SMALL[1]
        grid = drive.query_one(TaxiGrid)
        assert_whole(grid, 12)
        assert drawn(grid).count("H○") == 4
