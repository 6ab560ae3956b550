"""One follower's turn, in one app: the CPU a student's tab spends from the presenter's new page
being read to the frame that shows it, and until the tab is quiet again.

The class bench (:mod:`taxi_tui.cli.bench_class`) times sixty tabs on the same two cores, which
says whether the aim is met but not where a tab's time goes; this times one tab, headless, as a
student's tab is in a class: seated in a class file, the next page built beforehand, the presenter's
page written to the file and read by the tab's bar. Each frame is rendered to the text a terminal
would be sent (what the served app writes to its server). Run it as
``python -m taxi_tui.probes.follower_turn [--runs N] [--turns N] [--profile FILE]`` (the pages
whose agent plays on their own are timed to their first frame only), or with ``--idle S`` for the
CPU a follower spends a second between turns. Like the UI bench, it hooks
the app's ``_display`` to time frames: a probe, not the app.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import tempfile
import time
from pathlib import Path

#: The pages the class bench turns (the lesson's 1 to 6).
TURNS = 5
#: Seconds without a frame after which the tab counts as quiet.
QUIET = 0.4


def _seat(folder: Path):
    """A class file with a presenter on page 1, and this process seated in it as a named student."""
    from taxi_tui.engine.teaching.class_db import DB_ENV_VAR, SESSION_ENV_VAR, ClassDB, forget_class_seat

    db = ClassDB.in_folder(folder)
    teacher = db.open_session("teacher")
    db.set_name(teacher, "Teacher")
    db.set_lead(0, {"env": {"id": "Taxi-v4"}, "seed": 0})
    student = db.open_session("student")
    db.set_name(student, "Ana")
    os.environ[DB_ENV_VAR], os.environ[SESSION_ENV_VAR] = str(db.path), str(student)
    forget_class_seat()
    return db


class _Frames:
    """Counts the app's frames, rendering each to the terminal's text, with the CPU time at each."""

    def __init__(self, app) -> None:
        self.frames: list[tuple[float, float, str]] = []  # (wall, cpu, the title shown)
        inner = app._display

        def display(screen, renderable) -> None:
            if renderable is not None:
                render = getattr(renderable, "render_segments", None)
                if render is not None:
                    render(app.console)
                title = getattr(screen, "index", None)
                self.frames.append((time.perf_counter(), time.process_time(), title))
            inner(screen, renderable)

        app._display = display


async def _quiet(frames: _Frames, seconds: float = QUIET, limit: float = 5.0) -> None:
    start = time.perf_counter()
    while time.perf_counter() - start < limit:
        last = frames.frames[-1][0] if frames.frames else start
        if time.perf_counter() - max(last, start) > seconds:
            return
        await asyncio.sleep(0.02)


async def _turns(folder: Path, turns: int, materials, size=(120, 40), profile=None) -> list[dict]:
    from taxi_tui.app import TaxiApp
    from taxi_tui.engine.teaching.lesson import load_pages
    from taxi_tui.screens import lesson
    from taxi_tui.screens.lesson import LessonScreen
    from taxi_tui.settings import PlaySettings
    from taxi_tui.widgets import lesson_deck

    db = _seat(folder)
    lesson.PREBUILD_IN_CLASS, lesson.PREBUILD_SPREAD = 1.5, 0.0  # after the turn is quiet, sooner than 3 s
    app = TaxiApp(PlaySettings(seed=0, saves=folder))
    results = []
    async with app.run_test(size=size) as pilot:
        frames = _Frames(app)
        screen = LessonScreen(load_pages(), materials=materials)
        await app.push_screen(screen)
        for page in range(1, turns + 1):
            deadline = time.perf_counter() + 20
            while not (screen._deck._builds.get(page) and screen._deck._builds[page].done()):
                if time.perf_counter() > deadline:
                    raise RuntimeError(f"page {page + 1} was not built beforehand")
                await pilot.pause(0.05)
            await _quiet(frames)
            # As in a class, the page built beforehand has settled (its lines drawn) by the turn.
            await pilot.pause(getattr(lesson_deck, "DRAW_STAGED_AFTER", 0.0) + 0.3)
            frames.frames.clear()
            db.set_lead(page, {"env": {"id": "Taxi-v4"}, "seed": 0})
            if profile is not None:
                profile.enable()
            wall, cpu = time.perf_counter(), time.process_time()
            screen.class_bar.poll()  # what the tab's poll does within a quarter of a second
            await _quiet(frames)
            if profile is not None:
                profile.disable()
            # A page whose agent plays draws frames for as long as it plays: no quiet to wait for.
            playing = screen.board is not None and screen.board.playing
            shown = [f for f in frames.frames if f[2] == page]
            first = shown[0] if shown else None
            last = frames.frames[-1] if frames.frames else None
            results.append({
                "page": page + 1, "kind": screen.pages[page].live, "frames": len(frames.frames),
                "to_frame_cpu_ms": None if first is None else 1000 * (first[1] - cpu),
                "to_frame_ms": None if first is None else 1000 * (first[0] - wall),
                "to_quiet_cpu_ms": None if last is None or playing else 1000 * (last[1] - cpu),
                "frame_cpu_ms": [round(1000 * (f[1] - cpu)) for f in frames.frames[:6]],
            })
    return results


def _materials():
    """The lesson's materials, computed once and kept in a temporary folder between runs of the probe."""
    from taxi_tui.engine.teaching.lesson import Materials, prepare
    from taxi_tui.engine.teaching.materials_cache import MaterialsCache

    materials = Materials()
    prepare(materials, cache=MaterialsCache(Path(tempfile.gettempdir()) / "taxi-tui-probe-materials"))
    return materials


