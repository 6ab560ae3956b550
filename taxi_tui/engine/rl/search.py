"""Grid search over hyperparameters x seeds, ranked by the tutorial's reward per timestep."""

from __future__ import annotations

import itertools
import os
from dataclasses import dataclass, field, replace
from functools import lru_cache
from typing import Any, Callable, Iterator

import numpy as np

from taxi_tui.engine.rl.agents import GreedyAgent
from taxi_tui.engine.rl.algorithms import DEFAULT_ALGORITHM
from taxi_tui.engine.rl.envs import EnvConfig, is_exact_table, penalty_reward
from taxi_tui.engine.errors import TaxiTuiError, printable
from taxi_tui.engine.rl.evaluate import (
    SUMMARY_SEED, attainment, evaluate, greedy_return, greedy_sweep, optimality, optimum,
)
from taxi_tui.engine.rl.model import Model, env_model
from taxi_tui.engine.jobs import in_processes
from taxi_tui.engine.rl.qlearning import StopFn, TrainConfig
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.training import train

#: The most runs (grid points x seeds) one search may ask for: a few hours of work at most.
MAX_RUNS = 100_000
#: The most worker processes one search starts, whatever it is asked for.
MAX_WORKERS = 64


@dataclass(frozen=True)
class SearchSpace:
    """The grid: every combination of the lists, each trained with ``seeds`` seeds (0..seeds-1)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    episodes: int = 3_000
    alphas: tuple[float, ...] = (0.1, 0.5, 1.0)
    gammas: tuple[float, ...] = (0.6, 0.9, 0.99)
    epsilons: tuple[float, ...] = (0.1,)
    alpha_decays: tuple[str, ...] = ("constant",)
    epsilon_decays: tuple[str, ...] = ("constant",)
    q_inits: tuple[float, ...] = (0.0,)
    seeds: int = 3
    #: The first seed: a grid point trains with seeds first_seed .. first_seed + seeds - 1.
    first_seed: int = 0
    #: What learns at every grid point.
    algorithm: str = DEFAULT_ALGORITHM
    #: Every run stops after this many env steps (None: after its episodes).
    env_steps: int | None = None
    #: The planners' options, the same at every grid point: ``TrainConfig`` fields by name.
    planning: tuple[tuple[str, Any], ...] = ()

    def configs(self) -> list[TrainConfig]:
        """One TrainConfig per grid point (seed left unset).

        Raises:
            TaxiTuiError: for an empty grid, one too large, or a grid point the config refuses.
        """
        points = (len(self.alphas) * len(self.gammas) * len(self.epsilons) * len(self.alpha_decays)
                  * len(self.epsilon_decays) * len(self.q_inits))
        if points * self.seeds > MAX_RUNS:
            raise TaxiTuiError(f"the search asks for {points:,} configurations x {self.seeds:,} seeds = "
                               f"{points * self.seeds:,} runs; at most {MAX_RUNS:,} fit in one search")
        out = []
        for a, g, e, ad, ed, qi in itertools.product(
            self.alphas, self.gammas, self.epsilons, self.alpha_decays, self.epsilon_decays, self.q_inits
        ):
            out.append(TrainConfig(env=self.env, episodes=self.episodes, alpha=Schedule.parse(a, ad),
                                   gamma=Schedule(g), epsilon=Schedule.parse(e, ed), q_init=qi,
                                   algorithm=self.algorithm, env_steps=self.env_steps, **dict(self.planning)))
        if not out:
            raise TaxiTuiError("the search grid is empty")
        return out


@dataclass(frozen=True)
class SearchRow:
    """One grid point's results over its seeds."""

    config: TrainConfig
    seeds: int
    reward_per_move: float
    reward_per_move_std: float
    mean_penalties: float
    mean_timesteps: float
    optimal_share: float | None
    all_optimal_seeds: int | None
    env_steps: int
    train_seconds: float
    #: The greedy policies' exact expected return, and the share of the optimum it reaches (see
    #: :func:`~taxi_tui.engine.rl.evaluate.attainment`): the mean and the worst over the seeds.
    #: None where ``P`` does not hold the dynamics (fickle Taxi).
    greedy_return: float | None = None
    attained: float | None = None
    attained_worst: float | None = None
    #: The planners' planning updates over the seeds (counted apart from the env steps).
    planning_updates: int = 0

    def label(self) -> dict[str, Any]:
        c = self.config
        return {"alpha": c.alpha.describe(), "gamma": c.gamma.describe(), "epsilon": c.epsilon.describe(),
                "q_init": c.q_init}

    def to_json(self) -> dict[str, Any]:
        return {
            **self.label(),
            "config": self.config.to_json(),
            "seeds": self.seeds,
            "reward_per_move": self.reward_per_move,
            "reward_per_move_std": self.reward_per_move_std,
            "mean_penalties": self.mean_penalties,
            "mean_timesteps": self.mean_timesteps,
            "optimal_share": self.optimal_share,
            "all_optimal_seeds": self.all_optimal_seeds,
            "env_steps": self.env_steps,
            "train_seconds": self.train_seconds,
            "greedy_return": self.greedy_return,
            "attained": self.attained,
            "attained_worst": self.attained_worst,
            "planning_updates": self.planning_updates,
        }


@lru_cache(maxsize=8)
def _model(config: EnvConfig) -> Model:
    """A worker's compiled model of an env, made once for all the runs it is handed."""
    return env_model(config)


