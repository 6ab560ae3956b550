"""Benchmarks of the app: start to first frame, key-to-frame latency, and playback at 60 steps/s.

Runs headless: start-up in a fresh interpreter (the real ``taxi-tui`` command in a pseudo-terminal
where the platform has one, and ``App.run_test`` as well); latency and playback in this process
under ``App.run_test``, timing the moment Textual hands a finished frame to its driver.

``python -m taxi_tui.cli.bench_ui`` prints the figures as JSON; ``taxi-tui bench --ui`` shows them.
"""

from __future__ import annotations

import asyncio
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

#: The yardstick: a minimal Textual app (header, one line of text, footer), started the same way in
#: the same run, so the first frame is judged against what Textual itself costs on this machine.
_MINIMAL_APP = """
from textual.app import App
from textual.widgets import Footer, Header, Static

class Minimal(App):
    BINDINGS = [("q", "quit", "Quit")]
    def compose(self):
        yield Header()
        yield Static("Timesteps")
        yield Footer()
"""

#: Child script: start an app headless and print the wall-clock time of its first frame.
_HEADLESS_CHILD = """
import json, sys, time
{define}

class Probe({base}):
    first = None
    def _display(self, screen, renderable):
        if self.first is None and renderable is not None and screen.is_mounted:
            self.first, self.cpu = time.time(), time.process_time()
            self.exit()
        super()._display(screen, renderable)

async def main():
    app = Probe({arguments})
    async with app.run_test(size=(120, 40)) as pilot:
        while app.first is None:
            await pilot.pause(0.005)
    print(json.dumps({{"first_frame": app.first, "cpu": app.cpu, "numba": "numba" in sys.modules}}))

import asyncio
asyncio.run(main())
"""

#: What the child defines and starts: the taxi-tui drive screen, or the minimal app.
_TAXI = {"define": "from taxi_tui.app import TaxiApp\nfrom taxi_tui.settings import PlaySettings", "base": "TaxiApp",
         "arguments": "PlaySettings(seed=0, start_state=328, saves={saves!r})"}
_MINIMAL = {"define": _MINIMAL_APP, "base": "Minimal", "arguments": ""}


#: Start-ups timed by ``taxi-tui bench --ui``: enough for a median on a busy machine.
STARTUPS = 5


def _stats_ms(samples: list[float]) -> dict[str, float]:
    """Mean, median, 95th percentile and max of ``samples`` (seconds), in milliseconds."""
    if not samples:
        return {"n": 0}
    ms = sorted(s * 1000 for s in samples)
    return {
        "n": len(ms),
        "mean": round(statistics.fmean(ms), 2),
        "median": round(statistics.median(ms), 2),
        "p95": round(ms[min(len(ms) - 1, int(0.95 * len(ms)))], 2),
        "max": round(ms[-1], 2),
    }


def startup_headless(saves: Path, minimal: bool = False, env: dict[str, str] | None = None) -> dict[str, Any]:
    """Seconds from launching a fresh interpreter to the app's first frame (``run_test``).

    ``minimal``: start the minimal Textual app instead of taxi-tui's drive screen; ``env``: the
    child's environment (default: this one's).
    """
    child = _MINIMAL if minimal else {**_TAXI, "arguments": _TAXI["arguments"].format(saves=str(saves))}
    start = time.time()
    out = subprocess.run(
        [sys.executable, "-c", _HEADLESS_CHILD.format(**child)],
        capture_output=True, text=True, timeout=60, check=True, env=env,
    )
    data = json.loads(out.stdout.strip().splitlines()[-1])
    return {"seconds": round(data["first_frame"] - start, 3), "cpu_seconds": round(data["cpu"], 3),
            "numba_imported": data["numba"]}


def _command() -> list[str]:
    """The installed ``taxi-tui`` script beside this interpreter, else ``python -m taxi_tui``."""
    script = Path(sys.executable).with_name("taxi-tui")
    return [str(script)] if script.exists() else [sys.executable, "-m", "taxi_tui"]


