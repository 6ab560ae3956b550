"""The compiled inner loop of the bulk trainer and the model-free learners; the only module that
imports numba (:mod:`~taxi_tui.engine.rl.planning_kernel` compiles the planners with its ``compiled``).

It replays exactly what :class:`~taxi_tui.engine.rl.qlearning.StepLearner` does through
``env.step``, on the compiled model. numba draws from the very ``np.random.Generator`` objects it
is given (the env's and the agent's), one uniform per reset and per step from the env's, and from
the agent's one per action chosen (SARSA's a' included) plus Double Q's coin per step and one
per Dyna-Q planning update, just as ``reset``/``step``, ``choose_action``,
:class:`~taxi_tui.engine.rl.qlearning.StepLearner` and :mod:`~taxi_tui.engine.rl.planning` do:
both trainers give the same Q-table for the same seed.

Each family of algorithms has its own entry point, so a run compiles only its own: the episode
loop (:func:`episodes`) takes the family's learner as an argument and numba compiles one copy of it
per learner; a model-free run never compiles the planners' model and queue.
"""

from __future__ import annotations

import os
from pathlib import Path


def _cache_dir() -> None:
    # numba caches next to this file; a read-only install (site-packages owned by root, a wheel
    # in a container) needs a writable folder instead, and numba reads it only at import.
    if "NUMBA_CACHE_DIR" in os.environ or os.access(Path(__file__).parent, os.W_OK):
        return
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    os.environ["NUMBA_CACHE_DIR"] = str(base / "taxi-tui" / "numba")


_cache_dir()

import numba  # noqa: E402

#: How every kernel function is compiled: cached on disk, and free of the GIL (the UI keeps drawing).
compiled = numba.njit(cache=True, nogil=True)
#: The episode loop and the learners are inlined into each entry point: a learner handed to the loop
#: is then a call numba resolves there (a dispatcher passed on as a value is a pointer, which keeps
#: the entry out of the cache). Helpers called from one place are inlined too: numba optimises
#: each compiled function on its own, so fewer of them compile faster (and those called from many
#: places stay compiled once, which is faster than inlining each copy).
inlined = numba.njit(cache=True, nogil=True, inline="always")


@compiled
def _choose(q, s, eps, u):  # pragma: no cover - compiled
    """``agents.choose_action`` on row ``s``: the action for the uniform draw ``u``."""
    n_actions = q.shape[1]
    if u < eps:
        a = int(u / eps * n_actions)
        return n_actions - 1 if a >= n_actions else a
    best = q[s, 0]
    count = 1
    a = 0
    for b in range(1, n_actions):
        v = q[s, b]
        if v > best:
            best = v
            count = 1
            a = b
        elif v == best:
            count += 1
    if count > 1:
        pick = int((u - eps) / (1.0 - eps) * count)
        if pick >= count:
            pick = count - 1
        for b in range(n_actions):
            if q[s, b] == best:
                if pick == 0:
                    return b
                pick -= 1
    return a


@compiled
def row_max(q, s):  # pragma: no cover - compiled
    best = q[s, 0]
    for b in range(1, q.shape[1]):
        if q[s, b] > best:
            best = q[s, b]
    return best


@compiled
def _first_argmax(q, s):  # pragma: no cover - compiled
    a = 0
    for b in range(1, q.shape[1]):
        if q[s, b] > q[s, a]:
            a = b
    return a


@inlined
def _start_state(initial_cum, u):  # pragma: no cover - compiled
    """The first state whose running probability exceeds ``u`` (binary search; 0 if none, as argmax)."""
    n_states = initial_cum.shape[0]
    lo = 0
    hi = n_states
    while lo < hi:
        mid = (lo + hi) // 2
        if initial_cum[mid] > u:
            hi = mid
        else:
            lo = mid + 1
    return lo if lo < n_states else 0


