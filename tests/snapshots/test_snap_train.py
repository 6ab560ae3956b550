"""SVG snapshot of the Train tab after a finished seeded run.

The run's timings (seconds, steps per second) and the saved file's path (a temporary folder and a
clock in the name) vary, so the two lines that show them get fixed texts before the snapshot.
"""

from __future__ import annotations

import time

from textual.widgets import Input, Static

from taxi_tui.app import PlaySettings, TaxiApp

SIZE = (120, 40)


async def train_a_seeded_run(pilot) -> None:
    app = pilot.app
    await pilot.press("ctrl+t")
    await pilot.pause()
    screen = app.screen
    screen.query_one("#episodes", Input).value = "300"
    screen.query_one("#seed", Input).value = "0"
    await pilot.press("ctrl+r")
    deadline = time.monotonic() + 30
    while screen.result is None:
        assert time.monotonic() < deadline, "the run did not finish"
        await pilot.pause(0.05)
    app.clear_notifications()
    screen.query_one("#train-live", Static).update("Done: 300 episodes · 29,935 env steps in (timing hidden)")
    screen.query_one("#train-saved", Static).update("Saved to saves/qtable-taxi-v4-custom-seed0-(time).npz.")
    screen.query_one("#train-start").focus()
    await pilot.pause()
    await pilot.pause()


def test_train_tab_after_a_seeded_run(snap_compare, isolated_saves):
    app = TaxiApp(PlaySettings(seed=0, saves=isolated_saves))
    assert snap_compare(app, terminal_size=SIZE, run_before=train_a_seeded_run)
