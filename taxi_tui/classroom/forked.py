"""The server's side of the fork server (:mod:`taxi_tui.classroom.zygote`): start it, ask it for a
tab's app, and hold that app as :mod:`asyncio.subprocess` would (its pid, pipes, exit code), since
the zygote, not the server, is the app's parent and reports how it ended."""

from __future__ import annotations

import asyncio
import collections
import contextlib
import json
import logging
import os
import signal
import socket

from taxi_tui.classroom.zygote import APP_ARGV, MESSAGE_BYTES

log = logging.getLogger("taxi-tui-serve")

#: What Textual and Python read once, at start or at import: a child of the zygote has the values
#: the zygote started with, so a tab whose environment differs in one of them starts as a new process.
READ_AT_START = ("TEXTUAL", "ESCDELAY", "PYTHON", "NUMBA")
#: The exit code of an app whose zygote ended before it did (its real one went with the zygote).
LOST = 255
#: Bytes the zygote starts with beyond its own command line and environment, for a child's (which
#: /proc shows in their place) to fit: a tab's command line and its variables of its own.
ROOM = 4096
#: Seconds the zygote has to end once the server lets it go.
CLOSE_SECONDS = 5.0


class ForkedProcess:
    """A tab's app forked by the zygote, with what the session uses of an asyncio ``Process``."""

    def __init__(self, pid: int, stdin: asyncio.StreamWriter, stdout: asyncio.StreamReader,
                 stderr: asyncio.StreamReader) -> None:
        self.pid = pid
        self.stdin = stdin
        self.stdout = stdout
        self.stderr = stderr
        self.returncode: int | None = None
        self._ended = asyncio.Event()
        try:
            # Watched only if the zygote goes first: then this is how the app's end is known.
            self._pidfd: int | None = os.pidfd_open(pid)
        except (ProcessLookupError, OSError):
            self._pidfd = None  # already ended: the zygote's word on it is on its way

    async def wait(self) -> int:
        """The exit code, once the app has ended (negative for a signal)."""
        await self._ended.wait()
        assert self.returncode is not None
        return self.returncode

    def ended(self, code: int) -> None:
        if self.returncode is not None:
            return
        self.returncode = code
        self._ended.set()
        self.stdin.close()
        if self._pidfd is not None:
            with contextlib.suppress(ValueError, RuntimeError):
                asyncio.get_running_loop().remove_reader(self._pidfd)
            os.close(self._pidfd)
            self._pidfd = None

    def orphaned(self) -> None:
        """The zygote has ended: the app's end is known from its pid descriptor, its code is lost."""
        if self._pidfd is None:
            self.ended(LOST)
        else:
            asyncio.get_running_loop().add_reader(self._pidfd, self.ended, LOST)


