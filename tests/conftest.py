"""Shared test set-up: every test gets its own saves folder, so none touches ./saves; deterministic,
read-only Q-tables for the app's tests, computed once per run for all the workers; and one numba
cache for the whole run."""

import fcntl
import gc
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

#: The numba cache this run made (None when the caller chose one with NUMBA_CACHE_DIR).
_numba_cache: dict[str, object] = {}
#: Files the warm-up holds locked: until the model-free kernel (the one most tests run) is in the
#: run's cache, and until every family is.
MODEL_FREE, WARMING = "model-free.lock", "warming.lock"
#: The warm-up: the model-free kernel, its lock let go (its descriptor is argv[1]), then the planners.
_WARM_UP = """
import os, sys
from taxi_tui.engine.rl.bulk import warm_up
warm_up("q-learning")
os.close(int(sys.argv[1]))
warm_up("dyna-q")
warm_up("prioritized-sweeping")
"""


def pytest_configure(config):
    """Compile the kernels once per run, into a folder of its own, while the tests are collected.

    Without this numba writes its cache into the package (a test run should not), and each xdist
    worker would compile the kernels itself. Workers inherit the variable from the controller,
    which starts them after this hook; a worker that needs a kernel before the warm-up has saved
    it compiles it as it would anyway, unless it waits (:func:`warm_kernel_cache`,
    :func:`model_free_kernel`).
    """
    # A young collection every 10,000 new objects, not 700: a UI test makes millions, and each
    # tenth young round that survives climbs to a full one (see _freeze_what_lasts).
    gc.set_threshold(10_000, 10, 10)
    if hasattr(config, "workerinput") or "NUMBA_CACHE_DIR" in os.environ:
        return
    folder = Path(tempfile.mkdtemp(prefix="taxi-tui-numba-"))
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    # The warm-up inherits the locked files, and so holds each lock until it closes the file or
    # ends, however it ends.
    with open(folder / MODEL_FREE, "w") as first, open(folder / WARMING, "w") as every:
        for lock in (first, every):
            fcntl.flock(lock, fcntl.LOCK_EX)
        warm = subprocess.Popen([sys.executable, "-c", _WARM_UP, str(first.fileno())], stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, pass_fds=(first.fileno(), every.fileno()))
    _numba_cache.update(folder=str(folder), warm=warm)


def pytest_unconfigure(config):
    warm = _numba_cache.pop("warm", None)
    if warm is not None:
        if warm.poll() is None:
            warm.kill()
        warm.wait()
        del os.environ["NUMBA_CACHE_DIR"]
        shutil.rmtree(_numba_cache.pop("folder"), ignore_errors=True)


def _warmed(name: str) -> Path:
    """The run's numba cache once the warm-up has let go of its lock ``name`` (at most two
    minutes' wait: past that, a test compiles what it needs itself)."""
    folder = Path(os.environ["NUMBA_CACHE_DIR"])
    if (folder / name).exists():
        deadline = time.monotonic() + 120
        with open(folder / name) as lock:
            while time.monotonic() < deadline:
                try:
                    fcntl.flock(lock, fcntl.LOCK_SH | fcntl.LOCK_NB)
                    break
                except BlockingIOError:
                    time.sleep(0.05)
    return folder


@pytest.fixture(scope="session")
def warm_kernel_cache() -> Path:
    """The run's numba cache, once the warm-up has compiled every kernel family into it. For tests
    that would otherwise compile a family while the warm-up does, or in both workers at once:
    waiting costs less than compiling again."""
    return _warmed(WARMING)


@pytest.fixture(scope="session")
def model_free_kernel() -> Path:
    """The run's numba cache, once the warm-up has compiled the model-free kernel into it."""
    return _warmed(MODEL_FREE)


def read_only(q):
    """``q`` made read-only in place: a table shared by many tests is no test's to change."""
    q.setflags(write=False)
    return q


def made_once(tmp_path_factory, name: str, make) -> Path:
    """The file ``name``, written by ``make(path)`` in the first xdist worker that asks for it and
    read by the others (a session fixture is set up once per worker; the workers of one run share
    the parent of their base temporary folders, and a lock makes one that asks meanwhile wait).
    A file of the project's own formats, never a pickle: nothing read from disk is code."""
    root = tmp_path_factory.getbasetemp()
    if "PYTEST_XDIST_WORKER" in os.environ:
        root = root.parent
    path = root / name
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not path.exists():
            make(path)
    return path


@pytest.fixture(autouse=True)
def _freeze_what_lasts():
    """After each test, its garbage collected and what outlives it frozen (modules imported on
    demand such as numba's, the session's fixtures, Textual's caches): the collector's full rounds
    then walk only what the test running makes. Unfrozen, those rounds walked everything every
    test before had left, half a second each, dozens of times a run: a fifth of a worker's time.
    Textual's ``StylesCache.get_inner_outer`` is an ``lru_cache`` on a method, whose keys keep the
    last 1,024 widgets alive with every line each drew: let go of them first."""
    yield
    from textual._styles_cache import StylesCache  # the cache is Textual's own, in no public module

    StylesCache.get_inner_outer.cache_clear()
    gc.collect()
    gc.freeze()


@pytest.fixture(autouse=True)
def isolated_saves(tmp_path, monkeypatch):
    folder = tmp_path / "saves"
    monkeypatch.setenv("TAXI_TUI_SAVES", str(folder))
    return folder


@pytest.fixture(scope="session")
def optimal_qtable(tmp_path_factory):
    """Taxi-v4's exact optimal Q (value iteration): a Q-table without training, the same on every run."""
    from taxi_tui.engine.files.storage import load_qtable, save_qtable
    from taxi_tui.engine.rl.envs import EnvConfig, make_env
    from taxi_tui.engine.rl.evaluate import value_iteration
    from taxi_tui.engine.rl.model import compile_model

    config = EnvConfig()

    def save(path):
        q = value_iteration(compile_model(make_env(config)), config.time_limit()).q
        save_qtable(path, q, {"env": config.to_json(), "train": None})

    table = load_qtable(made_once(tmp_path_factory, "qtable-optimal.npz", save), expect_env=config)
    read_only(table.q)
    return table


@pytest.fixture(scope="session")
def lesson_materials(tmp_path_factory, model_free_kernel):
    """What the lesson computes when it opens (the tutorial's table, the comparison with it, three
    runs), computed in the test's process (the lesson runs the comparison in one of its own;
    ``test_lesson_engine`` checks the two agree). The table and runs take a second; the comparison
    (a quarter of a million ``env.step`` calls, seconds) is made once per run, as its JSON file."""
    from taxi_tui.engine.files.atomic import write_text_atomic
    from taxi_tui.engine.rl.envs import EnvConfig
    from taxi_tui.engine.teaching.comparison import compare
    from taxi_tui.engine.teaching.lesson import COMPARE_EPISODES, Materials, hyper_runs, tutorial_table

    table = tutorial_table()

    def save(path):
        write_text_atomic(path, json.dumps(compare(EnvConfig(), table, COMPARE_EPISODES, 0).to_json()))

    comparison = json.loads(made_once(tmp_path_factory, "lesson-comparison.json", save).read_text())
    materials = Materials(table=table, comparison=comparison, hyper=hyper_runs())
    read_only(materials.table.q)
    for _, run in materials.hyper:
        read_only(run.q)
    return materials
