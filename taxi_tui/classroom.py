"""The classroom in a browser: the app served by textual-serve, one app process per browser tab.

textual-serve does the serving (an aiohttp server, xterm.js in the page, a process per websocket);
this adds what a classroom needs around it:

- the page is the project's own template (``templates/app_index.html``), which takes its font from
  the files textual-serve ships, not from an outside font service: it works without internet;
- a **join code**: with one set (always, off loopback), every request and websocket must carry it,
  as ``?code=`` or the cookie the page sets; without it the answer is 403 and no app process starts;
- a bound on sessions at once, and each session's process stopped when its tab closes (killed if
  it does not quit in time), so nothing is left behind.

Imported only by ``taxi-tui serve`` (textual-serve is the optional extra ``taxi-tui[serve]``).
"""

from __future__ import annotations

import asyncio
import hmac
import ipaddress
import logging
import os
import secrets
import shlex
import signal
import socket
from pathlib import Path
from urllib.parse import urlsplit

from aiohttp import web
from textual_serve.app_service import AppService
from textual_serve.server import Server

log = logging.getLogger("taxi-tui-serve")

#: The page template of this package (the offline one).
TEMPLATES = Path(__file__).with_name("templates")
#: The cookie the page sets, so its static files and websocket carry the code without it in the URL
#: (with the port in its name: cookies are shared by every port of a host, classrooms are not).
COOKIE = "taxi_tui_code_{port}"
#: Seconds a closed tab's app process has to quit before it is killed.
STOP_SECONDS = 5.0
#: Sessions at once, by default: a classroom and a few spare, not a fork bomb.
MAX_SESSIONS = 60


