"""The policy and value map, drawn over the grid's cells: each cell's greedy move(s), its value as a
colour from a five-step scale (and as a number where the cell has room), cells never updated and
cells where the learned policy differs from the optimal one.

:class:`MapView` is what a screen hands the grid; :func:`draw_map` draws it on the grid's canvas.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

from rich.style import Style

from taxi_tui.widgets.canvas import Canvas
from taxi_tui.widgets.grid_geometry import map_places

if TYPE_CHECKING:  # the policy module (and numpy) are loaded when a map is first drawn, not for the first frame
    import numpy as np

    from taxi_tui.engine.rl.policy import PolicySlice

#: The value scale's component classes, lowest to highest (theme variables $taxi-heat-0 .. 4).
HEAT_CLASSES = tuple(f"heat-{i}" for i in range(5))
#: Marks the cells where the learned greedy move is not an optimal one.
DIFFERS = "*"
#: Ends the arrows that fit where more moves tie than the cell has room for.
MORE_TIED = "+"
#: Two tied moves drawn in one character, where a cell has room for only one.
PAIRS = {frozenset("↓↑"): "↕", frozenset("→←"): "↔"}


@dataclass(frozen=True, eq=False)
class MapView:
    """A slice to draw, the value edges of its colour bins, and where it differs from the optimum.

    ``source`` says whose values they are ("learned", "optimal (value iteration)").
    """

    cut: PolicySlice
    edges: np.ndarray
    differs: np.ndarray | None = None
    source: str = "learned"

    def bin_of(self, value: float) -> int:
        """The colour bin (0 .. 4) of ``value``."""
        import numpy as np

        return int(np.clip(np.searchsorted(self.edges[1:-1], value, side="right"), 0, len(HEAT_CLASSES) - 1))


def cell_signature(view: MapView, row: int, col: int) -> tuple:
    """What decides how a cell is drawn: the grid paints a cell again only when this changes."""
    cut = view.cut
    if cut.terminal[row, col]:
        return ("end",)
    kind = "fresh" if cut.fresh[row, col] else view.bin_of(float(cut.values[row, col]))
    differs = view.differs is not None and bool(view.differs[row, col])
    return (kind, cut.cell_glyph(row, col), f"{cut.values[row, col]:.1f}", differs)


def draw_cell(canvas: Canvas, view: MapView, row: int, col: int, x0: int, y0: int, cell_w: int, cell_h: int,
              style: Callable[..., Style]) -> None:
    """Paint one cell of ``view`` on ``canvas``, its top-left corner at (x0, y0)."""
    cut = view.cut
    if cut.terminal[row, col]:
        base = style("map-end")
    elif cut.fresh[row, col]:
        base = style("map-fresh")
    else:
        base = style(HEAT_CLASSES[view.bin_of(float(cut.values[row, col]))])
    for dy in range(cell_h):
        canvas.text(x0, y0 + dy, " " * cell_w, base)
    _draw_cell(canvas, view, row, col, x0, y0, cell_w, cell_h, base, style)


def _draw_cell(canvas: Canvas, view: MapView, row: int, col: int, x0: int, y0: int, w: int, h: int,
               base: Style, style) -> None:
    cut = view.cut
    places = map_places(w, h)
    differs = view.differs is not None and bool(view.differs[row, col])
    room = places.glyph_room
    mark = DIFFERS if differs and room > 1 else ""
    text = tied_text(cut.cell_glyph(row, col), room - len(mark)) + mark
    line = y0 + places.glyph
    # One line: the arrows follow the letter, leaving the cell's end to the taxi and the marks.
    x = x0 + 1 if h == 1 else x0 + max(1, (w - len(text)) // 2)
    canvas.text(x, line, text, base + style("map-glyph", True))
    if differs and text.endswith(DIFFERS):
        canvas.put(x + len(text) - 1, line, DIFFERS, base + style("map-differs", True))
    if places.value is not None and not cut.terminal[row, col]:
        value = value_text(float(cut.values[row, col]), w - 2)
        canvas.text(x0 + w - len(value) - 1, y0 + places.value, value, base + style("map-value", True))


def tied_text(glyphs: str, room: int) -> str:
    """A cell's greedy moves in at most ``room`` characters: those that fit and ``+`` for the rest
    (alone in a single character, unless the two tied moves are a pair such as ``↕``)."""
    if len(glyphs) <= room:
        return glyphs
    if room == 1:
        return PAIRS.get(frozenset(glyphs), MORE_TIED) if len(glyphs) == 2 else MORE_TIED
    return glyphs[: room - 1] + MORE_TIED


def value_text(value: float, room: int) -> str:
    """A cell's value in at most ``room`` characters: one decimal, or none where that is too long."""
    text = f"{value:.1f}"
    return text if len(text) <= room else f"{value:.0f}"[:room]
