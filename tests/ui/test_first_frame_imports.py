"""The drive screen draws its first frame without the modules only other screens need."""

from __future__ import annotations

import subprocess
import sys

#: Run the app headless to its first frame, then list every module it imported.
FIRST_FRAME = """
import asyncio, sys
from taxi_tui.app import TaxiApp
from taxi_tui.settings import PlaySettings

async def main():
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=sys.argv[1]))
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        assert type(app.screen).__name__ == "DriveScreen", app.screen

asyncio.run(main())
print(" ".join(sorted(sys.modules)))
"""

#: Packages and modules the first frame must not load (a prefix matches its submodules too).
NOT_NEEDED = (
    "numba", "plotext", "textual_plotext",  # the compiled trainer, the plots
    "taxi_tui.engine.teaching",  # the lesson, quiz and comparison content
    "taxi_tui.engine.files.replay",  # replays are read and written on demand
    "taxi_tui.screens.lesson", "taxi_tui.screens.learn", "taxi_tui.screens.compare", "taxi_tui.screens.curves",
    "taxi_tui.screens.quiz", "taxi_tui.screens.train", "taxi_tui.screens.replay_viewer",
    "taxi_tui.screens.open_dialog", "taxi_tui.screens.table_info",
)


def test_the_drive_screen_starts_without_the_plots_numba_or_the_teaching_screens(tmp_path):
    out = subprocess.run([sys.executable, "-c", FIRST_FRAME, str(tmp_path)], capture_output=True, text=True,
                         timeout=60, check=True)
    modules = out.stdout.split()
    assert "taxi_tui.screens.drive" in modules
    loaded = sorted(m for m in modules if any(m == name or m.startswith(name + ".") for name in NOT_NEEDED))
    assert loaded == []
