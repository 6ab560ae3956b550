"""``taxi-tui serve`` as a classroom uses it, through real HTTP and websockets on loopback: the join
code (403, and no app process, without it), the offline page, a process per tab that ends with the
tab, saves in the server's folder, the bound on sessions, and a clean stop."""

from __future__ import annotations

import asyncio
import os
import re
import signal
import time
from pathlib import Path

import aiohttp
import pytest
from served import CODE, Tab, alive, children_of, counter, wait_until

from taxi_tui.engine.files.replay import load_replay

#: ``play`` from state 328: the taxi is not on the passenger, so ``p`` is an illegal pickup (an
#: unseeded start is on the passenger in 12 of 300 start states, where ``p`` picks it up).
OFF_THE_PASSENGER = ("play", "--state", "328")

#: Addresses of the page a browser would ask for.
PAGES = ["/", "/static/js/textual.js", "/static/css/xterm.css", "/static/fonts/RobotoMono-Regular.ttf",
         "/download/anything"]


async def test_without_the_code_everything_is_refused_and_no_app_starts(classroom):
    room = classroom()
    async with aiohttp.ClientSession() as http:
        for wrong in ("", "?code=wrong", "?code=" + CODE[:-1]):
            for page in PAGES:
                async with http.get(room.base + page + wrong) as response:
                    assert response.status == 403, (page, wrong)
                    assert "join code" in await response.text()
            for code in ("", "nope"):
                with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
                    await http.ws_connect(room.ws_url(code=code) if code else room.ws_url().split("&code=")[0])
                assert refused.value.status == 403
    time.sleep(0.5)
    assert room.app_processes() == []


async def test_the_page_takes_every_file_from_the_server_itself(classroom):
    room = classroom()
    # unsafe: keep cookies of an IP address, as a browser does
    async with aiohttp.ClientSession(cookie_jar=aiohttp.CookieJar(unsafe=True)) as http:
        async with http.get(f"{room.base}/?code={CODE}") as response:
            assert response.status == 200
            page = await response.text()
        # Anything with a scheme or a protocol-relative address would leave the classroom.
        outside = re.findall(r"(?:https?:)?//[\w.-]+\.[a-z]{2,}[^\s\"')]*", page)
        assert outside == [], outside
        assert "googleapis" not in page and "gstatic" not in page
        local = re.findall(r"""(?:src|href)=["'](/[^"']+)["']|url\(["']?(/[^)"']+)""", page)
        files = sorted({a or b for a, b in local})
        assert any(f.endswith(".ttf") for f in files) and any(f.endswith(".js") for f in files), files
        for path in files:  # the cookie the page set carries the code
            async with http.get(room.base + path) as response:
                assert response.status == 200, path
        for folder in ("/static/", "/static/js/", "/static/fonts/"):  # files, not listings
            async with http.get(room.base + folder) as response:
                assert response.status == 404, folder
    assert room.app_processes() == []


async def test_each_tab_is_its_own_app_and_closing_it_ends_that_process(classroom):
    room = classroom(command=OFF_THE_PASSENGER)
    async with aiohttp.ClientSession() as http:
        first = Tab(await http.ws_connect(room.ws_url()))
        second = Tab(await http.ws_connect(room.ws_url()))
        for tab in (first, second):
            await tab.wait_for("Timesteps")
        apps = room.app_processes()
        assert len(apps) == 2
        await first.press("p")  # an illegal pickup: -10, a penalty
        await first.pump(10, lambda: counter(first, "Penalties") == "1")
        assert counter(first, "Penalties") == "1" and counter(first, "Reward (last)") == "-10"
        await second.pump(1)
        assert counter(second, "Penalties") == "0" and counter(second, "Timesteps") == "0"
        await first.press("\x1b[B")  # the down arrow, as xterm.js sends it
        await first.pump(10, lambda: counter(first, "Timesteps") == "2")
        assert counter(first, "Timesteps") == "2"

        await first.ws.close()
        wait_until(lambda: len(room.app_processes()) == 1, 15, "the closed tab's app to end")
        gone = [pid for pid in apps if not alive(pid)]
        assert len(gone) == 1
        await second.press("p")
        await second.pump(10, lambda: counter(second, "Penalties") == "1")
        assert counter(second, "Penalties") == "1"  # the other tab went on
        await second.ws.close()
    wait_until(lambda: room.app_processes() == [], 15, "the last app to end")


