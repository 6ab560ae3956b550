"""The grid as a scene: the same tiles, walls, letters and pieces the terminal's grid draws
(:mod:`taxi_tui.widgets.grid_tiles`, :mod:`taxi_tui.widgets.grid_pieces`), in pixels."""

from __future__ import annotations

from dataclasses import dataclass

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, TaxiState
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.export.palette import Palette
from taxi_tui.export.scene import Label, Line, Rect, Scene
from taxi_tui.widgets.grid_pieces import PASSENGER, SLIP, Pieces
from taxi_tui.widgets.grid_tiles import CLIFF, DESTINATION, HOLE, tile_class

#: Cell sizes in pixels: the largest that keeps the grid within ``MAX_GRID`` pixels across.
MAX_CELL, MIN_CELL, MAX_GRID = 84, 40, 720
WALL, GAP = 5, 1


@dataclass(frozen=True)
class GridBox:
    """Where a grid lies in a scene: its top-left corner and the side of a cell, in pixels."""

    x: float
    y: float
    cell: float

    def corner(self, row: int, col: int) -> tuple[float, float]:
        return self.x + col * self.cell, self.y + row * self.cell


def cell_size(grid: GridMap) -> int:
    """The side of a cell for ``grid``: large on small grids, never under ``MIN_CELL``."""
    return max(MIN_CELL, min(MAX_CELL, MAX_GRID // max(grid.cols, grid.rows)))


def draw_tiles(scene: Scene, grid: GridMap, box: GridBox, pal: Palette, letters: bool = True) -> None:
    """Every cell's floor, its letter and the marks that never move (hole, cliff, the lake's goal)."""
    c = box.cell
    for row in range(grid.rows):
        for col in range(grid.cols):
            x, y = box.corner(row, col)
            tile = grid.tile(row, col)
            kind = tile_class(grid, tile)
            scene.add(Rect(x, y, c, c, tile_fill(pal, kind)))
            if letters:
                draw_letter(scene, grid, box, row, col, pal)
            mark = {"H": HOLE, "C": CLIFF}.get(tile) if grid.family != "taxi" else None
            if mark:
                scene.add(Label(x + c / 2, y + c * 0.78, mark * 3, ink_of(pal, kind), c * 0.24))
            if tile == "G" and grid.family != "taxi":
                scene.add(Label(x + c * 0.82, y + c * 0.2, DESTINATION, pal["destination"], c * 0.3, bold=True))


def draw_letter(scene: Scene, grid: GridMap, box: GridBox, row: int, col: int, pal: Palette,
                colour: str | None = None) -> None:
    """A tile's letter in its top-left corner (Taxi's pads; the grid worlds' S, H, G, C), in its
    tile's colour unless ``colour`` is given."""
    tile = grid.tile(row, col)
    named = bool(tile.strip()) and tile != "." and (grid.family == "taxi" or tile in "SGHC")
    if named:
        x, y = box.corner(row, col)
        scene.add(Label(x + box.cell * 0.2, y + box.cell * 0.2, tile, colour or ink_of(pal, tile_class(grid, tile)),
                        box.cell * 0.3, bold=True))


def tile_fill(pal: Palette, kind: str) -> str:
    if kind.startswith("pad-") or kind in ("ice", "hole", "goal", "cliff"):
        return pal[f"{kind}-tile"]
    return pal["floor"]


def ink_of(pal: Palette, kind: str) -> str:
    return pal[kind] if kind.startswith("pad-") or kind in ("ice", "hole", "goal", "cliff") else pal["muted"]


def draw_lines(scene: Scene, grid: GridMap, box: GridBox, pal: Palette) -> None:
    """The frame and the walls thick, the boundaries a move passes thin and dashed (under the walls)."""
    c, x0, y0 = box.cell, box.x, box.y
    w, h, half = grid.cols * c, grid.rows * c, WALL / 2
    for boundary in range(1, grid.rows):
        y = y0 + boundary * c
        scene.add(Line(((x0, y), (x0 + w, y)), pal["gap"], GAP, dash=True))
    walls = []
    for row in range(grid.rows):
        for boundary in range(1, grid.cols):
            x, top = x0 + boundary * c, y0 + row * c
            if grid.wall_at(row, boundary):
                # Half a wall past the cell at both ends, so the walls of rows one under the other join.
                walls.append(Rect(x - half, top - half, WALL, c + WALL, pal["wall"]))
            else:
                scene.add(Line(((x, top), (x, top + c)), pal["gap"], GAP, dash=True))
    # The frame as four bars centred on the edge: an outline lies inside the box in Pillow, across it in SVG.
    scene.add(*walls, Rect(x0 - half, y0 - half, w + WALL, WALL, pal["wall"]),
              Rect(x0 - half, y0 + h - half, w + WALL, WALL, pal["wall"]),
              Rect(x0 - half, y0 - half, WALL, h + WALL, pal["wall"]),
              Rect(x0 + w - half, y0 - half, WALL, h + WALL, pal["wall"]))


def draw_pieces(scene: Scene, grid: GridMap, box: GridBox, pieces: Pieces, pal: Palette) -> None:
    """The taxi (or the agent ``@``), the waiting passenger ``●``, the destination ``★``, a bumped wall."""
    c = box.cell
    pos = pieces.position
    if isinstance(pos, TaxiState):
        draw_marks(scene, grid, box, pos.passenger, pos.destination, pal)
    x, y = box.corner(pos.row, pos.col)
    text, fill = _body(pieces, pal)
    width = c * (0.8 if len(text) > 2 else 0.5)
    scene.add(Rect(x + (c - width) / 2, y + c * 0.34, width, c * 0.32, fill, radius=c * 0.08),
              Label(x + c / 2, y + c / 2, text, pal["ink"] if fill != pal["error"] else pal["text"], c * 0.22,
                    bold=True))
    _draw_bump(scene, box, pieces, pal)


def draw_marks(scene: Scene, grid: GridMap, box: GridBox, passenger: int, destination: int, pal: Palette) -> None:
    """Taxi's waiting passenger ``●`` (none when aboard) and the destination ``★``."""
    c = box.cell
    if passenger != TAXI_IN_TAXI:
        x, y = box.corner(*grid.locs[passenger])
        scene.add(Label(x + c / 2, y + c * 0.8, PASSENGER, pal["passenger"], c * 0.32, bold=True))
    x, y = box.corner(*grid.locs[destination])
    scene.add(Label(x + c * 0.8, y + c * 0.2, DESTINATION, pal["destination"], c * 0.38, bold=True))


def _body(pieces: Pieces, pal: Palette) -> tuple[str, str]:
    """The taxi's (or agent's) text and colour: loaded, penalised or slipped show in the text too."""
    pos = pieces.position
    if isinstance(pos, TaxiState):
        loaded = pos.passenger == TAXI_IN_TAXI
        fill = pal["error"] if pieces.penalty else pal["taxi-loaded" if loaded else "taxi-empty"]
        mark = "!" if pieces.penalty else SLIP if pieces.slipped else ""
        return "taxi" + (PASSENGER if loaded else "") + mark, fill
    mark = "!" if pieces.penalty else DESTINATION if pieces.done else SLIP if pieces.slipped else ""
    return "@" + mark, pal["error"] if pieces.penalty else pal["accent"]


def _draw_bump(scene: Scene, box: GridBox, pieces: Pieces, pal: Palette) -> None:
    """A thick bar in the error colour on the side of the cell whose wall the last move hit."""
    if pieces.bump is None:
        return
    c, thick = box.cell, max(6, box.cell * 0.1)
    x, y = box.corner(pieces.position.row, pieces.position.col)
    bars = {"north": (x, y, c, thick), "south": (x, y + c - thick, c, thick),
            "west": (x, y, thick, c), "east": (x + c - thick, y, thick, c)}
    if pieces.bump in bars:
        scene.add(Rect(*bars[pieces.bump], pal["error"]))
