"""Scenes painted with Pillow: PNG images and animated GIFs.

Pillow is imported here only, and this module only where a raster is asked for, so the app and the
other commands never load it. The text is set in DejaVu Sans Mono where it is installed (it has
the terminal's ``●``, ``★`` and box glyphs); without it, in Pillow's own font, which lacks some of
the glyphs but keeps the letters and numbers.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING, BinaryIO, Sequence

from taxi_tui.export.files import ExportError
from taxi_tui.export.scene import Label, Line, Rect, Scene

if TYPE_CHECKING:
    from PIL import Image, ImageFont

FONT_FOLDERS = ("/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/dejavu", "/usr/share/fonts/TTF",
                "/usr/local/share/fonts", "/Library/Fonts", str(Path.home() / ".fonts"))
FONT_FILES = {False: "DejaVuSansMono.ttf", True: "DejaVuSansMono-Bold.ttf"}
DASH = 4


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
            width = int(round(item.width))
            if item.radius:
                draw.rounded_rectangle(box, item.radius, fill=item.fill, outline=item.outline, width=width)
            else:
                draw.rectangle(box, fill=item.fill, outline=item.outline, width=width)
        elif isinstance(item, Line):
            width = max(1, int(round(item.width)))
            for start, end in zip(item.points, item.points[1:]):
                if item.dash:
                    _dashed(draw, start, end, item.colour, width)
                else:
                    draw.line((start, end), fill=item.colour, width=width)
        elif isinstance(item, Label):
            draw.text((item.x, item.y), item.text, fill=item.colour, font=font(int(round(item.size)), item.bold),
                      anchor=f"{item.anchor}m")
    return image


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
    """An animated GIF of ``scenes``, each shown ``durations`` milliseconds, looping."""
    images = [paint(s) for s in scenes]
    images[0].save(handle, format="GIF", save_all=True, append_images=images[1:], duration=list(durations),
                   loop=0, disposal=1)
