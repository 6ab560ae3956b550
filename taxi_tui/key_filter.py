"""The key-storm filter: after a storm of keys the app answers the newest within a second instead
of working off a backlog, and the ways out (q, escape) always get through."""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from textual import events
from textual.message import Message

if TYPE_CHECKING:
    from textual.driver import Driver

#: A key that waited longer than this for its turn, with newer keys behind it, is dropped.
STALE_KEY_SECONDS = 0.5
#: Keys made this fast are a storm (a paste, a stuck key, a script), not typing: a held key repeats
#: at 25 to 40 a second. In a storm a key may wait only :data:`STORM_STALE_SECONDS`: on a quiet
#: machine a 560-key burst was worked through for most of a second before the help it ended with.
STORM_KEYS, STORM_WINDOW = 30, 0.5
STORM_STALE_SECONDS = 0.2
#: Keys never dropped, however late: the ways out.
NEVER_DROPPED = frozenset({"q", "escape", "ctrl+c", "ctrl+q"})
#: A span of kept keys ends by itself this long after it began: a screen that never draws (one
#: closed before its first frame) must not switch the filter off for good.
KEEP_AT_MOST = 10.0
#: How many spans of kept keys are remembered (the keys of older ones have long been served).
SPANS_KEPT = 8


def message_clock() -> Callable[[], float] | None:
    """The public clock that stamps Textual's messages (``Message.time``), or None if none does.

    Textual stamps them from a private module (``time.monotonic``, ``time.perf_counter`` on
    Windows); asking a fresh message which public clock agrees with it keeps the filter off the
    private API and right if Textual ever changes clocks.
    """
    for clock in (time.monotonic, time.perf_counter):
        before = clock()
        stamp = Message().time
        if before <= stamp <= clock():
            return clock
    return None


class KeyStormFilter:
    """Tells which keys to drop: those that waited over ``stale_seconds`` with newer ones behind.

    Args:
        clock: the clock of ``events.Key.time`` (found by :func:`message_clock` by default); with
            none, no key is ever dropped.
        stale_seconds: how long a key may wait for its turn.
    """

    def __init__(self, clock: Callable[[], float] | None = None, stale_seconds: float = STALE_KEY_SECONDS) -> None:
        self.clock = clock if clock is not None else message_clock()
        self.stale_seconds = stale_seconds
        #: When the newest key was made, and how many stale keys were dropped.
        self.newest = 0.0
        self.dropped = 0
        #: [start, end] spans: keys made within one are kept, however late (see :meth:`hold`).
        self.spans: list[list[float]] = []
        #: When the last :data:`STORM_KEYS` keys were made.
        self._recent: deque[float] = deque(maxlen=STORM_KEYS)

    def hold(self, since: float | None = None) -> Callable[[], None]:
        """Keep the keys made from ``since`` (now, by default) until the returned callable is called
        (or :data:`KEEP_AT_MOST` seconds have passed): they wait for work the app does on purpose
        (a screen opening, its env being made), not for a storm to pass. Five ``n`` pressed as the
        Learn screen opened gave one step: each waited over ``stale_seconds`` with the next behind.
        """
        if self.clock is None:
            return lambda: None
        start = self.clock() if since is None else since
        span = [start, start + KEEP_AT_MOST]
        self.spans = [*self.spans[1 - SPANS_KEPT:], span]

        def release() -> None:
            span[1] = min(span[1], max(start, self.clock()))

        return release

    @contextmanager
    def keeping(self, since: float | None = None) -> Iterator[None]:
        """Keep the keys made while the block runs (and from ``since``, when given): see :meth:`hold`."""
        release = self.hold(since)
        try:
            yield
        finally:
            release()

    def kept(self, key: events.Key) -> bool:
        """Whether ``key`` was made while keys were kept."""
        return any(start <= key.time <= end for start, end in self.spans)

    def posted(self, key: events.Key) -> None:
        """Note ``key`` as it is posted (on the driver's thread)."""
        self.newest = max(self.newest, key.time)
        self._recent.append(key.time)

    def storming(self) -> bool:
        """Whether the last :data:`STORM_KEYS` keys were made within :data:`STORM_WINDOW` seconds."""
        recent = self._recent.copy()  # appended to on the driver's thread: copied at once, in C
        return len(recent) == STORM_KEYS and recent[-1] - recent[0] < STORM_WINDOW

    def drops(self, key: events.Key) -> bool:
        """Whether ``key``, whose turn has come, is stale (and counted as dropped).

        Asked each time the app sees the key, forwarded or not: its first look only forwards the key
        to the focused widget, and the key comes back to the app for its binding behind the rest of
        a burst. Judged at the first look alone, a 560-key burst was always fresh and never dropped.
        """
        if self.clock is None or key.key in NEVER_DROPPED:
            return False
        if self.kept(key):
            return False
        stale = min(self.stale_seconds, STORM_STALE_SECONDS) if self.storming() else self.stale_seconds
        if self.newest > key.time and self.clock() - key.time > stale:
            self.dropped += 1
            return True
        return False


def noting_keys(driver_class: type[Driver], note: Callable[[events.Key], None]) -> type[Driver]:
    """``driver_class`` calling ``note(key)`` for each key as it reads it (on its input thread).

    A terminal's keys reach the app from its driver, not through ``App.post_message``: without
    this the filter never heard of the newer keys behind a stale one, and a burst of 560 keys
    was worked off for 25 s.
    """

    class KeyNotingDriver(driver_class):
        def process_message(self, message: Message) -> None:
            if isinstance(message, events.Key):
                note(message)
            super().process_message(message)

    KeyNotingDriver.__name__ = KeyNotingDriver.__qualname__ = f"KeyNoting{driver_class.__name__}"
    return KeyNotingDriver
