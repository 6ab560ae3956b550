"""The bulk trainer: the same learning as the step-wise learner, compiled, over the model.

numba is imported (through :mod:`taxi_tui.engine.kernel`) only when a bulk run starts.
"""

from __future__ import annotations

import math
import time

import numpy as np

from taxi_tui.engine.agents import agent_rng
from taxi_tui.engine.envs import EnvConfig, is_exact_table, make_env, penalty_reward
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.model import Model, compile_model
from taxi_tui.engine.qlearning import PROGRESS_INTERVAL, Progress, ProgressFn, StopFn, TrainConfig, TrainResult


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
    from taxi_tui.engine.kernel import run_episodes

    config = config.with_seed()
    if not is_exact_table(config.env):
        raise TaxiTuiError(
            f"{config.env.id} with {config.env.kwargs} has behaviour outside its table P; use --trainer step"
        )
    if model is None:
        env = make_env(config.env)
        model = compile_model(env)
        env.close()
    # 0 means no time limit; the kernel counts steps, so give it a bound it never reaches.
    max_steps = config.env.time_limit() or np.iinfo(np.int64).max
    n = config.episodes
    q = np.full((model.n_states, model.n_actions), config.q_init, dtype=np.float64)
    alphas, gammas, epsilons = config.schedule_arrays()
    penalty = penalty_reward(config.env.id)
    penalty = math.nan if penalty is None else float(penalty)
    steps = np.zeros(n, dtype=np.int64)
    returns = np.zeros(n, dtype=np.float64)
    penalties = np.zeros(n, dtype=np.int64)
    # The env's stream is what ``env.reset(seed=seed)`` would seed; the agent's is its own.
    env_rng = np.random.default_rng(config.seed)
    agent = agent_rng(config.seed)

    def call(ep: int, end: int) -> int:
        return run_episodes(
            model.next_states, model.cumprobs, model.n_outcomes, model.rewards, model.terminated,
            model.initial_cum, q, alphas, gammas, epsilons, ep, end, max_steps, penalty,
            env_rng, agent, steps, returns, penalties,
        )

    # An empty call compiles the kernel (or loads it from the cache) outside the timed run.
    t0 = time.perf_counter()
    call(0, 0)
    compile_seconds = time.perf_counter() - t0
    start = time.perf_counter()
    ep, env_steps, chunk, cancelled = 0, 0, 64, False
    last = start
    while ep < n:
        if should_stop is not None and should_stop():
            cancelled = True
            break
        t0 = time.perf_counter()
        end = min(n, ep + chunk)
        env_steps += call(ep, end)
        ep = end
        elapsed = time.perf_counter() - t0
        # Size the next chunk so progress arrives about ten times a second.
        chunk = int(min(max(chunk * PROGRESS_INTERVAL / max(elapsed, 1e-6), 64), 4 * chunk + 64))
        now = time.perf_counter()
        if on_progress is not None and (now - last >= PROGRESS_INTERVAL or ep == n):
            last = now
            on_progress(Progress(ep, n, env_steps, now - start))
    seconds = time.perf_counter() - start
    return TrainResult(
        q=q,
        config=config,
        trainer="bulk",
        episodes_done=ep,
        env_steps=env_steps,
        seconds=seconds,
        steps=steps[:ep],
        returns=returns[:ep],
        penalties=penalties[:ep],
        cancelled=cancelled,
        compile_seconds=compile_seconds,
    )


def warm_up() -> float:
    """Compile (or load from cache) the kernel on a tiny run; return the seconds it took."""
    t0 = time.perf_counter()
    train_bulk(TrainConfig(env=EnvConfig(), episodes=2, seed=0))
    return time.perf_counter() - t0
