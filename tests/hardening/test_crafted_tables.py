"""A crafted table never hangs or crashes: a time limit of 0 or of 1,000,000 steps with a reward
of +1 a step (no optimal episode ever ends) plans within a bounded horizon and bounded work, and
the greedy sweep over every start state steps them all at once."""

from __future__ import annotations

import numpy as np
import pytest

from taxi_tui.engine.rl import evaluate
from taxi_tui.engine.rl.envs import MAX_TIME_LIMIT, NO_LIMIT_HORIZON, EnvConfig
from taxi_tui.engine.rl.evaluate import MAX_PLANNING_WORK, greedy_sweep
from taxi_tui.engine.rl.model import env_model


@pytest.mark.parametrize("max_steps", [0, 20_000, MAX_TIME_LIMIT])
def test_planning_never_looks_further_than_the_no_limit_horizon(max_steps):
    assert EnvConfig(max_steps=max_steps).horizon() == NO_LIMIT_HORIZON


def test_the_greedy_sweep_steps_every_start_at_once_with_the_same_numbers():
    model = env_model(EnvConfig())
    q = np.random.default_rng(3).normal(size=(model.n_states, model.n_actions))
    sweep = greedy_sweep(model, q, 300, penalty=-10.0)
    policy = np.argmax(q, axis=1)
    for i, s in enumerate(sweep.starts[:40]):
        s, total, pen, t, done = int(s), 0.0, 0, 0, False
        while t < 300 and not done:
            a = policy[s]
            r, done, s = model.rewards[s, a, 0], model.terminated[s, a, 0], int(model.next_states[s, a, 0])
            total, pen, t = total + r, pen + (r == -10.0), t + 1
        assert (sweep.steps[i], sweep.returns[i], sweep.penalties[i], sweep.terminated[i]) == (t, total, pen, done)


#: Crafted envs paid +1 a step with the longest time limit: no optimal episode ever ends, so value
#: iteration runs its whole horizon (it was 1,000,000 sweeps, ten minutes of a blank quiz), and the
#: horizon (sweeps) it may run: Taxi's 10,000; a 32 x 32 slippery lake's 12,288 outcomes, fewer.
PAID_TO_WANDER = {
    "taxi": (EnvConfig(max_steps=MAX_TIME_LIMIT, rewards={"step": 1.0}), NO_LIMIT_HORIZON),
    "lake": (EnvConfig("FrozenLake-v1", {"desc": ["S" + "F" * 31, *["F" * 32] * 30, "F" * 31 + "G"],
                                         "is_slippery": True}, MAX_TIME_LIMIT, {"step": 1.0}),
             MAX_PLANNING_WORK // (32 * 32 * 4 * 3)),
}


@pytest.mark.parametrize("name", list(PAID_TO_WANDER))
def test_an_env_paid_to_wander_plans_a_bounded_horizon(monkeypatch, name):
    config, sweeps = PAID_TO_WANDER[name]
    model = env_model(config)
    asked = []

    def planned(model, horizon):
        asked.append(horizon)
        raise StopIteration  # the horizon is what is checked here, not the (half a second of) planning

    monkeypatch.setattr(evaluate, "value_iteration", planned)
    with pytest.raises(StopIteration):
        evaluate.optimum(config, model)
    assert asked == [sweeps] and sweeps <= NO_LIMIT_HORIZON
