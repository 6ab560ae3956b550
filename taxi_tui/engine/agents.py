"""Agents that pick actions: random, greedy and epsilon-greedy.

Each agent draws from its own generator, never the env's, so a replay re-simulates with the env's
seed alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: Which stream of a seed the agent draws from (the env takes the seed itself).
AGENT_STREAM = 1

DRIVERS = ("human", "random", "q", "epsilon")


def agent_rng(seed: int | None) -> np.random.Generator:
    """The agent's generator for ``seed``: independent of the env's ``reset(seed=seed)`` stream."""
    return np.random.default_rng(None if seed is None else [AGENT_STREAM, seed])


def choose_action(q_row: np.ndarray, epsilon: float, u: float) -> tuple[int, bool]:
    """Epsilon-greedy choice from one uniform ``u`` in [0, 1); returns (action, explored).

    ``u < epsilon`` explores: the action is ``u`` rescaled over all actions. Otherwise the rescaled
    ``u`` picks among the actions tied for the best value, so ties are broken at random. Using one
    uniform per step lets the compiled trainer make the very same choices.
    """
    n = len(q_row)
    if u < epsilon:
        return min(int(u / epsilon * n), n - 1), True
    best = q_row[0]
    count = 1
    for b in range(1, n):
        v = q_row[b]
        if v > best:
            best, count = v, 1
        elif v == best:
            count += 1
    pick = min(int((u - epsilon) / (1.0 - epsilon) * count), count - 1)
    for b in range(n):
        if q_row[b] == best:
            if pick == 0:
                return b, False
            pick -= 1
    raise AssertionError("unreachable: a best action always exists")


@dataclass
class RandomAgent:
    """Uniformly random actions, as the tutorial's ``env.action_space.sample()``."""

    n_actions: int
    rng: np.random.Generator = field(default_factory=lambda: agent_rng(None))
    name: str = "random"

    def act(self, state: int) -> int:
        return int(self.rng.integers(self.n_actions))


@dataclass
class GreedyAgent:
    """Always the best action of the Q-table (the first one on a tie, so it is deterministic)."""

    q: np.ndarray
    name: str = "q"

    def act(self, state: int) -> int:
        return int(np.argmax(self.q[state]))


@dataclass
class EpsilonGreedyAgent:
    """Explores with probability ``epsilon``, else greedy with random tie-breaking."""

    q: np.ndarray
    epsilon: float = 0.1
    rng: np.random.Generator = field(default_factory=lambda: agent_rng(None))
    name: str = "epsilon"

    def act(self, state: int) -> int:
        return choose_action(self.q[state], self.epsilon, float(self.rng.random()))[0]


def make_agent(driver: str, n_actions: int, q: np.ndarray | None, seed: int | None, epsilon: float = 0.1):
    """Build the agent for a driver name ("random", "q" or "epsilon")."""
    if driver == "random":
        return RandomAgent(n_actions, agent_rng(seed))
    if q is None:
        raise ValueError(f"the {driver!r} agent needs a Q-table")
    if driver == "q":
        return GreedyAgent(q)
    if driver == "epsilon":
        return EpsilonGreedyAgent(q, epsilon, agent_rng(seed))
    raise ValueError(f"unknown agent {driver!r}")
