"""The app's screenshot key: the screen as Textual draws it in SVG, saved into the saves folder
under a new name."""

from __future__ import annotations

from datetime import datetime
from pathlib import Path

from taxi_tui.engine.files.atomic import NameTaken
from taxi_tui.export.files import write_text_picture


def screenshot_name(screen: str, when: datetime) -> str:
    """``screenshot-replay-20250102-030405.svg``: the screen and the moment."""
    slug = "".join(c for c in screen.lower() if c.isalnum()) or "screen"
    return f"screenshot-{slug}-{when:%Y%m%d-%H%M%S}.svg"


def save_screenshot_svg(svg: str, folder: Path, screen: str, when: datetime | None = None) -> Path:
    """Write ``svg`` into ``folder`` atomically under a name no file has yet; returns its path.

    Raises:
        ExportError: when it cannot be written (with the reason, in one line).
    """
    base = screenshot_name(screen, when or datetime.now())
    path, n = Path(folder) / base, 2
    while True:
        try:
            # Two presses within a second must not overwrite the first picture.
            return write_text_picture(path, svg, overwrite=False, make_folder=True)
        except NameTaken:
            path = Path(folder) / f"{base.removesuffix('.svg')}-{n}.svg"
            n += 1