async def test_saves_from_browsers_go_to_the_servers_saves_folder_under_unique_names(classroom):
    room = classroom(command=("play", "--seed", "0"))  # both tabs drive the same episode
    async with aiohttp.ClientSession() as http:
        tabs = [Tab(await http.ws_connect(room.ws_url())) for _ in range(2)]
        for tab in tabs:
            await tab.wait_for("Timesteps")
            # Each key once the one before has counted: under load a key with the next behind it
            # waits past the storm filter's half second and is dropped (the replay had two steps).
            for steps, key in enumerate(("\x1b[B", "\x1b[A", "p"), start=1):
                await tab.press(key)
                await tab.pump(10, lambda steps=steps, tab=tab: counter(tab, "Timesteps") == str(steps))
        for tab in tabs:  # ctrl+s in both, within the same second: one name each
            await tab.ws.send_str('["stdin", "\\u0013"]')
        await tabs[0].pump(10, lambda: len(list(room.saves.glob("replay-*.json"))) == 2)
        for tab in tabs:
            await tab.ws.close()
    saved = sorted(room.saves.glob("replay-*.json"))
    assert len(saved) == 2
    for path in saved:
        replay = load_replay(path, saves=room.saves)
        assert len(replay.steps) == 3 and replay.steps[-1].reward == -10 and replay.seed == 0
    assert list(room.cwd.iterdir()) == []  # nothing written where the server was started
    assert [p.name for p in room.saves.iterdir() if not p.name.startswith("replay-")] == []  # no temporary files


async def test_sessions_beyond_the_bound_are_refused_and_the_others_go_on(classroom):
    room = classroom("--max-sessions", "1", command=OFF_THE_PASSENGER)
    async with aiohttp.ClientSession() as http:
        tab = Tab(await http.ws_connect(room.ws_url()))
        await tab.wait_for("Timesteps")
        with pytest.raises(aiohttp.WSServerHandshakeError) as refused:
            await http.ws_connect(room.ws_url())
        assert refused.value.status == 503
        await tab.press("p")
        await tab.pump(10, lambda: counter(tab, "Penalties") == "1")
        assert counter(tab, "Penalties") == "1"
        assert len(room.app_processes()) == 1
        await tab.ws.close()


async def test_odd_messages_end_only_their_own_session(classroom):
    room = classroom(command=OFF_THE_PASSENGER)
    async with aiohttp.ClientSession() as http:
        good = Tab(await http.ws_connect(room.ws_url()))
        await good.wait_for("Timesteps")
        (app,) = room.app_processes()
        junks = ("not json", '["stdin"]', '{"a": 1}', '["resize", {"width": "x"}]', "[1, 2, 3]",
                 '["resize", {"width": 100000, "height": 100000}]')
        bads = [Tab(await http.ws_connect(room.ws_url())) for _ in junks]
        for bad, junk in zip(bads, junks):
            await bad.ws.send_str(junk)
        await asyncio.gather(*(bad.pump(3) for bad in bads))  # side by side: three seconds, not eighteen
        for bad in bads:
            await bad.ws.close()
        await good.pump(1)
        wait_until(lambda: room.app_processes() == [app], 30, "the odd sessions' apps to end")
        await good.press("p")
        await good.pump(20, lambda: counter(good, "Penalties") == "1")
        assert counter(good, "Penalties") == "1", good.text
        await good.ws.close()
    wait_until(lambda: room.app_processes() == [], 20, "every app to end")


def test_a_page_of_another_site_cannot_open_a_session(classroom):
    """A websocket from another site's page (which a browser would send with the cookie) is
    refused; the server's own page is not."""
    room = classroom()

    async def connect(origin: str):
        async with aiohttp.ClientSession() as http:
            try:
                ws = await http.ws_connect(room.ws_url(), headers={"Origin": origin})
            except aiohttp.WSServerHandshakeError as refused:
                return refused.status
            await ws.close()
            return 101

    assert asyncio.run(connect("http://evil.example")) == 403
    assert asyncio.run(connect(f"http://127.0.0.1:{room.port}.evil.example")) == 403
    assert asyncio.run(connect(room.base)) == 101
    wait_until(lambda: room.app_processes() == [], 20, "the app to end")


