"""What the exit guard counts as a thread that would hold the interpreter's exit."""

from __future__ import annotations

import asyncio
import threading
import time

from taxi_tui.app import _close
from taxi_tui.exit_guard import lingering_threads


def test_a_closed_loops_idle_executor_threads_do_not_count_as_lingering():
    # The app's thread workers run in its loop's executor; closing the loop tells the idle threads to
    # end, and they do within milliseconds. Counted as lingering, they armed the 0.3 s deadline, and
    # the interpreter's own exit (0.8 s after a lesson) was ended by SIGALRM: "Alarm clock", code 142.
    loop = asyncio.new_event_loop()
    loop.run_until_complete(loop.run_in_executor(None, time.sleep, 0.001))
    _close(loop)
    assert not lingering_threads()


def test_a_busy_thread_still_counts_as_lingering():
    release = threading.Event()
    busy = threading.Thread(target=release.wait, name="busy")
    busy.start()
    try:
        assert lingering_threads()
    finally:
        release.set()
        busy.join()
