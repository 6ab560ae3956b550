"""Atomic file writes: a temporary file in the same folder, then a rename."""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path
from typing import BinaryIO, Callable

from taxi_tui.engine.files.quota import session_quota
from taxi_tui.engine.files.reading import file_kind

#: What the temporary name of an atomic write carries after the target's (see the saves scan).
TMP_MARK = "taxi-tui-"


class NameTaken(FileExistsError):
    """The target exists and was not to be overwritten (distinct from other "exists" errors)."""


def write_atomic(path: Path, write: Callable[[BinaryIO], None], *, overwrite: bool = True) -> Path:
    """Write ``path`` through ``write(file)`` so that readers see the old file or the whole new one.

    With ``overwrite=False`` an existing ``path`` is left alone and ``FileExistsError`` raised; the
    check and the rename are one step (a hard link), so two writers cannot both win: the loser
    gets :class:`NameTaken`. A served session's write beyond its share of the folder raises
    :class:`~taxi_tui.engine.files.quota.QuotaReached` and leaves nothing behind.
    """
    path = Path(path)
    check_target(path)
    quota = session_quota()
    path.parent.mkdir(parents=True, exist_ok=True)
    # Named so that the saves scan knows it for ours (TMP_NAME): it removes what a killed write left.
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.{TMP_MARK}", suffix=".tmp")
    try:
        # mkstemp makes the file private (0600); a save should get the mode any new file gets.
        os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, "wb") as handle:
            write(handle)
            handle.flush()
            os.fsync(handle.fileno())
            size = os.fstat(handle.fileno()).st_size
        if quota is not None:
            quota.check(path, size)
        if overwrite:
            os.replace(tmp, path)
        else:
            try:
                os.link(tmp, path)
            except FileExistsError:
                raise NameTaken(str(path)) from None
            os.unlink(tmp)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    if quota is not None:
        quota.record(path, size)
    _fsync_dir(path.parent)
    return path


class NotAFileTarget(OSError):
    """The target exists and is no regular file (a device, a FIFO, a folder): never replace it."""


def check_target(path: Path) -> None:
    """Refuse (NotAFileTarget) a target that exists and is no regular file; checked again at each write."""
    # Renaming over /dev/null (as root) or a FIFO would replace it with a regular file.
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    except OSError:
        return  # the write itself will say what is wrong
    if stat.S_ISLNK(mode):
        try:
            mode = os.stat(path).st_mode
        except OSError:
            return  # a dangling link: the rename replaces the link, not what it named
    if not stat.S_ISREG(mode):
        raise NotAFileTarget(0, f"it exists and is not a regular file ({file_kind(mode)})", str(path))


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _fsync_dir(folder: Path) -> None:
    """Make the rename itself durable (where the platform lets a folder be opened)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_text_atomic(path: Path, text: str, *, overwrite: bool = True) -> Path:
    """Write UTF-8 text atomically (see :func:`write_atomic`)."""
    return write_atomic(path, lambda f: f.write(text.encode("utf-8")), overwrite=overwrite)
