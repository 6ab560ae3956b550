"""The policy and value map of a slice as a scene: each cell in its value's colour (the app's
five-step scale), its greedy move(s) and its value, ``*`` where the move is not an optimal one."""

from __future__ import annotations

from taxi_tui.engine.rl.env_facts import pickup_words
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.export.grid_scene import GridBox, cell_size, draw_letter, draw_lines
from taxi_tui.export.palette import Palette
from taxi_tui.export.scene import Label, Rect, Scene, text_width
from taxi_tui.widgets.map_layer import DIFFERS, HEAT_CLASSES, MapView

MARGIN, HEADER, FOOTER = 16, 76, 64
#: Text sizes: the title, the slice under it, the note on the marks.
TITLE, SUBTITLE, NOTE = 18, 16, 13
MARKS = "arrows: greedy moves; {pickup}· never updated; ■ an end"
#: The colour scale's room: its label, five swatches and the top value.
SCALE_WIDTH = 2 * 16 + 52 + 5 * 54 + 90


def policy_scene(view: MapView, grid: GridMap, title: str, pal: Palette) -> Scene:
    """``view`` on ``grid``, ``title`` above it and the colour scale under it."""
    cell = cell_size(grid)
    cut = view.cut
    marks = MARKS.format(pickup=pickup_words(cut.names))
    marks += "; * not optimal" if view.differs is not None else ""
    texts = ((title, TITLE), (cut.title(), SUBTITLE), (marks, NOTE))
    width = int(max(2 * MARGIN + grid.cols * cell, SCALE_WIDTH, *(2 * MARGIN + text_width(t, size) for t, size in texts)))
    scene = Scene(width, int(HEADER + grid.rows * cell + FOOTER), pal["background"])
    box = GridBox((width - grid.cols * cell) / 2, HEADER, cell)
    # FrozenLake's values lie within 0 and 1: one decimal would show most cells alike.
    places = 2 if view.edges[-1] - view.edges[0] < 5 else 1
    for row in range(grid.rows):
        for col in range(grid.cols):
            x, y = box.corner(row, col)
            if cut.terminal[row, col]:
                fill = pal["map-end"]
            elif cut.fresh[row, col]:
                fill = pal["map-fresh"]
            else:
                fill = pal[HEAT_CLASSES[view.bin_of(float(cut.values[row, col]))]]
            scene.add(Rect(x, y, cell, cell, fill))
            # The grid worlds' letters take the text's colour: their own is made for their own tiles.
            draw_letter(scene, grid, box, row, col, pal, None if grid.family == "taxi" else pal["text"])
            differs = view.differs is not None and bool(view.differs[row, col])
            glyph = cut.cell_glyph(row, col)
            scene.add(Label(x + cell / 2, y + cell * 0.45, glyph, pal["text"], cell * (0.34 if len(glyph) < 3 else 0.24),
                            bold=True))
            if differs:
                scene.add(Label(x + cell * 0.86, y + cell * 0.2, DIFFERS, pal["error-text"], cell * 0.34, bold=True))
            if not cut.terminal[row, col]:
                scene.add(Label(x + cell / 2, y + cell * 0.78, f"{cut.values[row, col]:.{places}f}", pal["text"], cell * 0.2))
    draw_lines(scene, grid, box, pal)
    scene.add(Label(MARGIN, 24, title, pal["text"], TITLE, bold=True, anchor="l"))
    if cut.title():
        scene.add(Label(MARGIN, 54, cut.title(), pal["muted"], SUBTITLE, anchor="l"))
    y = HEADER + grid.rows * cell + 24
    _draw_scale(scene, view, pal, y, places)
    scene.add(Label(MARGIN, y + 26, marks, pal["muted"], NOTE, anchor="l"))
    return scene


def _draw_scale(scene: Scene, view: MapView, pal: Palette, y: float, places: int) -> None:
    """The five colours with the value each starts at, then what the marks mean."""
    edges = view.edges
    swatch = 52
    x = MARGIN
    scene.add(Label(x, y, "value", pal["muted"], 14, anchor="l"))
    x += 52
    for i, name in enumerate(HEAT_CLASSES):
        scene.add(Rect(x, y - 10, swatch, 20, pal[name]),
                  Label(x + swatch / 2, y, f"{edges[i]:.{places}f}", pal["text"], 12))
        x += swatch + 2
    scene.add(Label(x + 4, y, f"to {edges[-1]:.{places}f}", pal["muted"], 14, anchor="l"))
