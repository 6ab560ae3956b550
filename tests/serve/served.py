"""What the classroom tests share: ``taxi-tui serve`` on a free loopback port with a join code, its
app processes counted from /proc, and tabs as websocket clients that keep a screen (pyte).
(Not in conftest.py: two test folders' ``from conftest import`` would meet in one module name.)"""

from __future__ import annotations

import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

import aiohttp
import pyte

from taxi_tui.probes.tab_client import Client, free_port  # noqa: F401 - conftest uses free_port
from taxi_tui.probes.procfs import alive, children_of, served_apps  # noqa: F401 - the tests use both

CODE = "class-code-42"
WIDTH, HEIGHT = 120, 40


def wait_until(predicate, seconds: float, what: str) -> None:
    deadline = time.monotonic() + seconds
    while not predicate():
        if time.monotonic() > deadline:
            raise AssertionError(f"waited {seconds} s for {what}")
        time.sleep(0.1)


@dataclass
class Classroom:
    """One running ``taxi-tui serve``."""

    process: subprocess.Popen
    port: int
    code: str | None
    saves: Path
    cwd: Path
    banner: list[str] = field(default_factory=list)

    @property
    def base(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def ws_url(self, code: str | None = None, width: int = WIDTH, height: int = HEIGHT) -> str:
        code = self.code if code is None else code
        return f"{self.base}/ws?width={width}&height={height}" + (f"&code={code}" if code else "")

    def app_processes(self) -> list[int]:
        return served_apps(self.process.pid)

    def stop(self) -> int:
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(10)
        return self.process.returncode


class Tab(Client):
    """A browser tab as the page is: a websocket to /ws, keys sent as the page sends them, the
    screen kept by a terminal emulator."""

    def __init__(self, ws: aiohttp.ClientWebSocketResponse, width: int = WIDTH, height: int = HEIGHT) -> None:
        super().__init__(ws)
        self.screen = pyte.Screen(width, height)
        self.stream = pyte.ByteStream(self.screen)

    def received(self, data: bytes) -> None:
        self.stream.feed(data)

    @property
    def text(self) -> str:
        return "\n".join(self.screen.display)

    def line_with(self, label: str) -> str:
        return next((line for line in self.screen.display if label in line), "")

    async def pump(self, seconds: float, until=None) -> bool:
        """Read frames for up to ``seconds``, or until ``until()`` holds; whether it held."""
        deadline = time.monotonic() + seconds
        while not self.closed and (left := deadline - time.monotonic()) > 0:
            if until is not None and until():
                return True
            await self.frame(min(0.5, left))
        return until is not None and until()

    async def wait_for(self, text: str, seconds: float = 30) -> None:
        if not await self.pump(seconds, lambda: text in self.text):
            raise AssertionError(f"{text!r} never appeared; the screen:\n{self.text}")

    async def press(self, data: str, settle: float = 0.0) -> None:
        """Send ``data`` as the page sends a key, then read frames for ``settle`` seconds (a test
        that waits for what the key does pumps until it shows: a fixed second is only idle)."""
        await self.send_key(data)
        await self.pump(settle)


def counter(tab: Tab, label: str) -> str:
    """The value after ``label`` in the stats panel (``Timesteps       3`` -> ``3``)."""
    line = tab.line_with(label)
    after = line.split(label, 1)[1] if label in line else ""
    return after.replace("│", " ").split()[0] if after.split() else ""