async def test_stopping_the_server_stops_every_session(classroom):
    room = classroom()
    async with aiohttp.ClientSession() as http:
        tabs = [Tab(await http.ws_connect(room.ws_url())) for _ in range(2)]
        for tab in tabs:
            await tab.wait_for("Timesteps")
        apps = room.app_processes()
        assert len(apps) == 2
        room.process.send_signal(signal.SIGTERM)
        start = time.monotonic()
        for tab in tabs:
            await tab.pump(20, lambda: tab.closed)
        room.process.wait(30)
        stopped = time.monotonic() - start
    assert time.monotonic() - start < 25
    # Ten seconds more, once: each tab the stopping server closed waited for an answer it could not read.
    assert stopped < 6, f"the server took {stopped:.1f} s to stop"
    wait_until(lambda: not any(map(alive, apps)), 15, "the apps to end with the server")
    assert "Traceback" not in room.process.stderr.read()


def test_the_banner_says_where_and_with_which_code(classroom):
    room = classroom()
    assert room.banner[0] == f"taxi-tui classroom: open http://127.0.0.1:{room.port}/?code={CODE}"
    assert CODE in room.banner[1] and "this machine only" in room.banner[2]


async def test_closing_a_lesson_tab_ends_the_processes_its_app_started(classroom):
    """The lesson plays the tutorial's comparison in a process of its own: it ends with the tab too."""
    room = classroom(command=("lesson",))
    async with aiohttp.ClientSession() as http:
        tab = Tab(await http.ws_connect(room.ws_url()))
        await tab.wait_for("Page 1 of 11", seconds=60)
        (app,) = room.app_processes()
        wait_until(lambda: children_of(app), 30, "the lesson's own process to start")
        family = [app, *children_of(app)]
        await tab.ws.close()
    wait_until(lambda: not any(map(alive, family)), 20, "the app and what it started to end")


async def test_a_tab_whose_app_dies_is_told_why_and_its_slot_is_free_and_a_tab_has_its_share_of_the_saves(
        classroom):
    """The code from the environment (not in ps, nor passed to the apps); one tab's saves bounded
    and the tab told so; its app killed: the tab hears why and the only slot is free at once."""
    room = classroom("--max-sessions", "1", "--session-files", "1", command=OFF_THE_PASSENGER, code=None,
                     env={"TAXI_TUI_CODE": CODE})
    assert CODE in room.banner[0]
    async with aiohttp.ClientSession() as http:
        tab = Tab(await http.ws_connect(room.ws_url(code=CODE)))
        await tab.wait_for("Timesteps", seconds=60)
        (app,) = room.app_processes()
        variables = Path(f"/proc/{app}/environ").read_text().split("\0")  # /proc: no disk to wait for
        environment = dict(line.split("=", 1) for line in variables if "=" in line)
        assert "TAXI_TUI_CODE" not in environment and environment["TAXI_TUI_SAVES_QUOTA"] == "1 20000000"
        await tab.press("p", settle=0.3)
        await tab.pump(10, lambda: counter(tab, "Penalties") == "1")
        # ctrl+s, one at a time (a key with another behind it may be dropped as stale under load):
        # the first is saved, the second is beyond the share.
        await tab.ws.send_str('["stdin", "\\u0013"]')
        await tab.wait_for("Saved", seconds=30)
        # Again until it is refused (under load a key can be lost to the storm filter: any number of
        # tries beyond the share must all be refused). One word: the toast quotes the file's path,
        # whose length (the test's temp folder) moves where its lines wrap.
        for _ in range(10):
            await tab.ws.send_str('["stdin", "\\u0013"]')
            if await tab.pump(3, lambda: "share" in tab.text):
                break
        await tab.wait_for("share", seconds=5)
        assert len(list(room.saves.glob("replay-*.json"))) == 1
        os.kill(app, signal.SIGKILL)
        while (message := await tab.ws.receive(timeout=20)).type != aiohttp.WSMsgType.CLOSE:
            pass
        assert tab.ws.close_code == 1011 and "SIGKILL" in message.extra
        again = Tab(await http.ws_connect(room.ws_url(code=CODE)))  # the one slot, free at once
        await again.wait_for("Timesteps", seconds=60)
        await again.ws.close()
    wait_until(lambda: room.app_processes() == [], 15, "the app to end")
    room.stop()
    log = room.process.stderr.read()
    assert "SIGKILL" in log and "code=<hidden>" in log and CODE not in log and "Traceback" not in log
