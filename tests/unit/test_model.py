import numpy as np
import pytest
from gymnasium.envs.toy_text.utils import categorical_sample

from taxi_tui.engine.rl.envs import EnvConfig, make_env
from taxi_tui.engine.rl.model import compile_model

CONFIGS = [
    EnvConfig(),
    EnvConfig(kwargs={"is_rainy": True}),
    EnvConfig("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}),
    EnvConfig("CliffWalking-v1"),
]


@pytest.mark.parametrize("config", CONFIGS, ids=lambda c: f"{c.id}{c.kwargs}")
def test_compiled_arrays_equal_P(config):
    env = make_env(config)
    model = compile_model(env)
    table = env.unwrapped.P
    for s in range(model.n_states):
        for a in range(model.n_actions):
            outcomes = table[s][a]
            n = model.n_outcomes[s, a]
            assert n == len(outcomes)
            for k, (p, s2, r, done) in enumerate(outcomes):
                assert model.probs[s, a, k] == p
                assert model.next_states[s, a, k] == s2
                assert model.rewards[s, a, k] == r
                assert model.terminated[s, a, k] == done
            assert np.all(model.probs[s, a, n:] == 0)
            assert np.isclose(model.probs[s, a, :n].sum(), 1.0)
    assert np.array_equal(model.initial, env.unwrapped.initial_state_distrib)


@pytest.mark.parametrize("config", CONFIGS[1:3], ids=lambda c: f"{c.id}{c.kwargs}")
def test_sampling_matches_gymnasiums_categorical_sample(config):
    env = make_env(config)
    model = compile_model(env)
    table = env.unwrapped.P
    rng = np.random.default_rng(0)
    for _ in range(2000):
        s, a = int(rng.integers(model.n_states)), int(rng.integers(model.n_actions))
        u = float(rng.random())
        k = categorical_sample([t[0] for t in table[s][a]], _Fixed(u))
        assert model.sample(s, a, u)[0] == int(table[s][a][k][1])
    assert model.sample_start(0.5) == int(categorical_sample(model.initial, _Fixed(0.5)))


class _Fixed:
    """A generator stand-in that always draws ``u``."""

    def __init__(self, u):
        self.u = u

    def random(self):
        return self.u


def test_determinism_flag():
    assert compile_model(make_env(EnvConfig())).deterministic
    assert not compile_model(make_env(EnvConfig(kwargs={"is_rainy": True}))).deterministic