def startup_pty(saves: Path, marker: bytes = b"Timesteps", timeout: float = 20.0,
                minimal: bool = False, env: dict[str, str] | None = None) -> dict[str, Any] | None:
    """Seconds from starting the real command in a pseudo-terminal to the first frame with ``marker``.

    ``minimal``: start the minimal Textual app instead of ``taxi-tui play``; ``env``: the child's
    environment (default: this one's). Returns None where there are no pseudo-terminals (Windows).
    """
    if not hasattr(os, "openpty"):
        return None
    import fcntl
    import select
    import struct
    import termios

    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    env = {**(os.environ if env is None else env), "TERM": "xterm-256color", "COLUMNS": "120", "LINES": "40"}
    command = ([sys.executable, "-c", _MINIMAL_APP + "Minimal().run()"] if minimal
               else _command() + ["play", "--seed", "0", "--state", "328", "--saves", str(saves)])
    start = time.time()
    proc = subprocess.Popen(command, stdin=slave, stdout=slave, stderr=slave, env=env, close_fds=True,
                            start_new_session=True)
    os.close(slave)
    seen, first = b"", None
    try:
        while time.time() - start < timeout:
            ready, _, _ = select.select([master], [], [], 0.05)
            if ready:
                try:
                    chunk = os.read(master, 65536)
                except OSError:
                    break
                seen += chunk
                if marker in seen:
                    first = time.time() - start
                    break
            if proc.poll() is not None:
                break
        # Ask until it ends, reading what it writes meanwhile: an app blocked on a full terminal
        # never reads its q.
        deadline = time.time() + 10
        os.write(master, b"q")
        while proc.poll() is None and time.time() < deadline:
            if select.select([master], [], [], 0.05)[0]:
                try:
                    os.read(master, 65536)
                except OSError:
                    break
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    finally:
        os.close(master)
    label = "a minimal Textual app" if minimal else " ".join(command[:2])
    return {"seconds": None if first is None else round(first, 3), "command": label}


def first_frames(saves: Path, repeats: int = 1, pty: bool = True) -> dict[str, Any]:
    """taxi-tui's first frame and a minimal Textual app's, started in turn ``repeats`` times.

    Turns alternate so that a machine busy with other work slows both alike; each figure is the
    median of its runs and ``ratio`` is taxi-tui's median over the minimal app's. The children
    run as an installed package does, from compiled bytecode (kept in a temporary folder, filled
    by untimed starts of taxi-tui): an environment that forbids writing bytecode
    (``PYTHONDONTWRITEBYTECODE``) would otherwise have taxi-tui compile its sources on every start.

    Returns:
        ``startup_headless`` and ``minimal_headless`` (``run_test`` in a fresh interpreter: wall
        and CPU seconds), with ``pty``: ``startup_pty`` and ``minimal_pty`` (the real commands in a
        pseudo-terminal); ``ratio`` maps ``headless``, ``pty`` and ``headless_cpu`` to taxi-tui's
        time over the minimal app's.
    """
    runs: dict[str, list[dict[str, Any]]] = {}
    with tempfile.TemporaryDirectory(prefix="taxi-tui-bench-pyc-") as pycache:
        env = {key: value for key, value in os.environ.items() if key != "PYTHONDONTWRITEBYTECODE"}
        env["PYTHONPYCACHEPREFIX"] = pycache
        startup_headless(saves, env=env)
        if pty:
            startup_pty(saves, env=env)  # the command line's own modules
        for _ in range(max(1, repeats)):
            runs.setdefault("startup_headless", []).append(startup_headless(saves, env=env))
            runs.setdefault("minimal_headless", []).append(startup_headless(saves, minimal=True, env=env))
            if pty:
                for key, minimal in (("startup_pty", False), ("minimal_pty", True)):
                    run = startup_pty(saves, minimal=minimal, env=env)
                    if run is not None and run["seconds"] is not None:
                        runs.setdefault(key, []).append(run)
    result: dict[str, Any] = {}
    for key, samples in runs.items():
        seconds = [run["seconds"] for run in samples]
        result[key] = {**samples[0], "seconds": round(statistics.median(seconds), 3), "runs": seconds}
        if "cpu_seconds" in samples[0]:
            result[key]["cpu_seconds"] = round(statistics.median(run["cpu_seconds"] for run in samples), 3)
    result["ratio"] = {
        kind: round(result[f"startup_{kind}"]["seconds"] / result[f"minimal_{kind}"]["seconds"], 2)
        for kind in ("headless", "pty") if f"startup_{kind}" in result and f"minimal_{kind}" in result
    }
    # CPU time to the first frame: what a busy machine's waiting leaves out of the comparison.
    result["ratio"]["headless_cpu"] = round(result["startup_headless"]["cpu_seconds"]
                                            / result["minimal_headless"]["cpu_seconds"], 2)
    return result


