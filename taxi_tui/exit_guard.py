"""The app's last resort: once it is ending, the process is gone within a bounded time.

Textual's shutdown writes to the terminal through a bounded queue, and with the terminal gone that
write can block for ever; the interpreter's exit then joins every worker thread, and one busy in
a long computation holds it. So an ending is asked for the ordinary way, and a daemon thread kills
the app's worker processes and ends the process by force if it has not ended by its deadline.
The same thread notices the terminal hanging up (POLLHUP on its file), which needs no signal.

Nothing here takes a lock: :meth:`ExitGuard.arm` is called from signal handlers.
"""

from __future__ import annotations

import math
import os
import select
import sys
import threading
import time
from collections.abc import Callable

from taxi_tui.engine import jobs

#: Once the terminal is gone (SIGHUP, a hang-up): nothing is left to restore.
GONE_SECONDS = 0.8
#: After q or SIGTERM, with a terminal to restore (which takes milliseconds).
ENDING_SECONDS = 2.0
#: After the app has ended and restored the terminal: what is left is a busy worker thread.
LINGER_SECONDS = 0.3


class ExitGuard:
    """A watchdog thread with one deadline (none until :meth:`arm`), watching ``tty`` for a hang-up.

    Args:
        on_hangup: called (on the guard's thread) when the terminal hangs up.
    """

    def __init__(self, on_hangup: Callable[[], None]) -> None:
        self.on_hangup = on_hangup
        self.deadline = math.inf
        self.code = 1
        self._wake_read, self._wake_write = os.pipe()
        os.set_blocking(self._wake_write, False)

    def start(self, tty: int | None) -> None:
        """Start watching; ``tty``: the terminal's file descriptor (None: no hang-up to watch)."""
        threading.Thread(target=self._watch, args=(tty,), name="taxi-tui-exit-guard", daemon=True).start()

    def arm(self, seconds: float, code: int) -> None:
        """End the process with ``code`` in ``seconds`` unless it ends first (an earlier deadline stays)."""
        deadline = time.monotonic() + seconds
        if deadline < self.deadline:
            self.code = code
            self.deadline = deadline
        self._wake()

    def disarm(self) -> None:
        """No deadline (the app ended in time and the process goes on)."""
        self.deadline = math.inf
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
                self._end()
            for fd, _ in poller.poll(None if math.isinf(left) else max(1, int(left * 1000))):
                if fd == self._wake_read:
                    os.read(self._wake_read, 512)
                else:
                    poller.unregister(fd)
                    self.on_hangup()

    def _end(self) -> None:
        jobs.kill_all()
        for stream in (sys.stdout, sys.stderr):
            if stream is not sys.__stdout__ and stream is not sys.__stderr__:
                continue  # Textual's capture, still set: flushing it would call into the app
            try:
                stream.flush()
            except (OSError, ValueError, AttributeError):
                pass
        os._exit(self.code)


def lingering_threads() -> bool:
    """Whether a thread the interpreter's exit would wait for is still running."""
    main = threading.main_thread()
    return any(t.is_alive() and not t.daemon and t is not main for t in threading.enumerate())
