"""Paces playback by the clock: the steps due at a speed, with no backlog when the app falls behind."""

from __future__ import annotations

import math

#: Speeds that ``+`` and ``-`` step through, in steps per second.
SPEEDS = (1, 2, 3, 5, 10, 20, 30, 60, 120, 250, 500, 1000)
#: The timer never fires faster than the screen can show; above it, each tick takes several steps.
MAX_TICKS_PER_SECOND = 60
#: The same for an app served to a browser tab: its frames cross a socket to a page that shows a
#: few a second well, and one machine draws every tab of a class. An agent's page played at 60
#: frames a second took 0.6 s of CPU a second per tab: sixty tabs wanted thirty cores.
SERVED_TICKS_PER_SECOND = 15
#: In a class, the students' tabs together may spend this many cores playing an agent's page, so
#: that the presenter's next page still reaches them at once; a tick of the lesson's random agent
#: costs about ``TICK_SECONDS`` of CPU at a tick a second (at 120x40: its frame about 15 ms, its
#: 250 steps 8 ms). Sixty tabs at 15 ticks a second wanted more than two cores of the two, and the
#: page after the random agent's reached them in 11 s. The presenter's tab keeps the served rate:
#: the projector shows it.
CLASS_PLAY_CORES = 0.6
TICK_SECONDS = 0.024
#: The fewest ticks a student's tab plays (each then takes a second's steps).
CLASS_MIN_TICKS = 1.0


def class_ticks_per_second(students: int) -> float:
    """The ticks a second a student's tab plays, in a class of ``students`` on this machine."""
    share = CLASS_PLAY_CORES / (max(1, students) * TICK_SECONDS)
    return max(CLASS_MIN_TICKS, min(float(SERVED_TICKS_PER_SECOND), share))


class Pacer:
    """How many steps a playback timer tick should take.

    Steps are due at ``speed`` per second from when playback (re)started, so a late timer tick
    catches up; but never more than ``burst`` at once: if the app falls further behind, the missed
    steps are dropped and the clock restarts, so no backlog builds up.
    """

    def __init__(self, speed: float, now: float, ticks_per_second: float) -> None:
        self.ticks_per_second = ticks_per_second
        #: Steps given up because the app fell more than ``burst`` behind.
        self.dropped = 0
        self.restart(speed, now)

    def restart(self, speed: float, now: float) -> None:
        self.speed = float(speed)
        self.origin = now
        self.taken = 0

    @property
    def nominal(self) -> int:
        """Steps per tick when every tick is on time."""
        return max(1, math.ceil(self.speed / self.ticks_per_second))

    @property
    def burst(self) -> int:
        """The most steps one tick may take to catch up (four ticks' worth, about 67 ms)."""
        return 4 * self.nominal

    def due(self, now: float) -> int:
        """Steps to take now (call :meth:`took` with the number taken)."""
        due = int((now - self.origin) * self.speed) - self.taken
        if due > self.burst:
            self.dropped += due - self.burst
            self.restart(self.speed, now)
            self.taken = -self.burst  # the steps taken now belong to the old clock
            return self.burst
        return max(0, due)

    def took(self, steps: int) -> None:
        self.taken += steps


def faster(speed: float) -> float:
    """The next speed of ``SPEEDS`` above ``speed`` (the top one at the top)."""
    return float(next((s for s in SPEEDS if s > speed), SPEEDS[-1]))


def slower(speed: float) -> float:
    """The next speed of ``SPEEDS`` below ``speed`` (the bottom one at the bottom)."""
    return float(next((s for s in reversed(SPEEDS) if s < speed), SPEEDS[0]))
