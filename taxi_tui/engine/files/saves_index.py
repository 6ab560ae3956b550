"""What each file of a saves folder says, kept in a small index beside the files, so that a folder
of 10,000 files is read once and not at every listing (the open dialog, picking the best table).

An entry holds a file's name, size and modification time with its header (a few fields, JSON);
a file whose size or time changed is read again. The index is a hidden file of the folder, written
atomically, bounded in entries and bytes, and only for folders big enough to need one (a small
folder is read in milliseconds, and a new user's folder holds only what they saved). A broken or
foreign index is ignored and rewritten: every file is then read once more, nothing worse.

The scan also removes what an atomic write killed midway leaves: hidden
``.NAME.taxi-tui-xxxxxxxx.tmp`` files older than an hour (a live write renames its own within
seconds); nothing else, whatever its name (a ``.thesis.draft01.tmp`` of the user's was removed).
"""

from __future__ import annotations

import json
import os
import re
import stat
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from taxi_tui.engine.files.atomic import TMP_MARK, write_text_atomic
from taxi_tui.engine.files.reading import FileProblem, read_bounded

INDEX_NAME = ".taxi-tui-index"
INDEX_FORMAT = "taxi-tui-index"
INDEX_VERSION = 1
#: Folders with fewer listed files than this get no index file (reading them costs milliseconds).
INDEX_FROM = 64
#: Bounds of the index: the newest entries are kept; a bigger file is not read at all.
MAX_INDEX_ENTRIES = 50_000
MAX_INDEX_BYTES = 64 * 2**20
#: A temporary file of an atomic write this old belongs to a write that will never finish.
STALE_TMP_SECONDS = 3600.0
#: ``tempfile.mkstemp(prefix=".NAME.taxi-tui-", suffix=".tmp")``, as :func:`write_atomic` names them.
TMP_NAME = re.compile(r"^\..+\." + re.escape(TMP_MARK) + r"[a-z0-9_]{8}\.tmp$")

Header = dict[str, Any]


@dataclass(frozen=True)
class Reader:
    """How one kind of file is summarised: ``read(path)`` gives its header (a JSON object, which
    says what is wrong with a broken file too), ``valid(header)`` whether a header taken from the
    index (a file anyone could write) has the shape ``read`` gives."""

    read: Callable[[Path], Header]
    valid: Callable[[Any], bool]


@dataclass(frozen=True)
class Listed:
    """A file of the folder, its modification time, and its header."""

    path: Path
    mtime: float
    header: Header


def list_headers(folder: Path | str, readers: dict[str, Reader],
                 should_stop: Callable[[], bool] | None = None) -> Iterator[Listed]:
    """The files of ``folder`` whose names end in one of ``readers``' suffixes, in the order of the
    suffixes and newest first within each, with their headers: from the index where a file is
    unchanged, else read (and the index brought up to date once the listing ends or stops).

    ``should_stop``: asked between files; a listing stopped early still keeps what it has read.
    An unreadable or missing folder lists nothing.
    """
    folder = Path(folder)
    found, names = _scan(folder, tuple(readers))
    if not names:
        return
    known = _load_index(folder)
    fresh: dict[str, list] = {}
    changed = False  # a file read: the index is behind
    try:
        for suffix, reader in readers.items():
            for name, size, mtime_ns in found.get(suffix, []):
                if should_stop is not None and should_stop():
                    return
                entry = known.get(name)
                if entry is not None and entry[:2] == [size, mtime_ns] and reader.valid(entry[2]):
                    header = entry[2]
                else:
                    header = reader.read(folder / name)
                    changed = True
                fresh[name] = [size, mtime_ns, header]
                yield Listed(folder / name, mtime_ns / 1e9, header)
    finally:
        # Other kinds' entries stay (another listing reads them); those of removed files go.
        kept = {**{name: entry for name, entry in known.items() if name in names}, **fresh}
        if len(kept) >= INDEX_FROM and (changed or len(kept) != len(known)):
            _save_index(folder, kept)


def _scan(folder: Path, suffixes: tuple[str, ...]) -> tuple[dict[str, list[tuple[str, int, int]]], set[str]]:
    """(name, size, mtime_ns) of the files by suffix, newest first, and every name in the folder;
    stale temporary files removed."""
    found: dict[str, list[tuple[str, int, int]]] = {s: [] for s in suffixes}
    now = time.time()
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return found, set()
    for entry in entries:
        name = entry.name
        suffix = next((s for s in suffixes if name.endswith(s)), None)
        if suffix is None and not TMP_NAME.match(name):
            continue
        info = _stat(entry)
        if info is None:
            continue
        if suffix is None:
            if stat.S_ISREG(info.st_mode) and now - info.st_mtime > STALE_TMP_SECONDS:
                try:
                    os.unlink(entry.path)
                except OSError:
                    pass  # another process's, or a read-only folder: left as it is
            continue
        found[suffix].append((name, int(info.st_size), int(info.st_mtime_ns)))
    for listed in found.values():
        listed.sort(key=lambda item: item[2], reverse=True)
    return found, {entry.name for entry in entries}


def _stat(entry: os.DirEntry) -> os.stat_result | None:
    # A dangling link has its own time (and is listed: reading it says what is wrong).
    for follow in (True, False):
        try:
            return entry.stat(follow_symlinks=follow)
        except OSError:
            continue
    return None


def _load_index(folder: Path) -> dict[str, list]:
    """The index's entries by file name; nothing when there is none or it is not one of ours."""
    try:
        data = json.loads(read_bounded(folder / INDEX_NAME, MAX_INDEX_BYTES))
    except (FileProblem, ValueError, RecursionError):
        return {}
    if not isinstance(data, dict) or data.get("format") != INDEX_FORMAT or data.get("version") != INDEX_VERSION:
        return {}
    files = data.get("files")
    if not isinstance(files, dict):
        return {}
    return {name: entry for name, entry in files.items()
            if isinstance(entry, list) and len(entry) == 3 and all(type(x) is int for x in entry[:2])}


def _save_index(folder: Path, entries: dict[str, list]) -> None:
    kept = sorted(entries, key=lambda name: entries[name][1], reverse=True)
    text = json.dumps({"format": INDEX_FORMAT, "version": INDEX_VERSION,
                       "files": {name: entries[name] for name in kept[:MAX_INDEX_ENTRIES]}},
                      separators=(",", ":"))
    if len(text) > MAX_INDEX_BYTES:
        return
    try:
        write_text_atomic(folder / INDEX_NAME, text)
    except OSError:
        pass  # a read-only folder still lists, only more slowly
