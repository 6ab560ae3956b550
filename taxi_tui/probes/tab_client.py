"""One browser tab of ``taxi-tui serve`` as a websocket client: keys in, frames of the screen out."""

from __future__ import annotations

import asyncio
import json
import socket
import time

#: How long a tab waits for its first grid, and for the answer to a key.
START_TIMEOUT = 120.0
KEY_TIMEOUT = 10.0


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]



class Client:
    """One tab: a websocket, and the frames it has been sent."""

    def __init__(self, ws) -> None:
        self.ws = ws
        self.seen = bytearray()
        self.closed = False

    def received(self, data: bytes) -> None:
        """A frame of the screen (the terminal's bytes)."""
        self.seen += data

    async def send_key(self, key: str) -> None:
        """Send ``key`` as the page sends what is typed."""
        await self.ws.send_str(json.dumps(["stdin", key]))

    async def frame(self, timeout: float) -> bool:
        """Wait for the next frame of the screen; whether one came in time (False once closed)."""
        import aiohttp

        deadline = time.monotonic() + timeout
        while not self.closed and (left := deadline - time.monotonic()) > 0:
            try:
                message = await self.ws.receive(timeout=left)
            except asyncio.TimeoutError:
                return False
            except aiohttp.ClientConnectionResetError:
                # The server closed it while its ping was answered (a tab the server gave up on).
                self.closed = True
                return False
            if message.type == aiohttp.WSMsgType.BINARY:
                self.received(message.data)
                return True
            if message.type in (aiohttp.WSMsgType.CLOSE, aiohttp.WSMsgType.CLOSED, aiohttp.WSMsgType.ERROR):
                self.closed = True
        return False

    async def quiet(self, seconds: float = 0.3) -> None:
        """Read until no frame has come for ``seconds`` (the answer to the last key is complete)."""
        while await self.frame(seconds):
            pass

    async def drawn(self) -> float | None:
        """Seconds until the grid's panels are drawn, or None if they never were."""
        start = time.monotonic()
        while b"Timesteps" not in self.seen:
            if time.monotonic() - start > START_TIMEOUT or not await self.frame(START_TIMEOUT):
                return None
        await self.quiet()
        return time.monotonic() - start

    async def key_to_frame(self, key: str, jitter: float) -> float | None:
        """Seconds from ``key`` to the next frame; None when none came, or the tab was closed (a
        closed tab's key is unanswered, not the end of the whole measurement)."""
        import aiohttp

        await asyncio.sleep(jitter)
        sent = time.perf_counter()
        try:
            await self.send_key(key)
        except aiohttp.ClientConnectionResetError:
            self.closed = True
            return None
        if not await self.frame(KEY_TIMEOUT):
            return None
        latency = time.perf_counter() - sent
        await self.quiet()
        return latency
