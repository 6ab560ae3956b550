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

#: Child script: start the app headless and print the wall-clock time of the first frame.
_HEADLESS_CHILD = """
import json, sys, time
from taxi_tui.app import TaxiApp
from taxi_tui.settings import PlaySettings

class Probe(TaxiApp):
    first = None
    def _display(self, screen, renderable):
        if self.first is None and renderable is not None and screen.is_mounted:
            self.first = time.time()
            self.exit()
        super()._display(screen, renderable)

async def main():
    app = Probe(PlaySettings(seed=0, start_state=328, saves={saves!r}))
    async with app.run_test(size=(120, 40)) as pilot:
        while app.first is None:
            await pilot.pause(0.005)
    print(json.dumps({{"first_frame": app.first, "numba": "numba" in sys.modules}}))

import asyncio
asyncio.run(main())
"""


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


def startup_headless(saves: Path) -> dict[str, Any]:
    """Seconds from launching a fresh interpreter to the app's first frame (``run_test``)."""
    start = time.time()
    out = subprocess.run(
        [sys.executable, "-c", _HEADLESS_CHILD.format(saves=str(saves))],
        capture_output=True, text=True, timeout=60, check=True,
    )
    data = json.loads(out.stdout.strip().splitlines()[-1])
    return {"seconds": round(data["first_frame"] - start, 3), "numba_imported": data["numba"]}


def _command() -> list[str]:
    """The installed ``taxi-tui`` script beside this interpreter, else ``python -m taxi_tui``."""
    script = Path(sys.executable).with_name("taxi-tui")
    return [str(script)] if script.exists() else [sys.executable, "-m", "taxi_tui"]


def startup_pty(saves: Path, marker: bytes = b"Timesteps", timeout: float = 20.0) -> dict[str, Any] | None:
    """Seconds from starting the real command in a pseudo-terminal to the first frame with ``marker``.

    Returns None where there are no pseudo-terminals (Windows).
    """
    if not hasattr(os, "openpty"):
        return None
    import fcntl
    import select
    import struct
    import termios

    master, slave = os.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
    env = {**os.environ, "TERM": "xterm-256color", "COLUMNS": "120", "LINES": "40"}
    command = _command() + ["play", "--seed", "0", "--state", "328", "--saves", str(saves)]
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
        os.write(master, b"q")
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    finally:
        os.close(master)
    return {"seconds": None if first is None else round(first, 3), "command": " ".join(command[:2])}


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


async def _key_latency(saves: Path, keys: int) -> dict[str, Any]:
    from taxi_tui.app import TaxiApp
    from taxi_tui.settings import PlaySettings

    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=saves, max_steps=0))
    samples: list[float] = []
    async with app.run_test(size=(120, 40)) as pilot:
        clock = _FrameClock(app)
        await pilot.pause(0.2)
        episode = app.screen.session.episode
        for i in range(keys):
            before = episode.tally.timesteps
            key = ("up", "down", "left", "right")[i % 4]
            took = await _press_and_time(app, clock, key, lambda: episode.tally.timesteps > before)
            if took is not None:
                samples.append(took)
            await pilot.pause(0.02)
    return _stats_ms(samples)


async def _speed_key_latency(app, clock: _FrameClock, screen, speed: float, seconds: float) -> list[float]:
    """Key-to-frame times of + and - pressed while playback runs (speed -> next speed -> speed)."""
    latencies: list[float] = []
    until = time.perf_counter() + seconds
    while time.perf_counter() < until and screen.can_play():
        key, target = ("plus", None) if screen.speed == speed else ("minus", speed)
        old = screen.speed
        took = await _press_and_time(
            app, clock, key, (lambda: screen.speed != old) if target is None else (lambda: screen.speed == target)
        )
        if took is not None:
            latencies.append(took)
        await asyncio.sleep(0.1)
    return latencies