@inlined
def episodes(learn, ctx, env, q, schedules, ep_start, ep_end, max_steps, penalty, env_rng, agent_rng, out,
             env_limit):  # pragma: no cover - compiled
    """Train episodes ``ep_start..ep_end`` in place with ``learn``, stopping once ``env_limit`` env
    steps are taken (the episode under way ends there); returns (env steps, episodes run, planning updates).

    ``env`` is the compiled model's arrays (next states, cumulative probabilities, outcome counts,
    rewards, terminated, the start states' cumulative probabilities), ``schedules`` the per-episode
    alphas, gammas and epsilons, ``out`` the per-episode steps, returns and penalties written.
    ``learn(q, ctx, s, a, r, s2, term, alpha, gamma, eps, agent_rng)`` makes one real step's update
    with the family's own ``ctx`` and returns (the next action when it drew one, else -1;
    planning updates made).
    """
    next_states, cumprobs, n_outcomes, rewards, terminated, initial_cum = env
    alphas, gammas, epsilons = schedules
    out_steps, out_returns, out_penalties = out
    total = 0
    planned = 0
    for ep in range(ep_start, ep_end):
        if total >= env_limit:
            return total, ep - ep_start, planned
        s = _start_state(initial_cum, env_rng.random())
        alpha = alphas[ep]
        gamma = gammas[ep]
        eps = epsilons[ep]
        ret = 0.0
        pen = 0
        t = 0
        # SARSA draws each action one step ahead; -1: not drawn yet.
        a = -1
        while True:
            if a < 0:
                a = _choose(q, s, eps, agent_rng.random())
            u = env_rng.random()
            k = 0
            n_out = n_outcomes[s, a]
            if n_out > 1:
                for j in range(n_out):
                    if cumprobs[s, a, j] > u:
                        k = j
                        break
            s2 = next_states[s, a, k]
            r = rewards[s, a, k]
            term = terminated[s, a, k]
            a2, plans = learn(q, ctx, s, a, r, s2, term, alpha, gamma, eps, agent_rng)
            planned += plans
            t += 1
            ret += r
            if r == penalty:
                pen += 1
            s = s2
            a = a2
            if term or t >= max_steps or total + t >= env_limit:
                break
        out_steps[ep] = t
        out_returns[ep] = ret
        out_penalties[ep] = pen
        total += t
    return total, ep_end - ep_start, planned


@inlined
def _model_free(q, ctx, s, a, r, s2, term, alpha, gamma, eps, agent_rng):  # pragma: no cover - compiled
    """One real step of Q-learning (0), SARSA (1), Expected SARSA (2) or Double Q (3); ``ctx`` is
    (the algorithm's code, Double Q's two tables, whose mean ``q`` keeps)."""
    algorithm, tables = ctx
    n_actions = q.shape[1]
    a2 = -1
    nxt = 0.0
    if algorithm == 3:
        mine = 0 if agent_rng.random() < 0.5 else 1
        if not term:
            nxt = tables[1 - mine, s2, _first_argmax(tables[mine], s2)]
        tables[mine, s, a] = (1.0 - alpha) * tables[mine, s, a] + alpha * (r + gamma * nxt)
        q[s, a] = 0.5 * (tables[0, s, a] + tables[1, s, a])
        return a2, 0
    if not term:
        if algorithm == 0:
            nxt = row_max(q, s2)
        elif algorithm == 1:
            a2 = _choose(q, s2, eps, agent_rng.random())
            nxt = q[s2, a2]
        else:
            mean = 0.0
            for b in range(n_actions):
                mean += q[s2, b]
            mean = mean / n_actions
            nxt = eps * mean + (1.0 - eps) * row_max(q, s2)
    q[s, a] = (1.0 - alpha) * q[s, a] + alpha * (r + gamma * nxt)
    return a2, 0


@compiled
def run_episodes(env, q, algorithm, tables, schedules, ep_start, ep_end, max_steps, penalty, env_rng, agent_rng,
                 out, env_limit):  # pragma: no cover - compiled
    """:func:`episodes` for the model-free algorithms; ``algorithm`` is a code of
    ``algorithms.KERNEL_CODES`` below 4, ``tables`` Double Q's two (an empty pair for the others)."""
    return episodes(_model_free, (algorithm, tables), env, q, schedules, ep_start, ep_end, max_steps, penalty,
                    env_rng, agent_rng, out, env_limit)
