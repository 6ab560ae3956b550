"""Scenes written as SVG: plain shapes and text, in DejaVu Sans Mono where the viewer has it (the
font the GIFs use), else the viewer's monospace."""

from __future__ import annotations

from xml.sax.saxutils import escape

from taxi_tui.engine.errors import printable
from taxi_tui.export.scene import Label, Line, Rect, Scene

FONTS = "'DejaVu Sans Mono', 'Menlo', 'Consolas', monospace"
ANCHORS = {"l": "start", "m": "middle", "r": "end"}


def svg_text(scene: Scene, title: str = "") -> str:
    """``scene`` as an SVG document; ``title`` (shown by viewers on hover) is text, never markup."""
    out = [(f'<svg xmlns="http://www.w3.org/2000/svg" width="{scene.width}" height="{scene.height}" '
            f'viewBox="0 0 {scene.width} {scene.height}" font-family="{FONTS}">')]
    if title:
        out.append(f"<title>{escape(printable(title))}</title>")
    out.append(f'<rect width="100%" height="100%" fill="{scene.background}"/>')
    for item in scene.items:
        out.append(_element(item))
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _element(item: Rect | Line | Label) -> str:
    if isinstance(item, Rect):
        stroke = f' stroke="{item.outline}" stroke-width="{_n(item.width)}"' if item.outline else ""
        corner = f' rx="{_n(item.radius)}"' if item.radius else ""
        return (f'<rect x="{_n(item.x)}" y="{_n(item.y)}" width="{_n(item.w)}" height="{_n(item.h)}"{corner} '
                f'fill="{item.fill or "none"}"{stroke}/>')
    if isinstance(item, Line):
        points = " ".join(f"{_n(x)},{_n(y)}" for x, y in item.points)
        dash = ' stroke-dasharray="4 4"' if item.dash else ""
        return (f'<polyline points="{points}" fill="none" stroke="{item.colour}" stroke-width="{_n(item.width)}"'
                f'{dash} stroke-linejoin="round"/>')
    weight = ' font-weight="bold"' if item.bold else ""
    return (f'<text x="{_n(item.x)}" y="{_n(item.y)}" font-size="{_n(item.size)}"{weight} fill="{item.colour}" '
            f'text-anchor="{ANCHORS[item.anchor]}" dominant-baseline="central" xml:space="preserve">'
            f"{escape(printable(item.text))}</text>")


def _n(value: float) -> str:
    """A coordinate with at most one decimal (``12``, ``12.5``)."""
    return f"{value:.1f}".rstrip("0").rstrip(".")
