"""The bulk trainer: the same learning as the step-wise learner, compiled, over the model.

numba is imported (through :mod:`taxi_tui.engine.rl.kernel`) only when a bulk run starts.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from taxi_tui.engine.rl.agents import agent_rng
from taxi_tui.engine.rl.algorithms import KERNEL_CODES, PLANNERS
from taxi_tui.engine.rl.envs import EnvConfig, is_exact_table, penalty_reward
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.model import Model, env_model
from taxi_tui.engine.rl.evaluate import greedy_return
from taxi_tui.engine.rl.planning import LearnedModel, planning_stats
from taxi_tui.engine.rl.qlearning import (
    PROGRESS_INTERVAL, Curves, Progress, ProgressFn, StopFn, TrainConfig, TrainResult, double_tables,
)


@dataclass(frozen=True, eq=False)
class Chunked:
    """What :func:`run_compiled` did: episodes and steps run, per-episode curves, and timings."""

    episodes_done: int
    env_steps: int
    steps: np.ndarray
    returns: np.ndarray
    penalties: np.ndarray
    cancelled: bool
    seconds: float
    compile_seconds: float
    greedy_episodes: np.ndarray | None = None
    greedy_returns: np.ndarray | None = None
    planning_updates: int = 0


class _Kernel:
    """The compiled kernel bound to one run's arrays: ``run(ep, end)`` trains those episodes."""

    def __init__(self, model: Model, q: np.ndarray, config: TrainConfig, env_rng, agent, last: int,
                 tables: np.ndarray | None, learned: LearnedModel | None) -> None:
        if config.algorithm == "double-q" and tables is None:
            raise TaxiTuiError("double-q needs its two tables")
        if config.algorithm in PLANNERS and learned is None:
            raise TaxiTuiError(f"{config.algorithm} needs its learned model")
        self.model, self.q, self.env_rng, self.agent = model, q, env_rng, agent
        self.fn, self.learner = _entry(config, tables, learned)
        # 0 means no time limit; the kernel counts steps, so give it a bound it never reaches.
        self.max_steps = config.env.time_limit() or np.iinfo(np.int64).max
        self.schedules = config.schedule_arrays()
        penalty = penalty_reward(config.env)
        self.penalty = math.nan if penalty is None else float(penalty)
        self.steps, self.returns = np.zeros(last, np.int64), np.zeros(last, np.float64)
        self.penalties = np.zeros(last, np.int64)

    def run(self, ep: int, end: int, env_limit: int) -> tuple[int, int, int]:
        """Episodes ``ep .. end - 1``, at most ``env_limit`` env steps: (env steps, episodes, planning updates)."""
        m = self.model
        env = (m.next_states, m.cumprobs, m.n_outcomes, m.rewards, m.terminated, m.initial_cum)
        return self.fn(env, self.q, *self.learner, self.schedules, ep, end, self.max_steps, self.penalty,
                       self.env_rng, self.agent, (self.steps, self.returns, self.penalties), env_limit)


def _entry(config: TrainConfig, tables: np.ndarray | None, learned: LearnedModel | None) -> tuple:
    """The kernel's entry point for ``config``'s family and the arguments of its own it takes.

    Each family's is imported (and so compiled) only when it runs: a model-free run never
    compiles the planners' model and queue, nor a Dyna-Q run prioritized sweeping's heap.
    """
    if config.algorithm == "dyna-q":
        from taxi_tui.engine.rl.planning_kernel import run_dyna_q

        return run_dyna_q, (learned.arrays(), config.fresh_value(), config.plan_steps)
    if config.algorithm == "prioritized-sweeping":
        from taxi_tui.engine.rl.planning_kernel import run_sweeping

        return run_sweeping, (learned.arrays(), config.fresh_value(), config.plan_steps, config.threshold)
    from taxi_tui.engine.rl.kernel import run_episodes  # numba: only when a compiled run starts

    # The kernel takes one array type: an empty pair where the algorithm keeps a single table.
    return run_episodes, (KERNEL_CODES[config.algorithm], np.zeros((2, 0, 0)) if tables is None else tables)


