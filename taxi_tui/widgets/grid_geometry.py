"""Where a grid's cells fall in the widget: the cell sizes tried, the fitted layout, a cell's corner."""

from __future__ import annotations

from typing import NamedTuple

from textual.geometry import Size

from taxi_tui.engine.rl.grid_map import GridMap

#: Cell sizes (width, height) tried from the largest down; terminal cells are about twice as tall as wide.
CELL_SIZES = ((13, 6), (11, 5), (9, 4), (7, 3), (5, 2), (3, 1))


class Layout(NamedTuple):
    """Where the grid sits in the widget: cell size and the top-left offset."""

    cell_w: int
    cell_h: int
    left: int
    top: int

    def cell_origin(self, row: int, col: int) -> tuple[int, int]:
        """The top-left character inside cell (``row``, ``col``), past the wall lines."""
        return self.left + 1 + col * (self.cell_w + 1), self.top + 1 + row * (self.cell_h + 1)


def grid_size(grid: GridMap, cell_w: int, cell_h: int) -> Size:
    """The characters a grid takes with cells of ``cell_w`` x ``cell_h`` (one-character walls between)."""
    return Size(grid.cols * (cell_w + 1) + 1, grid.rows * (cell_h + 1) + 1)


def minimum_size(grid: GridMap) -> Size:
    """The smallest room the grid can be drawn in."""
    return grid_size(grid, *CELL_SIZES[-1])


def fit(grid: GridMap, room: Size) -> Layout | None:
    """The largest cell size whose grid fits in ``room``, centred; None when none fits."""
    for cell_w, cell_h in CELL_SIZES:
        need = grid_size(grid, cell_w, cell_h)
        if need.width <= room.width and need.height <= room.height:
            return Layout(cell_w, cell_h, (room.width - need.width) // 2, (room.height - need.height) // 2)
    return None
