"""Planning between steps (Sutton & Barto, chapter 8): a model learned from what the agent has seen.

Both planning algorithms first learn from the real step as Q-learning does, then record it in a
:class:`LearnedModel` and plan over that model:

- Dyna-Q (8.2): ``plan_steps`` updates of pairs drawn uniformly among those tried so far (one draw
  from the agent's generator each);
- prioritized sweeping (8.4): pairs whose model target differs from their value by more than
  ``threshold`` wait in a queue, the largest difference first (equal ones by pair number); each
  update puts the pairs that lead into its state back on the queue; at most ``plan_steps`` a step.

A planning update backs a pair up on the outcomes seen, weighted by their counts (an expected
update, 8.5): in a deterministic env that is the one outcome seen, exactly; in a stochastic one
it is an estimate that gets better with the counts. Untried pairs are never planned on, so with
``optimism`` they keep that value until tried and planning carries it to the states that lead to
them (R-max's optimism about the unknown); a pair's first real update starts from ``q_init``.

The compiled kernel does the same arithmetic in the same order, its queue a heap that pops in the
same order as :func:`numpy.argmax` over the priorities here, so both trainers agree bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from taxi_tui.engine.rl.algorithms import blend

#: ``LearnedModel.sizes``: pairs tried, predecessor links used, pairs waiting in the queue.
SEEN, LINKS, QUEUED = 0, 1, 2
#: How many of a step's planning updates the Learn screen writes out.
LARGEST = 3


@dataclass(frozen=True)
class Planned:
    """The planning a real step triggered: how many updates, the largest ones, the queue left."""

    count: int = 0
    #: (state, action, old value, new value) of the largest changes, largest first.
    largest: tuple[tuple[int, int, float, float], ...] = ()
    #: Prioritized sweeping: pairs still waiting in the queue after this step's planning (-1: no queue).
    queued: int = -1


@dataclass(frozen=True)
class PlanningStats:
    """What a planner's run did besides its env steps: planning updates, and the model it planned on."""

    updates: int
    pairs_seen: int
    #: The most outcomes one pair showed: above 1 the env is stochastic and the model an estimate.
    most_outcomes: int

    @property
    def estimated(self) -> bool:
        return self.most_outcomes > 1


def planning_stats(model: LearnedModel, updates: int) -> PlanningStats:
    return PlanningStats(int(updates), model.pairs_seen, model.most_outcomes)