async def _sample_playback(app, screen, speed: float, seconds: float, steps_done, next_episode) -> dict[str, Any]:
    """Play for ``seconds``, sampling how far behind the clock playback is and the message queues."""
    queue_sizes: list[int] = []
    lag: list[float] = []
    screen.playing = True
    start = time.perf_counter()
    while (now := time.perf_counter()) - start < seconds:
        if not screen.can_play():  # a run that ends: go on with the next episode
            next_episode()
            screen.playing = True
        queue_sizes.append(screen._message_queue.qsize() + app._message_queue.qsize())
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
        screen = app.screen
        finished = [0]  # steps of the episodes that ended during the run

        def steps_done() -> int:
            return finished[0] + screen.session.episode.tally.timesteps

        def next_episode() -> None:
            finished[0] += screen.session.episode.tally.timesteps
            screen.action_next_episode()

        frames_before = clock.frames
        sampled = await _sample_playback(app, screen, speed, seconds, steps_done, next_episode)
        steps, frames, elapsed = steps_done(), clock.frames - frames_before, sampled.pop("seconds")
        dropped = screen.dropped_steps
        latencies = await _speed_key_latency(app, clock, screen, speed, key_seconds)
        screen.playing = False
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
        screen.map_on = True
        await pilot.pause(0.1)
        learner = screen.session.learner
        frames_before = clock.frames
        sampled = await _sample_playback(app, screen, speed, seconds, lambda: learner.env_steps, lambda: None)
        updates, frames, elapsed = learner.env_steps, clock.frames - frames_before, sampled.pop("seconds")
        latencies = await _speed_key_latency(app, clock, screen, speed, key_seconds)
        screen.playing = False
    return {"target_updates_per_s": speed, "seconds": round(elapsed, 2), "updates": updates,
            "achieved_updates_per_s": round(updates / elapsed, 1), "frames_per_s": round(frames / elapsed, 1),
            **sampled, "dropped_updates": screen.dropped_steps, "key_to_frame_ms_while_learning": _stats_ms(latencies)}


async def _lesson_pages(saves: Path, materials, size: tuple[int, int], settle: float = 1.0,
                        pages=None) -> dict[str, Any]:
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
                    return live is not None and live.display and live.region.height > 0
                took = await _press_and_time(app, clock, "pagedown", shown)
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
                 settle: float = 1.0, pages=None) -> list[dict[str, Any]]:
    """Page-to-page times of the lesson at 80x24 and on a projector-sized 200x55.

    Args:
        materials: the lesson's ``Materials``, prepared here (a few seconds) when not given.
        settle: seconds between one page shown and the next PageDown.
        pages: the lesson's pages to turn (all of the package's when None).
    """
    from taxi_tui.engine.teaching.lesson import Materials, prepare

    if materials is None:
        materials = Materials()
        prepare(materials)
    return [asyncio.run(_lesson_pages(saves, materials, size, settle, pages)) for size in sizes]


def measure_ui(keys: int = 60, playback_seconds: float = 4.0, speed: float = 60.0,
               pty: bool = True, key_seconds: float = 2.0, lesson: bool = True) -> dict[str, Any]:
    """Measure the app headless.

    Args:
        keys: arrow-key presses timed from the key event to the first frame showing the step.
        playback_seconds: how long a random agent plays at ``speed`` (no time limit).
        speed: the playback speed under test, in steps per second.
        pty: also time the real ``taxi-tui`` command in a pseudo-terminal.
        key_seconds: how long + and - are timed while the agent plays and while the Learn screen learns.
        lesson: also page through the lesson (:func:`lesson_pages`: most of the run's time).

    Returns:
        ``startup_*`` (seconds to the first frame, and whether numba was imported),
        ``key_to_frame_ms`` (n, mean, median, p95, max) and ``playback`` (achieved steps/s,
        frames/s, steps behind the clock early and late, queued messages, key latency while playing).
    """
    with tempfile.TemporaryDirectory(prefix="taxi-tui-bench-ui-") as folder:
        saves = Path(folder)
        result: dict[str, Any] = {"startup_headless": startup_headless(saves)}
        if pty:
            result["startup_pty"] = startup_pty(saves)
        result["key_to_frame_ms"] = asyncio.run(_key_latency(saves, keys))
        result["playback"] = asyncio.run(_playback(saves, speed, playback_seconds, key_seconds))
        result["learn"] = asyncio.run(_learn_playback(saves, speed, playback_seconds, key_seconds))
        if lesson:
            result["lesson"] = lesson_pages(saves)
    return result


def format_ui(result: dict[str, Any]) -> list[str]:
    """Readable lines for :func:`measure_ui`'s result."""
    lines = []
    head = result["startup_headless"]
    lines.append(f"start to first frame (run_test): {head['seconds']:.3f} s; numba imported: {head['numba_imported']}")
    pty = result.get("startup_pty")
    if pty and pty.get("seconds") is not None:
        lines.append(f"start to first frame ({pty['command']} in a pty): {pty['seconds']:.3f} s")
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
    result = measure_ui()
    print(json.dumps(result, indent=2))
    for line in format_ui(result):
        print(line, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
