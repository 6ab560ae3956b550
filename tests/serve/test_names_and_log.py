"""The classroom's rules without a server: which Host and Origin it answers (DNS rebinding), and
its log of one short line per event, rate-limited, with the join code cut out."""

from __future__ import annotations

import io
import logging
import socket

import pytest

from taxi_tui.classroom.hosts import Names
from taxi_tui.classroom.log import OneLine, RateLimited, redact

PORT = 8000
LOOPBACK = Names("127.0.0.1", PORT, f"http://127.0.0.1:{PORT}")
PROXIED = Names("127.0.0.1", PORT, "https://class.example.org")


@pytest.mark.parametrize("host, accepted", [
    (f"127.0.0.1:{PORT}", True), ("127.0.0.1", True), (f"localhost:{PORT}", True), (f"LOCALHOST.:{PORT}", True),
    (f"[::1]:{PORT}", True), (f"{socket.gethostname()}:{PORT}", True), (f"10.1.2.3:{PORT}", True),
    (None, True),  # no Host: no browser, so no rebinding
    (f"attacker.example:{PORT}", False), (f"127.0.0.1.nip.io:{PORT}", False), ("localhost.attacker.example", False),
    (f"class.example.org:{PORT}", False), ("[::1", False), ("", False), (f"evil.example:{PORT}@127.0.0.1", False),
])
def test_only_this_machines_names_and_addresses_are_answered(host, accepted):
    assert LOOPBACK.accepts(host) is accepted


def test_behind_a_proxy_the_students_name_is_answered_too():
    assert PROXIED.accepts("class.example.org") and PROXIED.accepts("class.example.org:443")
    assert not PROXIED.accepts("class.example.org.attacker.example")


@pytest.mark.parametrize("origin, host, own", [
    (None, f"127.0.0.1:{PORT}", True),
    (f"http://127.0.0.1:{PORT}", f"127.0.0.1:{PORT}", True),
    (f"http://localhost:{PORT}", f"127.0.0.1:{PORT}", True),
    (f"http://10.1.2.3:{PORT}", f"10.1.2.3:{PORT}", True),  # the page at the address the tab used
    # Equal to Host is not enough: a name must be this machine's, an address the one asked.
    (f"http://attacker.example:{PORT}", f"attacker.example:{PORT}", False),
    (f"http://1.2.3.4:{PORT}", f"127.0.0.1:{PORT}", False),
    (f"http://127.0.0.1:{PORT + 1}", f"127.0.0.1:{PORT}", False),  # another program's page on this machine
    (f"http://127.0.0.1:{PORT}.evil.example", f"127.0.0.1:{PORT}", False),
    ("null", f"127.0.0.1:{PORT}", False), (f"file://127.0.0.1:{PORT}", f"127.0.0.1:{PORT}", False),
    (f"http://127.0.0.1:{PORT}x", f"127.0.0.1:{PORT}", False),
])
def test_a_websocket_only_from_the_servers_own_page(origin, host, own):
    assert LOOPBACK.own_page(origin, host) is own


def test_behind_a_proxy_the_page_is_the_students_address():
    assert PROXIED.own_page("https://class.example.org", "127.0.0.1:8000")
    assert not PROXIED.own_page("http://class.example.org", "127.0.0.1:8000")  # another scheme, another port
    assert not PROXIED.own_page("https://class.example.org.evil.example", "127.0.0.1:8000")


def record(message: str, *args, error: BaseException | None = None) -> logging.LogRecord:
    exc_info = (type(error), error, None) if error is not None else None
    return logging.LogRecord("aiohttp.server", logging.ERROR, __file__, 1, message, args, exc_info)


def test_an_error_is_one_line_without_its_traceback_or_the_code():
    class Protocol(Exception):
        message = "Invalid header token:\n\n  b'Ho st: x'\n     ^"

    try:
        raise Protocol("400, message:\n  ...")
    except Protocol as exc:
        line = OneLine().format(logging.LogRecord("aiohttp.server", logging.ERROR, __file__, 1,
                                                  "Error handling request from %s", ("127.0.0.1",),
                                                  (type(exc), exc, exc.__traceback__)))
    assert "\n" not in line and "Traceback" not in line and "locals" not in line
    assert line.endswith("Error handling request from 127.0.0.1 (Protocol: Invalid header token:)")
    assert len(OneLine().format(record("x" * 5000))) == 200
    assert "\\x1b" in OneLine().format(record("GET /\x1b]0;pwned\x07"))  # a terminal's escapes, escaped
    assert redact("/?code=class-code-42&x=1 /ws?width=9&code=abc") == "/?code=<hidden>&x=1 /ws?width=9&code=<hidden>"


def test_beyond_its_rate_the_log_counts_and_says_the_count_once_the_second_is_over():
    now = [100.0]
    out = io.StringIO()
    handler = RateLimited(out, per_second=3, clock=lambda: now[0])
    for n in range(10):
        handler.handle(record("bad request %d", n))
    assert len(out.getvalue().splitlines()) == 3
    handler.tick()  # within the second: nothing more
    now[0] += 1.0
    handler.tick()
    lines = out.getvalue().splitlines()
    assert len(lines) == 4 and lines[-1].endswith("... and 7 more lines like these, left out")
    handler.handle(record("a join"))
    assert out.getvalue().splitlines()[-1].endswith("a join")
    for n in range(5):
        handler.handle(record("bad request %d", n))
    handler.close()  # the server stops: the count is said
    assert out.getvalue().splitlines()[-1].endswith("... and 3 more lines like these, left out")