class LearnedModel:
    """What the agent has seen of each (state, action): its outcomes (next state, reward,
    terminated) in the order first seen, how often each came, and which pairs lead into each state.

    ``width`` is room for outcomes per pair; it grows when an env shows more (the compiled kernel
    gets the width of the env's own table, which no pair can exceed).
    """

    def __init__(self, n_states: int, n_actions: int, width: int = 1) -> None:
        self.n_actions = n_actions
        pairs = n_states * n_actions
        self.counts = np.zeros((n_states, n_actions, width), np.int64)
        self.next_states = np.zeros((n_states, n_actions, width), np.int64)
        self.rewards = np.zeros((n_states, n_actions, width), np.float64)
        self.terminated = np.zeros((n_states, n_actions, width), np.bool_)
        self.n_outcomes = np.zeros((n_states, n_actions), np.int64)
        self.totals = np.zeros((n_states, n_actions), np.int64)
        #: Pair numbers (``state * n_actions + action``) in the order first tried.
        self.seen = np.zeros(pairs, np.int64)
        #: Linked lists of predecessors: ``pred_head[s']`` the newest link, ``pred_next`` the one before.
        self.pred_head = np.full(n_states, -1, np.int64)
        self.pred_next = np.zeros(pairs * width, np.int64)
        self.pred_pair = np.zeros(pairs * width, np.int64)
        #: Prioritized sweeping's queue: a pair's priority, 0 when it is not queued.
        self.priority = np.zeros(pairs, np.float64)
        self.sizes = np.zeros(3, np.int64)

    @property
    def pairs_seen(self) -> int:
        return int(self.sizes[SEEN])

    @property
    def queued(self) -> int:
        return int(self.sizes[QUEUED])

    @property
    def most_outcomes(self) -> int:
        """The most outcomes any pair has shown: above 1, the model is an estimate from counts."""
        return int(self.n_outcomes.max(initial=0))

    def arrays(self) -> tuple[np.ndarray, ...]:
        """The arrays the compiled kernel plans on, in its order."""
        return (self.counts, self.next_states, self.rewards, self.terminated, self.n_outcomes, self.totals,
                self.seen, self.pred_head, self.pred_next, self.pred_pair, self.priority, self.sizes)

    def observe(self, s: int, a: int, r: float, s2: int, terminated: bool) -> None:
        """Count one real step's outcome (a new one gets the next slot, and a link into ``s2``)."""
        n = int(self.n_outcomes[s, a])
        k = next((j for j in range(n) if self.next_states[s, a, j] == s2 and self.rewards[s, a, j] == r
                  and self.terminated[s, a, j] == terminated), -1)
        if k < 0:
            if n == self.counts.shape[2]:
                self._grow()
            k = n
            self.next_states[s, a, k], self.rewards[s, a, k], self.terminated[s, a, k] = s2, r, terminated
            self.n_outcomes[s, a] = n + 1
            if not any(self.next_states[s, a, j] == s2 for j in range(n)):
                link = int(self.sizes[LINKS])
                self.pred_pair[link], self.pred_next[link] = s * self.n_actions + a, self.pred_head[s2]
                self.pred_head[s2] = link
                self.sizes[LINKS] = link + 1
        if self.totals[s, a] == 0:
            self.seen[self.sizes[SEEN]] = s * self.n_actions + a
            self.sizes[SEEN] += 1
        self.counts[s, a, k] += 1
        self.totals[s, a] += 1

    def _grow(self) -> None:
        def wider(x: np.ndarray) -> np.ndarray:
            return np.concatenate([x, np.zeros_like(x)], axis=-1)

        self.counts, self.next_states = wider(self.counts), wider(self.next_states)
        self.rewards, self.terminated = wider(self.rewards), wider(self.terminated)
        self.pred_next, self.pred_pair = wider(self.pred_next), wider(self.pred_pair)

    def target(self, q: np.ndarray, s: int, a: int, gamma: float) -> float:
        """The model's target for (s, a): the outcomes seen, weighted by their counts."""
        n, total, value = int(self.n_outcomes[s, a]), int(self.totals[s, a]), 0.0
        best = q[self.next_states[s, a, :n]].max(axis=1).tolist()
        # Summed one outcome after the other, in the order seen, as the kernel sums them.
        for count, r, ends, nxt in zip(self.counts[s, a, :n].tolist(), self.rewards[s, a, :n].tolist(),
                                       self.terminated[s, a, :n].tolist(), best):
            value += (count / total) * (r + gamma * (0.0 if ends else nxt))
        return value

    def queue(self, q: np.ndarray, pair: int, gamma: float, threshold: float) -> None:
        """Queue ``pair`` when its target differs from its value by more than ``threshold`` (a queued
        pair keeps the larger of its two priorities)."""
        s, a = divmod(pair, self.n_actions)
        p = abs(self.target(q, s, a, gamma) - float(q[s, a]))
        if p > threshold:
            if self.priority[pair] == 0.0:
                self.sizes[QUEUED] += 1
            self.priority[pair] = max(float(self.priority[pair]), p)

    def queue_predecessors(self, q: np.ndarray, state: int, gamma: float, threshold: float) -> None:
        """``state``'s values changed: queue the pairs that lead into it (newest link first)."""
        link = int(self.pred_head[state])
        while link >= 0:
            self.queue(q, int(self.pred_pair[link]), gamma, threshold)
            link = int(self.pred_next[link])

    def pop(self) -> int:
        """The queued pair of highest priority (the lowest numbered among equals), taken off the queue."""
        pair = int(np.argmax(self.priority))
        self.priority[pair] = 0.0
        self.sizes[QUEUED] -= 1
        return pair


def real_update(q: np.ndarray, model: LearnedModel, s: int, a: int, r: float, s2: int, terminated: bool,
                alpha: float, gamma: float, fresh: float) -> tuple[float, float, float]:
    """The real step's Q-learning update, recorded in the model; ``fresh`` (not NaN): the value a
    pair's first update starts from, in place of its optimistic one. Returns (old, max Q(s'), new)."""
    old = fresh if model.totals[s, a] == 0 and not np.isnan(fresh) else float(q[s, a])
    nxt = 0.0 if terminated else float(q[s2].max())
    new = blend(old, alpha, r + gamma * nxt)
    q[s, a] = new
    model.observe(s, a, r, s2, terminated)
    return old, nxt, new


def plan(q: np.ndarray, model: LearnedModel, algorithm: str, s: int, a: int, alpha: float, gamma: float,
         steps: int, threshold: float, rng: np.random.Generator) -> Planned:
    """Plan after the real update of (s, a): Dyna-Q's ``steps`` random updates or prioritized
    sweeping's queue; returns what it did."""
    done: list[tuple[float, int, int, float, float]] = []

    def update(pair: int) -> int:
        ps, pa = divmod(pair, model.n_actions)
        old = float(q[ps, pa])
        new = blend(old, alpha, model.target(q, ps, pa, gamma))
        q[ps, pa] = new
        done.append((abs(new - old), ps, pa, old, new))
        return ps

    if algorithm == "dyna-q":
        for _ in range(steps):
            seen = model.pairs_seen
            update(int(model.seen[min(int(rng.random() * seen), seen - 1)]))
        queued = -1
    else:
        model.queue(q, s * model.n_actions + a, gamma, threshold)
        model.queue_predecessors(q, s, gamma, threshold)
        while len(done) < steps and model.queued > 0:
            model.queue_predecessors(q, update(model.pop()), gamma, threshold)
        queued = model.queued
    largest = sorted(done, key=lambda d: -d[0])[:LARGEST]
    return Planned(len(done), tuple((ps, pa, old, new) for _, ps, pa, old, new in largest), queued)
