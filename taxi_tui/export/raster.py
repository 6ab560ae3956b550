"""Scenes painted with Pillow: PNG images and animated GIFs.

Pillow is imported here only, and this module only where a raster is asked for, so the app and the
other commands never load it. The text is set in DejaVu Sans Mono where it is installed (it has
the terminal's ``●``, ``★``, arrows and blocks); without it, in Pillow's own font, which lacks
them: the passenger and the destination are drawn as shapes then, and the other marks as the
nearest ASCII, so the letters and numbers stay and no mark becomes an empty box.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO

from taxi_tui.export.files import ExportError
from taxi_tui.export.scene import Label, Line, Rect, Scene

if TYPE_CHECKING:
    from PIL import Image, ImageFont

FONT_FOLDERS = ("/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/dejavu", "/usr/share/fonts/TTF",
                "/usr/local/share/fonts", "/Library/Fonts", str(Path.home() / ".fonts"))
FONT_FILES = {False: "DejaVuSansMono.ttf", True: "DejaVuSansMono-Bold.ttf"}
DASH = 4
#: Without DejaVu: what stands for the marks Pillow's own font has no glyph for.
ASCII_MARKS = str.maketrans({"●": "o", "★": "*", "○": "o", "▒": "#", "■": "#", "·": ".", "↑": "^", "↓": "v",
                             "←": "<", "→": ">"})


def require_pillow() -> None:
    """Raise an ExportError that says how to get Pillow when it is not installed."""
    try:
        import PIL  # noqa: F401
    except ImportError:
        raise ExportError("GIF and PNG pictures need Pillow: pip install pillow") from None


@cache
def font_file(bold: bool) -> str | None:
    """The path of DejaVu Sans Mono (bold or regular) if one of the usual folders has it."""
    for folder in FONT_FOLDERS:
        path = Path(folder) / FONT_FILES[bold]
        if path.is_file():
            return str(path)
    return None


@cache
def font(size: int, bold: bool) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    from PIL import ImageFont

    path = font_file(bold) or font_file(False)
    if path is None:
        return ImageFont.load_default(size)
    return ImageFont.truetype(path, size)


def paint(scene: Scene) -> Image.Image:
    """``scene`` as an RGB image."""
    from PIL import Image, ImageDraw

    image = Image.new("RGB", (scene.width, scene.height), scene.background)
    draw = ImageDraw.Draw(image)
    for item in scene.items:
        if isinstance(item, Rect):
            box = (item.x, item.y, item.x + item.w, item.y + item.h)
            width = round(item.width)
            if item.radius:
                draw.rounded_rectangle(box, item.radius, fill=item.fill, outline=item.outline, width=width)
            else:
                draw.rectangle(box, fill=item.fill, outline=item.outline, width=width)
        elif isinstance(item, Line):
            width = max(1, round(item.width))
            for start, end in zip(item.points, item.points[1:]):
                if item.dash:
                    _dashed(draw, start, end, item.colour, width)
                else:
                    draw.line((start, end), fill=item.colour, width=width)
        elif isinstance(item, Label):
            _text(draw, item)
    return image


def _text(draw, item: Label) -> None:
    text, size = item.text, round(item.size)
    if font_file(item.bold) is None and font_file(False) is None:
        if text in ("●", "★"):
            _mark(draw, text, item.x, item.y, size * 0.35, item.colour)
            return
        text = text.translate(ASCII_MARKS)
    draw.text((item.x, item.y), text, fill=item.colour, font=font(size, item.bold), anchor=f"{item.anchor}m")


def _mark(draw, glyph: str, x: float, y: float, r: float, colour: str) -> None:
    """``●`` as a disc, ``★`` as a five-pointed star, of radius ``r`` around (x, y)."""
    if glyph == "●":
        draw.ellipse((x - r, y - r, x + r, y + r), fill=colour)
        return
    points = [(x + (r if k % 2 == 0 else r * 0.45) * math.sin(k * math.pi / 5),
               y - (r if k % 2 == 0 else r * 0.45) * math.cos(k * math.pi / 5)) for k in range(10)]
    draw.polygon(points, fill=colour)


def _dashed(draw, start: tuple[float, float], end: tuple[float, float], colour: str, width: int) -> None:
    (x0, y0), (x1, y1) = start, end
    length = max(abs(x1 - x0), abs(y1 - y0))
    for k in range(0, int(length), 2 * DASH):
        a, b = k / length, min(1.0, (k + DASH) / length)
        draw.line(((x0 + (x1 - x0) * a, y0 + (y1 - y0) * a), (x0 + (x1 - x0) * b, y0 + (y1 - y0) * b)),
                  fill=colour, width=width)


def write_png(handle: BinaryIO, scene: Scene) -> None:
    """``scene`` as a PNG image."""
    paint(scene).save(handle, format="PNG", optimize=True)


def write_gif(handle: BinaryIO, scenes: Sequence[Scene], durations: Sequence[int]) -> None:
    """An animated GIF of ``scenes``, each shown ``durations`` milliseconds, looping.

    Every frame takes one palette, made once from every colour the scenes name and the first and
    last frames (for the shades of the text's edges): quantizing each frame on its own costs ten
    times more, and a palette from one frame alone misses the colours that come later (the loaded
    taxi). Each frame is kept only in that palette (a byte a pixel, not three).
    """
    from PIL import Image

    shared = _palette_image([paint(scenes[0]), paint(scenes[-1])], scenes)
    frames = [paint(scene).quantize(palette=shared, dither=Image.Dither.NONE) for scene in scenes]
    frames[0].save(handle, format="GIF", save_all=True, append_images=frames[1:], duration=list(durations),
                   loop=0, disposal=1)


#: The side of a named colour's block in the palette's picture.
SWATCH = 24


def _palette_image(sample: list[Image.Image], scenes: Sequence[Scene]) -> Image.Image:
    """A picture of ``sample`` and of every colour ``scenes`` name, quantized: the GIF's palette."""
    from PIL import Image

    named = sorted({scene.background for scene in scenes} | {c for scene in scenes for item in scene.items
                                                             for c in _colours(item) if c})
    width = max(image.width for image in sample)
    # The named colours in large blocks, so the quantizer keeps each of them exactly.
    per_row = width // SWATCH
    rows = -(-len(named) // per_row)
    board = Image.new("RGB", (width, sum(i.height for i in sample) + rows * SWATCH * 8), scenes[0].background)
    y = 0
    for image in sample:
        board.paste(image, (0, y))
        y += image.height
    for i, colour in enumerate(named):
        x, row = (i % per_row) * SWATCH, i // per_row
        board.paste(colour, (x, y + row * SWATCH * 8, x + SWATCH, y + (row + 1) * SWATCH * 8))
    return board.quantize(256, method=Image.Quantize.MEDIANCUT)


def _colours(item: Rect | Line | Label) -> tuple[str | None, ...]:
    if isinstance(item, Rect):
        return item.fill, item.outline
    return (item.colour,)
