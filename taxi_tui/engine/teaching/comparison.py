"""The tutorial's comparison: the random agent (with and without a time limit) against a Q-table,
over the same seeded episodes, beside the exact optimum. ``taxi-tui eval`` prints it."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from taxi_tui.engine.rl.agents import GreedyAgent, RandomAgent, agent_rng
from taxi_tui.engine.rl.envs import EnvConfig, is_exact_table, make_env, penalty_reward, shape_of
from taxi_tui.engine.rl.episode import Episode
from taxi_tui.engine.rl.evaluate import (
    EvalResult, Optimality, Optimum, evaluate, greedy_return, optimality, optimum, reached_goal,
)
from taxi_tui.engine.rl.model import env_model
from taxi_tui.engine.files.storage import QTable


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
    #: The greedy Q-agent's exact expected return within the horizon (None where ``P`` is not exact).
    greedy_value: float | None = None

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
            "greedy_return": self.greedy_value,
        }


def random_agent_factory(n_actions: int):
    """The random agent of episode sequence seed ``s``: its own stream, apart from the env's."""
    return lambda seed: RandomAgent(n_actions, agent_rng(seed))


def compare(config: EnvConfig, qtable: QTable, episodes: int = 100, seed: int = 0) -> Comparison:
    """Evaluate the random agent (unbounded and time-limited) and the greedy Q-agent on episodes
    ``seed .. seed + episodes - 1``."""
    model = env_model(config)
    random_agent = random_agent_factory(model.n_actions)
    best = optimum(config, model)
    return Comparison(
        config=config, episodes=episodes, seed=seed, qtable=qtable,
        random_unbounded=evaluate(config, random_agent, episodes, seed, unbounded=True, name="random"),
        random=evaluate(config, random_agent, episodes, seed, name="random"),
        q=evaluate(config, lambda _s: GreedyAgent(qtable.q), episodes, seed, name="q"),
        optimum=best,
        optimality=optimality(model, qtable.q, best, penalty_reward(config)),
        greedy_value=greedy_return(model, qtable.q, best.horizon) if is_exact_table(config) else None,
    )


@dataclass
class _Tally:
    """Per-episode results of one agent, as :func:`~taxi_tui.engine.rl.evaluate.evaluate` keeps them."""

    steps: list[int] = field(default_factory=list)
    returns: list[float] = field(default_factory=list)
    penalties: list[int] = field(default_factory=list)
    successes: list[bool] = field(default_factory=list)

    def add(self, episode: Episode, config: EnvConfig) -> None:
        t = episode.tally
        self.steps.append(t.timesteps)
        self.returns.append(t.total_reward)
        self.penalties.append(t.penalties)
        self.successes.append(reached_goal(config, episode.last))

    def result(self, name: str, seed: int, unbounded: bool) -> EvalResult:
        return EvalResult(name, len(self.steps), seed, unbounded, np.array(self.steps, dtype=np.int64),
                          np.array(self.returns, dtype=np.float64), np.array(self.penalties, dtype=np.int64),
                          np.array(self.successes, dtype=bool))


class SideBySide:
    """The random agent (no time limit, as the tutorial ran it) and the greedy Q-agent (the env's
    limit) played step by step through the same seeded episodes: episode k resets with seed + k.

    The agents are the ones ``taxi-tui eval`` evaluates (one random agent drawing from its own
    stream across the episodes), so when all episodes are done, :meth:`results` equal ``eval``'s
    ``random_unbounded`` and ``q`` figures for the same seed, episodes and table.
    """

    def __init__(self, config: EnvConfig, qtable: QTable, episodes: int = 100, seed: int = 0) -> None:
        self.config, self.qtable, self.episodes, self.seed = config, qtable, episodes, seed
        self.env = make_env(config)
        n_actions = shape_of(self.env)[1]
        self.random_agent = random_agent_factory(n_actions)(seed)
        self.greedy = GreedyAgent(qtable.q)
        self.index = 0
        self.fast_forwarded = 0
        self._random, self._q = _Tally(), _Tally()
        self._start_episodes()

    def _start_episodes(self) -> None:
        seed = self.seed + self.index
        self.random_episode = Episode(self.config, seed, max_steps=0)
        self.q_episode = Episode(self.config, seed, env=self.env)

    @property
    def done(self) -> bool:
        """Every episode played by both agents."""
        return self.index >= self.episodes

    @property
    def episode_done(self) -> bool:
        return self.random_episode.done and self.q_episode.done

    def step(self, steps: int = 1) -> None:
        """Up to ``steps`` steps of each agent in the current episode."""
        for _ in range(steps):
            if not self.random_episode.done:
                self.random_episode.step(self.random_agent.act(self.random_episode.state))
            if not self.q_episode.done:
                self.q_episode.step(self.greedy.act(self.q_episode.state))

    def fast_forward(self) -> int:
        """Play the random agent's episode to its end at once; the steps it took."""
        before = self.random_episode.tally.timesteps
        while not self.random_episode.done:
            self.random_episode.step(self.random_agent.act(self.random_episode.state))
        taken = self.random_episode.tally.timesteps - before
        self.fast_forwarded += taken
        return taken

    def finish_episode(self) -> int:
        """Play the current episode of both agents to its end at once; the random agent's steps that
        took (all of them counted in ``fast_forwarded``: none was shown)."""
        taken = self.fast_forward()
        while not self.q_episode.done:
            self.q_episode.step(self.greedy.act(self.q_episode.state))
        return taken

    def next_episode(self) -> None:
        """Count the finished episode of both agents and start the next one (until all are done)."""
        if not self.episode_done or self.done:
            return
        self._random.add(self.random_episode, self.config)
        self._q.add(self.q_episode, self.config)
        self.index += 1
        if not self.done:
            self._start_episodes()

    def run_to_end(self) -> None:
        """Play every remaining episode at once."""
        while not self.done:
            self.finish_episode()
            self.next_episode()

    def results(self) -> tuple[EvalResult, EvalResult] | None:
        """(random, Q-agent) over the episodes finished so far, None before the first."""
        if not self._q.steps:
            return None
        return self._random.result("random", self.seed, True), self._q.result("q", self.seed, False)
