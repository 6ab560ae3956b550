"""Where a grid's cells fall in the widget: the cell sizes tried, the fitted layout, a cell's corner.

Where no cell size fits with a line between every two rows, the rows are drawn without those lines
(no env has a wall across a column, so none is lost): a 12 x 12 lake at 80x24 needs it.
"""

from __future__ import annotations

from typing import NamedTuple

from textual.geometry import Size

from taxi_tui.engine.rl.grid_map import GridMap

#: Cell sizes (width, height) tried from the largest down; terminal cells are about twice as tall as wide.
#: The narrowest (the cliff's 12 columns at 80x24) holds a letter and one piece, or one arrow.
CELL_SIZES = ((13, 6), (11, 5), (9, 4), (7, 3), (5, 2), (3, 1), (2, 1))
#: With the map shown, a one-line cell must hold its letter, its arrows (up to four on a tie) and the
#: taxi and marks beside them: wider one-line cells come before the narrowest.
MAP_CELL_SIZES = ((13, 6), (11, 5), (9, 4), (7, 3), (5, 2), (7, 1), (5, 1), (3, 1), (2, 1))


class Layout(NamedTuple):
    """Where the grid sits in the widget: cell size, the top-left offset, and ``row_gap``: 1 where a
    line runs between two rows of cells, 0 where the rows touch."""

    cell_w: int
    cell_h: int
    left: int
    top: int
    row_gap: int = 1

    @property
    def row_step(self) -> int:
        """Lines from one row of cells to the next."""
        return self.cell_h + self.row_gap

    def cell_origin(self, row: int, col: int) -> tuple[int, int]:
        """The top-left character inside cell (``row``, ``col``), past the wall lines."""
        return self.left + 1 + col * (self.cell_w + 1), self.top + 1 + row * self.row_step


def grid_size(grid: GridMap, cell_w: int, cell_h: int, row_gap: int = 1) -> Size:
    """The characters a grid takes with cells of ``cell_w`` x ``cell_h`` (one-character walls between
    columns, and between rows where ``row_gap`` is 1)."""
    return Size(grid.cols * (cell_w + 1) + 1, grid.rows * (cell_h + row_gap) + 2 - row_gap)


def minimum_size(grid: GridMap) -> Size:
    """The smallest room the grid can be drawn in."""
    return grid_size(grid, *CELL_SIZES[-1], row_gap=0)


def fit(grid: GridMap, room: Size, mapped: bool = False) -> Layout | None:
    """The largest cell size whose grid fits in ``room``, centred; None when none fits.

    ``mapped``: the policy map is drawn over the cells (see :data:`MAP_CELL_SIZES`).
    """
    for row_gap in (1, 0):
        for cell_w, cell_h in MAP_CELL_SIZES if mapped else CELL_SIZES:
            need = grid_size(grid, cell_w, cell_h, row_gap)
            if need.width <= room.width and need.height <= room.height:
                return Layout(cell_w, cell_h, (room.width - need.width) // 2, (room.height - need.height) // 2,
                              row_gap)
    return None


class MapPlaces(NamedTuple):
    """Where a cell's parts go while the map is shown, as lines and columns inside the cell: the map's
    arrows and value, and the taxi and marks, which keep beside them, never on them.

    ``glyph`` is the arrows' line and ``glyph_room`` how many characters they may take (past the
    letter); ``value`` the value's line (None: no room for it); ``taxi`` the taxi's line; ``marks``
    the line of the passenger and destination marks, drawn right-aligned. Where ``taxi`` equals
    ``marks`` the taxi goes in short (``T``) just left of the marks.
    """

    glyph: int
    glyph_room: int
    value: int | None
    taxi: int
    marks: int

    @property
    def short_taxi(self) -> bool:
        return self.taxi == self.marks


#: What the pieces may take at the end of a one-line cell: the taxi and one mark (both marks and the
#: taxi meet only in an end state, whose single ``■`` leaves them room).
ONE_LINE_PIECES = 2


def map_places(cell_w: int, cell_h: int) -> MapPlaces:
    """Where the map's arrows and value and the pieces go in a ``cell_w`` x ``cell_h`` cell."""
    if cell_h >= 4:  # arrows, taxi, value each on a line of their own; the marks beside the letter
        return MapPlaces(1, cell_w - 1, cell_h - 1, cell_h // 2, 0)
    if cell_h == 3:  # the taxi joins the marks on the letter's line
        return MapPlaces(1, cell_w - 1, 2 if cell_w >= 7 else None, 0, 0)
    if cell_h == 2:  # the arrows beside the letter, the taxi and marks on the line below
        return MapPlaces(0, cell_w - 1, None, 1, 1)
    return MapPlaces(0, max(1, cell_w - 1 - ONE_LINE_PIECES), None, 0, 0)