class _FrameClock:
    """Wraps an app's ``_display`` to count frames and time the first one in which ``probe()`` holds.

    The probe is checked when the frame is handed over: rendering and handing over run without a
    pause in between, so a probe that holds then held while the frame was drawn.
    """

    def __init__(self, app) -> None:
        self.frames = 0
        self.probe = None
        self.hit: float | None = None
        inner = app._display

        def display(screen, renderable) -> None:
            if renderable is not None:
                render = getattr(renderable, "render_segments", None)
                if render is not None:
                    render(app.console)  # the text a real terminal would be sent
                self.frames += 1
                if self.probe is not None and self.hit is None and self.probe():
                    self.hit = time.perf_counter()
            inner(screen, renderable)

        app._display = display


async def _press_and_time(app, clock: _FrameClock, key: str, done, timeout: float = 2.0) -> float | None:
    """Post ``key`` as the terminal driver would; seconds until the first frame in which ``done()``."""
    from textual import events

    clock.probe, clock.hit = done, None
    start = time.perf_counter()
    app._driver.send_message(events.Key(key, key if len(key) == 1 else None))
    while clock.hit is None and time.perf_counter() - start < timeout:
        await asyncio.sleep(0.0005)
    clock.probe = None
    return None if clock.hit is None else clock.hit - start


async def _until_opened(pilot, seconds: float = 30.0) -> None:
    """Wait until the drive screen has made its env (it is deferred past the first frame; a loaded
    machine may take a while), so that what is timed next is the step, not gymnasium's import."""
    deadline = time.perf_counter() + seconds
    while not getattr(pilot.app.screen, "session", None) or not pilot.app.screen.session.opened:
        if time.perf_counter() > deadline:
            raise RuntimeError("the drive screen did not make its env in time")
        await pilot.pause(0.05)


async def _key_latency(saves: Path, keys: int) -> dict[str, Any]:
    from taxi_tui.app import TaxiApp
    from taxi_tui.settings import PlaySettings

    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=saves, max_steps=0))
    samples: list[float] = []
    async with app.run_test(size=(120, 40)) as pilot:
        clock = _FrameClock(app)
        await pilot.pause(0.2)
        await _until_opened(pilot)
        episode = app.screen.session.episode
        for i in range(keys):
            before = episode.tally.timesteps
            key = ("up", "down", "left", "right")[i % 4]
            took = await _press_and_time(app, clock, key, lambda: episode.tally.timesteps > before)
            if took is not None:
                samples.append(took)
            await pilot.pause(0.02)
    return _stats_ms(samples)


async def _speed_key_latency(app, clock: _FrameClock, board, speed: float, seconds: float) -> list[float]:
    """Key-to-frame times of + and - pressed while playback runs (speed -> next speed -> speed)."""
    latencies: list[float] = []
    until = time.perf_counter() + seconds
    while time.perf_counter() < until and board.can_play():
        key, target = ("plus", None) if board.speed == speed else ("minus", speed)
        old = board.speed
        took = await _press_and_time(
            app, clock, key, (lambda: board.speed != old) if target is None else (lambda: board.speed == target)
        )
        if took is not None:
            latencies.append(took)
        await asyncio.sleep(0.1)
    return latencies


