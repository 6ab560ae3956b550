"""The algorithm in files, summaries and on the command line; Double Q's two tables on disk."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli

from taxi_tui.engine.errors import SaveError
from taxi_tui.engine.fields import build_config
from taxi_tui.engine.files.saves import describe_table
from taxi_tui.engine.files.storage import (
    QTABLE_FORMAT,
    QTABLE_VERSION,
    load_qtable,
    save_qtable,
)
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.learning import LearnSession, save_learned
from taxi_tui.engine.rl.qlearning import TrainConfig, preset
from taxi_tui.engine.rl.search import SearchSpace
from taxi_tui.engine.training import train_and_save


def old_header(q_shape=(500, 6)) -> np.ndarray:
    """A header as files were written before there were four algorithms: no ``algorithm`` anywhere."""
    train = preset("fast", seed=0).to_json()
    del train["algorithm"]
    return np.array(json.dumps({"format": QTABLE_FORMAT, "format_version": QTABLE_VERSION,
                                "env": EnvConfig().to_json(), "train": train}))


def test_a_file_without_the_algorithm_reads_as_q_learning(tmp_path):
    path = tmp_path / "old.npz"
    np.savez(path, q=np.zeros((500, 6)), meta=old_header())
    table = load_qtable(path)
    assert table.meta.algorithm == "q-learning" and table.meta.train.algorithm == "q-learning"
    assert table.tables is None
    assert TrainConfig.from_json({**preset("fast").to_json(), "algorithm": "sarsa"}).algorithm == "sarsa"


def test_double_q_saves_both_tables_and_every_reader_sees_their_mean(tmp_path):
    config = preset("fast", env=EnvConfig("FrozenLake-v1"), episodes=200, seed=2, algorithm="double-q")
    trained = train_and_save(config, tmp_path, eval_episodes=0)
    table = load_qtable(trained.path)
    assert table.meta.algorithm == "double-q" and json.loads(str(np.load(trained.path)["meta"]))["algorithm"] \
        == "double-q"
    assert np.array_equal(table.tables, trained.result.tables)
    assert np.array_equal(table.q, 0.5 * (table.tables[0] + table.tables[1]))
    assert np.array_equal(np.argmax(table.q, axis=1), np.argmax(table.tables[0] + table.tables[1], axis=1))
    # Learning goes on from both tables, not from two copies of their mean.
    session = LearnSession(config, table.q, table.tables)
    assert np.array_equal(session.learner.tables, table.tables)
    again = load_qtable(save_learned(session, tmp_path).path)
    assert np.array_equal(again.tables, table.tables) and again.meta.algorithm == "double-q"
    assert "(Double Q-learning, " in describe_table(again)


def test_tables_that_do_not_fit_q_are_refused(tmp_path):
    path = tmp_path / "odd.npz"
    np.savez(path, q=np.zeros((500, 6)), tables=np.zeros((3, 500, 6)), meta=old_header())
    with pytest.raises(SaveError, match="array tables has shape"):
        load_qtable(path)
    save_qtable(path, np.zeros((500, 6)), {"env": EnvConfig().to_json()}, tables=np.full((2, 500, 6), np.nan))
    with pytest.raises(SaveError, match="tables holds NaN"):
        load_qtable(path)


def test_train_takes_the_algorithm_names_it_and_saves_it(tmp_path, capsys):
    result = run_cli(capsys, "train", "--env", "FrozenLake-v1", "--algorithm", "expected-sarsa", "--episodes", "40",
                     "--seed", "0",
                     "--saves", str(tmp_path), "--quiet", "--eval-episodes", "2")
    assert result.returncode == 0 and "Expected SARSA" in result.stdout
    (saved,) = tmp_path.glob("*.npz")
    assert load_qtable(saved).meta.train.algorithm == "expected-sarsa"
    bad = run_cli(capsys, "train", "--algorithm", "td-lambda")
    assert bad.returncode == 2 and "td-lambda" in bad.stderr


def test_the_form_and_the_search_carry_the_algorithm():
    values = {"episodes": "1000", "seed": "", "alpha": "1", "alpha-decay": "", "gamma": "0.99",
              "gamma-decay": "", "epsilon": "0.95", "epsilon-decay": "", "q-init": "0", "algorithm": "sarsa"}
    config = build_config(EnvConfig(), "fast", values)
    assert (config.algorithm, config.preset) == ("sarsa", "fast")  # a preset names hyperparameters only
    assert {c.algorithm for c in SearchSpace(algorithm="double-q", alphas=(0.5, 1.0)).configs()} == {"double-q"}
