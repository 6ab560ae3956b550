"""The compiled inner loop of the bulk trainer; the only module that imports numba.

It replays exactly what :class:`~taxi_tui.engine.rl.qlearning.StepLearner` does through
``env.step``, on the compiled model. numba draws from the very ``np.random.Generator`` objects it
is given (the env's and the agent's), one uniform per reset and per step from the env's, one per
step from the agent's, just as ``reset``/``step`` and ``choose_action`` do: both trainers give the
same Q-table for the same seed.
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


@numba.njit(cache=True, nogil=True)
def run_episodes(
    next_states, cumprobs, n_outcomes, rewards, terminated, initial_cum,
    q, alphas, gammas, epsilons, ep_start, ep_end, max_steps, penalty,
    env_rng, agent_rng, out_steps, out_returns, out_penalties,
):  # pragma: no cover - compiled
    """Train episodes ``ep_start..ep_end`` in place; returns the env steps taken."""
    n_states, n_actions = q.shape
    total = 0
    for ep in range(ep_start, ep_end):
        u = env_rng.random()
        # First state whose running probability exceeds u (binary search; 0 if none, as argmax).
        lo = 0
        hi = n_states
        while lo < hi:
            mid = (lo + hi) // 2
            if initial_cum[mid] > u:
                hi = mid
            else:
                lo = mid + 1
        s = lo if lo < n_states else 0
        alpha = alphas[ep]
        gamma = gammas[ep]
        eps = epsilons[ep]
        ret = 0.0
        pen = 0
        t = 0
        while True:
            u = agent_rng.random()
            if u < eps:
                a = int(u / eps * n_actions)
                if a >= n_actions:
                    a = n_actions - 1
            else:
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
                                a = b
                                break
                            pick -= 1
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
            old = q[s, a]
            next_max = 0.0
            if not term:
                next_max = q[s2, 0]
                for b in range(1, n_actions):
                    if q[s2, b] > next_max:
                        next_max = q[s2, b]
            q[s, a] = (1.0 - alpha) * old + alpha * (r + gamma * next_max)
            t += 1
            ret += r
            if r == penalty:
                pen += 1
            s = s2
            if term or t >= max_steps:
                break
        out_steps[ep] = t
        out_returns[ep] = ret
        out_penalties[ep] = pen
        total += t
    return total
