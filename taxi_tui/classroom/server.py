"""The classroom's server: textual-serve's, with what a classroom needs around it.

textual-serve does the serving (an aiohttp server, xterm.js in the page, a process per websocket);
this adds:

- the page is the project's own template (``templates/app_index.html``), which takes its font from
  the files textual-serve ships, not from an outside font service: it works without internet, and
  says in the tab why a session ended;
- only this machine's names in ``Host`` (421 otherwise), so a page a student visits cannot rebind
  its name to the classroom, and a websocket only from the server's own page;
- a **join code**: with one set (always, off loopback), every request and websocket must carry it,
  as ``?code=`` or the cookie the page sets; without it the answer is 403 and no app process starts;
- a bound on sessions at once; each session's process stopped when its tab closes (killed if it
  does not quit in time), its slot freed and its tab told when it ends by itself; and its share of
  the saves folder bounded;
- a **teacher code**, separate from the join code (checked the same constant-time way): a tab
  opened with ``?teacher=`` and it is the presenter's; every tab gets a row in the class file
  (:mod:`taxi_tui.engine.teaching.class_db`) and its app the file and the row's id, so the lesson
  can follow the presenter, pose questions and tally them (none of it through the server);
- a log of one short line per event, rate-limited, the codes cut out (:mod:`.log`).
"""

from __future__ import annotations

import asyncio
import hmac
import logging
import shlex
import signal
from collections.abc import Callable
from pathlib import Path

from aiohttp import web
from aiohttp.web_runner import GracefulExit
from textual_serve.server import Server

from taxi_tui.classroom.codes import CODE_ENV_VAR, TEACHER_ENV_VAR
from taxi_tui.classroom.forked import Zygote
from taxi_tui.classroom.hosts import Names, host_name, is_loopback
from taxi_tui.classroom.log import SAID, AccessLog, classroom_log
from taxi_tui.classroom.sessions import Session, reason_frame, size, stop_session
from taxi_tui.engine.errors import printable
from taxi_tui.engine.files.quota import Quota
from taxi_tui.engine.teaching.class_db import DB_ENV_VAR, SESSION_ENV_VAR, ClassDB

log = logging.getLogger("taxi-tui-serve")

#: The page template of this package (the offline one).
TEMPLATES = Path(__file__).parent.parent / "templates"
#: The cookie the page sets, so its static files and websocket carry the code without it in the URL
#: (with the port in its name: cookies are shared by every port of a host, classrooms are not).
COOKIE = "taxi_tui_code_{port}"
#: The cookie that makes a browser's tabs the presenter's, once it has come with ``?teacher=``.
TEACHER_COOKIE = "taxi_tui_teacher_{port}"
#: Sessions at once, by default: a classroom and a few spare, not a fork bomb.
MAX_SESSIONS = 60
#: Each session's share of the saves folder, by default: a lesson's worth of tables and replays.
QUOTA = Quota(files=100, bytes=20_000_000)
#: A websocket close code for "the app ended by itself" (1011: the server met a condition).
APP_ENDED = 1011
#: The server's variables no tab's app may see.
HIDDEN = (CODE_ENV_VAR, TEACHER_ENV_VAR)
#: Seconds the server waits for a tab to answer its close frame. A stopping server reads nothing
#: more (aiohttp drops what comes once it shuts down), so each tab it closes then waits this out:
#: aiohttp's default of ten seconds was the whole of the server's ten-second stop.
CLOSE_SECONDS = 1.0