class Zygote:
    """The fork server, seen from the server: started once, asked for each tab's app.

    Args:
        environment: the environment it starts with (every tab's, less what differs per tab).
    """

    def __init__(self, process: asyncio.subprocess.Process, channel: socket.socket,
                 environment: dict[str, str]) -> None:
        self.process = process
        self.channel = channel
        self.environment = environment
        self.alive = True
        self.ready = asyncio.Event()
        self._answers: collections.deque[tuple[asyncio.Future[ForkedProcess | None], tuple]] = collections.deque()
        self._apps: dict[int, ForkedProcess] = {}
        self._sending = asyncio.Lock()
        self._listening = asyncio.create_task(self._listen())

    @classmethod
    async def start(cls, command: str, environment: dict[str, str]) -> Zygote:
        """Start the zygote for the served ``command`` (it imports meanwhile; requests wait for it)."""
        ours, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        with theirs:
            process = await asyncio.create_subprocess_exec(
                *APP_ARGV[:2], "taxi_tui.classroom.zygote", str(theirs.fileno()), command, " " * ROOM,
                pass_fds=(theirs.fileno(),), env={**environment, "TAXI_TUI_ZYGOTE_ROOM": " " * ROOM},
                stdin=asyncio.subprocess.DEVNULL, stdout=asyncio.subprocess.DEVNULL,
                start_new_session=True,  # the teacher's Ctrl+C is the server's alone
            )
        ours.setblocking(False)
        return cls(process, ours, environment)

    def serves(self, argv: list[str], environment: dict[str, str]) -> bool:
        """Whether a child of the zygote would be what ``argv`` started with ``environment`` is."""
        if not self.alive or tuple(argv[:len(APP_ARGV)]) != APP_ARGV:
            return False
        names = {n for n in (*environment, *self.environment) if n.startswith(READ_AT_START)}
        return all(environment.get(n) == self.environment.get(n) for n in names)

    async def spawn(self, argv: list[str], environment: dict[str, str]) -> ForkedProcess | None:
        """The tab's app, forked; None if the zygote cannot (gone, or it refused): then the caller
        starts a process of its own."""
        message = json.dumps({"argv": argv, "env": environment, "cwd": os.getcwd()}).encode()
        if not self.serves(argv, environment) or len(message) > MESSAGE_BYTES:
            return None
        (in_read, in_write), (out_read, out_write), (err_read, err_write) = os.pipe(), os.pipe(), os.pipe()
        loop = asyncio.get_running_loop()
        stdin = await _writer(loop, in_write)
        (stdout, out_pipe), (stderr, err_pipe) = await _reader(loop, out_read), await _reader(loop, err_read)
        try:
            app = await self._ask(message, [in_read, out_write, err_write], (stdin, stdout, stderr))
        finally:
            for fd in (in_read, out_write, err_write):
                os.close(fd)  # the child's ends: the zygote has its own copies once they are sent
        if app is None:
            for pipe in (stdin.transport, out_pipe, err_pipe):
                pipe.close()
        return app

    async def _ask(self, message: bytes, fds: list[int], streams: tuple) -> ForkedProcess | None:
        loop = asyncio.get_running_loop()
        # One sender at a time: a tab that waits for room in the zygote's queue waits for the
        # socket to be writable, and the loop keeps one such wait per socket (a second would
        # replace the first, which then never hears).
        async with self._sending:
            while self.alive:
                try:
                    socket.send_fds(self.channel, [message], fds)
                except BlockingIOError:
                    writable = loop.create_future()
                    loop.add_writer(self.channel, writable.set_result, None)
                    try:
                        await writable
                    finally:
                        loop.remove_writer(self.channel)
                    continue
                except OSError:
                    self._lost()
                    return None
                answer = loop.create_future()
                # No await since the send: the answers come in this order.
                self._answers.append((answer, streams))
                break
            else:
                return None
        return await answer

    async def _listen(self) -> None:
        loop = asyncio.get_running_loop()
        try:
            while data := await loop.sock_recv(self.channel, MESSAGE_BYTES):
                self._heard(json.loads(data))
        except (OSError, ValueError) as exc:
            log.warning("the fork server's channel failed: %s", exc)
        finally:
            self._lost()

    def _heard(self, message: dict) -> None:
        if "ready" in message:
            self.ready.set()
        elif "ended" in message:
            app = self._apps.pop(message["ended"], None)
            if app is not None:
                app.ended(int(message["code"]))
        else:
            answer, streams = self._answers.popleft()
            pid = message.get("started")
            if pid is None:
                log.warning("the fork server refused a tab: %s", message.get("refused"))
                if not answer.cancelled():
                    answer.set_result(None)
                return
            # Kept at once, not when the asking task next runs: the app's end may be the next message.
            app = self._apps[pid] = ForkedProcess(pid, *streams)
            if answer.cancelled():  # the tab went while its app was being made
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(pid, signal.SIGKILL)
            else:
                answer.set_result(app)

    def _lost(self) -> None:
        if not self.alive:
            return
        self.alive = False
        if self._listening is not asyncio.current_task():
            self._listening.cancel()
        log.warning("the fork server has ended: new tabs start a process of their own")
        while self._answers:
            answer, _ = self._answers.popleft()
            if not answer.done():
                answer.set_result(None)
        for app in self._apps.values():
            app.orphaned()
        self._apps.clear()

    async def close(self) -> None:
        """Let the zygote go (it ends when its channel closes), and wait for it (killed if need be)."""
        self.alive = False
        self._listening.cancel()
        await asyncio.gather(self._listening, return_exceptions=True)
        self.channel.close()
        try:
            await asyncio.wait_for(self.process.wait(), CLOSE_SECONDS)
        except TimeoutError:
            with contextlib.suppress(ProcessLookupError):
                self.process.kill()
            await self.process.wait()


async def _reader(loop: asyncio.AbstractEventLoop, fd: int) -> tuple[asyncio.StreamReader, asyncio.ReadTransport]:
    reader = asyncio.StreamReader()
    transport, _ = await loop.connect_read_pipe(lambda: asyncio.StreamReaderProtocol(reader), os.fdopen(fd, "rb", 0))
    return reader, transport


async def _writer(loop: asyncio.AbstractEventLoop, fd: int) -> asyncio.StreamWriter:
    transport, protocol = await loop.connect_write_pipe(lambda: asyncio.StreamReaderProtocol(asyncio.StreamReader()),
                                                        os.fdopen(fd, "wb", 0))
    return asyncio.StreamWriter(transport, protocol, None, loop)

