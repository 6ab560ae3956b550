"""Two algorithms learning the same env from the same seed: the classic lesson of Sutton & Barto's
chapter 6 (Example 6.6). On CliffWalking with epsilon 0.1 and alpha 0.5, SARSA learns the safe path
away from the edge and Q-learning the shortest one along it, and SARSA does better *while
learning*: its own exploring moves are in its values, so it keeps away from where a random move
falls. The book's figure averages the online return per episode over many runs; so does this.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS, check_algorithm
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.evaluate import greedy_return, optimum
from taxi_tui.engine.rl.model import Model, env_model
from taxi_tui.engine.rl.qlearning import TrainConfig
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.training import train

#: The book's settings: epsilon 0.1, alpha 0.5, undiscounted, 500 episodes.
BOOK_EPISODES = 500
BOOK_ALPHA, BOOK_EPSILON, BOOK_GAMMA = 0.5, 0.1, 1.0
#: Runs averaged for the online-return curve (the book averages more; 10 already show the gap).
RUNS = 10
#: The last episodes whose online returns are compared (the book reads its figure's right end).
TAIL = 100
#: The book's pair: the on-policy learner and the off-policy one.
RACE_PAIR = ("sarsa", "q-learning")


def race_config(env: EnvConfig, algorithm: str, seed: int, episodes: int = BOOK_EPISODES) -> TrainConfig:
    """One side of the race: the book's hyperparameters with ``algorithm`` on ``env`` from ``seed``."""
    return TrainConfig(env=env, episodes=episodes, alpha=Schedule(BOOK_ALPHA), gamma=Schedule(BOOK_GAMMA),
                       epsilon=Schedule(BOOK_EPSILON), seed=seed, algorithm=check_algorithm(algorithm))


class GreedyPath(NamedTuple):
    """The states a greedy policy visits, and whether its episode ends there (else it goes round)."""

    states: list[int]
    ends: bool

    @property
    def steps(self) -> int:
        return len(self.states) - 1

    def describe(self) -> str:
        """``greedy path 13 steps to the end`` or ``greedy path goes round after 2 steps``."""
        return f"greedy path {self.steps} steps to the end" if self.ends else \
            f"greedy path goes round after {self.steps} steps"


def greedy_path(model: Model, q: np.ndarray, horizon: int) -> GreedyPath:
    """The states the greedy policy (first best on ties) visits from the most likely start, taking
    each action's most likely outcome, until the episode ends, a state repeats, or ``horizon``."""
    state = int(np.argmax(model.initial))
    path = [state]
    for _ in range(horizon):
        a = int(np.argmax(q[state]))
        k = int(np.argmax(model.probs[state, a]))
        if model.terminated[state, a, k]:
            return GreedyPath([*path, int(model.next_states[state, a, k])], True)
        state = int(model.next_states[state, a, k])
        if state in path:
            break
        path.append(state)
    return GreedyPath(path, False)


@dataclass(frozen=True, eq=False)
class RaceFigures:
    """One algorithm over ``runs`` seeds: its online return per episode (the mean over the runs),
    each run's mean online return over the last ``TAIL`` episodes, and each run's greedy policy's
    exact expected return after learning (with the steps of its path, and whether the path ends:
    with alpha 0.5 a table's noise can leave a greedy policy that goes round)."""

    algorithm: str
    online: np.ndarray
    tail: np.ndarray
    greedy: np.ndarray
    path_steps: np.ndarray
    path_ends: np.ndarray

    @property
    def label(self) -> str:
        return ALGORITHM_LABELS[self.algorithm]

    def to_json(self) -> dict[str, Any]:
        return {"algorithm": self.algorithm, "runs": len(self.tail),
                f"online_last_{TAIL}": [float(x) for x in self.tail],
                "greedy_return": [float(x) for x in self.greedy],
                "greedy_path_steps": [int(x) for x in self.path_steps],
                "greedy_path_ends": [bool(x) for x in self.path_ends]}


def race(env: EnvConfig, algorithms: tuple[str, ...], runs: int = RUNS, episodes: int = BOOK_EPISODES,
         first_seed: int = 0) -> list[RaceFigures]:
    """Each algorithm trained ``runs`` times (seeds ``first_seed``..), with the book's settings:
    the figures behind the side-by-side screen's plot and the cliff lesson's numbers."""
    model = env_model(env)
    horizon = optimum(env, model).horizon
    out = []
    for algorithm in algorithms:
        results = [train(race_config(env, algorithm, seed, episodes), model=model)
                   for seed in range(first_seed, first_seed + runs)]
        paths = [greedy_path(model, r.q, horizon) for r in results]
        out.append(RaceFigures(
            algorithm=algorithm,
            online=np.mean([r.returns for r in results], axis=0),
            tail=np.array([r.returns[-TAIL:].mean() for r in results]),
            greedy=np.array([greedy_return(model, r.q, horizon) for r in results]),
            path_steps=np.array([p.steps for p in paths]),
            path_ends=np.array([p.ends for p in paths]),
        ))
    return out


def race_lines(figures: list[RaceFigures]) -> list[str]:
    """The race in a few lines: online returns while learning, and the greedy path after."""
    lines = []
    for f in figures:
        ends = f.path_steps[f.path_ends]
        path = (f"its path ends in {len(ends)} of {len(f.tail)} runs, {int(np.median(ends))} steps (median)"
                if len(ends) else "its path never ends")
        lines.append(f"{f.label}: online return over the last {TAIL} episodes {f.tail.mean():.1f} "
                     f"(runs {f.tail.min():.1f} to {f.tail.max():.1f}); greedy policy after learning "
                     f"{f.greedy.mean():.1f}, {path}")
    return lines
