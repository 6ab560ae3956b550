"""``taxi-tui bench --serve``'s presenter figures: how long a page the presenter turns takes to reach
every student's tab on ``taxi-tui serve lesson``.

A server is started with a join code and a teacher code; a presenter's tab connects as the page
does, and the students' once its lesson has kept its materials for the class (as a teacher opens
the lesson before the class comes in); they wait for their first page and take the name offered. Then
each student drives the taxi of the first page at the class's own pace (an arrow key every few
seconds, the tabs' keys spread over :data:`~taxi_tui.cli.bench_serve.PACES`'s own pace), each key
timed to its tab's next frame; then the presenter turns ``PAGES`` pages, :data:`TURN_GAP` apart, and each
student's tab is timed from the key to the first frame that shows the new page's title (``Page N of``).
"""

from __future__ import annotations

import asyncio
import random
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from taxi_tui.classroom.codes import new_code
from taxi_tui.cli.bench_serve import (
    KEYS,
    PACES,
    ROUNDS,
    percentile,
    stop_server,
    wait_listening,
)
from taxi_tui.probes.procfs import cpu_seconds, served_apps
from taxi_tui.probes.tab_client import START_TIMEOUT, Client, free_port

STUDENTS = (10, 30)
#: Pages the presenter turns in a run: 1 to 6, the random agent's page (4, whose agent plays on
#: every tab) and the page after it among them (reached last by seconds, at first).
PAGES = 5
#: Seconds the presenter stays on a page before the next (a presenter talks a while on each; the
#: tabs build the next page meanwhile, as they do in a class).
TURN_GAP = 8.0
#: What xterm.js sends for PageDown.
PAGE_DOWN = "\x1b[6~"
#: Seconds a page has to reach a tab before it counts as never reached.
REACH_TIMEOUT = 30.0
#: Seconds a whole class may take (its tabs drawn, their keys, the pages turned): a class whose
#: tabs the server closed once left the bench waiting for ever, with no figures.
RUN_TIMEOUT = 600.0


async def _until(client: Client, text: bytes, seconds: float) -> float | None:
    """Seconds until ``text`` is in what ``client`` has been sent, or None if not within ``seconds``."""
    start = time.monotonic()
    while text not in client.seen:
        left = seconds - (time.monotonic() - start)
        if left <= 0 or not await client.frame(left):
            return None
    return time.monotonic() - start


async def _kept(presenter: Client, saves: Path, seconds: float) -> float | None:
    """Seconds until the presenter's tab has kept the lesson's materials in ``saves`` (None: not in
    time), its frames read meanwhile (a tab that reads nothing misses the server's pings and is closed)."""
    start = time.monotonic()
    while not any(saves.glob("lesson-materials-*/hyper.json")):
        if time.monotonic() - start > seconds:
            return None
        await presenter.frame(0.2)
    return time.monotonic() - start


async def _all_until(tabs: list, text: bytes, seconds: float) -> list[float | None]:
    """Each tab's seconds until ``text`` (None: not within ``seconds``); every tab read until the
    last is there, so none misses the server's pings while it waits for the others. A tab may be
    given as a coroutine that connects it: it is read from the moment it is connected."""
    there = [0]
    joined: list[Client | None] = [None] * len(tabs)

    async def one(n: int) -> float | None:
        start = time.monotonic()
        tab = tabs[n] if isinstance(tabs[n], Client) else await tabs[n]
        joined[n] = tab
        took = await _until(tab, text, seconds)
        there[0] += 1
        # A closed tab returns from frame() at once, without yielding: read it no more, or it
        # would starve every other tab (and the server's pings) until ``seconds``.
        while there[0] < len(tabs) and not tab.closed and time.monotonic() - start < seconds:
            await tab.frame(0.2)
        return took

    times = list(await asyncio.gather(*(one(n) for n in range(len(tabs)))))
    tabs[:] = joined
    return times