def run_compiled(
    model: Model,
    q: np.ndarray,
    config: TrainConfig,
    env_rng: np.random.Generator,
    agent: np.random.Generator,
    first: int,
    last: int,
    on_progress: ProgressFn | None = None,
    should_stop: StopFn | None = None,
    greedy_every: int = 0,
    tables: np.ndarray | None = None,
    learned: LearnedModel | None = None,
    steps_before: int = 0,
) -> Chunked:
    """Run episodes ``first .. last - 1`` of ``config`` on ``q`` in place, with the compiled kernel.

    ``env_rng`` is the env's generator (what ``env.reset(seed=...)`` seeded) and ``agent`` the
    agent's: they are advanced exactly as the step-wise learner would advance them, so a run can
    start fresh (``first`` 0) or carry on where a :class:`StepLearner` stands, bit for bit. Every
    ``greedy_every`` episodes (0: never) the greedy policy's exact expected return is measured.
    Double Q learns on ``tables`` (shape (2, states, actions), in place) and keeps ``q`` their mean;
    the planners plan on ``learned`` (in place); ``config.env_steps`` counts ``steps_before`` taken.
    """
    kernel = _Kernel(model, q, config, env_rng, agent, last, tables, learned)
    # An empty call compiles the kernel (or loads it from the cache) outside the timed run.
    t0 = time.perf_counter()
    kernel.run(first, first, 0)
    compile_seconds = time.perf_counter() - t0
    horizon = config.env.horizon()
    budget = (config.env_steps or np.iinfo(np.int64).max) - steps_before
    marks: list[tuple[int, float]] = []
    start = last_report = time.perf_counter()
    ep, env_steps, planned, chunk, cancelled, measuring = first, 0, 0, 64, False, 0.0
    while ep < last and env_steps < budget:
        if should_stop is not None and should_stop():
            cancelled = True
            break
        t0 = time.perf_counter()
        end = min(last, ep + chunk, (ep // greedy_every + 1) * greedy_every if greedy_every else last)
        steps, episodes, plans = kernel.run(ep, end, budget - env_steps)
        env_steps, planned, ep = env_steps + steps, planned + plans, ep + episodes
        if greedy_every and (ep % greedy_every == 0 or ep == last or env_steps >= budget):
            t1 = time.perf_counter()
            marks.append((ep, greedy_return(model, q, horizon)))
            measuring += time.perf_counter() - t1
            t0 += time.perf_counter() - t1
        # Size the next chunk so progress arrives about ten times a second.
        chunk = int(min(max(chunk * PROGRESS_INTERVAL / max(time.perf_counter() - t0, 1e-6), 64), 4 * chunk + 64))
        now = time.perf_counter()
        if on_progress is not None and (now - last_report >= PROGRESS_INTERVAL or ep == last or env_steps >= budget):
            last_report = now
            # Views of the episodes done: the kernel only writes the ones after them.
            done = Curves(kernel.returns[first:ep], kernel.steps[first:ep], kernel.penalties[first:ep], 1,
                          *_greedy_arrays(marks))
            on_progress(Progress(ep - first, last - first, env_steps, now - start, done, config.env_steps))
    # Measuring the greedy policy is not training: the seconds (and the steps per second) leave it out.
    return Chunked(ep - first, env_steps, kernel.steps[first:ep], kernel.returns[first:ep],
                   kernel.penalties[first:ep], cancelled, time.perf_counter() - start - measuring, compile_seconds,
                   *_greedy_arrays(marks), planned)


def _greedy_arrays(marks: list[tuple[int, float]]) -> tuple[np.ndarray | None, np.ndarray | None]:
    if not marks:
        return None, None
    return np.array([m[0] for m in marks], dtype=np.int64), np.array([m[1] for m in marks], dtype=np.float64)


def train_bulk(
    config: TrainConfig,
    on_progress: ProgressFn | None = None,
    should_stop: StopFn | None = None,
    model: Model | None = None,
    greedy_every: int = 0,
) -> TrainResult:
    """Train with the compiled kernel; same contract and result as ``StepLearner.train``.

    Raises:
        TaxiTuiError: for envs whose dynamics ``P`` does not hold (use the step trainer there).
    """
    config = config.with_seed()
    check_exact(config)
    model = model or env_model(config.env)
    q = np.full((model.n_states, model.n_actions), config.start_value, dtype=np.float64)
    tables = double_tables(q) if config.algorithm == "double-q" else None
    learned = LearnedModel(model.n_states, model.n_actions, model.next_states.shape[2]) \
        if config.algorithm in PLANNERS else None
    # The env's stream is what ``env.reset(seed=seed)`` would seed; the agent's is its own.
    run = run_compiled(model, q, config, np.random.default_rng(config.seed), agent_rng(config.seed), 0,
                       config.episodes, on_progress, should_stop, greedy_every, tables, learned)
    return TrainResult(
        q=q, config=config, trainer="bulk", episodes_done=run.episodes_done, env_steps=run.env_steps,
        seconds=run.seconds, steps=run.steps, returns=run.returns, penalties=run.penalties,
        cancelled=run.cancelled, compile_seconds=run.compile_seconds,
        greedy_episodes=run.greedy_episodes, greedy_returns=run.greedy_returns, tables=tables,
        planning=None if learned is None else planning_stats(learned, run.planning_updates),
    )


def check_exact(config: TrainConfig) -> None:
    """Refuse an env whose dynamics ``P`` does not hold (the compiled model would be wrong).

    Raises:
        TaxiTuiError: saying to use the step-wise trainer instead.
    """
    if not is_exact_table(config.env):
        raise TaxiTuiError(
            f"{config.env.id} with {config.env.kwargs} has behaviour outside its table P; use --trainer step"
        )


def warm_up(algorithm: str = "q-learning") -> float:
    """Compile (or load from cache) ``algorithm``'s kernel on a tiny run; return the seconds it took."""
    t0 = time.perf_counter()
    train_bulk(TrainConfig(env=EnvConfig(), episodes=2, seed=0, algorithm=algorithm))
    return time.perf_counter() - t0
