"""Work in processes of its own: a pool of spawned processes that are stopped when asked.

Pure-Python loops (``env.step`` by the hundred thousand) hold the GIL: run beside the app in a
thread, they would slow every frame. In another process they cost the app nothing.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import sys
from typing import Any, Callable, Iterator

#: How often a waiting caller checks whether it should stop.
POLL_SECONDS = 0.1


def in_processes(fn: Callable[[Any], Any], jobs: list, workers: int,
                 should_stop: Callable[[], bool] | None = None) -> Iterator[Any]:
    """``fn(job)`` for each job in a pool of ``workers`` spawned processes, as they finish (in any
    order); the pool is terminated when the caller stops early, a job fails, or ``should_stop`` says so.
    ``fn`` must be a module-level function (it is imported by name in the workers)."""
    # spawn, not fork: forking a process with threads (the TUI's) is unsafe.
    ctx = multiprocessing.get_context("spawn")
    with _usable_stderr():
        pool = ctx.Pool(workers, initializer=_quiet_worker)
    try:
        pending = pool.imap_unordered(fn, jobs)
        for _ in range(len(jobs)):
            while True:
                if should_stop is not None and should_stop():
                    return
                try:
                    item = pending.next(timeout=POLL_SECONDS)
                    break
                except multiprocessing.TimeoutError:
                    continue
            yield item
    finally:
        pool.terminate()
        pool.join()


@contextlib.contextmanager
def _usable_stderr() -> Iterator[None]:
    """Starting processes hands the resource tracker ``sys.stderr.fileno()``; under the app that
    stream is Textual's capture, whose fileno is -1 (``bad value(s) in fds_to_keep``). Give it
    /dev/null while the pool starts: the tracker then writes nowhere near the app's screen."""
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
