"""SVG snapshot of the Train tab after a finished seeded run.

What would vary is injected instead: the trainer's clock (a fake ``perf_counter`` that ticks a
millisecond per call), the file name's clock, and the saves folder (``saves`` under a temporary
working folder), so the live line and the saved path are the same on every run.
"""

from __future__ import annotations

import time as real_time
from pathlib import Path

from helpers import SIZE, wait_for
from textual.widgets import Input

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl import bulk
from taxi_tui.engine.files import saves
from taxi_tui.settings import PlaySettings
from taxi_tui.widgets.train_panel import TrainPanel


class TickingClock:
    """``time`` for the trainer: ``perf_counter`` advances one millisecond per call."""

    def __init__(self) -> None:
        self.now = 0.0

    def perf_counter(self) -> float:
        self.now += 0.001
        return self.now

    def __getattr__(self, name):
        return getattr(real_time, name)


async def train_a_seeded_run(pilot) -> None:
    app = pilot.app
    await pilot.press("ctrl+t")
    await pilot.pause()
    screen = app.screen
    screen.query_one("#episodes", Input).value = "300"
    screen.query_one("#seed", Input).value = "0"
    await pilot.press("ctrl+r")
    panel = screen.query_one(TrainPanel)
    start = screen.query_one("#train-start")
    await wait_for(pilot, lambda: panel.trained is not None and not start.disabled, "the run to end", timeout=30)
    app.clear_notifications()
    start.focus()
    await pilot.pause()
    await pilot.pause()


def test_train_tab_after_a_seeded_run(snap_compare, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(bulk, "time", TickingClock())
    monkeypatch.setattr(saves, "timestamp", lambda: "20250102-030405")
    app = TaxiApp(PlaySettings(seed=0, saves=Path("saves")))
    assert snap_compare(app, terminal_size=SIZE, run_before=train_a_seeded_run)
