"""The classroom's fork server: a tab's app is forked from it (not a new Python importing it all
again) and shows its own command line and environment in /proc; an app of it that ends with an
error has its tab told why as before; once it has gone, its apps still end when stopped and new
tabs start processes of their own."""

from __future__ import annotations

import asyncio
import contextlib
import os
import signal
import sys
from pathlib import Path

import aiohttp
from served import Tab, alive, wait_until
from textual_serve.download_manager import DownloadManager

from taxi_tui.classroom.forked import LOST, ForkedProcess, Zygote
from taxi_tui.classroom.sessions import Session, stop_session
from taxi_tui.probes.procfs import is_zygote


def parent(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])


async def test_a_tab_is_forked_from_the_zygote_and_shows_its_own_command_line(classroom):
    room = classroom()
    async with aiohttp.ClientSession() as http:
        tab = Tab(await http.ws_connect(room.ws_url()))
        await tab.wait_for("Timesteps", seconds=60)
        (app,) = room.app_processes()
        zygote = parent(app)
        assert is_zygote(zygote) and parent(zygote) == room.process.pid and not is_zygote(app)
        assert Path(f"/proc/{app}/cmdline").read_bytes().split(b"\0")[:5] == \
            [os.fsencode(sys.executable), b"-m", b"taxi_tui", b"play", b"--saves"]
        await tab.ws.close()
    room.stop()
    wait_until(lambda: not alive(zygote), 15, "the zygote to end with the server")


def session(command: str, argv: list[str], zygote: Zygote) -> Session:
    async def nothing(*_) -> None:
        pass

    return Session(command, argv=argv, zygote=zygote, environment={}, write_bytes=nothing, write_str=nothing,
                   close=nothing, download_manager=DownloadManager())


async def test_an_app_that_ends_with_an_error_says_why_and_without_the_zygote_tabs_start_their_own(tmp_path):
    zygote = await Zygote.start("play", Session.shared_environment())
    play = [sys.executable, "-m", "taxi_tui", "play", "--saves", str(tmp_path)]
    # "exec ...": what a tab would start were the zygote not asked (its words are not argparse's).
    plain = "exec sh -c 'echo started on its own >&2; exit 3'"
    burst: list = []
    failing = orphan = later = session(plain, play, zygote)  # each replaced by the one it stands for
    try:
        # Asked before it is ready, more at once than its socket holds (a sixth of it each): each
        # waits its turn.
        heavy = {**Session.shared_environment(), "TAXI_TUI_TEST_BULK": "x" * 40_000}
        asked = [zygote.spawn([*play, "--episodes-of-nothing"], heavy) for _ in range(16)]
        burst = await asyncio.wait_for(asyncio.gather(*asked), 60)
        assert all(isinstance(app, ForkedProcess) for app in burst)
        assert [await asyncio.wait_for(app.wait(), 30) for app in burst] == [2] * 16
        failing = session(plain, [*play, "--episodes-of-nothing"], zygote)
        await failing.start(80, 24)
        await asyncio.wait_for(failing.ended.wait(), 30)
        assert isinstance(failing._process, ForkedProcess)
        assert "unrecognized arguments: --episodes-of-nothing" in await failing.why_ended(10)
        assert failing._process.returncode == 2
        await stop_session(failing)

        orphan = session(plain, play, zygote)
        await orphan.start(80, 24)
        os.kill(zygote.process.pid, signal.SIGKILL)
        await asyncio.wait_for(zygote.process.wait(), 10)
        later = session(plain, play, zygote)
        await later.start(80, 24)
        await asyncio.wait_for(later.ended.wait(), 10)
        assert not isinstance(later._process, ForkedProcess)
        assert await later.why_ended(10) == "started on its own"
        await stop_session(orphan, seconds=1)  # it cannot quit before it is drawn: killed
        assert orphan._process.returncode == LOST and not alive(orphan._process.pid)
    finally:
        # An app whose server has gone waits for ever (Textual's web driver does not quit at the end
        # of its input): a test that fails half-way must not leave one.
        for started in (*burst, *(s._process for s in (failing, orphan, later) if s._process)):
            if started.returncode is None:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(started.pid, signal.SIGKILL)
        await zygote.close()


def test_a_lessons_zygote_computes_the_optimum_its_tabs_all_need_once():
    # Each tab of a class computed the same exact optimum for the pages that show it.
    from taxi_tui.classroom.zygote import preload
    from taxi_tui.engine.rl.envs import EnvConfig
    from taxi_tui.engine.teaching.lesson import optimum_table

    optimum_table.cache_clear()
    preload("lesson")
    hits = optimum_table.cache_info().hits
    optimum_table(EnvConfig())
    assert optimum_table.cache_info().hits == hits + 1
