"""``taxi-tui bench --serve``: a classroom's load on ``taxi-tui serve``, measured on loopback.

A server is started on a free port (with a join code, as off loopback); for 1, 10 and 30 tabs at
once, websocket clients connect as the page does, wait for their grid, then press keys in rounds,
each at a random moment within half a second of the others (a class pressing together), and time
each key to the first frame of the answer. Memory per session is read from /proc (RSS, and PSS,
which shares the pages the processes have in common fairly). With ``flood``, then, while one tab
plays: a page rebinding its own name to the server, and a flood of malformed requests from three
clients, with a page's file and the tab's keys timed before and during. Everything is bounded: a round waits
at most ``KEY_TIMEOUT`` for an answer, a start at most ``START_TIMEOUT`` (see :mod:`taxi_tui.probes.tab_client`).
"""

from __future__ import annotations

import asyncio
import json
import os
import random
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time

from taxi_tui.probes.flood import fetch_seconds, fetches_meanwhile, flood
from taxi_tui.probes.procfs import memory_kb, served_apps
from taxi_tui.probes.tab_client import KEY_TIMEOUT, Client, free_port

SESSIONS = (1, 10, 30)
ROUNDS = 12
#: How keys are pressed: all tabs within half a second of each other (a class pressing together),
#: then within three seconds (a class at its own pace, still faster than people read): (spread in
#: seconds, share of the rounds).
PACES = {"together": (0.5, 1.0), "own_pace": (3.0, 0.5)}
#: Down and up, as xterm.js sends the arrow keys: the taxi moves and comes back, round after round.
KEYS = ("\x1b[B", "\x1b[A")
#: Malformed requests in the flood ``taxi-tui bench --serve`` sends while a tab plays.
FLOOD = 1000
#: A page's file, fetched to time what a class waits for meanwhile.
PAGE_FILE = "/static/css/xterm.css"


def _listening(port: int) -> bool:
    with socket.socket() as probe:
        return probe.connect_ex(("127.0.0.1", port)) == 0


def wait_listening(server: subprocess.Popen, port: int, errors) -> None:
    """Return once ``server`` listens on ``port``; RuntimeError with its last words if it ends or takes a minute."""
    deadline = time.monotonic() + 60
    while not _listening(port):
        if server.poll() is not None or time.monotonic() > deadline:
            errors.seek(0)
            raise RuntimeError(f"taxi-tui serve did not start: {errors.read().decode()[-300:]}")
        time.sleep(0.1)


def stop_server(server: subprocess.Popen) -> None:
    """SIGTERM, as Ctrl+C would; its whole group killed if it has not ended in 30 s."""
    server.send_signal(signal.SIGTERM)
    try:
        server.wait(30)
    except subprocess.TimeoutExpired:
        os.killpg(server.pid, signal.SIGKILL)
        server.wait(10)


def _figures(times: list[float]) -> dict[str, float | None]:
    """Median, p95 and max of ``times`` (seconds) in milliseconds."""
    if not times:
        return {"median_ms": None, "p95_ms": None, "max_ms": None}
    return {"median_ms": 1000 * statistics.median(times), "p95_ms": 1000 * percentile(times, 0.95),
            "max_ms": 1000 * max(times)}


def percentile(values: list[float], share: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(share * (len(ordered) - 1))))]


