"""An asciinema v2 recording of the replay viewer: the viewer runs without a terminal, going to
each step in turn, and what it would have written to the terminal is kept with the moment of the
replay it shows (a step every ``1 / speed`` seconds), not the wall clock, so a cast is the same
every time.

The format (https://docs.asciinema.org/manual/asciicast/v2/): a JSON header line, then one JSON
array per line, ``[seconds, "o", text written]``.
"""

from __future__ import annotations

import asyncio
import json
import signal
import time
from collections.abc import Callable
from pathlib import Path

from textual.drivers.headless_driver import HeadlessDriver

from taxi_tui.app import TaxiApp
from taxi_tui.engine.errors import Terminated, ending_signals
from taxi_tui.engine.files.replay import Replay, ReplayCheck
from taxi_tui.settings import ReplaySettings

#: The terminal the viewer is recorded in (columns, rows): the size the app is tested at.
CAST_SIZE = (120, 40)
#: How long the first and the last frame stay, in seconds.
HOLD = 1.5
#: Shown before the viewer's first frame: hide the cursor, clear the screen.
PRELUDE = "\x1b[?25l\x1b[2J\x1b[H"
#: Waiting for a frame: how often to look, how long without a write means it is done, and the most
#: to wait for one (a step that changes nothing on screen writes nothing).
POLL, QUIET, FRAME_TIMEOUT = 0.005, 0.04, 2.0


class Tape:
    """What was written, by the moment (seconds) it is to be shown at; ``now`` is that moment."""

    def __init__(self) -> None:
        self.now = 0.0
        self.events: list[tuple[float, str]] = [(0.0, PRELUDE)]
        #: How many writes came, and the wall clock of the last one (to tell when a frame is done).
        self.writes = 0
        self.last_write = time.monotonic()

    def write(self, data: str) -> None:
        if not data:
            return
        self.writes += 1
        self.last_write = time.monotonic()
        when, text = self.events[-1]
        if when >= self.now:
            self.events[-1] = (when, text + data)  # one event per moment, so times only increase
        else:
            self.events.append((self.now, data))


class TapeDriver(HeadlessDriver):
    """Textual's headless driver, but the screen is drawn (``is_headless`` False) onto its ``tape``."""

    tape: Tape

    @property
    def is_headless(self) -> bool:
        return False

    def write(self, data: str) -> None:
        self.tape.write(data)


class RecordedApp(TaxiApp):
    """The app with a :class:`TapeDriver` of its own ``tape`` (set before Textual asks for the driver)."""

    def __init__(self, settings: ReplaySettings, tape: Tape) -> None:
        self.tape = tape
        super().__init__(settings)

    def get_driver_class(self):
        return type("BoundTapeDriver", (TapeDriver,), {"tape": self.tape})


def record_cast(replay: Replay, check: ReplayCheck, saves: Path, speed: float,
                on_progress: Callable[[int, int], None] | None = None) -> str:
    """The replay viewer playing ``replay`` at ``speed`` steps per second, as asciicast v2 text.

    ``on_progress(steps recorded, steps)`` is called after each step.

    Raises:
        Terminated: on SIGTERM or SIGHUP, once the viewer has stopped (nothing is written).
    """
    tape = Tape()
    settings = ReplaySettings(saves=saves, replay=replay, check=check, speed=speed)
    signum = asyncio.run(_record(RecordedApp(settings, tape), tape, speed, on_progress or (lambda done, total: None)))
    if signum:
        raise Terminated(signum)
    width, height = CAST_SIZE
    end = tape.events[-1][0] + HOLD
    header = {"version": 2, "width": width, "height": height, "duration": round(end, 3),
              "title": f"taxi-tui replay: {replay.env.id}, {len(replay.steps)} steps",
              "env": {"TERM": "xterm-256color"}}
    lines = [json.dumps(header)]
    lines += [json.dumps([round(when, 3), "o", text]) for when, text in tape.events]
    # Ends on a last, empty write, so players hold the final frame before they stop.
    lines.append(json.dumps([round(end, 3), "o", ""]))
    return "\n".join(lines) + "\n"


async def _record(app: RecordedApp, tape: Tape, speed: float, on_progress: Callable[[int, int], None]) -> int:
    """Record the viewer step by step; returns the ending signal that stopped it (0: none came).

    A signal stops the recording between two steps and the app ends as it always does: raised in
    the middle of the event loop (the command line's handler), it left Textual's tasks pending,
    and asyncio printed some 190 lines about them.
    """
    loop, signalled = asyncio.get_running_loop(), []
    handlers = {signum: signal.getsignal(signum) for signum in ending_signals()}
    for signum in handlers:
        loop.add_signal_handler(signum, signalled.append, signum)
    try:
        async with app.run_test(headless=False, size=CAST_SIZE):
            viewer = app.screen
            await _drawn(tape, 0)
            for position in range(1, viewer.length + 1):
                if signalled:
                    break
                tape.now = HOLD + (position - 1) / speed
                before = tape.writes
                viewer.seek(position)
                await _drawn(tape, before)
                on_progress(position, viewer.length)
    finally:
        for signum, handler in handlers.items():
            loop.remove_signal_handler(signum)
            # The loop leaves the default, not the handler it replaced (None: one set outside Python).
            signal.signal(signum, signal.SIG_DFL if handler is None else handler)
    return signalled[0] if signalled else 0


async def _drawn(tape: Tape, before: int) -> None:
    """Return once the screen has written since ``before`` writes and then gone quiet for a moment
    (Textual draws a change within a frame or two; a busy machine only makes this wait longer)."""
    deadline = time.monotonic() + FRAME_TIMEOUT
    while time.monotonic() < deadline:
        await asyncio.sleep(POLL)
        if tape.writes > before and time.monotonic() - tape.last_write >= QUIET:
            return
