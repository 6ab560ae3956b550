"""The benchmark's tab client counts a key to a tab the server closed as unanswered; it does not end
the measurement of the whole class with a traceback (a 30-then-60 run did so under load)."""

from __future__ import annotations

import aiohttp

from taxi_tui.probes.tab_client import Client


class ClosedSocket:
    async def send_str(self, data: str) -> None:
        raise aiohttp.ClientConnectionResetError("Cannot write to closing transport")


async def test_a_key_to_a_closed_tab_is_unanswered():
    tab = Client(ClosedSocket())
    assert await tab.key_to_frame("n", 0.0) is None
    assert tab.closed