async def _sample_playback(app, board, speed: float, seconds: float, steps_done, next_episode) -> dict[str, Any]:
    """Play for ``seconds``, sampling how far behind the clock playback is and the message queues."""
    queue_sizes: list[int] = []
    lag: list[float] = []
    board.playing = True
    start = time.perf_counter()
    while (now := time.perf_counter()) - start < seconds:
        if not board.can_play():  # a run that ends: go on with the next episode
            next_episode()
            board.playing = True
        queue_sizes.append(board.screen._message_queue.qsize() + app._message_queue.qsize())
        lag.append((now - start) * speed - steps_done())
        await asyncio.sleep(0.01)
    third = max(1, len(lag) // 3)  # lag and queue_sizes are sampled together
    return {
        "seconds": time.perf_counter() - start,
        # Steps behind the wall clock, early and late in the run: equal means no growing backlog.
        "steps_behind_first_third": round(statistics.fmean(lag[:third]), 1),
        "steps_behind_last_third": round(statistics.fmean(lag[-third:]), 1),
        "max_queued_messages": max(queue_sizes, default=0),
        "mean_queued_messages_first_third": round(statistics.fmean(queue_sizes[:third]), 1),
        "mean_queued_messages_last_third": round(statistics.fmean(queue_sizes[-third:]), 1),
    }


async def _playback(saves: Path, speed: float, seconds: float, key_seconds: float = 2.0) -> dict[str, Any]:
    """A random agent with no time limit plays at ``speed``: first alone, then while keys are timed."""
    from taxi_tui.app import TaxiApp
    from taxi_tui.settings import PlaySettings

    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=saves, driver="random", max_steps=0,
                               speed=speed, autoplay=False))
    async with app.run_test(size=(120, 40)) as pilot:
        clock = _FrameClock(app)
        await pilot.pause(0.2)
        await _until_opened(pilot)
        screen = app.screen
        finished = [0]  # steps of the episodes that ended during the run

        def steps_done() -> int:
            return finished[0] + screen.session.episode.tally.timesteps

        def next_episode() -> None:
            finished[0] += screen.session.episode.tally.timesteps
            screen.action_next_episode()

        frames_before = clock.frames
        sampled = await _sample_playback(app, screen.board, speed, seconds, steps_done, next_episode)
        steps, frames, elapsed = steps_done(), clock.frames - frames_before, sampled.pop("seconds")
        dropped = screen.board.dropped_steps
        latencies = await _speed_key_latency(app, clock, screen.board, speed, key_seconds)
        screen.board.playing = False
    return {
        "target_steps_per_s": speed,
        "seconds": round(elapsed, 2),
        "steps": steps,
        "achieved_steps_per_s": round(steps / elapsed, 1),
        "frames_per_s": round(frames / elapsed, 1),
        **sampled,
        "dropped_steps": dropped,
        "key_to_frame_ms_while_playing": _stats_ms(latencies),
    }


async def _learn_playback(saves: Path, speed: float, seconds: float, key_seconds: float = 2.0) -> dict[str, Any]:
    """The Learn screen at ``speed`` updates per second with the policy map on (the tutorial's settings)."""
    from taxi_tui.app import TaxiApp
    from taxi_tui.engine.rl.qlearning import preset
    from taxi_tui.settings import LearnSettings

    app = TaxiApp(LearnSettings(saves=saves, config=preset("tutorial", seed=0), speed=speed))
    async with app.run_test(size=(120, 40)) as pilot:
        clock = _FrameClock(app)
        await pilot.pause(0.2)
        screen = app.screen
        screen.board.map_on = True
        await pilot.pause(0.1)
        learner = screen.session.learner
        frames_before = clock.frames
        sampled = await _sample_playback(app, screen.board, speed, seconds, lambda: learner.env_steps, lambda: None)
        updates, frames, elapsed = learner.env_steps, clock.frames - frames_before, sampled.pop("seconds")
        latencies = await _speed_key_latency(app, clock, screen.board, speed, key_seconds)
        screen.board.playing = False
        dropped = screen.board.dropped_steps
    return {"target_updates_per_s": speed, "seconds": round(elapsed, 2), "updates": updates,
            "achieved_updates_per_s": round(updates / elapsed, 1), "frames_per_s": round(frames / elapsed, 1),
            **sampled, "dropped_updates": dropped, "key_to_frame_ms_while_learning": _stats_ms(latencies)}


