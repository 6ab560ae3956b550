"""The bulk trainer: the same learning as the step-wise learner, compiled, over the model.

numba is imported (through :mod:`taxi_tui.engine.kernel`) only when a bulk run starts.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from taxi_tui.engine.agents import agent_rng
from taxi_tui.engine.envs import EnvConfig, is_exact_table, penalty_reward
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.model import Model, env_model
from taxi_tui.engine.qlearning import PROGRESS_INTERVAL, Progress, ProgressFn, StopFn, TrainConfig, TrainResult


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
) -> Chunked:
    """Run episodes ``first .. last - 1`` of ``config`` on ``q`` in place, with the compiled kernel.

    ``env_rng`` is the env's generator (what ``env.reset(seed=...)`` seeded) and ``agent`` the
    agent's: they are advanced exactly as the step-wise learner would advance them, so a run can
    start fresh (``first`` 0) or carry on where a :class:`StepLearner` stands, bit for bit.
    """
    from taxi_tui.engine.kernel import run_episodes  # numba: only when a compiled run starts

    # 0 means no time limit; the kernel counts steps, so give it a bound it never reaches.
    max_steps = config.env.time_limit() or np.iinfo(np.int64).max
    alphas, gammas, epsilons = config.schedule_arrays()
    penalty = penalty_reward(config.env.id)
    penalty = math.nan if penalty is None else float(penalty)
    n = last - first
    steps, returns, penalties = np.zeros(last, np.int64), np.zeros(last, np.float64), np.zeros(last, np.int64)

    def call(ep: int, end: int) -> int:
        return run_episodes(
            model.next_states, model.cumprobs, model.n_outcomes, model.rewards, model.terminated,
            model.initial_cum, q, alphas, gammas, epsilons, ep, end, max_steps, penalty,
            env_rng, agent, steps, returns, penalties,
        )

    # An empty call compiles the kernel (or loads it from the cache) outside the timed run.
    t0 = time.perf_counter()
    call(first, first)
    compile_seconds = time.perf_counter() - t0
    start = last_report = time.perf_counter()
    ep, env_steps, chunk, cancelled = first, 0, 64, False
    while ep < last:
        if should_stop is not None and should_stop():
            cancelled = True
            break
        t0 = time.perf_counter()
        end = min(last, ep + chunk)
        env_steps += call(ep, end)
        ep = end
        # Size the next chunk so progress arrives about ten times a second.
        chunk = int(min(max(chunk * PROGRESS_INTERVAL / max(time.perf_counter() - t0, 1e-6), 64), 4 * chunk + 64))
        now = time.perf_counter()
        if on_progress is not None and (now - last_report >= PROGRESS_INTERVAL or ep == last):
            last_report = now
            on_progress(Progress(ep - first, n, env_steps, now - start))
    return Chunked(ep - first, env_steps, steps[first:ep], returns[first:ep], penalties[first:ep], cancelled,
                   time.perf_counter() - start, compile_seconds)


def train_bulk(
    config: TrainConfig,
    on_progress: ProgressFn | None = None,
    should_stop: StopFn | None = None,
    model: Model | None = None,
) -> TrainResult:
    """Train with the compiled kernel; same contract and result as ``StepLearner.train``.

    Raises:
        TaxiTuiError: for envs whose dynamics ``P`` does not hold (use the step trainer there).
    """
    config = config.with_seed()
    check_exact(config)
    model = model or env_model(config.env)
    q = np.full((model.n_states, model.n_actions), config.q_init, dtype=np.float64)
    # The env's stream is what ``env.reset(seed=seed)`` would seed; the agent's is its own.
    run = run_compiled(model, q, config, np.random.default_rng(config.seed), agent_rng(config.seed), 0,
                       config.episodes, on_progress, should_stop)
    return TrainResult(
        q=q, config=config, trainer="bulk", episodes_done=run.episodes_done, env_steps=run.env_steps,
        seconds=run.seconds, steps=run.steps, returns=run.returns, penalties=run.penalties,
        cancelled=run.cancelled, compile_seconds=run.compile_seconds,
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


def warm_up() -> float:
    """Compile (or load from cache) the kernel on a tiny run; return the seconds it took."""
    t0 = time.perf_counter()
    train_bulk(TrainConfig(env=EnvConfig(), episodes=2, seed=0))
    return time.perf_counter() - t0
