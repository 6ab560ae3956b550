"""What the grid widget draws between cells: a wall line exactly where the map has a wall."""

from __future__ import annotations

import pytest
from textual.app import App, ComposeResult

from taxi_tui.engine.rl.envs import EnvConfig, make_env
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.theme import variables
from taxi_tui.widgets.taxi_grid import TaxiGrid

MAPS = [EnvConfig(), EnvConfig("FrozenLake-v1", {"map_name": "8x8"}), EnvConfig("CliffWalking-v1")]


class GridApp(App):
    def __init__(self, grid: GridMap) -> None:
        super().__init__()
        self.grid = grid

    def get_theme_variable_defaults(self) -> dict[str, str]:
        return variables(dark=True)  # the grid's colours are the app's theme variables

    def compose(self) -> ComposeResult:
        yield TaxiGrid(self.grid)


@pytest.mark.parametrize("config", MAPS, ids=lambda c: c.id)
async def test_wall_lines_are_drawn_where_the_map_has_walls(config):
    grid = GridMap.from_env(make_env(config))
    app = GridApp(grid)
    async with app.run_test(size=(100, 40)) as pilot:
        await pilot.pause()
        widget = app.query_one(TaxiGrid)
        lay, lines = widget.layout(), [line.text for line in widget.lines]
        for row in range(grid.rows):
            y = lay.top + 1 + row * (lay.cell_h + 1)
            for boundary in range(grid.cols + 1):
                char = lines[y][lay.left + boundary * (lay.cell_w + 1)]
                assert (char == "┃") == grid.wall_at(row, boundary), (row, boundary, char)
