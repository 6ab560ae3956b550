"""What the exit guard counts as a thread that would hold the interpreter's exit."""

from __future__ import annotations

import asyncio
import subprocess
import sys
import threading
import time

import pytest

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


FAST_EXIT = """
import atexit, sys, threading, time
from pathlib import Path
from taxi_tui.exit_guard import exit_without_teardown
out = Path(sys.argv[1])
atexit.register(lambda: (out / "atexit").write_text("ran"))

class Torn:
    def __del__(self):
        (out / "teardown").write_text("ran")

torn = Torn()
if sys.argv[2] == "thread":
    threading.Thread(target=lambda: (time.sleep(0.3), (out / "thread").write_text("done"))).start()
exit_without_teardown(3)
"""


@pytest.mark.parametrize("with_thread", [False, True], ids=["nothing left", "a thread running"])
def test_a_finished_command_ends_without_the_interpreters_teardown_unless_a_thread_runs(tmp_path, with_thread):
    # A lesson's q: its app ended in 0.22 s, the interpreter then took 0.4 s freeing everything.
    done = subprocess.run([sys.executable, "-c", FAST_EXIT, str(tmp_path), "thread" if with_thread else "none"],
                          timeout=30)
    assert done.returncode == 3
    assert (tmp_path / "atexit").exists()  # the exit handlers ran either way
    assert (tmp_path / "thread").exists() == with_thread
    assert (tmp_path / "teardown").exists() == with_thread  # the ordinary exit, when a thread runs
