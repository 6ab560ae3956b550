"""The drive screen draws its first frame without the modules only other screens need, and without
numpy and gymnasium: its env is made once that frame is on the screen."""

from __future__ import annotations

import subprocess
import sys

#: Run the app headless to its first frame, then list every module it imported.
FIRST_FRAME = """
import asyncio, sys
from taxi_tui.app import TaxiApp
from taxi_tui.engine.session import DriveSession
from taxi_tui.settings import PlaySettings
from taxi_tui.widgets.stats import StatsPanel

# What was loaded when the session first makes its env: after a frame has laid the panels out.
opening, at_open = DriveSession.open, []

def open_and_note(session):
    if not at_open:
        at_open.append((app.screen.query_one(StatsPanel).region.height > 0, sorted(sys.modules)))
    opening(session)

DriveSession.open = open_and_note

async def main():
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        assert type(app.screen).__name__ == "DriveScreen", app.screen
        assert app.screen.session.opened

app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=sys.argv[1]))
asyncio.run(main())
laid_out, modules = at_open[0]
print(laid_out, " ".join(modules))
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


#: Loaded after the first frame: the drive session's env, made once the frame is on the screen.
AFTER_THE_FIRST_FRAME = ("numpy", "gymnasium")
#: Not loaded for the first frame either (some 15 ms of it): worker processes, loaded when a job
#: starts, the files' schema, when a file is read, and the trainer's runner, when one trains.
NOT_FOR_THE_FIRST_FRAME = ("multiprocessing", "taxi_tui.engine.jobs", "taxi_tui.engine.files.schema",
                           "taxi_tui.widgets.train_runner")


def _loaded(modules: list[str], names: tuple[str, ...]) -> list[str]:
    return sorted(m for m in modules if any(m == name or m.startswith(name + ".") for name in names))


def test_the_drive_screen_starts_without_the_plots_numba_or_the_teaching_screens(tmp_path):
    out = subprocess.run([sys.executable, "-c", FIRST_FRAME, str(tmp_path)], capture_output=True, text=True,
                         timeout=60, check=True)
    at_open, at_end = out.stdout.splitlines()[-2:]
    laid_out, *first = at_open.split()
    assert laid_out == "True"  # the env is made after a frame
    assert _loaded(first, AFTER_THE_FIRST_FRAME) == []
    assert _loaded(first, NOT_FOR_THE_FIRST_FRAME) == []
    modules = at_end.split()
    assert "taxi_tui.screens.drive" in modules and "gymnasium" in modules
    assert _loaded(modules, NOT_NEEDED) == []
