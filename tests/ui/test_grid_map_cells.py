"""The policy map on the grid at every cell size: each cell shows its arrows and value whole, and the
taxi, the waiting passenger and the destination beside them, never over them. The slice shown after
a delivery, the optimum's time limit, the optimum page's label, and the legends' words on the light theme."""

from __future__ import annotations

from helpers import FakeClock
from textual.app import App, ComposeResult

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, EnvConfig, TaxiState, make_env
from taxi_tui.engine.rl.evaluate import optimum
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.teaching.lesson import load_pages, page_session
from taxi_tui.theme import variables
from taxi_tui.widgets.board_map import BoardMap
from taxi_tui.widgets.board_sources import DriveSource
from taxi_tui.widgets.grid_geometry import map_places
from taxi_tui.widgets.legend import GridLegend
from taxi_tui.widgets.lesson_board import LessonDriveSource
from taxi_tui.widgets.map_layer import value_text
from taxi_tui.widgets.map_legend import MapLegend
from taxi_tui.widgets.taxi_grid import TaxiGrid

#: Terminal sizes that give the grid (the whole screen) each way of placing the map's parts
#: (:func:`~taxi_tui.widgets.grid_geometry.map_places`; the larger cells place them as 9 x 4 does).
ROOMS = {(51, 26): (9, 4), (41, 21): (7, 3), (31, 16): (5, 2), (41, 11): (7, 1), (31, 11): (5, 1)}


class GridApp(App):
    def __init__(self, grid: GridMap) -> None:
        super().__init__()
        self.grid = grid

    def get_theme_variable_defaults(self) -> dict[str, str]:
        return variables(self.current_theme.dark)

    def compose(self) -> ComposeResult:
        yield TaxiGrid(self.grid)


def cell_lines(grid: TaxiGrid, row: int, col: int) -> list[str]:
    lay, lines = grid.layout(), [line.text for line in grid.lines]
    x0, y0 = lay.cell_origin(row, col)
    return [lines[y0 + dy][x0:x0 + lay.cell_w] for dy in range(lay.cell_h)]


async def test_arrows_and_values_stay_whole_beside_the_pieces():
    env = make_env(EnvConfig())
    q = optimum(EnvConfig()).q
    board_map = BoardMap(lambda: env, "taxi", lambda: q)
    # The taxi at Y where the passenger waits (destination R); then aboard, at R: the taxi and a mark
    # share a cell, and the other mark has a cell of its own.
    positions = [TaxiState(4, 0, 2, 0), TaxiState(0, 0, 4, 0)]
    app = GridApp(GridMap.from_env(env))
    async with app.run_test(size=(51, 26)) as pilot:
        grid = app.query_one(TaxiGrid)
        for (width, height), cell in ROOMS.items():
            await pilot.resize_terminal(width, height)
            for pos in positions:
                view = board_map.view(q, None, (pos.row, pos.col, pos.passenger, pos.destination))
                grid.position, grid.policy = pos, view
                await pilot.pause()
                lay = grid.layout()
                assert (lay.cell_w, lay.cell_h) == cell
                places = map_places(*cell)
                for row in range(5):
                    for col in range(5):
                        lines = cell_lines(grid, row, col)
                        text = "\n".join(lines)
                        assert view.cut.cell_glyph(row, col) in lines[places.glyph], (cell, pos, row, col, text)
                        if places.value is not None:
                            value = value_text(float(view.cut.values[row, col]), cell[0] - 2)
                            assert value in lines[places.value], (cell, pos, row, col, text)
                taxi = "\n".join(cell_lines(grid, pos.row, pos.col))
                assert "T" in taxi or "taxi" in taxi, (cell, pos, taxi)
                assert "●" in "\n".join(cell_lines(grid, 4, 0)) if pos.passenger == 2 else True
                assert "★" in "\n".join(cell_lines(grid, 0, 0)), (cell, pos)


def test_after_a_delivery_the_map_shows_the_slice_just_driven():
    env = make_env(EnvConfig())
    board_map = BoardMap(lambda: env, "taxi", lambda: optimum(EnvConfig()).q)
    assert board_map.current_slice((4, 3, 3, 3)) == (TAXI_IN_TAXI, 3)  # delivered at B, not "at B, to B"
    assert board_map.current_slice((4, 3, 2, 3)) == (2, 3)
    view = board_map.view(None, None, (4, 3, 3, 3))
    assert not view.cut.terminal.all() and view.cut.title() == "passenger in the taxi, destination B"


def test_the_optimum_follows_the_sessions_own_time_limit():
    session = DriveSession(EnvConfig(), 0, start_state=328, max_steps=5)
    source = DriveSource(session)
    assert (source.optimum_q() == optimum(EnvConfig(max_steps=5)).q).all()
    assert not (source.optimum_q() == optimum(EnvConfig()).q).all()  # five steps reach no delivery from far
    session.set_time_limit(True)  # back to the env's 200
    assert (BoardMap(lambda: session.env, "taxi", source.optimum_q).optimum_q() == optimum(EnvConfig()).q).all()


def test_the_optimum_pages_map_is_labelled_the_optimum():
    page = next(p for p in load_pages() if p.live == "optimum")
    source = LessonDriveSource(page_session(page, None), page.live, FakeClock())
    view = BoardMap(lambda: source.env, "taxi", source.optimum_q).view(*source.table(), (0, 0, 2, 0))
    assert view.source.startswith("optimal") and view.differs is None


class LegendApp(App):
    def get_theme_variable_defaults(self) -> dict[str, str]:
        return variables(self.current_theme.dark)

    def compose(self) -> ComposeResult:
        yield MapLegend()
        yield GridLegend("taxi")


async def test_the_legends_words_are_dark_on_the_light_theme():
    app = LegendApp()
    async with app.run_test(size=(80, 10)) as pilot:
        app.theme = "textual-light"
        await pilot.pause()
        words = [app.query_one(MapLegend).get_visual_style("map-legend--text", partial=True),
                 app.query_one(GridLegend).get_visual_style("legend--text", partial=True)]
        assert all(style.foreground.brightness < 0.5 for style in words), words
