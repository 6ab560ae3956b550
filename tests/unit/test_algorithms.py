"""SARSA, Expected SARSA and Double Q beside Q-learning: both trainers alike, each update by hand."""

from __future__ import annotations

import numpy as np
import pytest

from taxi_tui.engine.rl.agents import agent_rng, choose_action
from taxi_tui.engine.rl.algorithms import ALGORITHMS, PLANNERS
from taxi_tui.engine.rl.bulk import train_bulk
from taxi_tui.engine.rl.envs import EnvConfig, action_names
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.qlearning import StepLearner, TrainConfig
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.teaching.update_lines import aside, figure, formula, line_decimals

ENVS = {
    "taxi": EnvConfig(max_steps=20),
    "lake": EnvConfig("FrozenLake-v1"),  # slippery: three outcomes per move
    "cliff": EnvConfig("CliffWalking-v1", max_steps=20),
}


#: The planners have their own, shorter runs (tests/unit/test_planning.py): step by step they plan slowly.
MODEL_FREE = tuple(a for a in ALGORITHMS if a not in PLANNERS)


def short_run(env: EnvConfig, algorithm: str, episodes: int = 200) -> TrainConfig:
    return TrainConfig(env=env, episodes=episodes, alpha=Schedule(0.5, "exp", rate=0.99, end=0.1),
                       gamma=Schedule(0.9), epsilon=Schedule(0.5, "linear", end=0.05), q_init=0.5, seed=7,
                       algorithm=algorithm)


@pytest.mark.parametrize("env", ENVS.values(), ids=ENVS.keys())
@pytest.mark.parametrize("algorithm", MODEL_FREE)
def test_both_trainers_give_the_same_tables_bit_for_bit(algorithm, env):
    cfg = short_run(env, algorithm, 300 if env.id == "FrozenLake-v1" else 120)
    bulk, step = train_bulk(cfg), StepLearner(cfg).train()
    assert np.array_equal(bulk.q, step.q)
    for name in ("steps", "returns", "penalties"):
        assert np.array_equal(getattr(bulk, name), getattr(step, name)), name
    if algorithm == "double-q":
        assert np.array_equal(bulk.tables, step.tables)
        assert np.array_equal(bulk.q, 0.5 * (bulk.tables[0] + bulk.tables[1]))
    else:
        assert bulk.tables is None and step.tables is None


def test_the_four_algorithms_learn_four_different_tables():
    tables = [train_bulk(short_run(ENVS["cliff"], a)).q for a in MODEL_FREE]
    assert all(not np.array_equal(tables[i], tables[j]) for i in range(4) for j in range(i))


@pytest.mark.parametrize("algorithm", MODEL_FREE[1:])
def test_skipping_ahead_mid_episode_equals_watching(algorithm):
    config = short_run(ENVS["cliff"], algorithm, 60)
    watched, skipped = LearnSession(config), LearnSession(config)
    while watched.episode < 40:
        watched.step()
    for _ in range(13):  # stopped in the middle of an episode (SARSA holds its next action)
        skipped.step()
    assert skipped.skip(40 - skipped.episode).trainer == "bulk"
    assert np.array_equal(watched.q, skipped.q)
    for _ in range(60):
        assert watched.step() == skipped.step()


def start_table(shift: int = 0) -> np.ndarray:
    """A Taxi table of quarters, no two neighbours alike, so the numbers of an update are plain."""
    s, a = np.meshgrid(np.arange(500), np.arange(6), indexing="ij")
    return (((s * 7 + a * 3 + shift) % 9) - 4) / 4.0


def session_of(algorithm: str, q: np.ndarray, tables: np.ndarray | None = None) -> LearnSession:
    cfg = TrainConfig(episodes=5, alpha=Schedule(0.5), gamma=Schedule(0.5), epsilon=Schedule(0.1), seed=5,
                      algorithm=algorithm)
    return LearnSession(cfg, q, tables)


def written(u):
    """A number as u's update line writes it: at the decimals its hand check needs."""
    decimals = line_decimals(u)
    return lambda value, whole=False: figure(value, decimals, whole)


NAMES = action_names(session_of("q-learning", start_table()).env)