def measure_turns(runs: int = 5, turns: int = TURNS, profile=None) -> list[dict]:
    """``runs`` apps, each turned ``turns`` pages as a follower; every turn's figures."""
    materials = _materials()
    results = []
    for _ in range(runs):
        with tempfile.TemporaryDirectory(prefix="taxi-tui-turn-") as folder:
            results += asyncio.run(_turns(Path(folder), turns, materials, profile=profile))
    return results


def _turn_line(r: dict) -> str:
    quiet = "its agent plays" if r["to_quiet_cpu_ms"] is None else f"until quiet {r['to_quiet_cpu_ms']:.0f} ms"
    return (f"page {r['page']} ({r['kind']}): to the frame {r['to_frame_cpu_ms']:.0f} ms of CPU "
            f"({r['to_frame_ms']:.0f} ms), {quiet}; the first frames at {r['frame_cpu_ms']} ms of CPU")


def format_turns(results: list[dict]) -> list[str]:
    lines = [_turn_line(r) for r in results]
    for key in ("to_frame_cpu_ms", "to_quiet_cpu_ms", "to_frame_ms"):
        values = [r[key] for r in results if r[key] is not None]
        if values:
            lines.append(f"{key}: median {statistics.median(values):.1f}, min {min(values):.1f}, "
                         f"max {max(values):.1f} ({len(values)} turns)")
    return lines


async def _idle(folder: Path, seconds: float, materials) -> tuple[float, bool]:
    """The CPU a follower's tab spends a second between turns (on the first page, the next one built
    and drawn), and whether the presenter's rings reach it (False: it polls)."""
    from taxi_tui.app import TaxiApp
    from taxi_tui.engine.teaching.lesson import load_pages
    from taxi_tui.screens.lesson import LessonScreen
    from taxi_tui.settings import PlaySettings

    _seat(folder)
    app = TaxiApp(PlaySettings(seed=0, saves=folder))
    async with app.run_test(size=(120, 40)) as pilot:
        screen = LessonScreen(load_pages(), materials=materials)
        await app.push_screen(screen)
        await pilot.pause(8)  # the next page built (PREBUILD_IN_CLASS and its spread) and drawn ahead
        cpu = time.process_time()
        await asyncio.sleep(seconds)
        return 1000 * (time.process_time() - cpu) / seconds, screen.class_bar._watch.watching


def measure_idle(seconds: float) -> str:
    """What :func:`_idle` measures, said in a line."""
    materials = _materials()
    with tempfile.TemporaryDirectory(prefix="taxi-tui-idle-") as folder:
        per_second, rung = asyncio.run(_idle(Path(folder), seconds, materials))
    how = "the presenter's rings reach it" if rung else "it polls ten times a second"
    return f"between turns: {per_second:.2f} ms of CPU a second over {seconds:g} s ({how})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--turns", type=int, default=TURNS)
    parser.add_argument("--profile", metavar="FILE", help="write a cProfile of the turns (not the start) to FILE")
    parser.add_argument("--idle", type=float, metavar="S",
                        help="instead, the CPU a follower's tab spends a second between turns, over S seconds")
    args = parser.parse_args()
    if args.idle:
        print(measure_idle(args.idle))
        return
    profile = None
    if args.profile:
        import cProfile

        profile = cProfile.Profile()
    print("\n".join(format_turns(measure_turns(args.runs, args.turns, profile))))
    if profile is not None:
        profile.dump_stats(args.profile)


if __name__ == "__main__":
    main()
