"""Reading files that come from outside: regular files only, bounded in size before they are read.

A replay on a FIFO would block forever, one linked to ``/dev/zero`` would never end; a file the
user may not read is a permission problem, not "not a zip archive". Every loader reads through
:func:`read_bounded`, which says each of these in one line.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path


class FileProblem(OSError):
    """A path that cannot be read as a file; the message is one line meant for the user."""


def describe_os_error(exc: OSError) -> str:
    """``permission denied``, ``no such file`` ...: an OSError in a few words."""
    if exc.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    if exc.errno == errno.ENOENT:
        return "no such file"
    if exc.errno == errno.EISDIR:
        return "is a folder, not a file"
    if exc.errno == errno.ELOOP:
        return "a symbolic link loop"
    return (exc.strerror or str(exc)).lower()


def read_bounded(path: Path | str, max_bytes: int) -> bytes:
    """The bytes of ``path``, which must be a regular file of at most ``max_bytes``.

    The file is opened without blocking (a FIFO would otherwise wait for a writer) and checked with
    ``fstat`` on the open descriptor, so a swap between the check and the read cannot fool it.

    Raises:
        FileProblem: naming what is wrong (not a regular file, too large, permission denied ...).
    """
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except OSError as exc:
        raise FileProblem(describe_os_error(exc)) from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            raise FileProblem(f"not a regular file ({file_kind(info.st_mode)})")
        if info.st_size > max_bytes:
            raise FileProblem(f"{info.st_size:,} bytes is over the limit of {max_bytes:,} bytes")
        chunks, left = [], max_bytes + 1
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
        data = b"".join(chunks)
    except FileProblem:
        raise
    except OSError as exc:
        raise FileProblem(describe_os_error(exc)) from None
    finally:
        os.close(fd)
    if len(data) > max_bytes:  # the file grew while it was read
        raise FileProblem(f"more than the limit of {max_bytes:,} bytes")
    return data


def is_regular_file(path: Path) -> bool:
    """Whether ``path`` is (or links to) a regular file; False for folders, FIFOs, devices, dangling links."""
    try:
        return stat.S_ISREG(os.stat(path).st_mode)
    except OSError:
        return False


def file_kind(mode: int) -> str:
    """What a file of ``mode`` is, in a few words: ``a folder``, ``a FIFO``, ``a device`` ..."""
    for test, name in ((stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a device"),
                       (stat.S_ISBLK, "a device"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a file"
