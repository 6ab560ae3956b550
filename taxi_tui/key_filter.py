"""The key-storm filter: after a storm of keys the app answers the newest within a second instead
of working off a backlog, and the ways out (q, escape) always get through."""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from textual import events
from textual.message import Message

if TYPE_CHECKING:
    from textual.driver import Driver

#: A key that waited longer than this for its turn, with newer keys behind it, is dropped.
STALE_KEY_SECONDS = 0.5
#: Keys never dropped, however late: the ways out.
NEVER_DROPPED = frozenset({"q", "escape", "ctrl+c", "ctrl+q"})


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
        #: Keys made within this span are kept, however late (see :meth:`keeping`).
        self.kept = (0.0, -1.0)

    @contextmanager
    def keeping(self) -> Iterator[None]:
        """Keep the keys made while the block runs: they wait for work the app does on purpose
        (making the env before the first step), not for a storm to pass. A student who pressed an
        arrow as the board appeared lost it: it waited over ``stale_seconds`` with the next behind."""
        start = self.clock() if self.clock is not None else 0.0
        try:
            yield
        finally:
            if self.clock is not None:
                self.kept = (start, self.clock())

    def posted(self, key: events.Key) -> None:
        """Note ``key`` as it is posted (on the driver's thread)."""
        self.newest = max(self.newest, key.time)

    def drops(self, key: events.Key) -> bool:
        """Whether ``key``, whose turn has come, is stale (and counted as dropped)."""
        if self.clock is None or key.is_forwarded or key.key in NEVER_DROPPED:
            return False
        if self.kept[0] <= key.time <= self.kept[1]:
            return False
        if self.newest > key.time and self.clock() - key.time > self.stale_seconds:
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
