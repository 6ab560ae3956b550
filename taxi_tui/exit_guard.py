"""The app's last resort: once it is ending, the process is gone within a bounded time.

When the terminal has gone (SIGHUP, or a hang-up on its file, POLLHUP, which needs no signal) there
is nothing to restore, and Textual's shutdown would block for ever writing to it through a bounded
queue: the app's worker processes are killed and the process ends at once (:meth:`ExitGuard.end_now`).
After q or SIGTERM the terminal is restored the ordinary way, but the interpreter's exit joins every
worker thread, and one busy in a long computation would hold it: a daemon thread kills the worker
processes and ends the process by force if it has not ended by its deadline.
A thread needs the GIL, which a busy extension can hold: a kernel timer (SIGALRM, left at its
default, which ends the process) backs the thread up, a little later, where the platform has one.

Nothing here takes a lock: :meth:`ExitGuard.arm` is called from signal handlers.
"""

from __future__ import annotations

import math
import os
import select
import signal
import sys
import threading
import time

#: The exit code of a hang-up, as of SIGHUP (128 + 1).
HANGUP_CODE = 129
#: After q or SIGTERM, with a terminal to restore (which takes milliseconds).
ENDING_SECONDS = 2.0
#: After the app has ended and restored the terminal: what is left is a busy worker thread.
LINGER_SECONDS = 0.3
#: How long after the thread's deadline the kernel's timer ends the process, if the thread could not.
BACKSTOP_SECONDS = 0.1
#: How long threads the interpreter's exit would wait for get to end before they count as lingering.
SETTLE_SECONDS = 0.1


class ExitGuard:
    """A watchdog thread with one deadline (none until :meth:`arm`), watching the terminal for a hang-up."""

    def __init__(self) -> None:
        self.deadline = math.inf
        self.code = 1
        self._timer = False
        self._wake_read, self._wake_write = os.pipe()
        os.set_blocking(self._wake_write, False)

    def start(self, tty: int | None) -> None:
        """Start watching; ``tty``: the terminal's file descriptor (None: no hang-up to watch).
        On the main thread, the kernel's timer backs the watchdog up."""
        if hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGALRM, signal.SIG_DFL)
            self._timer = True
        threading.Thread(target=self._watch, args=(tty,), name="taxi-tui-exit-guard", daemon=True).start()

    def arm(self, seconds: float, code: int) -> None:
        """End the process with ``code`` in ``seconds`` unless it ends first (an earlier deadline stays)."""
        deadline = time.monotonic() + seconds
        if deadline < self.deadline:
            self.code = code
            self.deadline = deadline
            if self._timer:
                signal.setitimer(signal.ITIMER_REAL, seconds + BACKSTOP_SECONDS)
        self._wake()

    def disarm(self) -> None:
        """No deadline (the app ended in time and the process goes on)."""
        self.deadline = math.inf
        if self._timer:
            signal.setitimer(signal.ITIMER_REAL, 0)
        self._wake()

    def _wake(self) -> None:
        try:
            os.write(self._wake_write, b"!")
        except OSError:
            pass  # the pipe is full: the guard is awake already

    def _watch(self, tty: int | None) -> None:
        poller = select.poll()
        poller.register(self._wake_read, select.POLLIN)
        if tty is not None:
            poller.register(tty, select.POLLHUP | select.POLLERR)
        while True:
            left = self.deadline - time.monotonic()
            if left <= 0:
                self.end_now(self.code)
            for fd, _ in poller.poll(None if math.isinf(left) else max(1, int(left * 1000))):
                if fd == self._wake_read:
                    os.read(self._wake_read, 512)
                else:
                    self.end_now(HANGUP_CODE, flush=False)

    def end_now(self, code: int, flush: bool = True) -> None:
        """Kill the worker processes, then end the process with ``code`` (no ``finally`` runs);
        ``flush``: write out what stdout and stderr hold first (not to a terminal that has gone)."""
        # Looked up, not imported: a process that never started a job has none to kill, and the
        # first frame need not wait for multiprocessing to load.
        jobs = sys.modules.get("taxi_tui.engine.jobs")
        if jobs is not None:
            jobs.kill_all()
        for stream in (sys.stdout, sys.stderr) if flush else ():
            if stream is not sys.__stdout__ and stream is not sys.__stderr__:
                continue  # Textual's capture, still set: flushing it would call into the app
            try:
                stream.flush()
            except (OSError, ValueError, AttributeError):
                pass
        os._exit(code)


def lingering_threads(settle: float = SETTLE_SECONDS) -> bool:
    """Whether a thread the interpreter's exit would wait for is still running ``settle`` seconds on.

    The app's thread workers run in its loop's executor, whose idle threads end within milliseconds
    of the loop's close: counted at once, they armed the short deadline after every run that had
    used one, and the interpreter's own exit (0.8 s after a lesson) was then ended by the kernel's
    timer ("Alarm clock", exit code 142, after a plain q)."""
    main = threading.main_thread()
    deadline = time.monotonic() + settle
    for thread in threading.enumerate():
        if thread.is_alive() and not thread.daemon and thread is not main:
            thread.join(max(0.0, deadline - time.monotonic()))
    return any(t.is_alive() and not t.daemon and t is not main for t in threading.enumerate())


def exit_without_teardown(code: int) -> None:
    """End the process once its command is done, without the interpreter's own teardown, when
    nothing is left for it to wait for (no thread it would join, no child process of ours).

    Freeing every object of Textual, numpy, gymnasium and numba took 0.4 s after a lesson's q, whose
    app had ended in 0.22 s: twice the app's own time, and over the second under load. The exit
    handlers (``atexit``, which flush and clean up) run first, and stdout and stderr are flushed.
    With a thread or a child still running it is the ordinary exit, which waits for them.
    """
    import atexit

    processes = sys.modules.get("multiprocessing")  # looked up: a command that started none has not loaded it
    run_exit_handlers = getattr(atexit, "_run_exitfuncs", None)  # CPython's, which its own exit calls
    if lingering_threads(0.0) or run_exit_handlers is None or (processes is not None and processes.active_children()):
        sys.exit(code)
    run_exit_handlers()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError, AttributeError):
            pass
    os._exit(code)
