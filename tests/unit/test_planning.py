"""Dyna-Q and prioritized sweeping: both trainers alike, the learned model, the env-step limit, the
update line of planning, the planning preset, and env steps on the command line and in the form."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli

from taxi_tui.engine.fields import FormError, build_config
from taxi_tui.engine.rl.algorithms import PLANNERS
from taxi_tui.engine.rl.bulk import train_bulk
from taxi_tui.engine.rl.efficiency import optimal_check
from taxi_tui.engine.rl.envs import EnvConfig, action_names
from taxi_tui.engine.rl.evaluate import optimality, optimum
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.model import env_model
from taxi_tui.engine.rl.planning import LearnedModel
from taxi_tui.engine.rl.qlearning import StepLearner, TrainConfig, preset
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.teaching.update_lines import aside, figure, planning_line

#: The planners' kernels, compiled once by the run's warm-up rather than here, in each worker.
pytestmark = pytest.mark.usefixtures("warm_kernel_cache")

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


def start_table() -> np.ndarray:
    """A Taxi table of quarters, no two neighbours alike, so the numbers of an update are plain."""
    s, a = np.meshgrid(np.arange(500), np.arange(6), indexing="ij")
    return (((s * 7 + a * 3) % 9) - 4) / 4.0


def test_a_planning_update_by_hand_is_the_update_line():
    config = TrainConfig(episodes=5, alpha=Schedule(0.5), gamma=Schedule(0.5), epsilon=Schedule(0.1), seed=5,
                         algorithm="dyna-q", plan_steps=1)
    session = LearnSession(config, start_table())
    names = action_names(session.env)
    for _ in range(40):  # a model of a few dozen pairs to draw from
        session.step()
    before = session.q.copy()
    u = session.step()
    (s, a, old, new), = u.planned.largest
    q = before.copy()
    q[u.state, u.action] = 0.5 * before[u.state, u.action] + 0.5 * (u.reward + 0.5 * before[u.next_state].max())
    model = session.learner.learned
    assert s * 6 + a in model.seen[:model.pairs_seen] and model.n_outcomes[s, a] == 1  # Taxi: one outcome
    s2, r, ends = model.next_states[s, a, 0], model.rewards[s, a, 0], model.terminated[s, a, 0]
    by_hand = 0.5 * q[s, a] + 0.5 * (r + (0.0 if ends else 0.5 * q[s2].max()))
    assert (old, new, session.q[s, a]) == (q[s, a], by_hand, by_hand)
    d = next(d for d in range(2, 9) if figure(old, d) != figure(new, d) or old == new)
    assert planning_line(u, names) == (f"planned 1 update on the model, pairs drawn at random; largest "
                                       f"Q({s}, {names[a]}) {figure(old, d)} -> {figure(new, d)}")
    assert aside(u, names) == planning_line(u, names)


def test_prioritized_sweeping_writes_its_queue_and_a_first_try_says_so():
    config = short_run(ENVS["taxi"], "prioritized-sweeping", 5, optimism=20.0, epsilon=Schedule(0.0), q_init=0.0,
                       alpha=Schedule(1.0))
    session = LearnSession(config)
    names = action_names(session.env)
    u = session.step()
    assert u.first_try and u.old_q == 0.0 and session.q[u.state].max() == 20.0  # the others still hold 20
    assert aside(u, names) == "first try: from q-init, not the optimism it held; planned nothing (queue 0): " \
                              "no change above the threshold"
    while not (u := session.step()).planned.count:
        pass
    assert f"(queue {u.planned.queued})" in planning_line(u, names) and "largest change first" in planning_line(u, names)


def test_the_planning_preset_is_optimal_within_its_env_steps_on_a_handful_of_seeds():
    model = env_model(EnvConfig())
    best = optimum(EnvConfig(), model)
    for seed in (2_000_000, 2_000_001, 2_000_002):
        result = train_bulk(preset("planning", seed=seed), model=model)
        assert result.env_steps <= 5_000 and result.config.algorithm == "prioritized-sweeping"
        assert optimality(model, result.q, best).share == 1.0, seed
        assert optimal_check(model, result.config)(result.q)  # the cheap verdict agrees with the sweep


def test_train_and_search_take_env_steps_and_count_planning_apart(tmp_path, capsys):
    result = run_cli(capsys, "train", "--preset", "planning", "--env-steps", "300", "--seed", "0",
                     "--saves", str(tmp_path), "--quiet", "--eval-episodes", "2")
    assert result.returncode == 0, result.stderr
    assert "Prioritized sweeping" in result.stdout and "300 (limit 300)" in result.stdout
    assert "planning updates (up to 100 a real step" in result.stdout and "the model is what was seen" in result.stdout
    lake = run_cli(capsys, "train", "--env", "FrozenLake-v1", "--algorithm", "dyna-q", "--episodes", "30",
                   "--seed", "0", "--saves", str(tmp_path), "--quiet", "--eval-episodes", "2")
    assert "an estimate from their counts" in lake.stdout
    found = run_cli(capsys, "search", "--algorithm", "dyna-q", "--env-steps", "200", "--alpha", "1", "--gamma", "0.9",
                    "--seeds", "1", "--workers", "1", "--episodes", "50", "--quiet", "--json")
    (row,) = json.loads(found.stdout)
    assert row["env_steps"] == 200 and row["planning_updates"] == 200 * 5


def test_the_train_form_reads_env_steps():
    values = {"episodes": "100", "env-steps": "2500", "seed": "", "alpha": "1", "alpha-decay": "", "gamma": "0.99",
              "gamma-decay": "", "epsilon": "0", "epsilon-decay": "", "q-init": "0", "rewards": "",
              "algorithm": "prioritized-sweeping"}
    assert build_config(EnvConfig(), "planning", values).env_steps == 2500
    assert build_config(EnvConfig(), "planning", {**values, "env-steps": " "}).env_steps is None
    with pytest.raises(FormError, match="Env steps"):
        build_config(EnvConfig(), "planning", {**values, "env-steps": "0"})


def test_a_run_ended_by_its_env_steps_says_so_not_that_its_episodes_are_done():
    from taxi_tui.engine.rl.learning import LearnSession
    from taxi_tui.widgets.board_sources import LearnSource

    session = LearnSession(preset("planning", seed=0, env_steps=40))
    session.advance(1_000)
    assert session.done and session.learner.episode < session.config.episodes
    said = LearnSource(session, np.zeros_like(session.q)).why_not("advance")
    assert said.startswith("The run's 40 env steps are taken")
