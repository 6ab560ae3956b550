"""Shared test set-up: every test gets its own saves folder, so none touches ./saves; and a
deterministic Q-table for the app's tests."""

import pytest


@pytest.fixture(autouse=True)
def isolated_saves(tmp_path, monkeypatch):
    folder = tmp_path / "saves"
    monkeypatch.setenv("TAXI_TUI_SAVES", str(folder))
    return folder


@pytest.fixture(scope="session")
def optimal_qtable(tmp_path_factory):
    """Taxi-v4's exact optimal Q (value iteration): a Q-table without training, the same on every run."""
    from taxi_tui.engine.rl.envs import EnvConfig, make_env
    from taxi_tui.engine.rl.evaluate import value_iteration
    from taxi_tui.engine.rl.model import compile_model
    from taxi_tui.engine.files.storage import load_qtable, save_qtable

    config = EnvConfig()
    q = value_iteration(compile_model(make_env(config)), config.time_limit()).q
    path = tmp_path_factory.mktemp("qtables") / "qtable-optimal.npz"
    save_qtable(path, q, {"env": config.to_json(), "train": None})
    return load_qtable(path, expect_env=config)


@pytest.fixture(scope="session")
def lesson_materials():
    """What the lesson computes when it opens (the tutorial's table, the comparison with it, three
    runs), computed once for the tests and in this process (the lesson runs the comparison in one
    of its own; ``test_lesson_engine`` checks the two agree)."""
    from taxi_tui.engine.teaching.comparison import compare
    from taxi_tui.engine.rl.envs import EnvConfig
    from taxi_tui.engine.teaching.lesson import COMPARE_EPISODES, Materials, hyper_runs, tutorial_table

    table = tutorial_table()
    return Materials(table=table, comparison=compare(EnvConfig(), table, COMPARE_EPISODES, 0).to_json(),
                     hyper=hyper_runs())
