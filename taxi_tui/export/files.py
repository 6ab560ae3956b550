"""Writing a picture: atomically (readers see the old file or the whole new one), a failure in one
line."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import BinaryIO

from taxi_tui.engine.errors import TaxiTuiError, printable
from taxi_tui.engine.files.atomic import NameTaken, write_atomic
from taxi_tui.engine.files.reading import describe_os_error


class ExportError(TaxiTuiError):
    """A picture that cannot be made or written."""


def write_picture(path: Path, write: Callable[[BinaryIO], None], *, overwrite: bool = True,
                  make_folder: bool = False) -> Path:
    """Write ``path`` through ``write(file)`` atomically; an OSError becomes an :class:`ExportError`
    (but :class:`~taxi_tui.engine.files.atomic.NameTaken`, with ``overwrite=False``, stays itself).
    The folder must exist: a picture's path is typed by hand, and a typo must not make folders
    (``make_folder``: it is the app's saves folder, made on its first save as for tables)."""
    folder = Path(path).parent
    if not make_folder and not folder.is_dir():
        what = "no such folder" if not folder.exists() else "not a folder"
        raise ExportError(f"cannot write {printable(path)}: {printable(folder)} is {what}")
    try:
        return write_atomic(Path(path), write, overwrite=overwrite)
    except NameTaken:
        raise
    except OSError as exc:
        raise ExportError(f"cannot write {printable(path)}: {describe_os_error(exc)}") from None


def write_text_picture(path: Path, text: str, *, overwrite: bool = True, make_folder: bool = False) -> Path:
    """Write an SVG (or any text) atomically, UTF-8."""
    return write_picture(path, lambda f: f.write(text.encode("utf-8")), overwrite=overwrite, make_folder=make_folder)


def suffix_of(path: Path, known: tuple[str, ...], option: str) -> str:
    """The suffix of ``path`` (lower case) when it is one of ``known``, else an ExportError."""
    suffix = Path(path).suffix.lower()
    if suffix not in known:
        shown = printable(Path(path).suffix) or "none"
        raise ExportError(f"{option} {printable(path)}: unknown suffix {shown}; use {', '.join(known)}")
    return suffix