async def _measure(port: int, code: str, sessions: int, rounds: int, server_pid: int) -> dict:
    import aiohttp

    url = f"http://127.0.0.1:{port}/ws?width=120&height=40&code={code}"
    rng = random.Random(sessions)
    async with aiohttp.ClientSession() as http:
        start = time.monotonic()
        clients = [Client(await http.ws_connect(url, max_msg_size=0)) for _ in range(sessions)]
        starts = await asyncio.gather(*(c.drawn() for c in clients))
        all_drawn = time.monotonic() - start
        apps = served_apps(server_pid)
        latencies: dict[str, list[float]] = {name: [] for name in PACES}
        missed = 0
        for name, (spread, share) in PACES.items():
            for n in range(max(1, int(rounds * share))):
                got = await asyncio.gather(*(c.key_to_frame(KEYS[n % 2], rng.uniform(0, spread)) for c in clients))
                latencies[name] += [g for g in got if g is not None]
                missed += sum(g is None for g in got)
        memory = [memory_kb(pid) for pid in apps]
        server_rss, _ = memory_kb(server_pid)
        for client in clients:
            await client.ws.close()
        closed = time.monotonic()
        while served_apps(server_pid) and time.monotonic() - closed < 30:
            await asyncio.sleep(0.1)
        left = len(served_apps(server_pid))
    drawn = [s for s in starts if s is not None]
    return {
        "sessions": sessions, "app_processes": len(apps), "never_drawn": sessions - len(drawn),
        "start_median_s": statistics.median(drawn) if drawn else None, "all_drawn_s": all_drawn,
        "keys": sum(map(len, latencies.values())), "keys_unanswered": missed,
        **{f"{name}_{key}": value for name, times in latencies.items() for key, value in _figures(times).items()},
        "rss_per_session_mb": statistics.mean(m[0] for m in memory) / 1024 if memory else None,
        "pss_per_session_mb": statistics.mean(m[1] for m in memory) / 1024 if memory else None,
        "server_rss_mb": server_rss / 1024, "processes_left_after_close": left,
        "seconds_to_end_sessions": time.monotonic() - closed,
    }


async def _rebound_ws(port: int, code: str, host: str) -> int:
    import aiohttp

    async with aiohttp.ClientSession() as http:
        try:
            ws = await http.ws_connect(f"http://127.0.0.1:{port}/ws?code={code}",
                                       headers={"Host": host, "Origin": f"http://{host}"})
        except aiohttp.WSServerHandshakeError as refused:
            return refused.status
        await ws.close()
        return 101


async def _keys_until(client: Client, done: asyncio.Event) -> tuple[list[float], int]:
    taken, missed, n = [], 0, 0
    while not done.is_set():
        got = await client.key_to_frame(KEYS[n % 2], 0.1)
        n += 1
        if got is None:
            missed += 1
        else:
            taken.append(got)
    return taken, missed


async def _guard(port: int, code: str, size: int) -> dict:
    """A rebinding attempt, then a flood of ``size`` malformed requests while one tab plays."""
    import aiohttp

    rebound = f"attacker.example:{port}"
    page = f"{PAGE_FILE}?code={code}"
    async with aiohttp.ClientSession() as http:
        _, rebound_page = await fetch_seconds(port, f"/?code={code}", host=rebound)
        rebound_ws = await _rebound_ws(port, code, rebound)
        tab = Client(await http.ws_connect(f"http://127.0.0.1:{port}/ws?width=120&height=40&code={code}",
                                           max_msg_size=0))
        await tab.drawn()
        quiet = [(await fetch_seconds(port, page))[0] for _ in range(20)]
        keys_quiet = [t for t in [await tab.key_to_frame(KEYS[n % 2], 0.1) for n in range(10)] if t is not None]
        done = asyncio.Event()
        during = asyncio.ensure_future(fetches_meanwhile(port, page, done))
        playing = asyncio.ensure_future(_keys_until(tab, done))
        seconds = await flood(port, size)
        done.set()
        fetched, (keys_during, missed) = await during, await playing
        await tab.ws.close()
    return {"rebound_page_status": rebound_page, "rebound_ws_status": rebound_ws, "flood": size,
            "flood_s": seconds, **{f"file_quiet_{k}": v for k, v in _figures(quiet).items()},
            **{f"file_during_{k}": v for k, v in _figures(fetched).items()},
            **{f"keys_quiet_{k}": v for k, v in _figures(keys_quiet).items()},
            **{f"keys_during_{k}": v for k, v in _figures(keys_during).items()}, "keys_during_unanswered": missed}


