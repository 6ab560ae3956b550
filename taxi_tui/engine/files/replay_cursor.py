"""A position along a recorded episode: what the replay viewer scrubs, without re-running anything."""

from __future__ import annotations

from taxi_tui.engine.files.replay import Replay, ReplayCheck


class ReplayCursor:
    """Positions 0 (the start state) to ``length`` (after the last step) of ``replay``.

    Args:
        replay: the loaded replay.
        check: its re-simulation (see :func:`taxi_tui.engine.files.replay.resimulate`).
    """

    def __init__(self, replay: Replay, check: ReplayCheck) -> None:
        self.replay = replay
        self.check = check
        self.records = replay.records()
        self.states = replay.states
        self.position = 0

    @property
    def length(self) -> int:
        """The number of steps."""
        return len(self.records)

    @property
    def divergence(self) -> int | None:
        """The position right after the first step that does not re-simulate (None: every step does)."""
        first = self.check.first_divergence
        return None if first is None else first + 1

    @property
    def state(self) -> int:
        return self.states[self.position]

    @property
    def at_end(self) -> bool:
        return self.position >= self.length

    def seek(self, position: int) -> int:
        """Go to ``position`` (clamped to 0..length); return the position reached."""
        self.position = max(0, min(self.length, int(position)))
        return self.position

    def advance(self, steps: int) -> int:
        """Move up to ``steps`` forward; return how many were taken (0 at the end)."""
        before = self.position
        return self.seek(before + max(0, int(steps))) - before
