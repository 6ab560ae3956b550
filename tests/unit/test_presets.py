"""Each env family trains with its own default preset, and the greedy policy's exact value is
shown beside the optimum on stochastic envs. The full 100-seed table is ``taxi-tui bench --presets``."""

from __future__ import annotations

import pytest

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.evaluate import attainment, greedy_return, optimum, summarise
from taxi_tui.engine.rl.model import env_model
from taxi_tui.engine.rl.qlearning import default_config, default_preset, learning_preset
from taxi_tui.engine.tables import evaluation_rows
from taxi_tui.engine.training import train
from taxi_tui.screens.curves import greedy_cell

LAKE = "FrozenLake-v1"
CLIFF = "CliffWalking-v1"


@pytest.mark.parametrize(("env", "name"), [
    (EnvConfig(), "fast"),
    (EnvConfig(kwargs={"is_rainy": True}), "taxi-rainy"),
    (EnvConfig(kwargs={"is_rainy": True, "fickle_passenger": True}), "taxi-rainy"),
    (EnvConfig(LAKE), "frozenlake"),
    (EnvConfig(LAKE, {"is_slippery": False}), "fast"),
    (EnvConfig(LAKE, {"map_name": "8x8"}), "frozenlake-8x8"),
    (EnvConfig(LAKE, {"map_name": "8x8", "is_slippery": False}), "frozenlake-8x8"),
    (EnvConfig(LAKE, {"desc": ["SFFFF", "FHFHF", "FFFHF", "HFFFG"]}), "frozenlake-8x8"),
    (EnvConfig(LAKE, {"desc": ["SF", "FG"]}), "frozenlake"),
    (EnvConfig(CLIFF), "fast"),
    (EnvConfig(CLIFF, {"is_slippery": True}), "cliffwalking-slippery"),
])
def test_each_env_family_has_its_default_preset(env, name):
    assert default_preset(env) == name
    config = default_config(env, seed=3)
    assert (config.preset, config.env, config.seed) == (name, env, 3)


def test_the_learn_screen_keeps_the_tutorial_on_taxi_only():
    assert learning_preset(EnvConfig()) == "tutorial"
    assert learning_preset(EnvConfig(kwargs={"is_rainy": True})) == "taxi-rainy"
    assert learning_preset(EnvConfig(LAKE)) == "frozenlake"
    assert learning_preset(EnvConfig(CLIFF)) == "fast"


def test_attainment_reads_costs_the_right_way_round():
    assert attainment(0.7, 0.74) == pytest.approx(0.7 / 0.74)
    assert attainment(-13.0, -13.0) == 1.0
    assert attainment(-26.0, -13.0) == 0.5
    assert attainment(-5.0, 4.0) < 0
    assert attainment(0.0, 0.0) == 1.0
    from taxi_tui.engine.tables import attained_text

    assert attained_text(attainment(0.7, 0.74)) == "95%"
    assert attained_text(attainment(-196.8, 3.955)) == "it loses where the optimum gains"  # not -4976%


def test_the_slippery_lake_default_reaches_the_optimum_on_held_out_seeds():
    env = EnvConfig(LAKE)
    model = env_model(env)
    best = optimum(env, model)
    for seed in (1_000, 1_001, 1_002):  # tuned on seeds 0-4
        q = train(default_config(env, seed=seed), model=model).q
        assert attainment(greedy_return(model, q, best.horizon), best.mean_return) >= 0.95


@pytest.mark.parametrize(("env", "seed"), [
    (EnvConfig(LAKE, {"map_name": "8x8"}), 2_010),  # the old default (100,000 episodes) reached 0.913 there
    (EnvConfig(CLIFF, {"is_slippery": True}), 2_003),  # the old default (10,000 episodes, epsilon 0.1): 0.912
])
def test_the_8x8_lake_and_the_slippery_cliff_reach_95_percent_on_the_old_defaults_worst_seeds(env, seed):
    model = env_model(env)
    best = optimum(env, model)
    q = train(default_config(env, seed=seed), model=model).q  # the README's held-out seeds, 2000-2099
    assert attainment(greedy_return(model, q, best.horizon), best.mean_return) >= 0.95


def test_a_stochastic_summary_shows_the_greedy_value_beside_the_optimum():
    env = EnvConfig(LAKE)
    model = env_model(env)
    q = train(default_config(env, seed=1_000), model=model).q
    summary = summarise(env, q, 5, model)
    assert summary.optimal_starts is None and summary.greedy_value == greedy_return(model, q, summary.horizon)
    label, text = evaluation_rows(summary)[-1]
    assert label == "optimum" and f"greedy policy {summary.greedy_value:.3f} of optimum {summary.optimum_return:.3f}" in text
    assert type(summary).from_json(summary.to_json()).greedy_value == summary.greedy_value
    assert greedy_cell(summary) == f"{summary.greedy_value:.2f} exact"


def test_the_preset_search_ranks_by_the_worst_seed_and_a_tie_goes_to_the_longer_run():
    from dataclasses import replace

    from taxi_tui.cli.bench_presets import format_presets, preset_rank
    from taxi_tui.engine.rl.search import SearchRow

    def row(episodes: int, worst: float, seconds: float) -> SearchRow:
        config = replace(default_config(EnvConfig(LAKE)), episodes=episodes)
        return SearchRow(config, 10, 0.0, 0.0, 0.0, 0.0, None, None, 0, seconds, 0.7, worst + 0.001, worst)

    rows = [row(5_000, 0.995, 0.1), row(20_000, 0.995, 0.4), row(2_000, 0.99, 0.05)]
    assert [r.config.episodes for r in sorted(rows, key=preset_rank)] == [20_000, 5_000, 2_000]
    line = format_presets([{"env": LAKE, "preset": "frozenlake", "episodes": 20_000, "seconds": 0.1,
                            "attained": 0.995, "attained_worst": 0.99, "held_out_seeds": 100}])[-1]
    assert line == f"| {LAKE} | `frozenlake` | 20,000 | 0.10 | 0.995, 0.990 (100 seeds) |"


def test_eval_trains_with_the_envs_default_and_shows_the_exact_greedy_value(capsys, tmp_path):
    from helpers import run_cli

    done = run_cli(capsys, "eval", "--env", LAKE, "--episodes", "5", "--saves", tmp_path)
    assert done.returncode == 0, done.stderr
    assert "training one with the 'frozenlake' preset" in done.stderr
    assert "Q-agent's greedy policy: exact expected return" in done.stdout and "optimum 0.744" in done.stdout