async def _lesson_pages(saves: Path, materials, size: tuple[int, int], settle: float = 1.0,
                        pages=None, timeout: float = 2.0) -> dict[str, Any]:
    """PageDown to the first frame showing the next page's board: every page the first time,
    ``settle`` seconds after the page before it was shown (the lesson builds the next page
    meanwhile), then again after going back; the slowest page of each round is named."""
    from taxi_tui.app import TaxiApp
    from taxi_tui.engine.teaching.lesson import load_pages
    from taxi_tui.screens.lesson import LessonScreen
    from taxi_tui.settings import PlaySettings

    app = TaxiApp(PlaySettings(seed=0, saves=saves))
    result: dict[str, Any] = {"size": f"{size[0]}x{size[1]}"}
    async with app.run_test(size=size) as pilot:
        clock = _FrameClock(app)
        screen = LessonScreen(pages or load_pages(), materials=materials)
        await app.push_screen(screen)
        await pilot.pause(0.3)
        for visit in ("first_visit_ms", "again_ms"):
            samples, slowest = [], (0.0, "")
            for target in range(1, len(screen.pages)):
                def shown(target=target) -> bool:
                    live = screen._live() if screen.index == target else None
                    return live is not None and live.display and not live.staged and live.region.height > 0
                took = await _press_and_time(app, clock, "pagedown", shown, timeout)
                if took is not None:
                    samples.append(took)
                    slowest = max(slowest, (took, screen.pages[target].live))
                await pilot.pause(settle)
            result[visit] = {**_stats_ms(samples), "slowest_page": slowest[1]}
            screen.index = 0
            await screen.show_page()
            await pilot.pause(0.2)
    return result


def lesson_pages(saves: Path, materials=None, sizes=((80, 24), (200, 55)),
                 settle: float = 1.0, pages=None, timeout: float = 2.0) -> list[dict[str, Any]]:
    """Page-to-page times of the lesson at 80x24 and on a projector-sized 200x55.

    Args:
        materials: the lesson's ``Materials``, prepared here (a few seconds) when not given.
        settle: seconds between one page shown and the next PageDown.
        pages: the lesson's pages to turn (all of the package's when None).
        timeout: seconds a page may take to show before it is left out of the figures.
    """
    from taxi_tui.engine.teaching.lesson import Materials, prepare

    if materials is None:
        materials = Materials()
        prepare(materials)
    return [asyncio.run(_lesson_pages(saves, materials, size, settle, pages, timeout)) for size in sizes]


def measure_ui(keys: int = 60, playback_seconds: float = 4.0, speed: float = 60.0,
               pty: bool = True, startups: int = 1, key_seconds: float = 2.0, lesson: bool = True) -> dict[str, Any]:
    """Measure the app headless.

    Args:
        keys: arrow-key presses timed from the key event to the first frame showing the step.
        playback_seconds: how long a random agent plays at ``speed`` (no time limit).
        speed: the playback speed under test, in steps per second.
        pty: also time the real ``taxi-tui`` command in a pseudo-terminal.
        startups: how many times each start-up is timed (taxi-tui and a minimal Textual app in turn).
        key_seconds: how long + and - are timed while the agent plays and while the Learn screen learns.
        lesson: also page through the lesson (:func:`lesson_pages`: most of the run's time).

    Returns:
        ``startup_*`` and ``minimal_*`` (median seconds to the first frame, whether numba was
        imported), ``first_frame_ratio`` (taxi-tui's over the minimal app's: headless, pty),
        ``key_to_frame_ms`` (n, mean, median, p95, max) and ``playback`` (achieved steps/s,
        frames/s, steps behind the clock early and late, queued messages, key latency while playing).
    """
    with tempfile.TemporaryDirectory(prefix="taxi-tui-bench-ui-") as folder:
        saves = Path(folder)
        starts = first_frames(saves, startups, pty)
        result: dict[str, Any] = {"first_frame_ratio": starts.pop("ratio"), **starts}
        result["key_to_frame_ms"] = asyncio.run(_key_latency(saves, keys))
        result["playback"] = asyncio.run(_playback(saves, speed, playback_seconds, key_seconds))
        result["learn"] = asyncio.run(_learn_playback(saves, speed, playback_seconds, key_seconds))
        if lesson:
            result["lesson"] = lesson_pages(saves)
    return result


