"""How a tab learns that the class file changed: when the presenter's tab rings it (a follower's,
see :mod:`~taxi_tui.engine.teaching.class_signal`), or by a poll of its version.

A follower reads the file as soon as the presenter rings, and otherwise once every
:data:`SLOW_POLL_SECONDS` (the class's count, a server's row): sixty idle followers no longer wake
ten times a second, and a turn reaches them without the poll's wait. The presenter's tab (whose
line counts the students' rows as they change) and a follower whose file cannot be watched poll
every :data:`POLL_SECONDS`.
"""

from __future__ import annotations

import asyncio
import sqlite3
import time
from collections.abc import Iterator
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from typing import Callable
from weakref import WeakKeyDictionary

from textual.dom import DOMNode

from taxi_tui.engine.errors import printable
from taxi_tui.engine.teaching.class_db import Changes, ClassDB, ClassError
from taxi_tui.engine.teaching.class_signal import Watch

#: Seconds between polls of the class file's version (well under a millisecond each).
POLL_SECONDS = 0.1
#: The same for a follower whose file rings: what the presenter writes comes with a ring.
SLOW_POLL_SECONDS = 1.0
#: Seconds a follower's playing board skips its ticks once the presenter rang: a ring is mostly a
#: turn, and sixty tabs still playing an agent's page (a tick about 20 ms, once a second each) took
#: a third of the cores from the turn; the tick waits, its steps taken by the next one, and the page
#: turned from stops playing anyway.
HOLD_TICKS_SECONDS = 1.0


#: What reading or writing the class file may raise: SQLite's errors (a full disk, a lock held past
#: the busy wait), and a row it cannot read (damaged by hand).
CLASS_FILE_ERRORS = (sqlite3.Error, ClassError, ValueError, KeyError, IndexError, TypeError)


#: Seconds before a tab says again that the class file fails (a full disk fails every read and write).
SAY_AGAIN_SECONDS = 10.0
_said_at: WeakKeyDictionary = WeakKeyDictionary()


def say_class_file_failed(node: DOMNode, exc: Exception) -> None:
    """Say in a notification that the class file failed (once in :data:`SAY_AGAIN_SECONDS` a tab)."""
    app, now = node.app, time.monotonic()
    if now - _said_at.get(app, -SAY_AGAIN_SECONDS) < SAY_AGAIN_SECONDS:
        return
    _said_at[app] = now
    node.notify(f"The class file failed: {printable(str(exc)) or type(exc).__name__}. The tab goes on.",
                title="Class", severity="error", timeout=6)


@contextmanager
def class_file(node: DOMNode) -> Iterator[None]:
    """Around a read or a write of the class file: an error is said in a notification, and the tab
    goes on (what failed is left undone)."""
    try:
        yield
    except CLASS_FILE_ERRORS as exc:
        say_class_file_failed(node, exc)


class _Rings:
    """The rings of one class file in one event loop, shared by the watches of one tab (the bar and a
    question's screen: inotify instances are limited per user, 128 by default, and sixty tabs with
    two each would take 120 of them)."""

    def __init__(self, watch: Watch, loop: asyncio.AbstractEventLoop) -> None:
        self.watch = watch
        self.loop = loop
        self.listeners: list[Callable[[], None]] = []

    def add(self, listener: Callable[[], None]) -> None:
        if not self.listeners:
            self.loop.add_reader(self.watch.fileno(), self._rang)
        self.listeners.append(listener)

    def remove(self, listener: Callable[[], None]) -> None:
        if listener in self.listeners:
            self.listeners.remove(listener)
            if not self.listeners:
                self.loop.remove_reader(self.watch.fileno())
                self.watch.close()
                _rings.pop((self.watch.path, self.loop), None)

    def _rang(self) -> None:
        self.watch.drain()
        for listener in list(self.listeners):
            listener()


#: The rings of each class file watched now, by file and event loop (an app's; tests run several
#: in one process), each closed when its last watch stops.
_rings: dict[tuple[Path, asyncio.AbstractEventLoop], _Rings] = {}


def rings_of(db: ClassDB) -> _Rings | None:
    """The rings of ``db``'s file in the running loop, shared; None where it cannot be watched."""
    key = (db.signal, asyncio.get_running_loop())
    if key not in _rings:
        watch = db.watch()
        if watch is None:
            return None
        _rings[key] = _Rings(watch, key[1])
    return _rings[key]


class ClassWatch:
    """Calls ``read`` whenever the class file ``db`` may have changed (see the module), or when
    ``due`` (asked at each poll) says there is something else to read it for."""

    def __init__(self, db: ClassDB, read: Callable[[], None], *, rung: bool,
                 due: Callable[[], bool] = lambda: False) -> None:
        self.db = db
        self.read = read
        self.due = due
        self.changes = Changes(db)
        #: Whether this tab listens for the presenter's rings (a follower) rather than polling fast.
        self.rung = rung
        self._rings: _Rings | None = None
        self._listener: Callable[[], None] | None = None
        self._node: DOMNode | None = None

    @property
    def watching(self) -> bool:
        """Whether the file's rings reach this tab (False: it polls every :data:`POLL_SECONDS`)."""
        return self._rings is not None

    def start(self, node: DOMNode) -> None:
        """Watch from now on, on ``node``'s timers (call :meth:`stop` when it unmounts)."""
        self._node = node
        with class_file(node):
            self.changes.new()
        self._rings = rings_of(self.db) if self.rung else None
        if self._rings is not None:
            self._listener = partial(self._rang, node)
            self._rings.add(self._listener)
        node.set_interval(SLOW_POLL_SECONDS if self.watching else POLL_SECONDS, self.poll)

    def _rang(self, node: DOMNode) -> None:
        # Called first, from the event loop, before the timers due in the same moment: the hold
        # comes before any agent's tick, the read right after.
        node.app.ticks_held_until = time.monotonic() + HOLD_TICKS_SECONDS
        node.call_next(self.poll)

    def poll(self) -> None:
        """Read the file if another tab changed it since the last look (or if it is due)."""
        with class_file(self._node):
            if self.changes.new() or self.due():
                self.read()

    def stop(self) -> None:
        if self._rings is not None:
            self._rings.remove(self._listener)
            self._rings = None
