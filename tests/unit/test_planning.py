"""Dyna-Q and prioritized sweeping: both trainers alike, the learned model, the env-step limit."""

from __future__ import annotations

import numpy as np
import pytest

from taxi_tui.engine.rl.algorithms import PLANNERS
from taxi_tui.engine.rl.bulk import train_bulk
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.planning import LearnedModel
from taxi_tui.engine.rl.qlearning import StepLearner, TrainConfig
from taxi_tui.engine.rl.schedules import Schedule

ENVS = {
    "taxi": EnvConfig(max_steps=20),
    "lake": EnvConfig("FrozenLake-v1"),  # slippery: the model counts three outcomes per move
    "cliff": EnvConfig("CliffWalking-v1", max_steps=20),
}


def short_run(env: EnvConfig, algorithm: str, episodes: int = 30, **changes) -> TrainConfig:
    base = {"alpha": Schedule(0.5, "exp", rate=0.99, end=0.1), "gamma": Schedule(0.9),
            "epsilon": Schedule(0.5, "linear", end=0.05), "q_init": 0.5, "seed": 7, "plan_steps": 4, "threshold": 1e-3}
    return TrainConfig(env=env, episodes=episodes, algorithm=algorithm, **{**base, **changes})


def same_runs(bulk, step) -> None:
    assert np.array_equal(bulk.q, step.q)
    for name in ("steps", "returns", "penalties"):
        assert np.array_equal(getattr(bulk, name), getattr(step, name)), name
    assert bulk.env_steps == step.env_steps and bulk.episodes_done == step.episodes_done
    assert bulk.planning == step.planning and bulk.planning.updates > 0


@pytest.mark.parametrize("env", ENVS.values(), ids=ENVS.keys())
@pytest.mark.parametrize("algorithm", PLANNERS)
def test_both_trainers_plan_the_same_tables_bit_for_bit(algorithm, env):
    cfg = short_run(env, algorithm, 60 if env.id == "FrozenLake-v1" else 30)
    bulk, step = train_bulk(cfg), StepLearner(cfg).train()
    same_runs(bulk, step)
    assert bulk.planning.estimated == (env.id == "FrozenLake-v1")


@pytest.mark.parametrize("algorithm", PLANNERS)
def test_optimism_and_an_env_step_limit_agree_bit_for_bit(algorithm):
    cfg = short_run(ENVS["taxi"], algorithm, 50, optimism=5.0, env_steps=333, epsilon=Schedule(0.0))
    bulk, step = train_bulk(cfg), StepLearner(cfg).train()
    same_runs(bulk, step)
    # The run stops at its 333rd step, in the middle of an episode that counts, cut short.
    assert bulk.env_steps == 333 == bulk.steps.sum() and bulk.episodes_done < 50
    assert (bulk.q == 5.0).any() and (bulk.q != 5.0).any()  # untried pairs keep the optimism


def test_the_two_planners_and_q_learning_learn_three_different_tables():
    tables = [train_bulk(short_run(ENVS["cliff"], a)).q for a in ("q-learning", *PLANNERS)]
    assert all(not np.array_equal(tables[i], tables[j]) for i in range(3) for j in range(i))


@pytest.mark.parametrize("algorithm", PLANNERS)
def test_skipping_ahead_mid_episode_equals_watching_a_planner(algorithm):
    config = short_run(ENVS["cliff"], algorithm, 30)
    watched, skipped = LearnSession(config), LearnSession(config)
    while watched.episode < 20:
        watched.step()
    for _ in range(13):
        skipped.step()
    assert skipped.skip(20 - skipped.episode).trainer == "bulk"
    assert np.array_equal(watched.q, skipped.q)
    assert np.array_equal(watched.learner.learned.priority, skipped.learner.learned.priority)
    for _ in range(30):
        assert watched.step() == skipped.step()


def test_the_model_keeps_outcomes_apart_counts_them_and_links_predecessors():
    model = LearnedModel(4, 2)
    model.observe(0, 1, -1.0, 2, False)
    model.observe(0, 1, -1.0, 2, False)
    model.observe(0, 1, -100.0, 2, False)  # the same next state with another reward: an outcome of its own
    model.observe(3, 0, 1.0, 2, True)
    assert model.n_outcomes[0, 1] == 2 and list(model.counts[0, 1]) == [2, 1] and model.totals[0, 1] == 3
    assert model.pairs_seen == 2 and list(model.seen[:2]) == [1, 6] and model.most_outcomes == 2
    links, link = [], model.pred_head[2]
    while link >= 0:
        links.append(int(model.pred_pair[link]))
        link = model.pred_next[link]
    assert links == [6, 1]  # one link per pair, newest first
    q = np.zeros((4, 2))
    q[2] = [3.0, 6.0]
    assert model.target(q, 0, 1, 0.5) == pytest.approx(2 / 3 * (-1 + 3.0) + 1 / 3 * (-100 + 3.0))
    assert model.target(q, 3, 0, 0.5) == 1.0  # terminated: no bootstrap
