"""What the tests share: the standard terminal size, bounded waiting, and a fake clock.

Imported as ``from helpers import ...`` (pytest puts ``tests/`` on the path for its conftest).
"""

from __future__ import annotations

import time
from typing import Callable

#: The terminal size of the Pilot tests and snapshots (the app's comfortable size).
SIZE = (120, 40)


async def wait_for(pilot, condition: Callable[[], bool], what: str, timeout: float = 10.0) -> None:
    """Return once ``condition()`` holds; fail, saying ``what`` was awaited, after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out after {timeout:g} s waiting for {what}"
        await pilot.pause(0.02)


class FakeClock:
    """A clock the tests move by hand: give it to a playback screen, then ``advance`` and ``tick``."""

    def __init__(self, now: float = 1000.0) -> None:
        self.now = now

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


def viewer_app(replay, check, saves, speed: float = 5.0):
    """The app with the replay viewer as its first screen, as ``taxi-tui replay PATH`` starts it."""
    from taxi_tui.app import TaxiApp
    from taxi_tui.settings import ReplaySettings

    return TaxiApp(ReplaySettings(saves=saves, replay=replay, check=check, speed=speed))