class ClassroomServer(Server):
    """textual-serve's server with the offline page, a join code and bounded, cleaned-up sessions.

    Args:
        argv: the command each session runs (``python -m taxi_tui play --saves DIR``).
        code: the join code, or None for none (loopback only; the command line enforces it).
        teacher_code: the presenter's code, or None for no class (a command other than the lesson).
        saves: the saves folder, where the class file is kept (needed with ``teacher_code``).
        max_sessions: sessions at once; more are refused (503).
        quota: each session's share of the saves folder.
    """

    def __init__(self, argv: list[str], *, host: str, port: int, code: str | None, public_url: str | None = None,
                 title: str = "taxi-tui", max_sessions: int = MAX_SESSIONS, quota: Quota = QUOTA,
                 teacher_code: str | None = None, saves: Path | None = None) -> None:
        # exec: the shell textual-serve starts the command with gives way to it, so stopping the
        # session stops the app itself.
        super().__init__("exec " + shlex.join(argv), host=host, port=port, title=title, public_url=public_url,
                         templates_path=TEMPLATES)
        self.argv = argv
        self.zygote: Zygote | None = None
        self.code = code
        self.cookie = COOKIE.format(port=port)
        self.teacher_code = teacher_code
        self.teacher_cookie = TEACHER_COOKIE.format(port=port)
        self.saves = saves
        self.class_db: ClassDB | None = None
        self.max_sessions = max_sessions
        self.quota = quota
        self.names = Names(host, port, self.public_url)
        self.sessions: set[Session] = set()
        self.open_sessions = 0  # counted from the handshake on, so a burst of them cannot pass the bound

    @property
    def join_url(self) -> str:
        """The address to open: with the code in it, when there is one."""
        return self.public_url.rstrip("/") + ("/?code=" + self.code if self.code else "/")

    @property
    def teacher_url(self) -> str | None:
        """The presenter's address (None without a class)."""
        return None if self.teacher_code is None else self.teacher_url_with(self.teacher_code)

    def teacher_url_with(self, code: str) -> str:
        """The presenter's address with ``code`` in the teacher code's place."""
        return self.join_url + ("&" if self.code else "?") + "teacher=" + code

    # Who may ask.
    def allowed(self, request: web.Request) -> bool:
        """Whether ``request`` carries the join code (always, when there is none)."""
        if self.code is None:
            return True
        return same_code(request.query.get("code") or request.cookies.get(self.cookie) or "", self.code)

    def teacher(self, request: web.Request) -> bool:
        """Whether ``request`` carries the teacher code (in ``?teacher=`` or the cookie it set)."""
        given = request.query.get("teacher") or request.cookies.get(self.teacher_cookie) or ""
        return self.teacher_code is not None and same_code(given, self.teacher_code)

    def same_origin(self, request: web.Request) -> bool:
        """Whether the websocket comes from this server's own page (browsers always say; other
        clients may not say at all)."""
        return self.names.own_page(request.headers.get("Origin"), request.headers.get("Host"))

    @web.middleware
    async def guard(self, request: web.Request, handler) -> web.StreamResponse:
        host = request.headers.get("Host")
        if not self.names.accepts(host):
            # A name this machine does not go by: a page rebinding its own name to this address.
            return refused(request, 421, f"not a name of this classroom: {host_name(host or '') or host!r}",
                           "taxi-tui: this classroom answers only to its own address\n")
        if not self.allowed(request):
            return refused(request, 403, "without the join code",
                           "taxi-tui: this classroom needs its join code (ask the teacher for the address "
                           "with ?code=...).\n")
        if "teacher" in request.query and not self.teacher(request):
            # Said, not ignored: a teacher who mistyped it would otherwise lead nobody, as a student.
            return refused(request, 403, "with a wrong teacher code",
                           "taxi-tui: that is not this classroom's teacher code\n")
        if request.match_info.route.name == "static" and not self._static_file(request.match_info["filename"]):
            raise web.HTTPNotFound()  # textual-serve lists its static folders; a classroom has no use for it
        if request.path == "/ws" and not self.same_origin(request):
            # Another site's page in a student's browser must not open sessions (the cookie would go along).
            return refused(request, 403, f"a websocket from another site's page ({request.headers.get('Origin')!r})",
                           "taxi-tui: a websocket from another site\n")
        response = await handler(request)
        if self.code is not None and request.query.get("code"):
            response.set_cookie(self.cookie, self.code, httponly=True, samesite="Strict")
        if self.teacher_code is not None and request.query.get("teacher"):
            response.set_cookie(self.teacher_cookie, self.teacher_code, httponly=True, samesite="Strict")
        return response

    def _static_file(self, name: str) -> bool:
        """Whether ``name`` is one of textual-serve's files (not a folder, not outside them)."""
        folder = Path(self.statics_path).resolve()
        target = (folder / name).resolve()
        return target.is_relative_to(folder) and target != folder and target.is_file()

    async def _make_app(self) -> web.Application:
        app = await super()._make_app()
        app.middlewares.append(self.guard)
        return app

    # Serving.
    def serve(self, debug: bool = False) -> None:
        """Serve until Ctrl+C or SIGTERM (textual-serve's, with the classroom's log)."""
        self.debug = debug
        loop = asyncio.new_event_loop()
        asyncio.set_event_loop(loop)
        for signum in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(signum, self.request_exit)
        try:
            with classroom_log() as self.log_handler:
                web.run_app(self._make_app(), host=self.host, port=self.port, handle_signals=False, loop=loop,
                            print=lambda *args: None, access_log_class=AccessLog)
        finally:
            asyncio.set_event_loop(None)  # run_app closed it (and with it the signal handlers)

    def request_exit(self) -> None:
        raise GracefulExit()

    async def on_startup(self, app: web.Application) -> None:
        """Quiet start (the command line prints the address and the code itself); the log's count of
        lines left out is said every second."""
        self._ticking = asyncio.create_task(self._tick_log())
        self.zygote = await self._start_zygote()
        if self.teacher_code is not None and self.saves is not None:
            self.saves.mkdir(parents=True, exist_ok=True)
            self.class_db = ClassDB.in_folder(self.saves)
            self.class_db.close_all()  # a restarted server: the last one's tabs are gone, their answers kept

    async def _start_zygote(self) -> Zygote | None:
        """The fork server for the served command (None, and tabs start processes of their own, if
        it cannot be started)."""
        served = self.argv[3] if len(self.argv) > 3 else "play"
        try:
            return await Zygote.start(served, Session.shared_environment(hidden=HIDDEN, debug=self.debug))
        except OSError as exc:
            log.warning("no fork server (%s): each tab starts a process of its own", exc)
            return None

    async def _tick_log(self) -> None:
        while True:
            await asyncio.sleep(1.0)
            self.log_handler.tick()

    async def on_shutdown(self, app: web.Application) -> None:
        """The server is stopping: every session's app with it, none left behind."""
        self._ticking.cancel()
        await asyncio.gather(*(stop_session(s) for s in list(self.sessions)), return_exceptions=True)
        if self.zygote is not None:
            await self.zygote.close()
        if self.class_db is not None:
            self.class_db.close_all()
            self.class_db.close()

    # Sessions.
    async def handle_websocket(self, request: web.Request) -> web.StreamResponse:
        """One browser tab: its own app process, stopped (and if need be killed) when the tab closes."""
        websocket = web.WebSocketResponse(heartbeat=15, timeout=CLOSE_SECONDS)
        if not websocket.can_prepare(request).ok:
            return refused(request, 400, "/ws without a websocket upgrade",
                           "taxi-tui: /ws is the page's websocket; open / in a browser\n")
        if self.open_sessions >= self.max_sessions:
            return refused(request, 503, f"a session beyond the bound of {self.max_sessions}",
                           f"taxi-tui: {self.max_sessions} sessions at once is the limit\n")
        self.open_sessions += 1
        freed = False

        def free() -> None:
            nonlocal freed
            if not freed:
                freed = True
                self.open_sessions -= 1

        try:
            return await self._session(request, websocket, free)
        finally:
            free()

    async def _session(self, request: web.Request, websocket: web.WebSocketResponse,
                       free: Callable[[], None]) -> web.WebSocketResponse:
        width = size(request.query.get("width"), 80)
        height = size(request.query.get("height"), 24)
        service: Session | None = None
        seat = None
        try:
            await websocket.prepare(request)
            environment = self.quota.environment()
            if self.class_db is not None:
                seat = self.class_db.open_session("teacher" if self.teacher(request) else "student")
                environment |= {DB_ENV_VAR: str(self.class_db.path), SESSION_ENV_VAR: str(seat)}
            service = Session(self.command, argv=self.argv, zygote=self.zygote, environment=environment,
                              hidden=HIDDEN, write_bytes=websocket.send_bytes, write_str=websocket.send_str,
                              close=websocket.close, download_manager=self.download_manager, debug=self.debug)
            self.sessions.add(service)
            await service.start(width, height)
            await self._until_either_ends(websocket, service, free)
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
            if seat is not None:
                self.class_db.close_session(seat)
        return websocket

    async def _until_either_ends(self, websocket: web.WebSocketResponse, service: Session,
                                 free: Callable[[], None]) -> None:
        """Relay the tab's messages until the tab closes, or the app ends by itself: then what it
        started is ended, its slot freed, and the tab told why (in the close frame, which the page
        shows), in that order, so a tab opened on hearing it finds the slot free."""
        messages = asyncio.ensure_future(self._process_messages(websocket, service))
        ended = asyncio.ensure_future(service.ended.wait())
        try:
            done, _ = await asyncio.wait((messages, ended), return_when=asyncio.FIRST_COMPLETED)
        finally:
            for task in (messages, ended):
                task.cancel()
            await asyncio.gather(messages, ended, return_exceptions=True)
        if messages in done and messages.exception() is not None:
            raise messages.exception()  # the session's own trouble: said once, by the caller
        if service.ended.is_set() and not websocket.closed:
            reason = await service.why_ended()
            await stop_session(service)
            free()
            if reason is None:
                await websocket.close()
            else:
                log.warning("a session's app ended by itself: %s", reason)
                await websocket.close(code=APP_ENDED, message=reason_frame(reason))

    async def _process_messages(self, websocket: web.WebSocketResponse, app_service: Session) -> None:
        # textual-serve's loop asserts on odd messages; a tab sending garbage is only ignored here.
        try:
            await super()._process_messages(websocket, app_service)
        except (AssertionError, ValueError, KeyError, TypeError, AttributeError) as error:
            log.warning("odd message from a tab, session closed: %s", error)


