"""Sample efficiency: how many real env steps a learner needs before its greedy policy is optimal.

The compiled trainer runs one episode at a time, and after each the greedy policy is checked: on
a deterministic env, optimal from every start state (as :func:`optimality` finds); on a
stochastic one, an exact expected return within ``TOLERANCE`` of the optimal policy's (the greedy
policy of the optimum's Q). A run stops where its config stops (episodes or env steps).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from taxi_tui.engine.rl.agents import agent_rng
from taxi_tui.engine.rl.algorithms import PLANNERS
from taxi_tui.engine.rl.bulk import check_exact, run_compiled, train_bulk
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.evaluate import greedy_return, optimality, optimum
from taxi_tui.engine.rl.model import Model, env_model
from taxi_tui.engine.rl.planning import LearnedModel
from taxi_tui.engine.rl.qlearning import (
    DEFAULT_PRESET,
    TrainConfig,
    double_tables,
    preset,
)

#: On a stochastic env, how close to the optimal policy's exact return counts as optimal (a share of it).
TOLERANCE = 0.01


@dataclass(frozen=True)
class Reached:
    """One seed's run: env steps (and planning updates) when the greedy policy was first optimal
    (None: not within the run), and the seconds of training it took to get there."""

    seed: int
    env_steps: int | None
    planning_updates: int | None
    seconds: float


@dataclass(frozen=True)
class Efficiency:
    """Many seeds' runs of one config: the env steps to optimal, over the seeds that got there."""

    config: TrainConfig
    runs: tuple[Reached, ...]

    @property
    def reached(self) -> list[int]:
        return [r.env_steps for r in self.runs if r.env_steps is not None]

    @property
    def share(self) -> float:
        """The share of seeds whose run reached optimal."""
        return len(self.reached) / max(len(self.runs), 1)

    def quantile(self, q: float) -> float | None:
        """A quantile of the env steps to optimal, counting a seed that never got there as infinite."""
        steps = np.array([np.inf if r.env_steps is None else r.env_steps for r in self.runs], dtype=np.float64)
        return None if not len(steps) else float(np.quantile(steps, q, method="higher"))

    @property
    def seconds(self) -> float:
        """The most training seconds one seed took to reach optimal (or to end its run)."""
        return max((r.seconds for r in self.runs), default=0.0)


def optimal_check(model: Model, config: TrainConfig):
    """A test of a Q-table: is its greedy policy optimal (see the module's note)?"""
    best, horizon = optimum(config.env, model), config.env.horizon()
    if model.deterministic:
        # The mean over the start states is optimal only where every start is (none can do better
        # than its optimum, and each weighs): the same verdict as the sweep, ten times cheaper.
        return lambda q: greedy_return(model, q, horizon) >= best.mean_return - 1e-9 * max(1.0, abs(best.mean_return))
    target = greedy_return(model, best.q, horizon)
    return lambda q: greedy_return(model, q, horizon) >= target - TOLERANCE * abs(target)


def steps_to_optimal(config: TrainConfig, model: Model, is_optimal, every: int = 1) -> Reached:
    """Train ``config`` (with its seed) an episode at a time until ``is_optimal`` says so (asked
    every ``every`` episodes: the count is then up to that many episodes late)."""
    q = np.full((model.n_states, model.n_actions), config.start_value, dtype=np.float64)
    tables = double_tables(q) if config.algorithm == "double-q" else None
    learned = LearnedModel(model.n_states, model.n_actions, model.next_states.shape[2]) \
        if config.algorithm in PLANNERS else None
    env_rng, agent = np.random.default_rng(config.seed), agent_rng(config.seed)
    steps = planned = 0
    seconds = 0.0
    for ep in range(config.episodes):
        t0 = time.perf_counter()
        run = run_compiled(model, q, config, env_rng, agent, ep, ep + 1, tables=tables, learned=learned,
                           steps_before=steps)
        seconds += time.perf_counter() - t0 - run.compile_seconds
        steps, planned = steps + run.env_steps, planned + run.planning_updates
        if run.episodes_done == 0:
            break
        if (ep + 1) % every == 0 and is_optimal(q):
            return Reached(int(config.seed), steps, planned, seconds)
    return Reached(int(config.seed), None, None, seconds)


def measure(config: TrainConfig, seeds: range, model: Model | None = None, every: int = 1) -> Efficiency:
    """Env steps to optimal of ``config`` for each seed of ``seeds`` (checked every ``every`` episodes)."""
    check_exact(config)
    model = model or env_model(config.env)
    is_optimal = optimal_check(model, config)
    return Efficiency(config, tuple(steps_to_optimal(replace(config, seed=s), model, is_optimal, every)
                                    for s in seeds))


#: The planners may take this many env steps in the comparison, to show where they get to optimal.
PLANNER_STEPS = 20_000
#: Q-learning's cap in the comparison (the default preset needs about 187,000 on Taxi), and how
#: often its greedy policy is checked (its episodes are long: each check is ten of them late at most).
Q_LEARNING_STEPS, Q_LEARNING_EPISODES, Q_LEARNING_EVERY = 1_000_000, 20_000, 10


def contenders(env: EnvConfig) -> list[tuple[TrainConfig, int]]:
    """The comparison's three learners on ``env`` and how often each is checked: Q-learning with the
    default preset, Dyna-Q and prioritized sweeping with the planning preset."""
    plan = preset("planning", env=env, env_steps=PLANNER_STEPS, episodes=PLANNER_STEPS)
    return [(preset(DEFAULT_PRESET, env=env, episodes=Q_LEARNING_EPISODES, env_steps=Q_LEARNING_STEPS),
             Q_LEARNING_EVERY), (replace(plan, algorithm="dyna-q"), 1), (plan, 1)]


def compare(env: EnvConfig, seeds: range) -> list[Efficiency]:
    """Env steps to optimal of the three learners of :func:`contenders`, over ``seeds``."""
    model = env_model(env)
    return [measure(config, seeds, model, every) for config, every in contenders(env)]


@dataclass(frozen=True)
class PresetCheck:
    """The planning preset run as it is (its own env-step limit) on many seeds."""

    optimal: int
    seeds: int
    median_seconds: float
    max_seconds: float
    max_env_steps: int


def check_planning_preset(seeds: range, env: EnvConfig | None = None) -> PresetCheck:
    """How many seeds' runs of the planning preset end optimal, and their compute time."""
    config = preset("planning", env=env or EnvConfig())
    model = env_model(config.env)
    best = optimum(config.env, model)
    runs = [train_bulk(replace(config, seed=s), model=model) for s in seeds]
    optimal = sum(optimality(model, r.q, best).share >= 1.0 for r in runs)
    seconds = sorted(r.seconds for r in runs)
    return PresetCheck(optimal, len(runs), seconds[len(seconds) // 2], seconds[-1], max(r.env_steps for r in runs))