def format_ui(result: dict[str, Any]) -> list[str]:
    """Readable lines for :func:`measure_ui`'s result."""
    lines = []
    ratio = result.get("first_frame_ratio", {})
    for kind, how in (("headless", "run_test"), ("pty", "in a pty")):
        ours, minimal = result.get(f"startup_{kind}"), result.get(f"minimal_{kind}")
        if not ours or ours.get("seconds") is None:
            continue
        line = f"start to first frame ({how}): {ours['seconds']:.3f} s"
        if minimal and kind in ratio:
            line += f", a minimal Textual app {minimal['seconds']:.3f} s: {ratio[kind]:.2f}x"
        if kind == "headless":
            if minimal and "headless_cpu" in ratio:
                line += (f"; CPU {ours['cpu_seconds']:.3f} s against {minimal['cpu_seconds']:.3f} s: "
                         f"{ratio['headless_cpu']:.2f}x")
            line += f"; numba imported: {ours['numba_imported']}"
        lines.append(line + f" (median of {len(ours.get('runs', [0]))})")
    k = result["key_to_frame_ms"]
    if k.get("n"):
        lines.append(f"key to frame: median {k['median']} ms, p95 {k['p95']} ms, max {k['max']} ms ({k['n']} keys)")
    p = result["playback"]
    kp = p["key_to_frame_ms_while_playing"]
    lines.append(
        f"playback at {p['target_steps_per_s']:g} steps/s: {p['achieved_steps_per_s']} steps/s, "
        f"{p['frames_per_s']} frames/s, behind the clock {p['steps_behind_first_third']} -> "
        f"{p['steps_behind_last_third']} steps, {p['dropped_steps']} steps dropped, "
        f"queued messages {p['mean_queued_messages_first_third']} -> {p['mean_queued_messages_last_third']} "
        f"(max {p['max_queued_messages']})"
    )
    if kp.get("n"):
        lines.append(f"key to frame while playing: median {kp['median']} ms, p95 {kp['p95']} ms ({kp['n']} keys)")
    learn = result.get("learn")
    if learn:
        kl = learn["key_to_frame_ms_while_learning"]
        lines.append(
            f"Learn screen, map on, at {learn['target_updates_per_s']:g} updates/s: {learn['achieved_updates_per_s']} "
            f"updates/s, {learn['frames_per_s']} frames/s, behind the clock {learn['steps_behind_first_third']} -> "
            f"{learn['steps_behind_last_third']}, {learn['dropped_updates']} dropped"
            + (f"; key to frame median {kl['median']} ms, p95 {kl['p95']} ms" if kl.get("n") else ""))
    for pages in result.get("lesson", []):
        first, again = pages["first_visit_ms"], pages["again_ms"]
        if first.get("n") and again.get("n"):
            lines.append(f"lesson page to page at {pages['size']}: first visit median {first['median']} ms "
                         f"(max {first['max']}, {first['slowest_page']}), again median {again['median']} ms "
                         f"(max {again['max']}, {again['slowest_page']})")
    return lines


def main() -> int:
    result = measure_ui(startups=STARTUPS)
    print(json.dumps(result, indent=2))
    for line in format_ui(result):
        print(line, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