def run_job(config_json: dict[str, Any]) -> dict[str, Any]:
    """Train one (config, seed) and score its greedy policy; runs in a worker process."""
    config = TrainConfig.from_json(config_json)
    env = config.env
    model = _model(env)
    result = train(config, model=model)
    best = optimum(env, model)
    penalty = penalty_reward(env)
    if model.deterministic:
        # Every start state once: exact, and cheaper than sampling.
        sweep = greedy_sweep(model, result.q, best.horizon, penalty=penalty)
        opt = optimality(model, result.q, best, penalty)
        rpm, pens, steps = sweep.reward_per_move, float(sweep.penalties.mean()), float(sweep.steps.mean())
        share = opt.share
    else:
        ev = evaluate(env, lambda _s: GreedyAgent(result.q), 200, seed=SUMMARY_SEED)
        rpm, pens, steps, share = ev.reward_per_move, ev.mean_penalties, ev.mean_steps, None
    value = greedy_return(model, result.q, best.horizon) if is_exact_table(env) else None
    return {"reward_per_move": rpm, "penalties": pens, "timesteps": steps, "share": share,
            "env_steps": result.env_steps, "seconds": result.seconds, "greedy_return": value,
            "attained": None if value is None else attainment(value, best.mean_return),
            "planning_updates": 0 if result.planning is None else result.planning.updates}


def _aggregate(config: TrainConfig, runs: list[dict[str, Any]]) -> SearchRow:
    rpm = np.array([r["reward_per_move"] for r in runs])
    shares = [r["share"] for r in runs]
    has_share = all(s is not None for s in shares)
    exact = all(r.get("greedy_return") is not None for r in runs)
    attained = [r["attained"] for r in runs] if exact else None
    return SearchRow(
        config=config,
        seeds=len(runs),
        reward_per_move=float(rpm.mean()),
        reward_per_move_std=float(rpm.std()),
        mean_penalties=float(np.mean([r["penalties"] for r in runs])),
        mean_timesteps=float(np.mean([r["timesteps"] for r in runs])),
        optimal_share=float(np.mean(shares)) if has_share else None,
        all_optimal_seeds=sum(s >= 1.0 for s in shares) if has_share else None,
        env_steps=int(sum(r["env_steps"] for r in runs)),
        train_seconds=float(sum(r["seconds"] for r in runs)),
        greedy_return=float(np.mean([r["greedy_return"] for r in runs])) if exact else None,
        attained=float(np.mean(attained)) if attained else None,
        attained_worst=float(np.min(attained)) if attained else None,
        planning_updates=int(sum(r["planning_updates"] for r in runs)),
    )


def rank(rows: list[SearchRow]) -> list[SearchRow]:
    """Best first: reward per timestep, then fewer penalties, then more optimal start states."""
    return sorted(rows, key=lambda r: (-r.reward_per_move, r.mean_penalties, -(r.optimal_share or 0.0)))


def run_search(
    space: SearchSpace,
    workers: int | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    should_stop: StopFn | None = None,
) -> list[SearchRow]:
    """Run the grid on ``workers`` processes (all cores by default; 1 runs in this process).

    ``should_stop`` is polled about ten times a second; when it answers True the worker processes
    are terminated (none is left behind) and the rows of the runs finished so far are returned.

    Raises:
        TaxiTuiError: for a grid that cannot run, or any failure of a run (one line).
    """
    configs = space.configs()
    return rank(run_configs(configs, range(space.first_seed, space.first_seed + space.seeds), workers,
                            on_progress, should_stop))


def run_configs(
    configs: list[TrainConfig],
    seeds: range,
    workers: int | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    should_stop: StopFn | None = None,
) -> list[SearchRow]:
    """Train and score each config with each of ``seeds``, as :func:`run_search` does; one row per
    config that ran, in the order of ``configs``.

    Raises:
        TaxiTuiError: for any failure of a run (one line).
    """
    jobs = [(i, replace(c, seed=seed).to_json()) for i, c in enumerate(configs) for seed in seeds]
    results: dict[int, list[dict[str, Any]]] = {i: [] for i in range(len(configs))}
    workers = max(1, min(workers or os.cpu_count() or 1, len(jobs), MAX_WORKERS))
    runs = _in_process(jobs, should_stop) if workers == 1 else _in_pool(jobs, workers, should_stop)
    try:
        for done, (i, result) in enumerate(runs, 1):
            results[i].append(result)
            if on_progress:
                on_progress(done, len(jobs))
    except TaxiTuiError:
        raise
    except Exception as exc:  # noqa: BLE001 - whatever a worker raised, the caller gets one line
        raise TaxiTuiError(f"the search failed: {type(exc).__name__}: {printable(exc)[:160]}") from None
    return [_aggregate(configs[i], got) for i, got in results.items() if got]


def _indexed_job(job: tuple[int, dict[str, Any]]) -> tuple[int, dict[str, Any]]:
    return job[0], run_job(job[1])


def _in_process(jobs: list, should_stop: StopFn | None) -> Iterator[tuple[int, dict[str, Any]]]:
    for job in jobs:
        if should_stop is not None and should_stop():
            return
        yield _indexed_job(job)


def _in_pool(jobs: list, workers: int, should_stop: StopFn | None) -> Iterator[tuple[int, dict[str, Any]]]:
    return in_processes(_indexed_job, jobs, workers, should_stop)
