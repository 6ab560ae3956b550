"""What a picture is made of, before it is painted: rectangles, lines and text on a canvas of
pixels. One scene becomes a GIF frame (:mod:`~taxi_tui.export.raster`) or an SVG
(:mod:`~taxi_tui.export.vector`), so both show the same drawing.
"""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Rect:
    """A filled rectangle (``radius``: rounded corners); ``outline`` drawn ``width`` pixels wide."""

    x: float
    y: float
    w: float
    h: float
    fill: str | None
    outline: str | None = None
    width: float = 0
    radius: float = 0


@dataclass(frozen=True)
class Line:
    """A polyline through ``points``; ``dash``: drawn dashed (the grid's open boundaries)."""

    points: tuple[tuple[float, float], ...]
    colour: str
    width: float = 1
    dash: bool = False


@dataclass(frozen=True)
class Label:
    """Text; ``anchor`` is where (x, y) lies on it: ``l``, ``m`` or ``r`` across, always mid-height."""

    x: float
    y: float
    text: str
    colour: str
    size: float = 16
    bold: bool = False
    anchor: str = "m"


#: The advance of a monospace character (DejaVu Sans Mono's), as a share of the text size.
CHAR_WIDTH = 0.61


def text_width(text: str, size: float) -> float:
    """About how wide ``text`` is at ``size``, in pixels (monospace), for making room for it."""
    return CHAR_WIDTH * size * len(text)


@dataclass
class Scene:
    """A picture of ``width`` x ``height`` pixels on ``background``; ``items`` painted in order."""

    width: int
    height: int
    background: str
    items: list[Rect | Line | Label] = field(default_factory=list)

    def add(self, *items: Rect | Line | Label) -> None:
        self.items.extend(items)