async def _read_for(client: Client, seconds: float) -> None:
    """Read ``client``'s frames for ``seconds`` (a tab that reads nothing misses the server's pings)."""
    end = time.monotonic() + seconds
    while (left := end - time.monotonic()) > 0 and not client.closed:
        await client.frame(min(left, 0.5))


async def _read_on(client: Client) -> None:
    """Read ``client``'s frames until cancelled: a tab that reads nothing misses the server's pings
    and is closed (its frames are not timed; only its keys are sent meanwhile)."""
    while not client.closed:
        await client.frame(1.0)
        client.seen.clear()


async def _measure(port: int, code: str, teacher_code: str, students: int, saves: Path, server: int,
                   turn_gap: float) -> dict:
    import aiohttp

    url = f"http://127.0.0.1:{port}/ws?width=120&height=40&code={code}"
    async with aiohttp.ClientSession() as http:
        start = time.monotonic()
        presenter = Client(await http.ws_connect(f"{url}&teacher={teacher_code}", max_msg_size=0))
        await _until(presenter, b"Presenter", START_TIMEOUT)
        presenter_drawn = time.monotonic() - start
        kept = await _kept(presenter, saves, START_TIMEOUT)
        reading = asyncio.ensure_future(_read_on(presenter))
        start, others = time.monotonic(), set(served_apps(server))
        async def connect() -> Client:
            return Client(await http.ws_connect(url, max_msg_size=0))

        tabs: list = [connect() for _ in range(students)]  # connected at once, each read once it is
        drawn = await _all_until(tabs, b"Your name for the class", START_TIMEOUT)
        all_drawn = time.monotonic() - start
        # What the students' apps took of the cores until the last was drawn (whatever else ran).
        spent = [cpu_seconds(pid) for pid in set(served_apps(server)) - others]
        for tab in tabs:
            await tab.send_key("\r")  # the name offered
        # Until the toast naming each student has gone (3 s): its frame is no answer to a key.
        await asyncio.gather(*(tab.quiet(3.5) for tab in tabs))
        spread, share = PACES["own_pace"]
        rng, keyed, unanswered = random.Random(students), [], 0
        for n in range(max(1, int(ROUNDS * share))):
            got = await asyncio.gather(*(tab.key_to_frame(KEYS[n % 2], rng.uniform(0, spread)) for tab in tabs))
            keyed += [g for g in got if g is not None]
            unanswered += sum(g is None for g in got)
        by_page: dict[int, list[float]] = {}
        missed = 0
        for page in range(2, 2 + PAGES):
            for tab in tabs:
                tab.seen.clear()
            await presenter.send_key(PAGE_DOWN)
            times = await _all_until(tabs, f"Page {page} of".encode(), REACH_TIMEOUT)
            by_page[page] = [t for t in times if t is not None]
            missed += sum(t is None for t in times)
            await asyncio.gather(*(_read_for(tab, turn_gap) for tab in tabs))
        reached = [t for got in by_page.values() for t in got]
        reading.cancel()
        await asyncio.gather(reading, return_exceptions=True)
        for tab in (presenter, *tabs):
            await tab.ws.close()
    ready = [d for d in drawn if d is not None]
    return {"students": students, "tabs_closed": sum(tab.closed for tab in tabs), "presenter_drawn_s": presenter_drawn, "materials_kept_s": kept,
            "never_drawn": students - len(ready), "all_drawn_s": all_drawn,
            "cpu_per_tab_s": statistics.mean(spent) if spent else None,
            "pages": PAGES, "turn_gap_s": turn_gap, "reached": len(reached), "never_reached": missed,
            "reach_median_ms": 1000 * statistics.median(reached) if reached else None,
            "reach_max_ms": 1000 * max(reached) if reached else None,
            "reach_by_page_ms": {page: (1000 * statistics.median(t), 1000 * max(t)) for page, t in by_page.items() if t},
            "keys": len(keyed), "keys_unanswered": unanswered,
            "own_pace_median_ms": 1000 * statistics.median(keyed) if keyed else None,
            "own_pace_p95_ms": 1000 * percentile(keyed, 0.95) if keyed else None}


