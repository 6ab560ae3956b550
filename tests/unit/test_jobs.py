"""The job runner: results as in this process, stopped at once, nothing left behind, never outlives its parent.

The jobs are builtins (``math.factorial``, ``time.sleep``): a spawned worker imports its function by
name, and these need no test module on its path.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from taxi_tui.engine.jobs import JobError, in_a_process, in_processes
from taxi_tui.engine.rl.search import SearchSpace, run_search
from taxi_tui.probes.procfs import alive, children_of

pytestmark = pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to find the workers")


def _workers() -> list[int]:
    """This process's children but the resource tracker (it serves every spawn of the process)."""
    return [pid for pid in children_of(os.getpid())
            if b"resource_tracker" not in Path(f"/proc/{pid}/cmdline").read_bytes()]


def _stop_after(seconds: float):
    start: list[float] = []

    def stop() -> bool:
        start or start.append(time.monotonic())
        return time.monotonic() - start[0] > seconds

    return stop


def test_results_are_those_of_this_process():
    jobs = list(range(12))
    assert sorted(in_processes(math.factorial, jobs, 3)) == [math.factorial(n) for n in jobs]
    assert in_a_process(math.sqrt, 16.0) == 4.0
    assert not _workers()


def test_a_failing_job_raises_its_own_exception_and_stops_the_rest():
    with pytest.raises(ValueError, match="math domain error"):
        list(in_processes(math.sqrt, [-1.0, 4.0, 9.0], 2))
    assert not _workers()


def test_a_worker_that_dies_is_an_error_not_a_hang():
    t0 = time.monotonic()
    with pytest.raises(JobError, match="ended before it answered"):
        in_a_process(os._exit, 3)
    assert time.monotonic() - t0 < 10 and not _workers()


def test_stop_mid_run_ends_every_worker_within_a_second():
    answers = in_processes(time.sleep, [60] * 4, 2, should_stop=_stop_after(1.0))
    t0 = time.monotonic()
    assert list(answers) == []
    assert time.monotonic() - t0 < 1.0 + 1.0  # the second of work, then at most a second to stop
    assert not _workers()


def test_a_single_job_stopped_returns_none_at_once():
    t0 = time.monotonic()
    assert in_a_process(time.sleep, 60, should_stop=_stop_after(0.5)) is None
    assert time.monotonic() - t0 < 1.5 and not _workers()


def test_leaving_the_loop_early_kills_the_workers():
    answers = in_processes(time.sleep, [0.1, 60, 60], 2)
    assert next(answers) is None
    t0 = time.monotonic()
    answers.close()
    assert time.monotonic() - t0 < 1.0 and not _workers()


def test_workers_die_with_their_parent():
    code = ("import time\nfrom taxi_tui.engine.jobs import in_processes\n"
            "list(in_processes(time.sleep, [60, 60], 2))\n")
    parent = subprocess.Popen([sys.executable, "-c", code])
    try:
        deadline = time.monotonic() + 30
        while len(children_of(parent.pid)) < 3 and time.monotonic() < deadline:  # two workers and the tracker
            time.sleep(0.05)
        family = children_of(parent.pid)
        assert len(family) >= 3, "the workers did not start"
    finally:
        parent.kill()
        parent.wait(timeout=10)
    # A worker looks every 0.1 s (0.1-0.6 s measured, on a loaded machine); the margin is for the load.
    deadline = time.monotonic() + 3.0
    while any(map(alive, family)) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not any(map(alive, family))


def test_a_search_on_workers_equals_the_search_in_this_process():
    space = SearchSpace(episodes=200, alphas=(0.5, 1.0), gammas=(0.9,), epsilons=(0.5,), seeds=2)

    def rows(workers: int) -> list[dict]:
        return [{k: v for k, v in row.to_json().items() if k != "train_seconds"}
                for row in run_search(space, workers=workers)]

    assert rows(2) == rows(1)
    assert not _workers()
