"""The classroom's fork server (a "zygote"): one process, started with the server, that imports once
what every tab's app needs (Textual and its web driver, numpy, gymnasium, the app, its screens and
widgets, the served command) and then forks a child per tab that runs the app at once. A new Python
per tab spends most of its first second importing all of that again; sixty tabs opened together
pay it sixty times over on two cores.

``python -m taxi_tui.classroom.zygote FD COMMAND ROOM``: ``FD`` is a ``SOCK_SEQPACKET`` socket to
the server (:mod:`taxi_tui.classroom.forked` holds the other end), ``COMMAND`` the served command,
``ROOM`` blanks: room for each child's own command line in /proc (the zygote's environment has room
for the child's too, in ``TAXI_TUI_ZYGOTE_ROOM``). One
message each way at a time, JSON:

- the server asks ``{"argv": [...], "env": {...}, "cwd": ...}`` with the tab's stdin, stdout and
  stderr pipes passed along (``SCM_RIGHTS``);
- the zygote answers ``{"started": PID}`` (the child leads a process session of its own by then),
  or ``{"refused": WHY}``; and, when a child ends, ``{"ended": PID, "code": CODE}`` (negative for
  a signal, as :mod:`asyncio.subprocess` says it), since the zygote, not the server, is its parent.

The zygote ends when the server's end of the socket closes. It never starts a thread (a fork copies
only the forking thread; a lock another thread held would stay held in the child for ever).
"""

from __future__ import annotations

import errno
import json
import os
import select
import signal
import socket
import sys
from dataclasses import dataclass

#: The largest message (a tab's environment and command line, with room to spare).
MESSAGE_BYTES = 1 << 18
#: The descriptors a request brings: the tab's stdin, stdout and stderr.
FDS = 3
#: What tells numpy's BLAS libraries how many threads to start.
BLAS_THREADS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: How a request's argv starts for the zygote to run it: the app itself, ``python -m taxi_tui``.
APP_ARGV = (sys.executable, "-m", "taxi_tui")


@dataclass(frozen=True)
class Request:
    """What a child runs: the command line's arguments after ``taxi-tui``, the environment, the
    folder, and the tab's pipes (stdin, stdout, stderr)."""

    args: tuple[str, ...]
    env: dict[str, str]
    cwd: str
    fds: tuple[int, int, int]


def preload(command: str) -> None:
    """Import what a tab's app imports on its way to its first frame (its lazy imports too), and
    compute what each tab of a lesson would compute alike."""
    import importlib
    import pkgutil

    import taxi_tui.screens
    import taxi_tui.widgets

    names = ["taxi_tui.__main__", f"taxi_tui.cli.{command}", "taxi_tui.app", "textual.drivers.web_driver",
             "numpy", "gymnasium.envs.toy_text", "taxi_tui.engine.rl.bulk"]
    for package in (taxi_tui.screens, taxi_tui.widgets):
        names += [f"{package.__name__}.{info.name}" for info in pkgutil.iter_modules(package.__path__)]
    for name in names:
        importlib.import_module(name)
    from taxi_tui.cli.parser import build_parser

    build_parser(command)
    if command == "lesson":
        from taxi_tui.engine.rl.envs import EnvConfig
        from taxi_tui.engine.teaching.lesson import load_pages, optimum_table

        # Every tab of a class computed the same exact optimum (33 ms) for the pages that show it:
        # computed here, each child has it from the fork. So are the lesson's pages' bounds, parsed
        # once (a teacher's own pages are checked again by each tab: they may have changed).
        optimum_table(EnvConfig())
        load_pages()


def serve(channel: socket.socket) -> Request:
    """Answer the server's requests until it goes (then exit); returns only in a child, with its request."""
    wake_read, wake_write = os.pipe2(os.O_NONBLOCK | os.O_CLOEXEC)
    signal.set_wakeup_fd(wake_write)
    signal.signal(signal.SIGCHLD, lambda *_: None)  # a handler, so the wakeup descriptor hears of it
    poller = select.poll()  # not epoll: a poll object holds no descriptor for the children to inherit
    poller.register(channel, select.POLLIN)
    poller.register(wake_read, select.POLLIN)
    while True:
        try:
            events = poller.poll()
        except InterruptedError:
            continue
        for fd, _ in events:
            if fd == wake_read:
                while _drained(wake_read):
                    pass
                _report_ended(channel)
                continue
            request = _receive(channel)
            if request is None:
                sys.exit(0)  # the server has gone; its tabs' apps end as their pipes close
            if isinstance(request, str):
                _send(channel, {"refused": request})
                continue
            try:
                pid = _fork(request)
            except OSError as exc:  # no more processes: this tab is refused, the zygote stays
                pid = -1
                _send(channel, {"refused": f"cannot fork: {exc.strerror or exc}"})
            if pid == 0:
                signal.set_wakeup_fd(-1)
                signal.signal(signal.SIGCHLD, signal.SIG_DFL)
                for own in (wake_read, wake_write):
                    os.close(own)
                channel.close()
                return request
            for fd_ in request.fds:
                os.close(fd_)
            if pid > 0:
                _send(channel, {"started": pid})
        _report_ended(channel)  # a child may have ended before its SIGCHLD had a handler to wake


