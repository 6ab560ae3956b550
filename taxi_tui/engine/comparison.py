"""The tutorial's comparison: the random agent (with and without a time limit) against a Q-table,
over the same seeded episodes, beside the exact optimum. ``taxi-tui eval`` prints it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from taxi_tui.engine.agents import GreedyAgent, RandomAgent, agent_rng
from taxi_tui.engine.envs import EnvConfig, penalty_reward
from taxi_tui.engine.evaluate import EvalResult, Optimality, Optimum, evaluate, optimality, value_iteration
from taxi_tui.engine.model import env_model
from taxi_tui.engine.storage import QTable


@dataclass(frozen=True, eq=False)
class Comparison:
    """Three evaluations over the same seeds, the optimum, and the table's optimality."""

    config: EnvConfig
    episodes: int
    seed: int
    qtable: QTable
    random_unbounded: EvalResult
    random: EvalResult
    q: EvalResult
    optimum: Optimum
    optimality: Optimality | None

    def to_json(self) -> dict[str, Any]:
        return {
            "env": self.config.to_json(),
            "episodes": self.episodes,
            "seed": self.seed,
            "qtable": str(self.qtable.path),
            "random_unbounded": self.random_unbounded.to_json(),
            "random": self.random.to_json(),
            "q": self.q.to_json(),
            "optimum": self.optimum.to_json(),
            "optimality": None if self.optimality is None else self.optimality.to_json(),
        }


def random_agent_factory(n_actions: int):
    """The random agent of episode sequence seed ``s``: its own stream, apart from the env's."""
    return lambda seed: RandomAgent(n_actions, agent_rng(seed))


def compare(config: EnvConfig, qtable: QTable, episodes: int = 100, seed: int = 0) -> Comparison:
    """Evaluate the random agent (unbounded and time-limited) and the greedy Q-agent on episodes
    ``seed .. seed + episodes - 1``."""
    model = env_model(config)
    random_agent = random_agent_factory(model.n_actions)
    optimum = value_iteration(model, config.time_limit())
    return Comparison(
        config=config, episodes=episodes, seed=seed, qtable=qtable,
        random_unbounded=evaluate(config, random_agent, episodes, seed, unbounded=True, name="random"),
        random=evaluate(config, random_agent, episodes, seed, name="random"),
        q=evaluate(config, lambda _s: GreedyAgent(qtable.q), episodes, seed, name="q"),
        optimum=optimum,
        optimality=optimality(model, qtable.q, optimum, penalty_reward(config)),
    )