def test_the_first_sarsa_update_by_hand_is_the_update_line():
    q0 = start_table()
    session = session_of("sarsa", q0)
    u = session.step()
    n = written(u)
    s, a, s2 = u.state, u.action, u.next_state
    draws = agent_rng(5)
    assert a == choose_action(q0[s], 0.1, draws.random())[0]
    a2 = choose_action(q0[s2], 0.1, draws.random())[0]  # a' is drawn before Q(s, a) changes
    new = 0.5 * q0[s, a] + 0.5 * (u.reward + 0.5 * q0[s2, a2])
    assert (u.next_action, u.new_q, session.q[s, a]) == (a2, new, new)
    assert formula(u, NAMES) == (f"Q({s}, {NAMES[a]}) <- (1 - {n(0.5)}) * {n(q0[s, a])} + {n(0.5)} * ({n(u.reward, True)} "
                                 f"+ {n(0.5)} * Q({s2}, {NAMES[a2]}) = {n(q0[s2, a2])}) = {n(new)}")
    assert aside(u, NAMES).startswith(f"a' = {NAMES[a2]} drawn now")
    assert session.step().action == a2  # and then taken


def test_the_first_expected_sarsa_update_by_hand_is_the_update_line():
    q0 = start_table()
    session = session_of("expected-sarsa", q0)
    u = session.step()
    n = written(u)
    s, a, s2 = u.state, u.action, u.next_state
    mean, best = q0[s2].sum() / 6, q0[s2].max()
    expected = 0.1 * mean + 0.9 * best  # epsilon spread over all six actions, the rest on the best
    new = 0.5 * q0[s, a] + 0.5 * (u.reward + 0.5 * expected)
    assert u.next_max == pytest.approx(expected) and session.q[s, a] == pytest.approx(new)
    assert formula(u, NAMES) == (f"Q({s}, {NAMES[a]}) <- (1 - {n(0.5)}) * {n(q0[s, a])} + {n(0.5)} * ({n(u.reward, True)} "
                                 f"+ {n(0.5)} * E Q({s2}) = {n(0.1)} * mean {n(mean)} + {n(0.9)} * max {n(best)} "
                                 f"= {n(expected)}) = {n(new)}")


def test_the_first_double_q_updates_by_hand_are_the_update_lines():
    qa, qb = start_table(), start_table(4)
    tables = np.stack([qa, qb])
    session = session_of("double-q", 0.5 * (qa + qb), tables)
    draws = agent_rng(5)
    picked = set()
    for _ in range(12):
        u = session.step()
        n = written(u)
        s, a, s2 = u.state, u.action, u.next_state
        acting = 0.5 * (tables[0] + tables[1])
        assert a == choose_action(acting[s], 0.1, draws.random())[0]  # acts on the mean (as on the sum)
        which = 0 if draws.random() < 0.5 else 1
        mine, other = tables[which], tables[1 - which]
        a_star = int(np.argmax(mine[s2]))
        old = mine[s, a]
        new = 0.5 * old + 0.5 * (u.reward + 0.5 * other[s2, a_star])
        assert (u.table, u.next_action, u.new_q) == (which, a_star, new)
        me, ev = ("QA", "QB") if which == 0 else ("QB", "QA")
        assert formula(u, NAMES) == (f"{me}({s}, {NAMES[a]}) <- (1 - {n(0.5)}) * {n(old)} + {n(0.5)} * ({n(u.reward, True)} "
                                     f"+ {n(0.5)} * {ev}({s2}, argmax {me} = {NAMES[a_star]}) = "
                                     f"{n(other[s2, a_star])}) = {n(new)}")
        assert aside(u, NAMES).startswith(f"coin {u.coin:.2f}") and f"{me} learns, {ev} evaluates" in aside(u, NAMES)
        mine[s, a] = new
        picked.add(which)
        assert np.array_equal(session.learner.tables, tables)
        assert np.array_equal(session.q, 0.5 * (tables[0] + tables[1]))
    assert picked == {0, 1}


def test_acting_on_the_mean_of_two_tables_is_acting_on_their_sum():
    rng = np.random.default_rng(0)
    qa, qb = rng.integers(-3, 3, (50, 6)) / 2.0, rng.integers(-3, 3, (50, 6)) / 2.0  # many ties
    for s in range(50):
        for u in rng.random(20):
            assert choose_action(0.5 * (qa[s] + qb[s]), 0.2, u) == choose_action(qa[s] + qb[s], 0.2, u)