def measure_serve(sessions: tuple[int, ...] = SESSIONS, rounds: int = ROUNDS, flood_size: int = 0) -> dict:
    """Start ``taxi-tui serve`` and measure each number of ``sessions`` in turn (see the module);
    with ``flood_size``, then a rebinding attempt and a flood of that many malformed requests."""
    from taxi_tui.classroom.codes import new_code

    port, code = free_port(), new_code()
    with tempfile.TemporaryDirectory(prefix="taxi-tui-bench-serve-") as saves, \
            tempfile.TemporaryFile() as errors:  # a file, not a pipe: nobody reads it while the bench runs
        server = subprocess.Popen(
            [sys.executable, "-m", "taxi_tui", "serve", "--port", str(port), "--code", code, "--saves", saves,
             "--max-sessions", str(max(sessions)), "play", "--seed", "0"],
            stdout=subprocess.DEVNULL, stderr=errors, start_new_session=True,
        )
        try:
            wait_listening(server, port, errors)
            runs = [asyncio.run(_measure(port, code, n, rounds, server.pid)) for n in sessions]
            guard = asyncio.run(_guard(port, code, flood_size)) if flood_size else None
        finally:
            stop_server(server)
    return {"cores": os.cpu_count(), "rounds": rounds, "runs": runs, **({"guard": guard} if guard else {})}


def mb(value: float | None) -> str:
    return "-" if value is None else f"{value:.0f} MB"


def format_serve(data: dict) -> list[str]:
    rounds = data["rounds"]
    lines = [f"{data['cores']} cores; each tab pressed {rounds} keys with all tabs within 0.5 s of each other "
             f"(together), then {rounds // 2} within 3 s (own pace); key to frame, median / p95 / max in ms"]
    lines.append(f"{'tabs':>5}{'drawn (median / all)':>23}{'together':>18}{'own pace':>18}{'RSS/tab':>9}{'PSS/tab':>9}"
                 f"{'left':>6}")
    for run in data["runs"]:
        def ms(pace: str) -> str:
            figures = [run[f"{pace}_{key}"] for key in ("median_ms", "p95_ms", "max_ms")]
            return "-" if None in figures else " / ".join(f"{f:.0f}" for f in figures)

        drawn = f"{run['start_median_s']:.1f} / {run['all_drawn_s']:.1f} s" if run["start_median_s"] else "never"
        lines.append(f"{run['sessions']:>5}{drawn:>23}{ms('together'):>18}{ms('own_pace'):>18}"
                     f"{mb(run['rss_per_session_mb']):>9}{mb(run['pss_per_session_mb']):>9}"
                     f"{run['processes_left_after_close']:>6}")
        if run["keys_unanswered"] or run["never_drawn"]:
            lines.append(f"      {run['keys_unanswered']} keys unanswered in {KEY_TIMEOUT:g} s, "
                         f"{run['never_drawn']} tabs never drawn")
    if "guard" in data:
        lines += format_guard(data["guard"])
    return lines


def format_guard(guard: dict) -> list[str]:
    def ms(prefix: str) -> str:
        figures = [guard[f"{prefix}_{key}"] for key in ("median_ms", "max_ms")]
        return "-" if None in figures else " / ".join(f"{f:.0f}" for f in figures) + " ms"

    rebinding = (f"a page rebinding its name to the server: GET / {guard['rebound_page_status']}, "
                 f"websocket {guard['rebound_ws_status']}")
    flooded = (f"{guard['flood']:,} malformed requests from 3 clients took {guard['flood_s']:.1f} s, while a tab "
               f"played; median / max before -> during: a page's file {ms('file_quiet')} -> {ms('file_during')}, "
               f"the tab's keys {ms('keys_quiet')} -> {ms('keys_during')} "
               f"({guard['keys_during_unanswered']} unanswered)")
    return [rebinding, flooded]


if __name__ == "__main__":
    result = measure_serve(flood_size=FLOOD)
    print(json.dumps(result, indent=2))
    print("\n".join(format_serve(result)))
