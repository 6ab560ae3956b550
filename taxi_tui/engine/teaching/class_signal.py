"""The presenter's writes told to the followers as they happen, beside the class file.

A follower learns of the presenter's page from the class file; polling it ten times a second cost
sixty idle tabs a third of a core between turns (each poll wakes the tab's event loop), and at a
turn every tab polled again for each of the sixty rows the others wrote, though a follower needs
none of them. So the presenter's tab, after each write a follower needs (the page, its settings, a
question posed, revealed or put away), rings a small file beside the class file (it opens and closes
it for writing); each follower's tab watches that file with Linux's inotify and reads the class file
only when it rings, at once. Where there is no inotify (another system, or the per-user limit on
inotify instances reached: ``fs.inotify.max_user_instances``, 128 by default), :func:`watch` gives
None and the tab polls as before.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

#: The file rung beside the class file: its name and the suffix added to the class file's.
SUFFIX = "-lead"
#: inotify's event for a file closed after it was opened for writing, and its flag not to follow a link.
IN_CLOSE_WRITE = 0x8
IN_DONT_FOLLOW = 0x02000000
#: Bytes read from an inotify descriptor at a time (its events are 16 bytes and a name, here none).
READ_BYTES = 4096


def signal_path(db_path: Path) -> Path:
    """The file rung for the class file at ``db_path``."""
    return db_path.with_name(db_path.name + SUFFIX)


def ring(path: Path) -> bool:
    """Tell the tabs watching ``path`` that the presenter wrote (made when missing); whether it could."""
    return _open(path, os.O_WRONLY)


def _open(path: Path, mode: int) -> bool:
    """Open ``path`` (made when missing) in ``mode`` and close it; whether it could. A symbolic link
    or a FIFO put in its place is not followed nor waited on: it only fails, and the followers read
    the class file at their slower poll."""
    try:
        os.close(os.open(path, mode | os.O_CREAT | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC, 0o600))
    except OSError:
        return False
    return True


class Watch:
    """An inotify descriptor that becomes readable when ``path`` rings (see :func:`watch`)."""

    def __init__(self, fd: int, path: Path) -> None:
        self.fd = fd
        self.path = path

    def fileno(self) -> int:
        return self.fd

    def drain(self) -> None:
        """Read the rings so far (many rings before a read are one)."""
        try:
            while os.read(self.fd, READ_BYTES):
                pass
        except OSError:  # nothing more to read (the descriptor does not block)
            pass

    def close(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1


def watch(path: Path) -> Watch | None:
    """A :class:`Watch` on ``path`` (made when missing, not rung: a tab joining rings no other), or
    None where inotify cannot be had."""
    if sys.platform != "linux" or not _open(path, os.O_RDONLY):
        return None
    import ctypes

    try:
        libc = ctypes.CDLL(None, use_errno=True)
        fd = libc.inotify_init1(os.O_NONBLOCK | os.O_CLOEXEC)
    except (OSError, AttributeError):
        return None
    if fd < 0:
        return None
    if libc.inotify_add_watch(fd, os.fsencode(path), IN_CLOSE_WRITE | IN_DONT_FOLLOW) < 0:
        os.close(fd)
        return None
    return Watch(fd, path)