def measure_presenter(students: tuple[int, ...] = STUDENTS, turn_gap: float = TURN_GAP) -> dict:
    """Start ``taxi-tui serve lesson`` and time the presenter's pages reaching each number of students,
    ``turn_gap`` seconds on each page, each class on a server and in a saves folder of its own: a
    presenter opening the lesson lands on the class's page, and the second class began where the
    first had ended (page 4, whose agent plays on every tab), so its tabs were never quiet and it
    never ended."""
    return {"runs": [_one_class(n, turn_gap) for n in students]}


def _one_class(students: int, turn_gap: float) -> dict:
    port, code, teacher = free_port(), new_code(), new_code()
    with tempfile.TemporaryDirectory(prefix="taxi-tui-bench-class-") as saves, tempfile.TemporaryFile() as errors:
        server = subprocess.Popen(
            [sys.executable, "-m", "taxi_tui", "serve", "--port", str(port), "--code", code, "--teacher-code",
             teacher, "--saves", saves, "--max-sessions", str(students + 1), "lesson"],
            stdout=subprocess.DEVNULL, stderr=errors, start_new_session=True,
        )
        try:
            wait_listening(server, port, errors)
            try:
                return asyncio.run(asyncio.wait_for(
                    _measure(port, code, teacher, students, Path(saves), server.pid, turn_gap), RUN_TIMEOUT))
            except TimeoutError:
                return {"students": students, "timed_out_s": RUN_TIMEOUT}
        finally:
            stop_server(server)


def format_presenter(data: dict) -> list[str]:
    gaps = {run["turn_gap_s"] for run in data["runs"] if "turn_gap_s" in run}
    pace = f", {'/'.join(f'{g:g}' for g in sorted(gaps))} s on each" if gaps else ""
    lines = [f"the presenter turns {PAGES} pages of the lesson{pace}; from the key to each student's tab showing it"]
    for run in data["runs"]:
        if "timed_out_s" in run:
            lines.append(f"{run['students']:>5} students: no figures, the class had not ended after "
                         f"{run['timed_out_s']:g} s")
            continue
        figures = (f"median {run['reach_median_ms']:.0f} ms, max {run['reach_max_ms']:.0f} ms"
                   if run["reach_median_ms"] is not None else "never")
        kept = "never" if run["materials_kept_s"] is None else f"{run['materials_kept_s']:.0f} s later"
        lines.append(f"{run['students']:>5} students: presenter drawn in {run['presenter_drawn_s']:.1f} s, its "
                     f"materials kept {kept}; the students all drawn in {run['all_drawn_s']:.1f} s"
                     + (f" ({run['cpu_per_tab_s']:.2f} s of CPU per tab by then)" if run.get("cpu_per_tab_s") else "")
                     + f"; a page reached them in {figures}"
                     + (f"; {run['never_reached']} never within {REACH_TIMEOUT:g} s" if run["never_reached"] else "")
                     + (f"; {run['tabs_closed']} tabs closed by the server" if run["tabs_closed"] else ""))
        if run.get("reach_by_page_ms"):
            lines.append(f"{'':>5} page by page, median (max): " + ", ".join(
                f"{page} {median:.0f} ({top:.0f}) ms" for page, (median, top) in run["reach_by_page_ms"].items()))
        if run.get("own_pace_p95_ms") is not None:
            lines.append(f"{'':>5} their keys at the class's own pace, on the first page: key to frame median "
                         f"{run['own_pace_median_ms']:.0f} ms, p95 {run['own_pace_p95_ms']:.0f} ms "
                         f"({run['keys']} keys" + (f", {run['keys_unanswered']} unanswered)" if run["keys_unanswered"]
                                                   else ")"))
    return lines
