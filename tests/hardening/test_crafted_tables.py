"""A crafted table never hangs or crashes: a time limit of 0 or of 1,000,000 steps with a reward
of +1 a step (no optimal episode ever ends) plans within the bounded horizon, in about a second."""

from __future__ import annotations

import time

import numpy as np
import pytest

from taxi_tui.engine.rl.envs import MAX_TIME_LIMIT, NO_LIMIT_HORIZON, EnvConfig
from taxi_tui.engine.rl.evaluate import greedy_sweep, optimum
from taxi_tui.engine.rl.model import env_model


@pytest.mark.parametrize("max_steps", [0, 20_000, MAX_TIME_LIMIT])
def test_planning_never_looks_further_than_the_no_limit_horizon(max_steps):
    assert EnvConfig(max_steps=max_steps).horizon() == NO_LIMIT_HORIZON


def test_a_table_paid_to_drive_forever_has_its_optimum_in_seconds_not_minutes():
    config = EnvConfig(max_steps=MAX_TIME_LIMIT, rewards={"step": 1.0})
    start = time.perf_counter()
    best = optimum(config)
    assert time.perf_counter() - start < 5  # ten minutes before the bound
    assert best.horizon == NO_LIMIT_HORIZON and best.mean_steps is None  # the optimal taxi never delivers
    assert best.mean_return == pytest.approx(NO_LIMIT_HORIZON + 19)  # +1 a step, then the +20 at the end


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
