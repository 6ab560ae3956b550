"""The taxi in the grid's one-line cells (the lesson's and the Learn screen's boards at 80x24): what it
carries, and whether the last step was a penalty, is in its text, never in its colour alone."""

from __future__ import annotations

import pytest
from rich.style import Style

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, EnvConfig, TaxiState, make_env
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.widgets.canvas import Canvas
from taxi_tui.widgets.grid_geometry import Layout, grid_size
from taxi_tui.widgets.grid_pieces import Pieces, draw_pieces

GRID = GridMap.from_env(make_env(EnvConfig()))
ONE_LINE = Layout(3, 1, 0, 0)


def cell_text(pieces: Pieces) -> str:
    """The three characters of the taxi's cell, drawn in one-line cells of three."""
    canvas = Canvas(grid_size(GRID, 3, 1), Style())
    draw_pieces(canvas, GRID, ONE_LINE, pieces, lambda *names, partial=False: Style())
    x0, y0 = ONE_LINE.cell_origin(pieces.position.row, pieces.position.col)
    return "".join(canvas.chars[y0][x0:x0 + 3])


@pytest.mark.parametrize(("pieces", "text"), [
    (Pieces(TaxiState(2, 2, TAXI_IN_TAXI, 0)), " T●"),  # carrying, as the legend's taxi●
    (Pieces(TaxiState(2, 2, 0, 1), penalty=True), " T!"),  # an illegal pickup or dropoff
    (Pieces(TaxiState(2, 2, 0, 1)), " T "),  # empty
    (Pieces(TaxiState(0, 0, 0, 1)), " ●T"),  # at R (the letter is the tiles' layer), the passenger waiting
    (Pieces(TaxiState(0, 0, TAXI_IN_TAXI, 0)), " T●"),  # aboard, at its destination R: the taxi comes first
], ids=["carrying", "penalty", "empty", "waiting-here", "carrying-at-pad"])
def test_a_one_line_cell_says_in_text_what_the_taxi_carries(pieces, text):
    assert cell_text(pieces) == text
