"""The compiled inner loop of the bulk trainer; the only module that imports numba.

It replays exactly what :class:`~taxi_tui.engine.rl.qlearning.StepLearner` does through
``env.step``, on the compiled model. numba draws from the very ``np.random.Generator`` objects it
is given (the env's and the agent's), one uniform per reset and per step from the env's, and from
the agent's one per action chosen (SARSA's a' included) plus Double Q's coin per step and one
per Dyna-Q planning update, just as ``reset``/``step``, ``choose_action``,
:class:`~taxi_tui.engine.rl.qlearning.StepLearner` and :mod:`~taxi_tui.engine.rl.planning` do:
both trainers give the same Q-table for the same seed.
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
import numpy as np


@numba.njit(cache=True, nogil=True)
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


@numba.njit(cache=True, nogil=True)
def _row_max(q, s):  # pragma: no cover - compiled
    best = q[s, 0]
    for b in range(1, q.shape[1]):
        if q[s, b] > best:
            best = q[s, b]
    return best


@numba.njit(cache=True, nogil=True)
def _first_argmax(q, s):  # pragma: no cover - compiled
    a = 0
    for b in range(1, q.shape[1]):
        if q[s, b] > q[s, a]:
            a = b
    return a


@numba.njit(cache=True, nogil=True)
def _target(q, counts, nexts, rews, terms, n_out, totals, s, a, gamma):  # pragma: no cover - compiled
    """``LearnedModel.target``: the outcomes seen of (s, a), weighted by their counts."""
    total = totals[s, a]
    value = 0.0
    for k in range(n_out[s, a]):
        nxt = 0.0
        if not terms[s, a, k]:
            nxt = _row_max(q, nexts[s, a, k])
        value += (counts[s, a, k] / total) * (rews[s, a, k] + gamma * nxt)
    return value


@numba.njit(cache=True, nogil=True)
def _observe(lm, n_actions, s, a, r, s2, term):  # pragma: no cover - compiled
    """``LearnedModel.observe`` (the width is the env table's: it never runs out)."""
    counts, nexts, rews, terms, n_out, totals, seen, head, nxt_link, link_pair, _, sizes = lm
    n = n_out[s, a]
    k = -1
    for j in range(n):
        if nexts[s, a, j] == s2 and rews[s, a, j] == r and terms[s, a, j] == term:
            k = j
            break
    if k < 0:
        k = n
        nexts[s, a, k] = s2
        rews[s, a, k] = r
        terms[s, a, k] = term
        n_out[s, a] = n + 1
        linked = False
        for j in range(n):
            if nexts[s, a, j] == s2:
                linked = True
        if not linked:
            link = sizes[1]
            link_pair[link] = s * n_actions + a
            nxt_link[link] = head[s2]
            head[s2] = link
            sizes[1] = link + 1
    if totals[s, a] == 0:
        seen[sizes[0]] = s * n_actions + a
        sizes[0] += 1
    counts[s, a, k] += 1
    totals[s, a] += 1


@numba.njit(cache=True, nogil=True)
def _before(priority, i, j):  # pragma: no cover - compiled
    """Whether pair ``i`` pops before ``j``: a higher priority, or the lower number among equals
    (the order of ``np.argmax`` over the priorities)."""
    return priority[i] > priority[j] or (priority[i] == priority[j] and i < j)


@numba.njit(cache=True, nogil=True)
def _swap(heap, where, i, j):  # pragma: no cover - compiled
    """Swap heap slots ``i`` and ``j``, keeping ``where`` (each pair's slot) right."""
    heap[i], heap[j] = heap[j], heap[i]
    where[heap[i]] = i
    where[heap[j]] = j


@numba.njit(cache=True, nogil=True)
def _sift_up(heap, where, priority, i):  # pragma: no cover - compiled
    while i > 0:
        parent = (i - 1) // 2
        if not _before(priority, heap[i], heap[parent]):
            break
        _swap(heap, where, i, parent)
        i = parent


@numba.njit(cache=True, nogil=True)
def _sift_down(heap, where, priority, i, size):  # pragma: no cover - compiled
    while True:
        best = i
        for c in (2 * i + 1, 2 * i + 2):
            if c < size and _before(priority, heap[c], heap[best]):
                best = c
        if best == i:
            break
        _swap(heap, where, i, best)
        i = best


@numba.njit(cache=True, nogil=True)
def _queue(q, lm, heap, where, n_actions, pair, gamma, theta):  # pragma: no cover - compiled
    """``LearnedModel.queue``, keeping the heap in order."""
    counts, nexts, rews, terms, n_out, totals, _, _, _, _, priority, sizes = lm
    s = pair // n_actions
    a = pair - s * n_actions
    p = abs(_target(q, counts, nexts, rews, terms, n_out, totals, s, a, gamma) - q[s, a])
    if p > theta:
        if priority[pair] == 0.0:
            where[pair] = sizes[2]
            heap[sizes[2]] = pair
            sizes[2] += 1
        if p > priority[pair]:
            priority[pair] = p
            _sift_up(heap, where, priority, where[pair])


@numba.njit(cache=True, nogil=True)
def _queue_predecessors(q, lm, heap, where, n_actions, state, gamma, theta):  # pragma: no cover - compiled
    head, nxt_link, link_pair = lm[7], lm[8], lm[9]
    link = head[state]
    while link >= 0:
        _queue(q, lm, heap, where, n_actions, link_pair[link], gamma, theta)
        link = nxt_link[link]


@numba.njit(cache=True, nogil=True)
def _pop(lm, heap, where):  # pragma: no cover - compiled
    priority, sizes = lm[10], lm[11]
    pair = heap[0]
    size = sizes[2] - 1
    heap[0] = heap[size]
    where[heap[0]] = 0
    sizes[2] = size
    priority[pair] = 0.0
    where[pair] = -1
    _sift_down(heap, where, priority, 0, size)
    return pair


@numba.njit(cache=True, nogil=True)
def _plan(q, lm, heap, where, algorithm, s, a, alpha, gamma, steps, theta, agent_rng):  # pragma: no cover - compiled
    """``planning.plan`` without its record: the planning updates made."""
    counts, nexts, rews, terms, n_out, totals, seen, _, _, _, _, sizes = lm
    n_actions = q.shape[1]
    done = 0
    if algorithm == 4:
        for _ in range(steps):
            i = int(agent_rng.random() * sizes[0])
            pair = seen[min(i, sizes[0] - 1)]
            ps = pair // n_actions
            pa = pair - ps * n_actions
            q[ps, pa] = (1.0 - alpha) * q[ps, pa] + alpha * _target(q, counts, nexts, rews, terms, n_out, totals,
                                                                    ps, pa, gamma)
            done += 1
        return done
    _queue(q, lm, heap, where, n_actions, s * n_actions + a, gamma, theta)
    _queue_predecessors(q, lm, heap, where, n_actions, s, gamma, theta)
    while done < steps and sizes[2] > 0:
        pair = _pop(lm, heap, where)
        ps = pair // n_actions
        pa = pair - ps * n_actions
        q[ps, pa] = (1.0 - alpha) * q[ps, pa] + alpha * _target(q, counts, nexts, rews, terms, n_out, totals,
                                                                ps, pa, gamma)
        done += 1
        _queue_predecessors(q, lm, heap, where, n_actions, ps, gamma, theta)
    return done


@numba.njit(cache=True, nogil=True)
def _heapify(lm, heap, where):  # pragma: no cover - compiled
    """The heap of the pairs queued (the step-wise learner keeps only their priorities)."""
    priority, sizes = lm[10], lm[11]
    size = 0
    for pair in range(priority.shape[0]):
        where[pair] = -1
        if priority[pair] > 0.0:
            heap[size] = pair
            where[pair] = size
            size += 1
    sizes[2] = size
    for i in range(size // 2 - 1, -1, -1):
        _sift_down(heap, where, priority, i, size)


@numba.njit(cache=True, nogil=True)
def run_episodes(
    next_states, cumprobs, n_outcomes, rewards, terminated, initial_cum,
    q, algorithm, tables, alphas, gammas, epsilons, ep_start, ep_end, max_steps, penalty,
    env_rng, agent_rng, out_steps, out_returns, out_penalties,
    lm, fresh, plan_steps, theta, env_limit,
):  # pragma: no cover - compiled
    """Train episodes ``ep_start..ep_end`` in place, stopping once ``env_limit`` env steps are taken
    (the episode under way ends there); returns (env steps, episodes run, planning updates).

    ``algorithm`` is a code of ``algorithms.KERNEL_CODES`` (0 Q-learning, 1 SARSA, 2 Expected
    SARSA, 3 Double Q, 4 Dyna-Q, 5 prioritized sweeping); ``tables`` are Double Q's two (``q``
    kept their mean), ``lm`` the planners' ``LearnedModel.arrays()``, unused otherwise; ``fresh``
    (not NaN) is where a planner's first update of a pair starts.
    """
    n_states, n_actions = q.shape
    total = 0
    planned = 0
    heap = np.zeros(lm[10].shape[0], np.int64)
    where = np.zeros(lm[10].shape[0], np.int64)
    if algorithm == 5:
        _heapify(lm, heap, where)
    for ep in range(ep_start, ep_end):
        if total >= env_limit:
            return total, ep - ep_start, planned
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
            a2 = -1
            nxt = 0.0
            if algorithm >= 4:
                old = fresh if lm[5][s, a] == 0 and not np.isnan(fresh) else q[s, a]
                if not term:
                    nxt = _row_max(q, s2)
                q[s, a] = (1.0 - alpha) * old + alpha * (r + gamma * nxt)
                _observe(lm, n_actions, s, a, r, s2, term)
                planned += _plan(q, lm, heap, where, algorithm, s, a, alpha, gamma, plan_steps, theta, agent_rng)
            elif algorithm == 3:
                mine = 0 if agent_rng.random() < 0.5 else 1
                if not term:
                    nxt = tables[1 - mine, s2, _first_argmax(tables[mine], s2)]
                tables[mine, s, a] = (1.0 - alpha) * tables[mine, s, a] + alpha * (r + gamma * nxt)
                q[s, a] = 0.5 * (tables[0, s, a] + tables[1, s, a])
            else:
                if not term:
                    if algorithm == 0:
                        nxt = _row_max(q, s2)
                    elif algorithm == 1:
                        a2 = _choose(q, s2, eps, agent_rng.random())
                        nxt = q[s2, a2]
                    else:
                        mean = 0.0
                        for b in range(n_actions):
                            mean += q[s2, b]
                        mean = mean / n_actions
                        nxt = eps * mean + (1.0 - eps) * _row_max(q, s2)
                q[s, a] = (1.0 - alpha) * q[s, a] + alpha * (r + gamma * nxt)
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
