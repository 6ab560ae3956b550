"""Work in processes of its own, that can always be stopped at once and that end with their parent.

Pure-Python loops (``env.step`` by the hundred thousand) hold the GIL: run beside the app in a
thread, they would slow every frame. In another process they cost the app nothing.

No ``multiprocessing.Pool``: its ``terminate`` joins a task-handler thread that can stay blocked
writing jobs to workers that are already dead, and the app's shutdown hung there. Here each worker
is one spawned process with a pipe of its own; it is handed a job only when it has said it is idle
(so no write to it can block), every wait has a timeout, and stopping kills the processes (SIGTERM,
then SIGKILL after :data:`GRACE_SECONDS`). A worker also watches its parent and exits when the
parent is gone, however the parent ended.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import sys
import threading
import time
import weakref
from multiprocessing.connection import Connection, wait
from typing import Any, Callable, Iterator

from taxi_tui.engine.errors import TaxiTuiError

#: How often a waiting caller checks whether it should stop, and a worker whether its parent lives.
POLL_SECONDS = 0.1
#: How long a stopped worker has to end on SIGTERM before it is sent SIGKILL.
GRACE_SECONDS = 0.2

_READY = "ready"
#: The crews of the calls still running, for :func:`kill_all`.
_LIVE: weakref.WeakSet[_Crew] = weakref.WeakSet()


class JobError(TaxiTuiError):
    """A worker process died before it answered, or a job's exception could not be sent back."""


def in_a_process(fn: Callable[[Any], Any], job: Any, should_stop: Callable[[], bool] | None = None) -> Any:
    """``fn(job)`` in one spawned process; None when ``should_stop`` answered True first (the
    process is killed then). ``fn`` must be a module-level function (it is imported by name).

    Raises:
        Exception: what ``fn`` raised, or :class:`JobError` when the process died.
    """
    with contextlib.closing(in_processes(fn, [job], 1, should_stop)) as answers:
        return next(answers, None)


def in_processes(fn: Callable[[Any], Any], jobs: list, workers: int,
                 should_stop: Callable[[], bool] | None = None) -> Iterator[Any]:
    """``fn(job)`` for each job on at most ``workers`` spawned processes, yielded as they finish (in
    any order). The processes are killed when the caller stops iterating, a job fails, or
    ``should_stop`` (polled every :data:`POLL_SECONDS`) answers True.

    Raises:
        Exception: what a job raised, or :class:`JobError` when a worker died.
    """
    if not jobs or (should_stop is not None and should_stop()):
        return
    crew = _Crew(fn, min(max(1, workers), len(jobs)))
    try:
        yield from crew.run(list(jobs), should_stop)
    finally:
        crew.kill()


def kill_all() -> None:
    """SIGKILL the workers of every call still running, without waiting: a program's last act
    before it ends by force (``os._exit``), which no ``finally`` survives."""
    for crew in list(_LIVE):
        for process in list(crew.processes):
            with contextlib.suppress(Exception):  # closed or never started: nothing to kill
                process.kill()


class _Crew:
    """The worker processes of one call, each with its pipe."""

    def __init__(self, fn: Callable[[Any], Any], size: int) -> None:
        # spawn, not fork: forking a process with threads (the TUI's) is unsafe.
        ctx = multiprocessing.get_context("spawn")
        self.processes: list[multiprocessing.process.BaseProcess] = []
        self.pipes: dict[Connection, multiprocessing.process.BaseProcess] = {}
        _LIVE.add(self)
        try:
            with _usable_stderr():
                for _ in range(size):
                    mine, theirs = ctx.Pipe()
                    process = ctx.Process(target=_serve, args=(theirs, fn, os.getpid()), daemon=True)
                    self.processes.append(process)
                    self.pipes[mine] = process
                    process.start()
                    theirs.close()
        except BaseException:
            self.kill()
            raise

    def run(self, jobs: list, should_stop: Callable[[], bool] | None) -> Iterator[Any]:
        todo = list(reversed(jobs))
        running = 0
        while todo or running:
            if should_stop is not None and should_stop():
                return
            for conn in wait(list(self.pipes), timeout=POLL_SECONDS):
                message = self._receive(conn)
                answered = not isinstance(message, str)  # the first message only says the worker is ready
                running -= answered
                if todo:
                    conn.send(todo.pop())  # the worker is idle, reading: this write cannot block
                    running += 1
                else:
                    del self.pipes[conn]
                    conn.close()  # the idle worker reads end-of-file and exits
                if answered:
                    ok, value = message
                    if not ok:
                        raise value
                    yield value

    def _receive(self, conn: Connection) -> Any:
        try:
            return conn.recv()
        except (EOFError, OSError):
            process = self.pipes[conn]
            process.join(GRACE_SECONDS)
            raise JobError(f"a worker process ended before it answered (exit code {process.exitcode})") from None
        except Exception as exc:  # noqa: BLE001 - an answer that does not unpickle here
            raise JobError(f"a worker's answer could not be read: {type(exc).__name__}: {exc}") from None

    def kill(self) -> None:
        """End every worker within about ``2 * GRACE_SECONDS``; never waits longer."""
        for conn in self.pipes:
            conn.close()
        self.pipes.clear()
        started = [p for p in self.processes if p.pid is not None]
        for process in started:
            if process.is_alive():
                process.terminate()
        deadline = time.monotonic() + GRACE_SECONDS
        for process in started:
            process.join(max(0.0, deadline - time.monotonic()))
        for process in started:
            if process.is_alive():
                process.kill()
                process.join(GRACE_SECONDS)
        for process in started:
            if process.exitcode is not None:
                process.close()
        self.processes.clear()


def _serve(conn: Connection, fn: Callable[[Any], Any], parent: int) -> None:
    """A worker: say it is idle, run each job it is handed, until its pipe closes or its parent goes."""
    _quiet_worker()
    # Ctrl-C reaches the whole process group; the parent decides, and kills its workers.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    try:
        conn.send(_READY)
        while True:
            try:
                job = conn.recv()
            except (EOFError, OSError):
                return
            try:
                answer = (True, fn(job))
            except Exception as exc:  # noqa: BLE001 - the parent raises it
                answer = (False, exc)
            try:
                conn.send(answer)
            except (BrokenPipeError, ConnectionError):
                raise
            except Exception as exc:  # noqa: BLE001 - an answer that does not pickle: nothing was written
                conn.send((False, JobError(f"a job's answer could not be sent back: {type(exc).__name__}: {exc}")))
    except (BrokenPipeError, ConnectionError):
        return


def _watch_parent(parent: int) -> None:
    """Exit when the parent is gone (its children are handed to another process then)."""
    while os.getppid() == parent:
        time.sleep(POLL_SECONDS)
    os._exit(1)


@contextlib.contextmanager
def _usable_stderr() -> Iterator[None]:
    """Starting processes hands the resource tracker ``sys.stderr.fileno()``; under the app that
    stream is Textual's capture, whose fileno is -1 (``bad value(s) in fds_to_keep``). Give it
    /dev/null while the processes start: the tracker then writes nowhere near the app's screen."""
    try:
        usable = sys.stderr is not None and sys.stderr.fileno() >= 0
    except (AttributeError, OSError, ValueError):
        usable = False
    if usable:
        yield
        return
    saved = sys.stderr
    with open(os.devnull, "w") as devnull:
        sys.stderr = devnull
        try:
            yield
        finally:
            sys.stderr = saved


def _quiet_worker() -> None:
    """A worker's prints and warnings go nowhere: under the app they would write over its screen."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, 1)
    os.dup2(devnull, 2)
    os.close(devnull)
