"""The grid's still layer: the frame, the walls between cells, each cell's floor and letter (a pad, S,
H, G, C) and the marks that never move (a hole ``○``, the cliff ``▒``, FrozenLake's goal ``★``).

It is drawn once per size and theme; ``style(name, partial=False)`` gives the rich style of the
widget's component class ``taxi-grid--<name>``.
"""

from __future__ import annotations

from typing import Callable

from rich.style import Style
from textual.geometry import Size

from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.widgets.canvas import Canvas
from taxi_tui.widgets.grid_geometry import Layout

StyleOf = Callable[..., Style]

PAD_CLASSES = {"R": "pad-r", "G": "pad-g", "Y": "pad-y", "B": "pad-b"}
LAKE_CLASSES = {"S": "start", "F": "ice", "H": "hole", "G": "goal"}
CLIFF_CLASSES = {"S": "start", "G": "goal", "C": "cliff", ".": "floor"}

DESTINATION = "★"
HOLE = "○"
CLIFF = "▒"

#: Heavy box-drawing characters by which arms they have: (up, down, left, right).
JUNCTIONS = {
    (True, True, True, True): "╋", (True, True, True, False): "┫", (True, True, False, True): "┣",
    (True, False, True, True): "┻", (False, True, True, True): "┳", (True, True, False, False): "┃",
    (False, False, True, True): "━", (True, False, True, False): "┛", (True, False, False, True): "┗",
    (False, True, True, False): "┓", (False, True, False, True): "┏", (True, False, False, False): "╹",
    (False, True, False, False): "╻", (False, False, True, False): "╸", (False, False, False, True): "╺",
}


def tile_class(grid: GridMap, tile: str) -> str:
    """The component class (without its ``taxi-grid--`` prefix) of a tile of ``grid``'s family."""
    family = grid.family
    if family == "taxi":
        return PAD_CLASSES.get(tile, "floor")
    if family == "frozenlake":
        return LAKE_CLASSES.get(tile, "floor")
    return CLIFF_CLASSES.get(tile, "floor")


def draw_tiles(canvas: Canvas, grid: GridMap, lay: Layout, style: StyleOf) -> None:
    """The whole still layer: the lines, then every cell's tile."""
    draw_lines(canvas, grid, lay, style)
    for row in range(grid.rows):
        for col in range(grid.cols):
            draw_tile(canvas, grid, lay, row, col, style)


def draw_note(room: Size, lines: list[str], background: Style, style: StyleOf) -> Canvas:
    """A canvas of ``room`` with ``lines`` centred on it (said instead of a grid that does not fit)."""
    canvas = Canvas(room, background)
    note = style("note")
    top = max(0, (room.height - len(lines)) // 2)
    for i, text in enumerate(lines):
        canvas.text(max(0, (room.width - len(text)) // 2), top + i, text, note)
    return canvas


def draw_lines(canvas: Canvas, grid: GridMap, lay: Layout, style: StyleOf) -> None:
    """The frame, the walls between cells and faint dotted lines where a move can pass."""
    g, w, h = grid, lay.cell_w, lay.cell_h
    wall, gap = style("wall"), style("gap")
    # The lines above each row and below the last; between rows only where the layout leaves one.
    ruled = [0, g.rows] if not lay.row_gap else range(g.rows + 1)
    for r in ruled:
        y = lay.cell_origin(r, 0)[1] - 1 if r < g.rows else lay.cell_origin(r - 1, 0)[1] + h
        for c in range(g.cols + 1):
            x = lay.left + c * (w + 1)
            arms = (
                r > 0 and g.wall_at(r - 1, c),
                r < g.rows and g.wall_at(r, c),
                c > 0 and r in (0, g.rows),
                c < g.cols and r in (0, g.rows),
            )
            if any(arms):
                canvas.put(x, y, JUNCTIONS[arms], wall)
            if c < g.cols and r in (0, g.rows):
                canvas.text(x + 1, y, "━" * w, wall)
    for r in range(g.rows):
        y0 = lay.cell_origin(r, 0)[1]
        for c in range(g.cols + 1):
            x = lay.left + c * (w + 1)
            is_wall = g.wall_at(r, c)
            for dy in range(h):
                canvas.put(x, y0 + dy, "┃" if is_wall else "┆", wall if is_wall else gap)


def _named(grid: GridMap, tile: str) -> bool:
    # Taxi names its pads; the grid worlds name only start, goal, holes and cliff, not plain floor.
    return bool(tile.strip()) and tile != "." and (grid.family == "taxi" or tile in "SGHC")


def draw_tile(canvas: Canvas, grid: GridMap, lay: Layout, row: int, col: int, style: StyleOf) -> None:
    """A cell's floor, its letter (a pad, S, H, G, C) and the marks that never move."""
    x0, y0 = lay.cell_origin(row, col)
    w, h = lay.cell_w, lay.cell_h
    tile = grid.tile(row, col)
    base = style(tile_class(grid, tile))
    for dy in range(h):
        canvas.text(x0, y0 + dy, " " * w, base)
    if _named(grid, tile):
        canvas.put(x0, y0, tile, base)  # the tile's style colours its letter
    fixed = {"H": HOLE * 3, "C": CLIFF * 3}.get(tile) if grid.family != "taxi" else None
    if fixed:
        if h == 1:
            canvas.put(x0 + w - 1, y0, fixed[0], base)
        else:
            canvas.text(x0 + max(0, (w - len(fixed)) // 2), y0 + h - 1, fixed, base)
    if tile == "G" and grid.family != "taxi":
        canvas.put(x0 + w - 1, y0, DESTINATION, base + style("destination", partial=True))


def draw_letter(canvas: Canvas, grid: GridMap, lay: Layout, row: int, col: int, style: StyleOf) -> None:
    """A tile's letter again, over the map's colours, so the pads and holes stay named."""
    tile = grid.tile(row, col)
    if _named(grid, tile):
        x0, y0 = lay.cell_origin(row, col)
        canvas.put(x0, y0, tile, style(tile_class(grid, tile)))