def _drained(fd: int) -> bool:
    try:
        return bool(os.read(fd, 512))
    except BlockingIOError:
        return False


def _receive(channel: socket.socket) -> Request | str | None:
    """The next request; a string says why it cannot be run; None: the server has gone."""
    try:
        data, fds, _, _ = socket.recv_fds(channel, MESSAGE_BYTES, FDS)
    except ConnectionResetError:
        return None
    if not data:
        return None
    try:
        asked = json.loads(data)
        argv, env, cwd = list(asked["argv"]), dict(asked["env"]), str(asked["cwd"])
    except (ValueError, KeyError, TypeError) as exc:
        for fd in fds:
            os.close(fd)
        return f"not a request: {exc}"
    if len(fds) != FDS or tuple(argv[:len(APP_ARGV)]) != APP_ARGV:
        for fd in fds:
            os.close(fd)
        return "a request runs python -m taxi_tui with three pipes"
    return Request(tuple(argv[len(APP_ARGV):]), env, cwd, tuple(fds))


def _fork(request: Request) -> int:
    """Fork the child for ``request``; in the zygote, once the child leads its own session (so that
    the server can stop its process group as soon as it hears the pid)."""
    ready_read, ready_write = os.pipe2(os.O_CLOEXEC)
    pid = os.fork()
    if pid == 0:
        os.close(ready_read)
        os.setsid()
        os.close(ready_write)  # the zygote's read below ends here
        return 0
    os.close(ready_write)
    os.read(ready_read, 1)
    os.close(ready_read)
    return pid


def _report_ended(channel: socket.socket) -> None:
    """Tell the server of every child that has ended (reaping them)."""
    while True:
        try:
            pid, status = os.waitpid(-1, os.WNOHANG)
        except ChildProcessError:
            return
        if pid == 0:
            return
        _send(channel, {"ended": pid, "code": os.waitstatus_to_exitcode(status)})


def _send(channel: socket.socket, message: dict) -> None:
    try:
        channel.sendall(json.dumps(message).encode())
    except OSError as exc:
        if exc.errno not in (errno.EPIPE, errno.ECONNRESET):
            raise
        sys.exit(0)  # the server has gone


def become(request: Request) -> int:
    """In the child: take the tab's pipes, environment and folder, and run the app as
    ``python -m taxi_tui ARGS`` would; its exit code."""
    for target, fd in enumerate(request.fds):
        os.dup2(fd, target)
        os.close(fd)
    os.environ.clear()  # the C library's environ no longer points into the zygote's: it may be rewritten
    os.environ.update(request.env)
    shown = _areas()
    _rewrite(*shown["environ"], [f"{name}={value}" for name, value in request.env.items()])
    _rewrite(*shown["cmdline"], [*APP_ARGV, *request.args])
    os.chdir(request.cwd)
    import numpy

    # The random module reseeds itself in a fork's child; numpy's global generator does not (the
    # app keeps to its own seeded generators, but a library's use of the global one must not be
    # the same in every tab).
    numpy.random.seed()
    import taxi_tui.__main__ as entry

    sys.argv = [entry.__file__, *request.args]
    return entry.main(list(request.args))


def threads() -> int:
    """How many threads this process has (the native ones too, which :mod:`threading` does not see)."""
    return len(os.listdir("/proc/self/task"))


def _areas() -> dict[str, tuple[int, int]]:
    """Where this process's command line and initial environment are, which is what /proc (``ps``,
    and whoever looks at a tab's app from outside) shows of it."""
    with open("/proc/self/stat") as stat:
        fields = [int(f) for f in stat.read().rsplit(")", 1)[1].split()[45:49]]
    return {"cmdline": (fields[0], fields[1]), "environ": (fields[2], fields[3])}


def _rewrite(start: int, end: int, items: list[str]) -> bool:
    """Show ``items`` in /proc in place of what the zygote started with (as setproctitle does): a
    child's environment and command line are then its own there too. The zygote starts with room for
    them; when they do not fit, the zygote's are left (and False)."""
    import ctypes

    data = b"".join(item.encode("utf-8", "surrogateescape") + b"\0" for item in items)
    if len(data) > end - start:
        return False
    ctypes.memmove(start, data.ljust(end - start, b"\0"), end - start)
    return True


def main(argv: list[str]) -> int:
    """The zygote: preload, tell the server it is ready, then serve; in each child, run its app."""
    channel = socket.socket(fileno=int(argv[1]))
    # OpenBLAS starts a pool of threads when numpy is imported, unless told one is enough: a fork
    # would copy none of them. The children compute with one, which sixty tabs on two cores do anyway.
    for name in BLAS_THREADS:
        os.environ[name] = "1"
    preload(argv[2])
    if threads() != 1:
        sys.exit(f"taxi-tui's fork server: {threads()} threads after its imports, where a fork needs one")
    import gc

    # What the imports made is shared with every child; freezing it keeps the collector from
    # touching (and so copying) those pages in each child.
    gc.freeze()
    _send(channel, {"ready": os.getpid()})
    code = become(serve(channel))  # in a child, once its app has ended
    from taxi_tui.exit_guard import exit_without_teardown

    exit_without_teardown(code)  # a tab closing spent 0.4 s of a core freeing what the fork shared
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv))
