"""Agents that pick actions: random, greedy and epsilon-greedy.

Each agent draws from its own generator, never the env's, so a replay re-simulates with the env's
seed alone.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol, runtime_checkable

from taxi_tui.engine.errors import TaxiTuiError

if TYPE_CHECKING:  # the drive screen names the drivers before numpy is loaded
    import numpy as np

#: Which stream of a seed the agent draws from (the env takes the seed itself).
AGENT_STREAM = 1

#: Everyone who can drive, in the order the app's ``m`` key cycles through them.
DRIVERS = ("human", "random", "q", "epsilon")
#: The drivers that are agents (``watch --agent``, ``record --agent``).
AGENTS = DRIVERS[1:]
#: The drivers that follow a Q-table.
QTABLE_DRIVERS = ("q", "epsilon")
#: How the app and the replay viewer name each driver.
DRIVER_LABELS = {"human": "you", "random": "random agent", "q": "Q-agent (greedy)",
                 "epsilon": "Q-agent (epsilon-greedy)"}


@runtime_checkable
class Agent(Protocol):
    """Anything that picks an action for a state. Agents with randomness draw from ``rng``."""

    name: str

    def act(self, state: int) -> int:
        """The action to take in ``state``."""
        ...


def agent_rng(seed: int | None) -> np.random.Generator:
    """The agent's generator for ``seed``: independent of the env's ``reset(seed=seed)`` stream."""
    import numpy as np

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
        return int(self.q[state].argmax())


@dataclass
class EpsilonGreedyAgent:
    """Explores with probability ``epsilon``, else greedy with random tie-breaking."""

    q: np.ndarray
    epsilon: float = 0.1
    rng: np.random.Generator = field(default_factory=lambda: agent_rng(None))
    name: str = "epsilon"

    def act(self, state: int) -> int:
        return choose_action(self.q[state], self.epsilon, float(self.rng.random()))[0]


def make_agent(driver: str, n_actions: int, q: np.ndarray | None, seed: int | None, epsilon: float = 0.1) -> Agent:
    """Build the agent for a driver name (one of ``AGENTS``).

    Raises:
        TaxiTuiError: for an unknown name, or a Q-agent without a table.
    """
    if driver == "random":
        return RandomAgent(n_actions, agent_rng(seed))
    if driver not in AGENTS:
        raise TaxiTuiError(f"unknown agent {driver!r} (use {', '.join(AGENTS)})")
    if q is None:
        raise TaxiTuiError(f"the {driver!r} agent needs a Q-table")
    if driver == "q":
        return GreedyAgent(q)
    return EpsilonGreedyAgent(q, epsilon, agent_rng(seed))
