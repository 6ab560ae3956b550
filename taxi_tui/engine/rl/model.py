"""The env's transition table ``P`` compiled to dense arrays, for fast learning and exact planning.

Outcomes of each (state, action) keep ``P``'s order, and cumulative probabilities are computed
with ``np.cumsum`` exactly as gymnasium's ``categorical_sample`` does, so sampling a uniform ``u``
here picks the same outcome ``env.step`` would pick with the same ``u``.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np

from taxi_tui.engine.rl.envs import EnvConfig, make_env, shape_of


@dataclass(frozen=True, eq=False)
class Model:
    """Dense arrays of shape (states, actions, outcomes); unused outcome slots are padding.

    Attributes:
        next_states: int64 next state of each outcome.
        probs: float64 probability of each outcome (0 in padding).
        cumprobs: float64 running sum of ``probs`` per (state, action), +inf in padding.
        rewards: float64 reward of each outcome.
        terminated: bool, whether the outcome ends the episode.
        n_outcomes: int64 (states, actions), how many outcomes are real.
        initial: float64 (states,), the start distribution.
        initial_cum: float64 (states,), its running sum, as ``reset`` samples it.
    """

    next_states: np.ndarray
    probs: np.ndarray
    cumprobs: np.ndarray
    rewards: np.ndarray
    terminated: np.ndarray
    n_outcomes: np.ndarray
    initial: np.ndarray
    initial_cum: np.ndarray

    @property
    def n_states(self) -> int:
        return int(self.next_states.shape[0])

    @property
    def n_actions(self) -> int:
        return int(self.next_states.shape[1])

    @property
    def deterministic(self) -> bool:
        """True when every (state, action) has a single outcome."""
        return bool(np.all(self.n_outcomes == 1))

    def sample(self, state: int, action: int, u: float) -> tuple[int, float, bool]:
        """The outcome ``env.step`` would take for uniform ``u``: (next state, reward, terminated)."""
        k = pick_outcome(self.cumprobs[state, action], int(self.n_outcomes[state, action]), u)
        return (
            int(self.next_states[state, action, k]),
            float(self.rewards[state, action, k]),
            bool(self.terminated[state, action, k]),
        )

    def sample_start(self, u: float) -> int:
        """The start state ``reset`` would pick for uniform ``u``."""
        return pick_outcome(self.initial_cum, self.n_states, u)


def pick_outcome(cumprobs: np.ndarray, n: int, u: float) -> int:
    """First index whose running probability exceeds ``u``; 0 if none (as ``np.argmax`` gives)."""
    for k in range(n):
        if cumprobs[k] > u:
            return k
    return 0


def compile_model(env: gym.Env) -> Model:
    """Compile ``env.unwrapped.P`` into a :class:`Model`."""
    base = env.unwrapped
    table = base.P
    n_states, n_actions = shape_of(env)
    width = max(len(table[s][a]) for s in range(n_states) for a in range(n_actions))
    shape = (n_states, n_actions, width)
    next_states = np.zeros(shape, dtype=np.int64)
    probs = np.zeros(shape, dtype=np.float64)
    cumprobs = np.full(shape, np.inf, dtype=np.float64)
    rewards = np.zeros(shape, dtype=np.float64)
    terminated = np.zeros(shape, dtype=bool)
    n_outcomes = np.zeros((n_states, n_actions), dtype=np.int64)
    for s in range(n_states):
        for a in range(n_actions):
            outcomes = table[s][a]
            n = len(outcomes)
            n_outcomes[s, a] = n
            p = np.array([o[0] for o in outcomes], dtype=np.float64)
            probs[s, a, :n] = p
            cumprobs[s, a, :n] = np.cumsum(p)
            next_states[s, a, :n] = [int(o[1]) for o in outcomes]
            rewards[s, a, :n] = [float(o[2]) for o in outcomes]
            terminated[s, a, :n] = [bool(o[3]) for o in outcomes]
    initial = np.asarray(base.initial_state_distrib, dtype=np.float64)
    return Model(
        next_states=next_states,
        probs=probs,
        cumprobs=cumprobs,
        rewards=rewards,
        terminated=terminated,
        n_outcomes=n_outcomes,
        initial=initial,
        initial_cum=np.cumsum(initial),
    )


def env_model(config: EnvConfig) -> Model:
    """The compiled model of ``config``'s env."""
    env = make_env(config)
    try:
        return compile_model(env)
    finally:
        env.close()
