"""What a class sees: at 80x24 the cliff's and a 12 x 12 lake's boards drawn (lesson, learn, drive), not a note of the size
they need; on a projector the passenger and destination as badges, not specks; a tie in a narrow
cell marked as one; the code view's loop head kept in view."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from helpers import FakeClock, wait_for
from textual.app import App, ComposeResult

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.envs import EnvConfig, TaxiState, encode_state, make_env
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.teaching.lesson import Materials, load_pages
from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.settings import LearnSettings
from taxi_tui.theme import HIGH_CONTRAST, THEMES, variables
from taxi_tui.widgets.board_map import BoardMap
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


class GridApp(App):
    def on_mount(self) -> None:
        self.register_theme(HIGH_CONTRAST)

    def get_theme_variable_defaults(self) -> dict[str, str]:
        return variables(self.current_theme.dark)

    def compose(self) -> ComposeResult:
        yield TaxiGrid(GridMap.from_env(make_env(EnvConfig())))


def mark_colours(grid: TaxiGrid) -> dict[str, tuple[str | None, str | None]]:
    """The (ink, block) colours of the passenger and destination glyphs as drawn."""
    found = {}
    for line in grid.lines:
        for segment in line:
            for mark in "●★":
                if mark in segment.text and segment.style.bgcolor is not None:
                    found[mark] = (segment.style.color.triplet.hex, segment.style.bgcolor.triplet.hex)
    return found


async def test_the_passenger_and_destination_are_badges_where_the_cell_has_room(optimal_qtable):
    app = GridApp()
    env = make_env(EnvConfig())
    board_map = BoardMap(lambda: env, "taxi", lambda: optimal_qtable.q)
    pos = TaxiState(3, 1, 2, 0)  # the passenger at Y, the destination R, the taxi in neither
    async with app.run_test(size=(71, 36)) as pilot:  # 13 x 6 cells, as on a projector
        grid = app.query_one(TaxiGrid)
        grid.position = pos
        for theme in THEMES:
            app.theme = theme
            for view in (None, board_map.view(optimal_qtable.q, None, tuple(pos))):
                grid.policy = view
                await pilot.pause()
                colours = app.theme_variables
                ink = colours["taxi-badge-ink"].lower()
                assert mark_colours(grid) == {"●": (ink, colours["taxi-passenger"].lower()),
                                              "★": (ink, colours["taxi-destination"].lower())}, (theme, view)


async def test_a_tie_cut_short_in_a_narrow_cell_says_more_moves_tie(optimal_qtable):
    env = make_env(EnvConfig())
    board_map = BoardMap(lambda: env, "taxi", lambda: optimal_qtable.q)
    q = np.zeros((500, 6))
    q[:, 0] = 1.0  # south everywhere; then ties in three cells of the slice (passenger at Y, destination R)
    ties = {(0, 1): (0, 1), (0, 2): (0, 1, 2), (1, 2): (2, 3)}
    for (row, col), actions in ties.items():
        state = encode_state(env, (row, col, 2, 0))
        q[state] = 0.0
        q[state, list(actions)] = 1.0
    app = GridApp()
    async with app.run_test(size=(21, 11)) as pilot:  # 3 x 1 cells: one character for the moves
        grid = app.query_one(TaxiGrid)
        grid.position = TaxiState(4, 4, 2, 0)
        grid.policy = board_map.view(q, None, (4, 4, 2, 0))
        await pilot.pause()
        assert grid.layout().cell_w == 3
        assert [cell_text(grid, *cell)[1] for cell in ties] == ["↕", "+", "↔"]
        assert cell_text(grid, 1, 1)[1] == "↓"
        await pilot.resize_terminal(31, 11)  # 5 x 1 cells: two characters
        await pilot.pause()
        assert grid.layout().cell_w == 5
        assert [cell_text(grid, *cell)[1:3] for cell in ties] == ["↓↑", "↓+", "→←"]


def cell_text(grid: TaxiGrid, row: int, col: int) -> str:
    lay = grid.layout()
    x0, y0 = lay.cell_origin(row, col)
    return grid.lines[y0].text[x0:x0 + lay.cell_w]


async def test_the_learn_screen_at_80x24_draws_the_cliff_and_keeps_the_code_views_head(isolated_saves):
    """The cliff's grid got 22 columns beside the panels; SARSA's loop with its notes is taller than the
    code view, whose first two rows went out of view."""
    from taxi_tui.widgets.code_panel import CodePanel

    config = replace(preset("tutorial", seed=0, env=EnvConfig("CliffWalking-v1")), algorithm="sarsa")
    app = TaxiApp(LearnSettings(saves=isolated_saves, config=config))
    async with app.run_test(size=SMALL) as pilot:
        await wait_for(pilot, lambda: bool(app.screen.query(TaxiGrid)), "the learn screen")
        await pilot.pause()
        assert_whole(app.screen.query_one(TaxiGrid), 4)
        await pilot.press("c")
        panel = app.screen.query_one(CodePanel)
        clipped = 0
        for _ in range(8):  # two whole updates, phase by phase
            await pilot.press("n")
            rows = panel.render().plain.splitlines()
            program, line = panel.frame.program, panel.frame.line
            assert rows[0].startswith("for episode") and rows[1].lstrip().startswith("alpha, gamma"), rows
            assert any(row.startswith(program.lines[line]) for row in rows), (program.lines[line], rows)
            clipped += rows[2].strip() == "⋮"
        assert clipped  # the panel was too short for the loop at least once
