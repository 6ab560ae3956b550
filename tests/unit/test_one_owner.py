"""One owner for each fact: the horizon, the optimum, the seed, the env of a training run, the
search's defaults."""

from __future__ import annotations

import argparse
import re
from dataclasses import replace
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import taxi_tui
from taxi_tui.cli import search as search_cli
from taxi_tui.engine import fields
from taxi_tui.engine.errors import EnvError, TaxiTuiError
from taxi_tui.engine.rl import qlearning
from taxi_tui.engine.rl.envs import MAX_TIME_LIMIT, NO_LIMIT_HORIZON, EnvConfig
from taxi_tui.engine.rl.agents import GreedyAgent
from taxi_tui.engine.rl.evaluate import evaluate, greedy_return, greedy_sweep, optimum, value_iteration
from taxi_tui.engine.rl.model import Model, env_model
from taxi_tui.engine.rl.qlearning import TrainConfig, preset
from taxi_tui.engine.rl.search import SearchSpace
from taxi_tui.engine.training import train_and_save

PACKAGE = Path(taxi_tui.__file__).parent


def _sources() -> dict[str, str]:
    return {str(p.relative_to(PACKAGE)): p.read_text(encoding="utf-8") for p in PACKAGE.rglob("*.py")}


def test_the_horizon_is_the_time_limit_or_the_no_limit_horizon_never_zero():
    assert EnvConfig().horizon() == EnvConfig().time_limit() == 200  # Taxi's registered TimeLimit
    assert EnvConfig(max_steps=7).horizon() == 7
    assert EnvConfig("CliffWalking-v1").horizon() == 500  # the app's own limit where gymnasium sets none
    assert EnvConfig(max_steps=0).time_limit() == 0 and EnvConfig(max_steps=0).horizon() == NO_LIMIT_HORIZON


@pytest.mark.parametrize("steps", [-1, MAX_TIME_LIMIT + 1, True, 2.5, "200"])
def test_a_time_limit_that_is_no_step_count_is_refused_where_the_config_is_made(steps):
    with pytest.raises(EnvError, match="time limit"):
        EnvConfig(max_steps=steps)


def test_planning_refuses_a_horizon_of_zero_with_one_line():
    model = env_model(EnvConfig())
    q = np.zeros((model.n_states, model.n_actions))
    for plan in (lambda: value_iteration(model, 0), lambda: greedy_return(model, q, 0),
                 lambda: greedy_sweep(model, q, 0)):
        with pytest.raises(TaxiTuiError, match="horizon of 0"):
            plan()


def test_an_env_without_a_time_limit_has_an_optimum():
    """It was an UnboundLocalError in the greedy sweep (a horizon of 0)."""
    unbounded, bounded = optimum(EnvConfig(max_steps=0)), optimum(EnvConfig())
    assert unbounded.horizon == NO_LIMIT_HORIZON
    # Every optimal Taxi episode ends within a few steps: the limit changes nothing.
    assert unbounded.mean_return == pytest.approx(bounded.mean_return)
    assert np.array_equal(unbounded.q, bounded.q)


def test_a_config_without_a_time_limit_evaluates_whole_episodes():
    q = optimum(EnvConfig()).q
    free = evaluate(EnvConfig(max_steps=0), lambda _s: GreedyAgent(q), 5, seed=0)
    assert free.success_rate == 1.0 and free.mean_steps > 0  # it ran no step at all before


def test_the_optimum_is_computed_once_per_config_and_read_only():
    config = EnvConfig(rewards={"step": -2.0})
    first = optimum(config)
    assert optimum(EnvConfig(rewards={"step": -2.0})) is first  # an equal config is the same key
    assert hash(config) == hash(EnvConfig(rewards={"step": -2.0}))
    exact = value_iteration(env_model(config), config.horizon())
    assert np.array_equal(first.q, exact.q) and first.mean_return == exact.mean_return
    with pytest.raises(ValueError, match="read-only"):
        first.q[0, 0] = 1.0
    assert optimum(replace(config, max_steps=50)) is not first  # another horizon, another optimum


