"""The Learn screen's model: each update's numbers, skipping ahead equal to watching, the editor."""

from __future__ import annotations

import numpy as np
import pytest

from taxi_tui.engine.rl.envs import EnvConfig, encode_state, make_env
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.qlearning import preset


def test_the_first_updates_are_the_tutorials_formula_by_hand():
    session = LearnSession(preset("tutorial", seed=0, episodes=10))
    q = np.zeros((500, 6))
    cells = set()
    for _ in range(30):
        u = session.step()
        cells.add((u.state, u.action))
        bootstrap = 0.0 if u.terminated else q[u.next_state].max()
        expected = (1 - 0.1) * q[u.state, u.action] + 0.1 * (u.reward + 0.6 * bootstrap)
        assert (u.alpha, u.gamma, u.epsilon) == (0.1, 0.6, 0.1)
        assert u.old_q == q[u.state, u.action] and u.next_max == bootstrap and u.new_q == expected
        assert u.explored == (u.draw < 0.1)
        q[u.state, u.action] = expected
    assert np.array_equal(session.q, q) and session.visited == len(cells)


#: The episode skipped to: the first episodes that end before their time limit are within it, and
#: stepping is slow (most early episodes take their 200 steps, at about 0.15 ms each).
SKIPPED_TO = 50


@pytest.mark.parametrize("env", [EnvConfig(), EnvConfig(kwargs={"is_rainy": True}),
                                 EnvConfig("FrozenLake-v1", {"map_name": "8x8"})], ids=["taxi", "rainy", "lake"])
def test_skipping_ahead_gives_the_table_watching_gives_bit_for_bit(env):
    config = preset("fast", env=env, seed=3, episodes=400)
    watched = LearnSession(config)
    while watched.episode < SKIPPED_TO:
        watched.step()
    skipped = LearnSession(config)
    for _ in range(57):  # stopped in the middle of an episode
        skipped.step()
    run = skipped.skip(SKIPPED_TO - skipped.episode)
    assert skipped.episode == SKIPPED_TO and run.trainer == "bulk"
    assert np.array_equal(watched.q, skipped.q)
    a, b = watched.curves(), skipped.curves()
    for name in ("returns", "steps", "penalties"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for _ in range(300):  # and both go on alike, the random streams included
        assert watched.step() == skipped.step()


def test_a_skip_stops_at_the_runs_end():
    session = LearnSession(preset("fast", seed=0, episodes=50))
    assert session.skip(1000).episodes == 50 and session.done


def test_a_skip_to_the_runs_end_leaves_the_learner_where_it_last_stood():
    """The grid showed state 0 (taxi, passenger and destination all at R) after a whole run skipped."""
    config = preset("fast", seed=0, episodes=50)
    watched, skipped = LearnSession(config), LearnSession(config)
    while not watched.done:
        watched.step()
    assert skipped.skip(1000).trainer == "bulk" and np.array_equal(watched.q, skipped.q)
    assert skipped.recent[-1] == watched.recent[-1]
    assert skipped.shown_state == watched.shown_state == watched.recent[-1].next_state
    assert watched.curves().greedy_episodes.tolist()[-1] == skipped.curves().greedy_episodes.tolist()[-1] == 50


def test_the_editor_puts_the_agent_where_it_is_told_and_learning_goes_on_from_there():
    session = LearnSession(preset("tutorial", seed=0))
    env = make_env(EnvConfig())
    assert session.encode(3, 1, 2, 0) == encode_state(env, (3, 1, 2, 0)) == 328
    session.put(328)
    assert session.state == 328
    update = session.step()
    assert update.state == 328


def test_changed_rewards_reach_the_env_the_model_and_the_optimum():
    from taxi_tui.engine.rl.evaluate import value_iteration
    from taxi_tui.engine.rl.model import env_model

    plain = value_iteration(env_model(EnvConfig()), 200)
    free = value_iteration(env_model(EnvConfig(rewards={"step": 0.0})), 200)
    assert plain.mean_return == pytest.approx(7.93, abs=0.01) and free.mean_return == 20.0
    session = LearnSession(preset("tutorial", seed=0))
    session.set_rewards({"step": 0.0})
    update = session.step()
    assert update.reward in (0.0, -10.0, 20.0) and session.config.env.rewards == {"step": 0.0}
    env = make_env(EnvConfig(rewards={"illegal": -50.0}))
    assert env.unwrapped.P[328][4][0][2] == -50.0 and env.unwrapped.P[328][0][0][2] == -1.0


def test_advancing_by_whole_episodes_is_stepping_them_out():
    stepped, whole = LearnSession(preset("fast", seed=3, episodes=40)), LearnSession(preset("fast", seed=3, episodes=40))
    while stepped.episode < 5:
        stepped.step()
    stepped.finish_episode()
    assert whole.advance(5, whole_episodes=True) == 5
    assert whole.episode == stepped.episode and np.array_equal(whole.q, stepped.q)
    assert whole.advance(1000, whole_episodes=True) == 35 and whole.done  # it stops at the run's end
    assert whole.advance(3) == 0
