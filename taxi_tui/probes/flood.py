"""What an attacker's client sends a classroom: malformed requests by the thousand, and a page that
rebinds its own name to the server's address; and a plain client's fetch, timed, to see what a
class meanwhile waits for a page's file."""

from __future__ import annotations

import asyncio
import time

#: Requests aiohttp cannot parse (a bad path, header, version, length).
MALFORMED = (b"GET /\x01 HTTP/1.1\r\nHost: x\r\n\r\n", b"GET / HTTP/1.1\r\nHo st: x\r\n\r\n",
             b"GET / HTTP/9.9\r\n\r\n", b"GET / HTTP/1.1\r\nContent-Length: x\r\n\r\n")


async def send(port: int, request: bytes) -> bytes:
    """``request`` as is, on a connection of its own; the answer's status line."""
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        writer.write(request)
        await writer.drain()
        return await reader.readline()
    finally:
        writer.close()


async def flood(port: int, total: int, clients: int = 3) -> float:
    """``total`` malformed requests from ``clients`` clients, each one after the other; seconds taken."""
    async def client(first: int) -> None:
        for n in range(first, total, clients):
            await send(port, MALFORMED[n % len(MALFORMED)])

    start = time.monotonic()
    await asyncio.gather(*(client(k) for k in range(clients)))
    return time.monotonic() - start


async def fetch_seconds(port: int, path: str, host: str | None = None) -> tuple[float, int]:
    """Seconds to fetch ``path`` whole, and the answer's status."""
    start = time.monotonic()
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    try:
        writer.write(f"GET {path} HTTP/1.1\r\nHost: {host or f'127.0.0.1:{port}'}\r\nConnection: close\r\n\r\n"
                     .encode())
        await writer.drain()
        answer = await reader.read()
    finally:
        writer.close()
    return time.monotonic() - start, int(answer.split(b" ", 2)[1]) if answer.startswith(b"HTTP/") else 0


async def fetches_meanwhile(port: int, path: str, done: asyncio.Event, pause: float = 0.02) -> list[float]:
    """Fetch ``path`` again and again until ``done``; the seconds each took."""
    taken: list[float] = []
    while not done.is_set():
        taken.append((await fetch_seconds(port, path))[0])
        await asyncio.sleep(pause)
    return taken