def test_a_config_with_a_map_is_hashable():
    desc = ["SFFF", "FHFH", "FFFH", "HFFG"]
    config = EnvConfig("FrozenLake-v1", {"desc": desc, "is_slippery": False})
    assert hash(config) == hash(EnvConfig("FrozenLake-v1", {"is_slippery": False, "desc": list(desc)}))
    assert optimum(config).mean_return == pytest.approx(1.0)  # the non-slippery map is always solved


def test_no_caller_runs_value_iteration_or_falls_back_to_a_limit_of_its_own():
    for name, text in _sources().items():
        if name != "engine/rl/evaluate.py":
            assert "value_iteration(" not in text, f"{name} plans on its own: use engine.rl.evaluate.optimum"
        assert not re.search(r"time_limit\(\) or \d", text), f"{name} has its own fallback limit: use horizon()"
        assert "MAX_HORIZON" not in text, name


def test_a_fresh_seed_is_drawn_in_one_place():
    drawn = [name for name, text in _sources().items() if "SeedSequence" in text]
    assert drawn == ["engine/rl/envs.py"]


def test_a_run_without_a_seed_draws_one_once_and_saves_it(tmp_path, monkeypatch):
    draws = []
    monkeypatch.setattr(qlearning, "fresh_seed", lambda: draws.append(1) or 4242)
    trained = train_and_save(preset("fast", episodes=30), tmp_path, eval_episodes=2)
    assert draws == [1]
    assert trained.result.config.seed == 4242 and trained.table.meta.train.seed == 4242
    assert "4242" in trained.path.name


def test_training_and_saving_makes_the_env_once_and_compiles_it_once(tmp_path, monkeypatch):
    made, compiled = [], []
    real_make, real_init = gym.make, Model.__init__
    monkeypatch.setattr(gym, "make", lambda *a, **k: made.append(a[0]) or real_make(*a, **k))
    monkeypatch.setattr(Model, "__init__", lambda self, *a, **k: compiled.append(1) or real_init(self, *a, **k))
    config = preset("fast", env=EnvConfig(rewards={"step": -1.5}), episodes=30, seed=0)  # an optimum not yet cached
    trained = train_and_save(config, tmp_path, eval_episodes=3)
    assert trained.summary is not None and trained.summary.horizon == 200
    assert made == ["Taxi-v4"] and compiled == [1]


def test_the_search_form_and_command_share_one_table_of_fields():
    grid = SearchSpace()
    parser = argparse.ArgumentParser()
    search_cli.add_arguments(parser, "search")
    args = parser.parse_args([])
    assert (args.alpha, args.gamma, args.epsilon, args.epsilon_decay, args.alpha_decay, args.q_init) == (
        grid.alphas, grid.gammas, grid.epsilons, grid.epsilon_decays, grid.alpha_decays, grid.q_inits)
    assert (args.episodes, args.seeds, args.first_seed, args.workers) == (grid.episodes, grid.seeds,
                                                                          grid.first_seed, None)
    form = {key: default for key, (_, default) in fields.SEARCH_FIELDS.items()}
    space, workers = fields.build_space(EnvConfig(), form)
    assert space == grid and workers is None
    typed = parser.parse_args(["--alpha", "0.2, 0.4", "--episodes", "77", "--workers", "2"])
    given, workers = fields.build_space(EnvConfig(), {**form, "s-alpha": "0.2, 0.4", "s-episodes": "77",
                                                      "s-workers": "2"})
    assert (typed.alpha, typed.episodes, typed.workers) == (given.alphas, given.episodes, workers)
    for source in (Path(search_cli.__file__).read_text(), Path(fields.__file__).read_text()):
        # The defaults live in SearchSpace, not in strings or tuples of their own.
        assert '"0.1,0.5,1"' not in source and "(0.1, 0.5, 1.0)" not in source and "3_000" not in source


def test_a_bad_search_field_is_named_alike_in_the_form_and_the_command():
    with pytest.raises(TaxiTuiError, match="episodes: must be within"):
        fields.SEARCH_TABLE["s-episodes"].read(str(qlearning.MAX_EPISODES + 1))
    parser = argparse.ArgumentParser()
    search_cli.add_arguments(parser, "search")
    with pytest.raises(SystemExit):
        parser.parse_args(["--episodes", str(qlearning.MAX_EPISODES + 1)])
    assert TrainConfig(seed=3).with_seed().seed == 3
