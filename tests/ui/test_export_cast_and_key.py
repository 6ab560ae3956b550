"""The replay viewer recorded as an asciinema cast, and the app's key that saves the screen as SVG."""

from __future__ import annotations

import gc
import json
import os
import signal
import xml.etree.ElementTree as ET
from dataclasses import replace
from pathlib import Path

import pytest
from helpers import SIZE, viewer_app, wait_for

from taxi_tui.engine.errors import Terminated
from taxi_tui.engine.files.replay import load_replay, resimulate

REPLAY = Path(__file__).resolve().parents[2] / "assets" / "replay-taxi-v4-human-from-328.json"


def test_a_cast_is_asciicast_v2_that_ends_on_the_last_step(isolated_saves):
    pyte = pytest.importorskip("pyte")
    from taxi_tui.export.cast import record_cast

    full = load_replay(REPLAY)
    replay = replace(full, steps=full.steps[:2])  # two steps are enough, and each costs a redraw
    text = record_cast(replay, resimulate(replay), isolated_saves, speed=4.0)
    header, *events = [json.loads(line) for line in text.splitlines()]
    assert header["version"] == 2 and (header["width"], header["height"]) == SIZE
    assert all(len(e) == 3 and isinstance(e[0], float) and e[1] == "o" and isinstance(e[2], str) for e in events)
    times = [e[0] for e in events]
    assert times == sorted(times) and len(set(times)) == len(times)  # increasing, as players need
    assert header["duration"] == times[-1]
    screen = pyte.Screen(*SIZE)
    stream = pyte.Stream(screen)
    for _, _, data in events:
        stream.feed(data)
    shown = "\n".join(screen.display)
    assert "Step 2 / 2" in shown and "taxi" in shown and "Re-simulated from seed 0" in shown


def test_sigterm_while_a_cast_records_stops_it_quietly_and_progress_is_told(isolated_saves, capfd):
    """SIGTERM raised Terminated in the middle of the event loop: Textual's tasks were left pending
    and asyncio printed some 190 lines about them. Now the recording stops between two steps."""
    from taxi_tui.export.cast import record_cast

    full = load_replay(REPLAY)
    replay = replace(full, steps=full.steps[:6])
    told = []

    def progress(done: int, total: int) -> None:
        told.append((done, total))
        if done == 2:
            os.kill(os.getpid(), signal.SIGTERM)

    handler = signal.getsignal(signal.SIGTERM)
    signal.signal(signal.SIGTERM, lambda signum, frame: pytest.fail("the recording's own handler was not used"))
    try:
        with pytest.raises(Terminated) as ended:
            record_cast(replay, resimulate(replay), isolated_saves, speed=4.0, on_progress=progress)
        assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL  # the command line's handler is back
    finally:
        signal.signal(signal.SIGTERM, handler)
    gc.collect()
    assert ended.value.signum == signal.SIGTERM
    assert told[:2] == [(1, 6), (2, 6)] and len(told) <= 3  # stopped at the next step
    assert "Task was destroyed" not in capfd.readouterr().err


async def test_w_saves_the_screen_as_svg_into_the_saves_folder(isolated_saves):
    replay = load_replay(REPLAY)
    app = viewer_app(replay, resimulate(replay), isolated_saves)
    said, notify = [], app.notify
    app.notify = lambda message, **kwargs: (said.append(message), notify(message, **kwargs))
    async with app.run_test(size=SIZE) as pilot:
        app.screen.seek(2)
        await pilot.press("w")
        await wait_for(pilot, lambda: any(isolated_saves.glob("screenshot-*.svg")), "the screenshot")
        (saved,) = isolated_saves.glob("screenshot-*.svg")
        assert saved.name.startswith("screenshot-replayviewer-") and not list(isolated_saves.glob(".*.tmp"))
        root = ET.parse(saved).getroot()
        assert "Step\xa02\xa0/\xa012" in "".join(root.itertext())  # what changed just before is on it
        assert any(str(saved) in m and m.startswith("Saved the screen to") for m in said)
