import numpy as np
import pytest

from taxi_tui.engine.rl.agents import GreedyAgent, RandomAgent, agent_rng
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.evaluate import Summary, evaluate, greedy_sweep, optimality, summarise, value_iteration
from taxi_tui.engine.rl.model import env_model
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.training import train


@pytest.fixture(scope="module")
def taxi_model():
    return env_model(EnvConfig())


@pytest.fixture(scope="module")
def taxi_optimum(taxi_model):
    return value_iteration(taxi_model, 200)


def test_taxi_optimum(taxi_optimum):
    assert round(taxi_optimum.mean_return, 2) == 7.93
    assert round(taxi_optimum.mean_steps, 2) == 13.07


def test_the_optimum_is_optimal_from_every_start(taxi_model, taxi_optimum):
    opt = optimality(taxi_model, taxi_optimum.q, taxi_optimum, -10.0)
    assert (opt.optimal_starts, opt.total_starts) == (300, 300)
    assert opt.share == 1.0


def test_a_zero_table_is_not_optimal(taxi_model, taxi_optimum):
    opt = optimality(taxi_model, np.zeros((500, 6)), taxi_optimum, -10.0)
    assert opt.optimal_starts < 300


def test_cliffwalking_optimum():
    model = env_model(EnvConfig("CliffWalking-v1"))
    best = value_iteration(model, 500)
    assert best.mean_return == -13.0 and best.mean_steps == 13.0


def test_stochastic_optimum_has_no_sweep():
    config = EnvConfig("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True})
    model = env_model(config)
    best = value_iteration(model, config.time_limit())
    assert 0.5 < best.mean_return < 1.0
    assert optimality(model, best.q, best) is None


def test_random_agent_metrics_follow_the_tutorial():
    config = EnvConfig()
    run = evaluate(config, lambda s: RandomAgent(6, agent_rng(s)), episodes=5, seed=0, unbounded=True)
    assert run.success_rate == 1.0
    assert run.mean_steps > 200  # thousands of steps per trip, as the tutorial shows
    assert run.mean_penalties > 10
    assert run.reward_per_move == pytest.approx(run.returns.sum() / run.steps.sum())
    limited = evaluate(config, lambda s: RandomAgent(6, agent_rng(s)), episodes=5, seed=0)
    assert limited.steps.max() <= 200


def test_evaluation_is_seeded():
    config = EnvConfig()
    a = evaluate(config, lambda s: RandomAgent(6, agent_rng(s)), 3, seed=4)
    b = evaluate(config, lambda s: RandomAgent(6, agent_rng(s)), 3, seed=4)
    assert np.array_equal(a.returns, b.returns)


def test_trained_agent_matches_the_tutorials_claims(taxi_model, taxi_optimum):
    result = train(preset("fast", seed=0))
    run = evaluate(EnvConfig(), lambda _s: GreedyAgent(result.q), 100, seed=0)
    assert run.mean_penalties == 0.0 and run.success_rate == 1.0
    assert 11 < run.mean_steps < 15
    sweep = greedy_sweep(taxi_model, result.q, 200, penalty=-10.0)
    assert sweep.penalties.sum() == 0 and sweep.terminated.all()
    summary = summarise(EnvConfig(), result.q, episodes=20, model=taxi_model)
    assert summary.optimal_starts == 300 and summary.optimal
    assert Summary.from_json(summary.to_json()) == summary


@pytest.mark.parametrize("seed", range(2_000_000, 2_000_010))
def test_default_preset_is_optimal_on_seeds_it_was_not_chosen_on(seed, taxi_model, taxi_optimum):
    """Ten of the 1,000 held-out seeds (``taxi-tui search ... --first-seed 2000000 --seeds 1000``
    checks them all: 1,000 of 1,000)."""
    cfg = preset("fast", seed=seed)
    assert cfg.episodes <= 1500
    result = train(cfg)
    assert optimality(taxi_model, result.q, taxi_optimum).optimal_starts == 300


def test_a_frozenlake_hole_is_no_success():
    config = EnvConfig("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False})
    # Straight down from the start falls into the hole at (3, 0): the episode ends, unsuccessfully.
    down = evaluate(config, lambda _s: GreedyAgent(np.tile([0.0, 1.0, 0.0, 0.0], (16, 1))), 2, seed=0)
    assert not down.successes.any() and down.mean_steps == 3
    path = np.zeros((16, 4))
    for state, action in {0: 1, 4: 1, 8: 2, 9: 2, 10: 1, 14: 2}.items():
        path[state, action] = 1.0
    walk = evaluate(config, lambda _s: GreedyAgent(path), 2, seed=0)
    assert walk.success_rate == 1.0 and walk.mean_return == 1.0
