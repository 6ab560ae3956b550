"""What the classroom answers to what is not a student's browser on its page: a page rebinding its
own name to the loopback server, a plain GET of the websocket, the static folders, malformed
requests by the hundred; each refused in one short line of the log, and no session started."""

from __future__ import annotations

import asyncio
import re
import socket
import time

import aiohttp

from taxi_tui.classroom.log import PER_SECOND

#: Requests aiohttp cannot parse (a bad path, header, version, length), as a flood sends them.
MALFORMED = (b"GET /\x01 HTTP/1.1\r\nHost: x\r\n\r\n", b"GET / HTTP/1.1\r\nHo st: x\r\n\r\n",
             b"GET / HTTP/9.9\r\n\r\n", b"GET / HTTP/1.1\r\nContent-Length: x\r\n\r\n")
FLOOD = 200
#: Folders of textual-serve's static files, spelt as a client trying to list them would.
FOLDERS = ("/static/.", "/static/%2e", "/static/js/.", "/static/js/%2e", "/static/%2e/", "/static//",
           "/static/%2e%2e/", "/static/js/..", "/static/fonts/./")
#: Names a page may rebind to 127.0.0.1 (its own, or one made to look like this machine's).
REBOUND = ("attacker.example", "127.0.0.1.nip.io", "localhost.attacker.example")


async def status(http: aiohttp.ClientSession, url: str, **headers: str) -> int:
    async with http.get(url, headers=headers) as response:
        return response.status


async def ws_status(http: aiohttp.ClientSession, url: str, **headers: str) -> int:
    try:
        ws = await http.ws_connect(url, headers=headers)
    except aiohttp.WSServerHandshakeError as refused:
        return refused.status
    await ws.close()
    return 101


def raw_get(port: int, request: bytes) -> bytes:
    """The start of the answer to ``request`` sent as is (a client library would tidy a path's dots)."""
    with socket.create_connection(("127.0.0.1", port), timeout=10) as connection:
        connection.sendall(request)
        return connection.recv(64)


async def test_what_is_no_student_on_the_page_is_refused_in_one_line_each(classroom):
    started = time.monotonic()
    room = classroom(code=None)  # the loopback server needs no code: the Host is all that guards it
    port = room.port
    async with aiohttp.ClientSession() as http:
        for name in REBOUND:
            assert await status(http, room.base + "/", Host=f"{name}:{port}") == 421, name
            assert await ws_status(http, room.ws_url(), Host=f"{name}:{port}", Origin=f"http://{name}:{port}") == 421
        for own in (f"127.0.0.1:{port}", f"localhost:{port}", f"[::1]:{port}", f"{socket.gethostname()}:{port}"):
            assert await status(http, room.base + "/", Host=own) == 200, own
        # An Origin is not trusted for equalling a Host: a page at someone's address is not this one.
        assert await ws_status(http, room.ws_url(), Host=f"10.9.8.7:{port}", Origin=f"http://1.2.3.4:{port}") == 403
        assert await ws_status(http, room.ws_url(), Origin="null") == 403
        async with http.get(room.base + "/ws") as response:  # no upgrade: no websocket, no crash
            assert response.status == 400 and "websocket" in await response.text()
        for folder in FOLDERS:
            head = raw_get(port, f"GET {folder} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
            assert head.startswith(b"HTTP/1.1 404"), (folder, head)
        answers = await asyncio.gather(*(asyncio.to_thread(raw_get, port, MALFORMED[n % len(MALFORMED)])
                                         for n in range(FLOOD)))
        assert all(b" 400 " in answer for answer in answers)
        assert await status(http, f"{room.base}/static/css/xterm.css") == 200  # still answering
    assert room.app_processes() == []
    room.stop()
    log = room.process.stderr.read().splitlines()
    assert "Traceback" not in "\n".join(log) and all(len(line) <= 200 for line in log)
    assert sum("not a name of this classroom" in line for line in log) == 2 * len(REBOUND)
    assert sum("without a websocket upgrade" in line for line in log) == 1
    # One line per bad request at most, and no more than the rate allows: the rest are counted.
    bad = sum("Error handling request" in line for line in log)
    left_out = sum(int(m.group(1)) for m in map(re.compile(r"and (\d+) more lines like these").search, log) if m)
    assert bad + left_out >= FLOOD and bad <= FLOOD
    assert len(log) <= (PER_SECOND + 1) * (time.monotonic() - started + 1)