def same_code(given: str, code: str) -> bool:
    """Whether ``given`` is ``code``, in a time that does not say how much of it was right."""
    return hmac.compare_digest(given.encode(), code.encode())


def refused(request: web.Request, status: int, why: str, text: str) -> web.Response:
    """A refusal, with its one line in the log (and none from the access log)."""
    request[SAID] = True
    log.warning("%s %s %s: %s", request.remote, request.method, request.path, printable(why))
    return web.Response(status=status, text=text)


def describe(server: ClassroomServer, teacher_code_given: bool = False) -> list[str]:
    """What the teacher's terminal says at start: where, who may join, how to stop. A teacher code
    the teacher gave (an option, the environment, a file) is not printed: a terminal's output may
    end in a log (nohup, systemd), and they know it."""
    from urllib.parse import urlsplit

    lines = [f"taxi-tui classroom: open {server.join_url}"]
    if server.code:
        lines.append(f"join code: {server.code} (a browser without it gets 403)")
    if server.teacher_url and teacher_code_given:
        lines.append(f"the presenter (you): open {server.teacher_url_with('YOUR-TEACHER-CODE')} "
                     "with the teacher code you gave in its place")
    elif server.teacher_url:
        lines.append(f"the presenter (you): open {server.teacher_url} (teacher code {server.teacher_code}; "
                     "keep it to yourself)")
    if not is_loopback(server.host):
        lines.append(f"listening on {server.host}: anyone on this network with the code can join. "
                     "No TLS: put it behind a reverse proxy beyond a classroom network.")
    elif not is_loopback(urlsplit(server.public_url).hostname or ""):
        lines.append(f"listening on this machine for {server.public_url} (a reverse proxy in front of it)")
    else:
        lines.append("listening on this machine only (--host to open it to the classroom)")
    lines.append("each browser tab gets its own app; Ctrl+C stops the server")
    return lines
