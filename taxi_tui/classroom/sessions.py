"""One browser tab's app process: forked by the classroom's zygote (or, without one, started anew)
in a session of its own, relayed to the tab, stopped (killed if need be) when the tab closes, and,
when it ends by itself, able to say why."""

from __future__ import annotations

import asyncio
import json
import logging
import os
import signal

from textual_serve.app_service import AppService

from taxi_tui.classroom.forked import ForkedProcess, Zygote
from taxi_tui.engine.errors import printable

log = logging.getLogger("taxi-tui-serve")

#: Seconds a closed tab's app process has to quit before it is killed.
STOP_SECONDS = 5.0
#: Bytes of an app's stderr kept to say why it ended (its last line is the reason).
STDERR_TAIL = 4096
#: Seconds an app's stderr is read on once its output has ended (what it printed as it ended).
LAST_WORDS_SECONDS = 1.0
#: What a websocket close frame can carry of a reason (RFC 6455: 125 bytes with the code).
REASON_BYTES = 123
#: The line textual-serve's driver writes before its packets.
PRELUDE = b"__GANGLION__\n"


class Session(AppService):
    """One tab's app: in a process session of its own, so the teacher's Ctrl+C reaches only the
    server, and stopping it stops every process the app started (the lesson's and the search's
    workers); sized within reason however the page asks; its stderr kept (not poured into the
    server's log) to say why it ended.

    Args:
        environment: variables set for the app beyond the server's own (its saves quota);
        hidden: the server's variables the app must not see (the join code);
        zygote: the fork server to ask for the app first, and ``argv`` the command as a list for it
            (the app is started with ``command`` when there is none, or it cannot).
    """

    def __init__(self, command: str, *, environment: dict[str, str], hidden: tuple[str, ...] = (),
                 zygote: Zygote | None = None, argv: list[str] | None = None, **kwargs) -> None:
        super().__init__(command, **kwargs)
        self.environment = environment
        self.hidden = hidden
        self.zygote = zygote
        self.argv = argv
        self.stderr_tail = b""
        self.ended = asyncio.Event()

    @classmethod
    def shared_environment(cls, *, hidden: tuple[str, ...] = (), debug: bool = False) -> dict[str, str]:
        """What every tab's app has of the environment, whatever its own (the zygote's)."""
        return cls("", environment={}, hidden=hidden, write_bytes=None, write_str=None, close=None,
                   download_manager=None, debug=debug)._build_environment()

    def _build_environment(self, width: int = 80, height: int = 24) -> dict[str, str]:
        environment = {**super()._build_environment(width=width, height=height), **self.environment}
        for name in self.hidden:
            environment.pop(name, None)
        return environment

    async def _open_app_process(self, width: int = 80, height: int = 24) -> asyncio.subprocess.Process | ForkedProcess:
        environment = self._build_environment(width=width, height=height)
        process = None
        if self.zygote is not None and self.argv is not None:
            process = await self.zygote.spawn(self.argv, environment)
        if process is None:
            # textual-serve's own, with start_new_session (pinned textual-serve < 2).
            process = await asyncio.create_subprocess_shell(
                self.command, stdin=asyncio.subprocess.PIPE, stdout=asyncio.subprocess.PIPE,
                stderr=asyncio.subprocess.PIPE, env=environment, start_new_session=True,
            )
        self._process = process
        assert process.stdin is not None
        self._stdin = process.stdin
        return process

    async def on_meta(self, data: bytes) -> None:
        # The app says "exit" as it ends, crashed or not: the tab is closed once its exit code says
        # which (by the server, when this relay ends), not here.
        if json.loads(data).get("type") != "exit":
            await super().on_meta(data)

    async def set_terminal_size(self, width, height) -> None:
        await super().set_terminal_size(size(width, 80), size(height, 24))

    async def run(self) -> None:
        """Relay the app's packets to the tab until its output ends (textual-serve's protocol)."""
        process = self._process
        assert process is not None and process.stdout is not None and process.stderr is not None
        keeping = asyncio.create_task(self._keep_stderr(process.stderr))
        try:
            await self._relay(process.stdout)
        except (asyncio.IncompleteReadError, ConnectionResetError, asyncio.CancelledError):
            pass
        finally:
            # Its last words may come just after its output ends: they are why it ended.
            await asyncio.wait((keeping,), timeout=LAST_WORDS_SECONDS)
            keeping.cancel()
            await asyncio.gather(keeping, return_exceptions=True)
            self.ended.set()

    async def _relay(self, stdout: asyncio.StreamReader) -> None:
        for _ in range(10):  # the driver's first lines, up to its prelude
            line = await stdout.readline()
            if not line or line == PRELUDE:
                break
        handlers = {b"D": self.on_data, b"M": self.on_meta, b"P": self.on_packed}
        while True:
            kind = await stdout.readexactly(1)
            payload = await stdout.readexactly(int.from_bytes(await stdout.readexactly(4), "big"))
            handler = handlers.get(kind)
            if handler is not None:
                await handler(payload)

    async def _keep_stderr(self, stderr: asyncio.StreamReader) -> None:
        while data := await stderr.read(STDERR_TAIL):
            self.stderr_tail = (self.stderr_tail + data)[-STDERR_TAIL:]

    async def why_ended(self, seconds: float = 1.0) -> str | None:
        """Why the app ended by itself, in one line for the tab and the log; None if it was quit."""
        process = self._process
        if process is None:
            return "the app did not start"
        try:
            code = await asyncio.wait_for(process.wait(), seconds)
        except TimeoutError:
            return "the app stopped answering"
        if code < 0:
            try:
                name = signal.Signals(-code).name
            except ValueError:
                name = f"signal {-code}"
            return f"the app was stopped ({name})"
        if code == 0:
            return None
        lines = [printable(line).strip() for line in self.stderr_tail.decode("utf-8", "replace").splitlines()]
        said = next((line for line in reversed(lines) if line), "")
        return said or f"the app ended (exit code {code})"


def reason_frame(text: str) -> bytes:
    """``text`` as a websocket close reason: UTF-8, cut to what a close frame holds."""
    data = text.encode("utf-8")
    if len(data) <= REASON_BYTES:
        return data
    return data[:REASON_BYTES - 3].decode("utf-8", "ignore").encode("utf-8") + "…".encode()


def size(text: object, default: int) -> int:
    """A terminal size from the page: a whole number within reason."""
    try:
        value = int(text or default)
    except (TypeError, ValueError, OverflowError):
        return default
    return min(max(value, 10), 500)


async def stop_session(service: AppService, seconds: float = STOP_SECONDS) -> None:
    """Ask the session's app to quit; kill its process group if it has not within ``seconds``
    (and whatever the app left running in the group either way)."""
    process = service._process
    try:
        await asyncio.wait_for(service.stop(), seconds)
    except Exception as error:  # noqa: BLE001 - whatever the app did, its processes must end
        if not isinstance(error, asyncio.TimeoutError):
            log.warning("a session did not stop cleanly: %s", error)
    finally:
        if process is not None:
            await _end_group(process, seconds)


async def _end_group(process: asyncio.subprocess.Process | ForkedProcess, seconds: float) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)  # the app is its group's leader (start_new_session)
    except (ProcessLookupError, PermissionError):
        pass
    if process.returncode is None:
        try:
            await asyncio.wait_for(process.wait(), seconds)
        except TimeoutError:
            log.warning("a session's process did not end")
