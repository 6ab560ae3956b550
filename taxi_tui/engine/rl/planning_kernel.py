"""The planners compiled (:mod:`~taxi_tui.engine.rl.planning`, in the same order): their own
entry points, so only a planner's run compiles the learned model and the queue.

Dyna-Q and prioritized sweeping each give :func:`~taxi_tui.engine.rl.kernel.episodes` a learner of
their own: each compiles its own planning, and neither compiles the other's.
"""

from __future__ import annotations

import numpy as np

from taxi_tui.engine.rl.kernel import compiled, episodes, inlined, row_max


@compiled
def _target(q, counts, nexts, rews, terms, n_out, totals, s, a, gamma):  # pragma: no cover - compiled
    """``LearnedModel.target``: the outcomes seen of (s, a), weighted by their counts."""
    total = totals[s, a]
    value = 0.0
    for k in range(n_out[s, a]):
        nxt = 0.0
        if not terms[s, a, k]:
            nxt = row_max(q, nexts[s, a, k])
        value += (counts[s, a, k] / total) * (rews[s, a, k] + gamma * nxt)
    return value


@inlined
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


@compiled
def _before(priority, i, j):  # pragma: no cover - compiled
    """Whether pair ``i`` pops before ``j``: a higher priority, or the lower number among equals
    (the order of ``np.argmax`` over the priorities)."""
    return priority[i] > priority[j] or (priority[i] == priority[j] and i < j)


@compiled
def _swap(heap, where, i, j):  # pragma: no cover - compiled
    """Swap heap slots ``i`` and ``j``, keeping ``where`` (each pair's slot) right."""
    heap[i], heap[j] = heap[j], heap[i]
    where[heap[i]] = i
    where[heap[j]] = j


@inlined
def _sift_up(heap, where, priority, i):  # pragma: no cover - compiled
    while i > 0:
        parent = (i - 1) // 2
        if not _before(priority, heap[i], heap[parent]):
            break
        _swap(heap, where, i, parent)
        i = parent


@compiled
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


@compiled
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


@compiled
def _queue_predecessors(q, lm, heap, where, n_actions, state, gamma, theta):  # pragma: no cover - compiled
    head, nxt_link, link_pair = lm[7], lm[8], lm[9]
    link = head[state]
    while link >= 0:
        _queue(q, lm, heap, where, n_actions, link_pair[link], gamma, theta)
        link = nxt_link[link]


@inlined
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


@inlined
def _backup(q, lm, pair, alpha, gamma):  # pragma: no cover - compiled
    """One planning update of ``pair`` on the model's target; returns its state."""
    counts, nexts, rews, terms, n_out, totals = lm[:6]
    ps = pair // q.shape[1]
    pa = pair - ps * q.shape[1]
    q[ps, pa] = (1.0 - alpha) * q[ps, pa] + alpha * _target(q, counts, nexts, rews, terms, n_out, totals,
                                                            ps, pa, gamma)
    return ps


@inlined
def _real_update(q, lm, fresh, s, a, r, s2, term, alpha, gamma):  # pragma: no cover - compiled
    """``planning.real_update``: Q-learning's update of the real step, then the step into the model."""
    old = fresh if lm[5][s, a] == 0 and not np.isnan(fresh) else q[s, a]
    nxt = 0.0
    if not term:
        nxt = row_max(q, s2)
    q[s, a] = (1.0 - alpha) * old + alpha * (r + gamma * nxt)
    _observe(lm, q.shape[1], s, a, r, s2, term)


@inlined
def _dyna_q(q, ctx, s, a, r, s2, term, alpha, gamma, eps, agent_rng):  # pragma: no cover - compiled
    """The real step, then ``steps`` updates of pairs drawn uniformly among those tried;
    ``ctx`` is (the model's arrays, the fresh value, the planning steps)."""
    lm, fresh, steps = ctx
    _real_update(q, lm, fresh, s, a, r, s2, term, alpha, gamma)
    seen, sizes = lm[6], lm[11]
    for _ in range(steps):
        i = int(agent_rng.random() * sizes[0])
        _backup(q, lm, seen[min(i, sizes[0] - 1)], alpha, gamma)
    return -1, steps


@inlined
def _sweeping(q, ctx, s, a, r, s2, term, alpha, gamma, eps, agent_rng):  # pragma: no cover - compiled
    """The real step, then the queue's largest changes, at most ``steps``; ``ctx`` is (the model's
    arrays, the heap and each pair's slot in it, the fresh value, the planning steps, the threshold)."""
    lm, heap, where, fresh, steps, theta = ctx
    _real_update(q, lm, fresh, s, a, r, s2, term, alpha, gamma)
    n_actions = q.shape[1]
    sizes = lm[11]
    _queue(q, lm, heap, where, n_actions, s * n_actions + a, gamma, theta)
    _queue_predecessors(q, lm, heap, where, n_actions, s, gamma, theta)
    done = 0
    while done < steps and sizes[2] > 0:
        ps = _backup(q, lm, _pop(lm, heap, where), alpha, gamma)
        done += 1
        _queue_predecessors(q, lm, heap, where, n_actions, ps, gamma, theta)
    return -1, done


@inlined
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


@compiled
def run_dyna_q(env, q, lm, fresh, plan_steps, schedules, ep_start, ep_end, max_steps, penalty, env_rng, agent_rng,
               out, env_limit):  # pragma: no cover - compiled
    """:func:`~taxi_tui.engine.rl.kernel.episodes` for Dyna-Q on ``lm``, ``LearnedModel.arrays()``
    (in place); ``fresh`` (not NaN) is where a pair's first real update starts."""
    return episodes(_dyna_q, (lm, fresh, plan_steps), env, q, schedules, ep_start, ep_end, max_steps, penalty,
                    env_rng, agent_rng, out, env_limit)


@compiled
def run_sweeping(env, q, lm, fresh, plan_steps, theta, schedules, ep_start, ep_end, max_steps, penalty, env_rng,
                 agent_rng, out, env_limit):  # pragma: no cover - compiled
    """:func:`~taxi_tui.engine.rl.kernel.episodes` for prioritized sweeping on ``lm`` (in place),
    its queue rebuilt as a heap from the priorities the model holds."""
    heap = np.zeros(lm[10].shape[0], np.int64)
    where = np.zeros(lm[10].shape[0], np.int64)
    _heapify(lm, heap, where)
    return episodes(_sweeping, (lm, heap, where, fresh, plan_steps, theta), env, q, schedules, ep_start, ep_end,
                    max_steps, penalty, env_rng, agent_rng, out, env_limit)
