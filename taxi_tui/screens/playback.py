"""The base screen for everything that plays step by step: the drive screen, the replay viewer and
the Learn screen. Playback is a ``set_interval`` timer started and stopped by the ``playing``
reactive (like Textual's demo game), paced by the clock so a late tick catches up and a long stall
drops steps instead of queueing them (:class:`~taxi_tui.engine.pacer.Pacer`).
"""

from __future__ import annotations

import time
from typing import Callable, ClassVar

from textual.binding import Binding
from textual.reactive import reactive
from textual.timer import Timer

from taxi_tui.engine.pacer import MAX_TICKS_PER_SECOND, Pacer, faster, slower
from taxi_tui.screens.base import TaxiScreen

SPEED = Binding.Group("Speed", compact=True)


PLAYBACK_ACTIONS = frozenset({"toggle_play", "faster", "slower"})


class PlaybackScreen(TaxiScreen):
    """Plays, pauses and paces steps; subclasses say how to take them (:meth:`play_steps`).

    Args:
        speed: steps per second.
        clock: the time source of the pacer (tests give a fake one and call :meth:`tick`).
    """

    BINDINGS = [
        Binding("space", "toggle_play", "Play", tooltip="Start or pause playback."),
        Binding("plus,equals_sign", "faster", "Faster", group=SPEED, key_display="+",
                tooltip="Play faster (up to 1000 steps per second)."),
        Binding("minus", "slower", "Slower", group=SPEED, key_display="-",
                tooltip="Play slower (down to 1 step per second)."),
    ]

    #: False for a screen with nothing to play (the quiz): its playback keys are hidden and do nothing.
    PLAYS: ClassVar[bool] = True

    playing: reactive[bool] = reactive(False, init=False)
    speed: reactive[float] = reactive(5.0, init=False)

    def __init__(self, *, speed: float = 5.0, clock: Callable[[], float] | None = None, **kwargs) -> None:
        super().__init__(**kwargs)
        self.set_reactive(PlaybackScreen.speed, float(speed))
        self.clock = clock or time.monotonic
        self._timer: Timer | None = None
        self._pacer: Pacer | None = None

    def play_steps(self, steps: int) -> int:
        """Take up to ``steps`` steps now; return how many were taken (0 ends playback)."""
        return 0

    def can_play(self) -> bool:
        """Whether there is anything to play from here."""
        return self.PLAYS

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in PLAYBACK_ACTIONS:
            return self.PLAYS
        return True

    def playback_changed(self) -> None:
        """Show ``playing`` and ``speed`` (the status bar); called whenever either changes."""

    @property
    def dropped_steps(self) -> int:
        """Steps given up since playback started, because the app fell too far behind."""
        return 0 if self._pacer is None else self._pacer.dropped

    def steps_per_tick(self) -> int:
        """Steps each timer tick takes at the current speed (above 60 steps/s, more than one)."""
        return Pacer(self.speed, 0.0, min(self.speed, MAX_TICKS_PER_SECOND)).nominal

    def watch_playing(self, playing: bool) -> None:
        self._restart_timer(playing)
        self.playback_changed()

    def watch_speed(self) -> None:
        if self.playing:
            self._restart_timer(True)
        self.playback_changed()

    def _restart_timer(self, playing: bool) -> None:
        """Stop the timer, and start a fresh one at the current speed when ``playing``."""
        if self._timer is not None:
            self._timer.stop()
            self._timer = None
        if playing:
            ticks = min(self.speed, MAX_TICKS_PER_SECOND)
            self._pacer = Pacer(self.speed, self.clock(), ticks)
            self._timer = self.set_interval(1 / ticks, self.tick)

    def tick(self) -> None:
        """One timer tick: the steps due by the clock, then playback stops if nothing is left."""
        if not self.playing or self._pacer is None:
            return
        due = self._pacer.due(self.clock())
        taken = self.play_steps(due) if due else 0
        self._pacer.took(taken)
        if (due and not taken) or not self.can_play():
            self.playing = False

    def action_toggle_play(self) -> None:
        """Play or pause."""
        self.playing = not self.playing and self.can_play()

    def action_faster(self) -> None:
        """Play faster (the next of the speeds)."""
        self.speed = faster(self.speed)

    def action_slower(self) -> None:
        """Play slower (the previous of the speeds)."""
        self.speed = slower(self.speed)
