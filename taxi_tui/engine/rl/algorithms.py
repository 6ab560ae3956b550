"""The four tabular TD-control algorithms of Sutton & Barto's chapter 6, one update each.

All four move ``Q(s,a)`` towards ``r + gamma * v(s')`` with step ``alpha`` and do not bootstrap on a
*terminated* step (a truncated one still does); they differ in ``v(s')``:

- Q-learning: ``max_a' Q(s',a')`` (:func:`~taxi_tui.engine.rl.qlearning.q_update`);
- SARSA: ``Q(s',a')`` for the next action ``a'`` already drawn by the epsilon-greedy policy, which
  the agent then takes;
- Expected SARSA: the expectation of ``Q(s',.)`` under the epsilon-greedy policy, which is
  ``epsilon * mean Q(s') + (1 - epsilon) * max Q(s')`` (ties share the greedy mass, and their
  values are all the max);
- Double Q-learning: two tables; a coin picks the one updated, which chooses ``a* = argmax`` at
  ``s'``, and the other evaluates it. The agent acts on their mean (it picks exactly what their sum
  picks: halving is exact), and that mean is the table every reader sees.

Two more learn from the real step as Q-learning does and then plan on a model of what they have
seen (chapter 8, see :mod:`~taxi_tui.engine.rl.planning`): Dyna-Q and prioritized sweeping.

The compiled kernel writes the same arithmetic in the same order, so both trainers agree bit for bit.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from taxi_tui.engine.errors import TaxiTuiError

if TYPE_CHECKING:  # the names are read before the first frame, which comes before numpy is loaded
    import numpy as np

ALGORITHMS = ("q-learning", "sarsa", "expected-sarsa", "double-q", "dyna-q", "prioritized-sweeping")
DEFAULT_ALGORITHM = "q-learning"
#: The algorithms that plan on a learned model between real steps.
PLANNERS = ("dyna-q", "prioritized-sweeping")
#: How the summaries and the Learn screen name each algorithm.
ALGORITHM_LABELS = {"q-learning": "Q-learning", "sarsa": "SARSA", "expected-sarsa": "Expected SARSA",
                    "double-q": "Double Q-learning", "dyna-q": "Dyna-Q",
                    "prioritized-sweeping": "Prioritized sweeping"}
#: The compiled kernel's code for each algorithm (its position in ``ALGORITHMS``).
KERNEL_CODES = {name: code for code, name in enumerate(ALGORITHMS)}
#: Below this coin draw Double Q updates table A (evaluated by B), else B (evaluated by A).
COIN_A = 0.5


def blend(old: float, alpha: float, target: float) -> float:
    """``(1 - alpha) * old + alpha * target``, the one step every algorithm takes."""
    return (1.0 - alpha) * old + alpha * target


def sarsa_update(q: np.ndarray, s: int, a: int, r: float, s2: int, a2: int | None, terminated: bool,
                 alpha: float, gamma: float) -> tuple[float, float, float]:
    """SARSA in place: bootstrap on ``Q(s', a2)``, the next action already drawn; returns
    (old Q(s,a), Q(s',a') used, new Q(s,a))."""
    old = float(q[s, a])
    nxt = 0.0 if terminated or a2 is None else float(q[s2, a2])
    new = blend(old, alpha, r + gamma * nxt)
    q[s, a] = new
    return old, nxt, new


def expected_terms(row: np.ndarray, epsilon: float) -> tuple[float, float, float]:
    """(mean, max, expectation) of one Q-row under the epsilon-greedy policy, summed in index order
    (as the kernel sums it)."""
    total = 0.0
    best = float(row[0])
    for v in row:
        total += float(v)
        best = max(best, float(v))
    mean = total / len(row)
    return mean, best, epsilon * mean + (1.0 - epsilon) * best


def expected_sarsa_update(q: np.ndarray, s: int, a: int, r: float, s2: int, terminated: bool, alpha: float,
                          gamma: float, epsilon: float) -> tuple[float, float, float, float, float]:
    """Expected SARSA in place; returns (old Q(s,a), mean Q(s'), max Q(s'), expectation used, new Q(s,a))."""
    old = float(q[s, a])
    mean, best, expected = (0.0, 0.0, 0.0) if terminated else expected_terms(q[s2], epsilon)
    new = blend(old, alpha, r + gamma * expected)
    q[s, a] = new
    return old, mean, best, expected, new


def double_q_update(tables: np.ndarray, q: np.ndarray, s: int, a: int, r: float, s2: int, terminated: bool,
                    alpha: float, gamma: float, coin: float) -> tuple[int, int, float, float, float]:
    """Double Q-learning in place on ``tables`` (shape (2, states, actions)), keeping ``q`` their mean.

    Returns (table updated: 0 for A, 1 for B; ``a*`` chosen by it at ``s'``, -1 when terminated;
    old value; the other table's ``Q(s', a*)`` used; new value).
    """
    which = 0 if coin < COIN_A else 1
    mine, other = tables[which], tables[1 - which]
    best = -1 if terminated else int(mine[s2].argmax())  # the first of equal maxima, as the kernel
    old = float(mine[s, a])
    nxt = 0.0 if terminated else float(other[s2, best])
    new = blend(old, alpha, r + gamma * nxt)
    mine[s, a] = new
    q[s, a] = 0.5 * (tables[0, s, a] + tables[1, s, a])
    return which, best, old, nxt, new


def check_algorithm(name: str) -> str:
    """``name`` if it is one of ``ALGORITHMS``.

    Raises:
        TaxiTuiError: naming the known ones.
    """
    if name not in ALGORITHMS:
        raise TaxiTuiError(f"unknown algorithm {name!r} (use {', '.join(ALGORITHMS)})")
    return name