def is_loopback(host: str) -> bool:
    """Whether ``host`` (a name or an address) only listens on this machine."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        try:
            return all(ipaddress.ip_address(info[4][0]).is_loopback
                       for info in socket.getaddrinfo(host, None))
        except (OSError, ValueError):
            return False


def new_code() -> str:
    """A join code: short enough to read off a projector, long enough not to be guessed."""
    return secrets.token_urlsafe(6)


class Session(AppService):
    """One tab's app: in a process session of its own, so the teacher's Ctrl+C reaches only the
    server, and stopping it stops every process the app started (the lesson's and the search's
    workers); and sized within reason however the page asks."""

    async def _open_app_process(self, width: int = 80, height: int = 24) -> asyncio.subprocess.Process:
        # textual-serve's own, with start_new_session (pinned textual-serve < 2).
        self._process = process = await asyncio.create_subprocess_shell(
            self.command, stdin=asyncio.subprocess.PIPE, stdout=asyncio.subprocess.PIPE,
            stderr=asyncio.subprocess.PIPE, env=self._build_environment(width=width, height=height),
            start_new_session=True,
        )
        assert process.stdin is not None
        self._stdin = process.stdin
        return process

    async def set_terminal_size(self, width, height) -> None:
        await super().set_terminal_size(_size(width, 80), _size(height, 24))


class ClassroomServer(Server):
    """textual-serve's server with the offline page, a join code and bounded, cleaned-up sessions.

    Args:
        argv: the command each session runs (``python -m taxi_tui play --saves DIR``).
        code: the join code, or None for none (loopback only; the command line enforces it).
        max_sessions: sessions at once; more are refused (503).
    """

    def __init__(self, argv: list[str], *, host: str, port: int, code: str | None, public_url: str | None = None,
                 title: str = "taxi-tui", max_sessions: int = MAX_SESSIONS) -> None:
        # exec: the shell textual-serve starts the command with gives way to it, so stopping the
        # session stops the app itself.
        super().__init__("exec " + shlex.join(argv), host=host, port=port, title=title, public_url=public_url,
                         templates_path=TEMPLATES)
        self.code = code
        self.cookie = COOKIE.format(port=port)
        self.max_sessions = max_sessions
        self.sessions: set[AppService] = set()
        self.open_sessions = 0  # counted from the handshake on, so a burst of them cannot pass the bound

    @property
    def join_url(self) -> str:
        """The address to open: with the code in it, when there is one."""
        return self.public_url.rstrip("/") + ("/?code=" + self.code if self.code else "/")

    # The code.
    def allowed(self, request: web.Request) -> bool:
        """Whether ``request`` carries the join code (always, when there is none)."""
        if self.code is None:
            return True
        given = request.query.get("code") or request.cookies.get(self.cookie) or ""
        return hmac.compare_digest(given.encode(), self.code.encode())

    def same_origin(self, request: web.Request) -> bool:
        """Whether the websocket comes from this server's own page (browsers always say; other
        clients may not say at all)."""
        origin = request.headers.get("Origin")
        if origin is None:
            return True
        return urlsplit(origin).netloc in {request.host, urlsplit(self.public_url).netloc}

    @web.middleware
    async def guard(self, request: web.Request, handler) -> web.StreamResponse:
        if not self.allowed(request):
            return web.Response(status=403, text="taxi-tui: this classroom needs its join code (ask the teacher "
                                                 "for the address with ?code=...).\n")
        if request.path.startswith("/static") and "." not in request.path.rsplit("/", 1)[-1]:
            raise web.HTTPNotFound()  # textual-serve lists its static folders; a classroom has no use for it
        if request.path == "/ws" and not self.same_origin(request):
            # Another site's page in a student's browser must not open sessions (the cookie would go along).
            return web.Response(status=403, text="taxi-tui: a websocket from another site\n")
        response = await handler(request)
        if self.code is not None and request.query.get("code"):
            response.set_cookie(self.cookie, self.code, httponly=True, samesite="Strict")
        return response

    async def _make_app(self) -> web.Application:
        app = await super()._make_app()
        app.middlewares.append(self.guard)
        return app

    async def on_startup(self, app: web.Application) -> None:
        """Quiet start: the command line prints the address and the code itself."""

    async def on_shutdown(self, app: web.Application) -> None:
        """The server is stopping: every session's app with it, none left behind."""
        await asyncio.gather(*(stop_session(s) for s in list(self.sessions)), return_exceptions=True)

    # Sessions.
    async def handle_websocket(self, request: web.Request) -> web.WebSocketResponse:
        """One browser tab: its own app process, stopped (and if need be killed) when the tab closes."""
        if self.open_sessions >= self.max_sessions:
            raise web.HTTPServiceUnavailable(text=f"taxi-tui: {self.max_sessions} sessions at once is the limit\n")
        self.open_sessions += 1
        try:
            return await self._session(request)
        finally:
            self.open_sessions -= 1

    async def _session(self, request: web.Request) -> web.WebSocketResponse:
        websocket = web.WebSocketResponse(heartbeat=15)
        width = _size(request.query.get("width"), 80)
        height = _size(request.query.get("height"), 24)
        service: AppService | None = None
        try:
            await websocket.prepare(request)
            service = Session(self.command, write_bytes=websocket.send_bytes, write_str=websocket.send_str,
                                 close=websocket.close, download_manager=self.download_manager, debug=self.debug)
            self.sessions.add(service)
            await service.start(width, height)
            await self._process_messages(websocket, service)
        except asyncio.CancelledError:
            await websocket.close()
        except Exception as error:  # noqa: BLE001 - one tab's trouble must not stop the server
            log.warning("session ended: %s", error)
        finally:
            if service is not None:
                try:
                    await stop_session(service)
                finally:
                    self.sessions.discard(service)
        return websocket

    async def _process_messages(self, websocket: web.WebSocketResponse, app_service: AppService) -> None:
        # textual-serve's loop asserts on odd messages; a tab sending garbage is only ignored here.
        try:
            await super()._process_messages(websocket, app_service)
        except (AssertionError, ValueError, KeyError, TypeError, AttributeError) as error:
            log.warning("odd message from a tab, session closed: %s", error)


def _size(text: object, default: int) -> int:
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


async def _end_group(process: asyncio.subprocess.Process, seconds: float) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)  # the app is its group's leader (start_new_session)
    except (ProcessLookupError, PermissionError):
        pass
    if process.returncode is None:
        try:
            await asyncio.wait_for(process.wait(), seconds)
        except asyncio.TimeoutError:
            log.warning("a session's process did not end")


def describe(server: ClassroomServer) -> list[str]:
    """What the teacher's terminal says at start: where, who may join, how to stop."""
    lines = [f"taxi-tui classroom: open {server.join_url}"]
    if server.code:
        lines.append(f"join code: {server.code} (a browser without it gets 403)")
    if not is_loopback(server.host):
        lines.append(f"listening on {server.host}: anyone on this network with the code can join. "
                     "No TLS: put it behind a reverse proxy beyond a classroom network.")
    elif not is_loopback(urlsplit(server.public_url).hostname or ""):
        lines.append(f"listening on this machine for {server.public_url} (a reverse proxy in front of it)")
    else:
        lines.append("listening on this machine only (--host to open it to the classroom)")
    lines.append("each browser tab gets its own app; Ctrl+C stops the server")
    return lines
