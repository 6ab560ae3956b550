"""Signals and storms: floods of notifications and keys, resizes, SIGTERM to the app and to a
search, a Train form asked for the impossible, a worker that dies, and an agent that never stops.
The app keeps answering, cleans up as Ctrl-C does, and says what went wrong."""

from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import Pty, wait_for, wait_for_handler
from textual import events

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.episode import MAX_BACK, MAX_STEPS
from taxi_tui.probes.procfs import alive, children_of
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.files.storage import QTable, TableMeta
from taxi_tui.settings import PlaySettings

SIZE = (120, 40)


async def answers_within(pilot, app, seconds: float) -> float:
    """Seconds until the app serves a fresh key (the drive screen's step), failing past ``seconds``."""
    episode = app.screen.session.episode
    before = episode.tally.timesteps
    start = time.perf_counter()
    await pilot.press("up" if before % 2 else "down")
    await wait_for(pilot, lambda: app.screen.session.episode.tally.timesteps != before, "a step", timeout=seconds)
    return time.perf_counter() - start


async def test_a_flood_of_notifications_and_resizes_leaves_the_app_answering_and_idle(isolated_saves):
    app = TaxiApp(PlaySettings(saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        for i in range(2000):
            # Expired before they are shown (timeout 0), repeated and distinct: the toasts once set
            # negative timers that spun a core.
            app.notify("the same message" if i % 2 else f"message {i % 50}", timeout=0 if i % 3 else 0.001)
            if i % 200 == 0:
                await pilot.resize_terminal(80 + i % 60, 24 + i % 20)
        await pilot.resize_terminal(*SIZE)
        await pilot.pause(0.5)
        assert await answers_within(pilot, app, 3.0) < 3.0
        cpu = time.process_time()
        await pilot.pause(1.0)
        assert time.process_time() - cpu < 0.6  # idle, not spinning
        assert len(app.screen.query("Toast")) <= 60  # repeats shown once, expired ones gone


def backlog_time() -> float:
    """A key's time two seconds before now, on Textual's own clock: a key that old, with newer ones
    behind, is stale. Taken before the app is made: a key made while the first screen opens is kept
    however late, and on a loaded machine "two seconds ago" fell within that (the test then failed)."""
    return events.Key("right", None).time - 2.0


async def test_a_storm_of_keys_is_dropped_not_queued_and_the_newest_is_served(isolated_saves):
    backlog = backlog_time()
    app = TaxiApp(PlaySettings(saves=isolated_saves, max_steps=0))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        episode = app.screen.session.episode
        late = events.Key("right", None)
        for _ in range(500):
            key = events.Key("left" if _ % 2 else "right", None)
            key.time = backlog  # they waited two seconds or more for their turn: a backlog
            app.post_message(key)
        app.post_message(late)
        await wait_for(pilot, lambda: app.dropped_keys >= 500, "the backlog to be dropped", timeout=10)
        await pilot.pause()
        assert episode.tally.timesteps <= 1  # only the newest key moved the taxi
        assert await answers_within(pilot, app, 1.0) < 1.0


async def test_the_ways_out_are_never_dropped(isolated_saves):
    app = TaxiApp(PlaySettings(saves=isolated_saves))
    async with app.run_test(size=SIZE):
        for _ in range(50):
            key = events.Key("right", None)
            key.time -= 5.0
            app.post_message(key)
        quit_key = events.Key("q", "q")
        quit_key.time -= 5.0
        app.post_message(quit_key)
        app.post_message(events.Key("right", None))
        deadline = time.monotonic() + 10
        while app.return_code is None and time.monotonic() < deadline:
            await asyncio.sleep(0.05)
    assert app.return_code == 0  # q was served, however late


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to find the pool's processes")
@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGHUP, 129)], ids=["SIGTERM", "SIGHUP"])
def test_sigterm_to_a_search_stops_its_workers_and_the_resource_tracker(tmp_path, signum, code):
    # The child starts with SIGHUP's default even when the suite runs under nohup (which it would
    # inherit, and rightly keep: see the test below).
    proc = subprocess.Popen([sys.executable, "-m", "taxi_tui", "search", "--alpha", "0.1,0.5,1", "--gamma", "0.6,0.9",
                             "--seeds", "40", "--episodes", "20000", "--workers", "2"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    while len(children_of(proc.pid)) < 3 and time.monotonic() < deadline:  # two workers and the tracker
        time.sleep(0.1)
    children = children_of(proc.pid)
    assert len(children) >= 3, "the pool did not start"
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == code and err.strip() == "taxi-tui search: terminated", err  # no leak warnings
    deadline = time.monotonic() + 10
    while any(alive(pid) for pid in children) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(alive(pid) for pid in children)


def test_under_nohup_sighup_stays_ignored(tmp_path):
    """``nohup taxi-tui train ...`` must outlive the terminal: an ignored SIGHUP is left ignored."""
    proc = subprocess.Popen([sys.executable, "-m", "taxi_tui", "train", "--episodes", "2000000", "--trainer", "step",
                             "--quiet", "--out", str(tmp_path / "t.npz")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGHUP, signal.SIG_IGN))
    wait_for_handler(proc.pid, signal.SIGTERM)  # into the command, past the interpreter's start
    time.sleep(0.5)  # into the training loop
    proc.send_signal(signal.SIGHUP)
    time.sleep(1.5)
    assert proc.poll() is None, "SIGHUP ended a command run under nohup"
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143, err


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="no pseudo-terminals here")
def test_sigterm_to_the_app_restores_the_terminal(tmp_path):
    with Pty([sys.executable, "-m", "taxi_tui", "play"], tmp_path) as pty:
        deadline = time.monotonic() + 30
        while b"Timesteps" not in pty.read() and time.monotonic() < deadline:
            pass
        assert b"\x1b[?1049h" in pty.seen and b"\x1b[?1000h" in pty.seen  # alternate screen and mouse on
        started = len(pty.seen)
        pty.proc.send_signal(signal.SIGTERM)
        pty.wait(timeout=15)
        tail = pty.read(0.5)[started:]
        assert pty.proc.returncode == 143
        assert b"\x1b[?1049l" in tail and b"\x1b[?1000l" in tail  # both off again
        assert b"terminated" in tail and b"Traceback" not in tail


async def test_the_train_form_refuses_what_cannot_fit_at_the_field(isolated_saves):
    from textual.widgets import Input

    from taxi_tui.screens.train import TrainScreen

    app = TaxiApp(PlaySettings(saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("ctrl+t")
        await wait_for(pilot, lambda: isinstance(app.screen, TrainScreen) and app.screen.is_mounted, "Train")
        field = app.screen.query_one("#episodes", Input)
        field.value = str(10**12)
        await pilot.press("ctrl+r")
        await pilot.pause(0.3)
        problem = str(app.screen.query_one("#form-problem").content)
        assert "episodes" in problem.lower()
        assert not app.screen.workers  # nothing started


async def test_a_worker_that_dies_says_so_on_screen(isolated_saves, monkeypatch):
    from taxi_tui.engine import training
    from taxi_tui.screens.train import TrainScreen

    def boom(*args, **kwargs):
        raise RuntimeError("the kernel fell over")

    monkeypatch.setattr(training, "train_and_save", boom)
    app = TaxiApp(PlaySettings(saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("ctrl+t")
        await wait_for(pilot, lambda: isinstance(app.screen, TrainScreen) and app.screen.is_mounted, "Train")
        await pilot.press("ctrl+r")
        await wait_for(pilot, lambda: any("fell over" in n.message for n in app._notifications), "the failure")
        message = next(n.message for n in app._notifications if "fell over" in n.message)
        assert message.startswith("RuntimeError: ")
        assert app.is_running


def test_an_agent_that_never_stops_keeps_memory_bounded_and_says_where_back_ends():
    # Q all zero: the greedy agent always goes south, into the bottom wall, for ever (no time limit).
    table = QTable(np.zeros((500, 6)), TableMeta(env=EnvConfig()))
    session = DriveSession(EnvConfig(), 0, driver="q", qtable=table, max_steps=0)
    for _ in range(MAX_BACK + 500):
        session.agent_step()
    episode = session.episode
    assert len(episode._snapshots) == MAX_BACK and not episode.done
    for _ in range(MAX_BACK):
        assert session.back()
    assert not session.back() and not episode.can_back and episode.history  # the bound, not the start
    assert MAX_STEPS == 100_000  # an episode without a limit ends there (a replay holds no more)


async def test_the_drive_screen_says_why_back_stops_at_the_bound(isolated_saves):
    app = TaxiApp(PlaySettings(saves=isolated_saves, max_steps=0))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        episode = screen.session.episode
        for _ in range(3):
            await pilot.press("down")
        episode._snapshots.clear()  # as after more than MAX_BACK steps
        screen.refresh_bindings()
        await pilot.press("b")
        await pilot.pause()
        assert any("Step back reaches the last 10,000 steps" in n.message for n in app._notifications)


#: Keys never pressed by the sweep below: the ways out (tested above).
WAYS_OUT = {"q", "ctrl+q", "ctrl+c", "escape"}


@pytest.mark.parametrize("screen", ["quiz", "compare", "curves", "play", "learn"])
async def test_every_key_a_screen_binds_leaves_the_app_running(isolated_saves, optimal_qtable, screen):
    """Each key of each screen, pressed once (the quiz once crashed on space, a playback key it
    inherited with nothing to play)."""
    from textual.screen import Screen

    from taxi_tui.screens.base import merged_bindings
    from taxi_tui.settings import LearnSettings, TeachSettings

    if screen == "play":
        settings = PlaySettings(saves=isolated_saves, qtable=optimal_qtable, driver="q")
    elif screen == "learn":
        from taxi_tui.engine.rl.qlearning import preset

        settings = LearnSettings(saves=isolated_saves, config=preset("tutorial"))
    else:
        # A step a second: the comparison still plays while its keys are pressed, but no longer
        # keeps the app busy (each key waited a second for an idle app, drawing thirty steps).
        settings = TeachSettings(saves=isolated_saves, screen=screen, qtable=optimal_qtable, episodes=2, seed=0,
                                 speed=1.0)
    app = TaxiApp(settings)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        home: Screen = app.screen
        keys = sorted({key.strip() for b in merged_bindings(home) for key in b.key.split(",")} - WAYS_OUT)
        assert keys
        for key in keys:
            await pilot.press(key)
            await pilot.pause()
            assert app.is_running and app.return_code is None, f"{key} ended the app"
            while app.screen is not home and len(app.screen_stack) > 1:
                app.pop_screen()
                await pilot.pause()


#: Seconds within which every app of :func:`test_every_screen_ends_promptly_when_its_terminal_goes`
#: must have ended (see there).
ENDED_WITHIN = 3.0
#: A command for each kind of screen, as started by hand; the Train screen is opened from play.
GONE_SCREENS = {
    "play": ["play"],
    "watch": ["watch", "--agent", "random", "--speed", "1000", "--max-steps", "0"],
    "learn": ["learn", "--play"],
    "lesson": ["lesson"],
    "lesson-8": ["lesson", "--page", "8"],  # its figures are being prepared, in a thread and a process
    "quiz": ["quiz"],
    "compare": ["compare"],
    "curves": ["curves"],
    "train": ["play"],
}


@pytest.mark.skipif(not hasattr(os, "openpty") or not Path("/proc").is_dir(), reason="needs pseudo-terminals and /proc")
def test_every_screen_ends_promptly_when_its_terminal_goes(tmp_path):
    """A closed window (the terminal's end closed: a hang-up, and no signal, as here) or a SIGHUP,
    every other app: each ends, its worker processes with it, whatever it was doing (once, a shutdown
    blocked for ever writing to the gone terminal, or waiting for a lesson's thread): within a
    second alone, within :data:`ENDED_WITHIN` among the suite's workers."""
    ptys = {name: Pty([sys.executable, "-m", "taxi_tui", *argv], tmp_path) for name, argv in GONE_SCREENS.items()}
    try:
        deadline = time.monotonic() + 60
        for pty in ptys.values():
            while b"\x1b[?1049h" not in pty.read(0.05) and time.monotonic() < deadline:
                pass
        ptys["train"].read(0.3)
        os.write(ptys["train"].master, b"\x14")  # ctrl+t
        while not children_of(ptys["lesson-8"].proc.pid) and time.monotonic() < deadline:
            for pty in ptys.values():
                pty.read(0.02)
        assert all(pty.proc.poll() is None for pty in ptys.values()), "an app did not start"
        children = {pid for pty in ptys.values() for pid in children_of(pty.proc.pid)}
        assert children, "the lesson started no process"
        for i, pty in enumerate(ptys.values()):
            pty.hang_up() if i % 2 else pty.proc.send_signal(signal.SIGHUP)
        gone = time.monotonic()
        # Each app kills its workers; the resource tracker ends on EOF. The aim is a second for all of
        # them; the test allows ENDED_WITHIN: what it catches is an app that never ends (a shutdown
        # blocked writing to the gone terminal, or waiting for a lesson's thread), and here the suite's
        # workers share the two cores with the nine apps (once, on CI, one took over a second).
        while time.monotonic() - gone < ENDED_WITHIN and (any(pty.proc.poll() is None for pty in ptys.values())
                                                         or any(alive(pid) for pid in children)):
            time.sleep(0.02)
        left = [name for name, pty in ptys.items() if pty.proc.poll() is None]
        assert not left, f"still running {ENDED_WITHIN:g} s after the terminal went: {left}"
        assert not [pid for pid in children if alive(pid)], f"a worker process outlived its app by {ENDED_WITHIN:g} s"
    finally:
        for pty in ptys.values():
            pty.close()


async def test_keys_read_from_the_terminal_reach_the_storm_filter_and_the_footer_rebuilds_once_a_frame(isolated_saves):
    """A terminal's keys come from the driver, not App.post_message: the filter once never heard
    of the newer keys behind a stale one, and worked off a 560-key burst for 25 s. And m and l by
    the thousand change what can act on every key: the footer once rebuilt itself for each of
    them, a backlog of tens of seconds behind the keys (q in it)."""
    from textual.drivers.headless_driver import HeadlessDriver
    from textual.drivers.linux_driver import LinuxDriver

    from taxi_tui.key_filter import noting_keys

    backlog = backlog_time()
    app = TaxiApp(PlaySettings(saves=isolated_saves, max_steps=0))
    assert issubclass(app.driver_class, LinuxDriver) or sys.platform == "win32"
    assert app.driver_class.process_message is not LinuxDriver.process_message  # the app's driver notes keys
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        episode = app.screen.session.episode
        terminal = noting_keys(HeadlessDriver, lambda key: app.key_filter.posted(key))(app)
        for i in range(200):
            stale = events.Key("left" if i % 2 else "right", None)
            stale.time = backlog
            terminal.process_message(stale)
        terminal.process_message(events.Key("right", None))
        await wait_for(pilot, lambda: app.dropped_keys >= 200, "the stale keys to be dropped", timeout=10)
        await pilot.pause()
        assert episode.tally.timesteps <= 1

        from textual.widgets import Input

        field = Input(id="typed")
        await app.screen.mount(field)
        field.focus()
        await pilot.pause()
        for char in "0.25":
            typed = events.Key(char, char)
            typed.time -= 2.0  # typed while the app was busy: text, every key of it counts
            terminal.process_message(typed)
        await wait_for(pilot, lambda: field.value == "0.25", "the typed text")
        await field.remove()

        published = []
        app.screen.bindings_updated_signal.subscribe(app.screen, published.append)
        for _ in range(500):
            app.screen.refresh_bindings()
        await pilot.pause()
        await pilot.pause()
        assert 1 <= len(published) <= 2
