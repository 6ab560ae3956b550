"""Each learning update written out with its numbers put in, as the Learn screen and the lesson show it.

One rule per algorithm (see :mod:`taxi_tui.engine.rl.algorithms`): the target names what it
bootstraps on, and a second line says what only that algorithm draws or does (SARSA's next action,
Double Q's coin, the planners' planning updates). Plain strings: the panels style them.
"""

from __future__ import annotations

from taxi_tui.engine.rl.algorithms import COIN_A
from taxi_tui.engine.rl.qlearning import Update

TABLES = ("QA", "QB")


def num(value: float) -> str:
    """A number as the update panel writes it: two decimals, or two significant digits when tiny."""
    if value != 0 and abs(value) < 0.005:
        return f"{value:.2g}"
    return f"{value:.2f}".rstrip("0").rstrip(".") if float(value).is_integer() else f"{value:.2f}"


#: The most decimals an update line uses before it gives up checking its own arithmetic.
MAX_DECIMALS = 8


def figure(value: float, decimals: int | None, whole: bool = False) -> str:
    """``value`` at ``decimals`` (a tiny value in two significant digits; ``whole``: a whole number
    without a point, as a reward is written); ``decimals`` None: exactly (the shortest text that
    reads back as the same float). A value is written with as many decimals as the values beside
    it: ``= -1.00`` beside ``-0.10``, not ``= -1``."""
    value = float(value)
    if decimals is None:
        return repr(value)
    if value.is_integer():
        return f"{value:.0f}" if whole else f"{value:.{decimals}f}"
    if abs(value) < 0.5 * 10.0 ** -decimals:
        return f"{value:.2g}"
    return f"{value:.{decimals}f}"


def _parts(u: Update, decimals: int | None) -> dict[str, str]:
    return {name: figure(getattr(u, name), decimals, whole=name == "reward")
            for name in ("alpha", "old_q", "reward", "gamma", "next_max", "new_q")}


def _adds_up(u: Update, decimals: int) -> bool:
    """Whether the update worked by hand from its printed operands gives its printed result (every
    algorithm's target is reward + gamma * the value it bootstraps on, ``next_max``)."""
    f = {name: float(text) for name, text in _parts(u, decimals).items()}
    target = f["reward"] + (0.0 if u.terminated else f["gamma"] * f["next_max"])
    return figure((1 - f["alpha"]) * f["old_q"] + f["alpha"] * target, decimals) == figure(u.new_q, decimals)


def line_decimals(u: Update) -> int:
    """The fewest decimals (two at least) at which the update line's arithmetic gives its result."""
    return next((d for d in range(2, MAX_DECIMALS) if _adds_up(u, d)), MAX_DECIMALS)


def bootstrap(u: Update, names: tuple[str, ...], decimals: int | None = 2) -> str:
    """What the target takes from s', with its value: ``max Q(228) = -0.41`` and the like."""
    s2 = u.next_state
    value = figure(u.next_max, decimals)
    if u.algorithm == "sarsa":
        return f"Q({s2}, {names[u.next_action]}) = {value}"
    if u.algorithm == "expected-sarsa":
        e = u.epsilon
        return (f"E Q({s2}) = {figure(e, decimals)} * mean {figure(u.next_mean, decimals)} + "
                f"{figure(1.0 - e, decimals)} * max {figure(u.next_best, decimals)} = {value}")
    if u.algorithm == "double-q":
        mine, other = TABLES[u.table], TABLES[1 - u.table]
        return f"{other}({s2}, argmax {mine} = {names[u.next_action]}) = {value}"
    return f"max Q({s2}) = {value}"


def formula(u: Update, names: tuple[str, ...], exact: bool = False) -> str:
    """``Q(328, north) <- (1 - 0.10) * -0.59 + 0.10 * (-1 + 0.60 * max Q(228) = -0.41) = -0.62``, with
    as many decimals as the hand check needs (:func:`line_decimals`), or ``exact``: every digit."""
    decimals = None if exact else line_decimals(u)
    f = _parts(u, decimals)
    target = f["reward"] if u.terminated else f"{f['reward']} + {f['gamma']} * {bootstrap(u, names, decimals)}"
    table = TABLES[u.table] if u.algorithm == "double-q" else "Q"
    return (f"{table}({u.state}, {names[u.action]}) <- (1 - {f['alpha']}) * {f['old_q']} + {f['alpha']} * "
            f"({target}) = {f['new_q']}")


def compared(draw: float, epsilon: float) -> tuple[str, str]:
    """The draw and epsilon with the fewest decimals (two at least) at which they compare as they are."""
    for d in range(2, MAX_DECIMALS):
        a, b = f"{draw:.{d}f}", f"{epsilon:.{d}f}"
        if (float(a) < float(b)) == (draw < epsilon):
            return a, b
    return repr(draw), repr(epsilon)


def choice(u: Update, names: tuple[str, ...] | None = None) -> str:
    """Why the action was taken: the draw against epsilon, and on a tie which actions it was among."""
    why = _draw(u.explored, u.draw, u.epsilon)
    if not u.explored and names is not None and len(u.tied) > 1:
        why += f"; tie: drew {names[u.action]} among {', '.join(names[a] for a in u.tied)}"
    return why


def _draw(explored: bool, draw: float, epsilon: float) -> str:
    shown, eps = compared(draw, epsilon)
    if explored:
        return f"explored: draw {shown} < epsilon {eps}"
    return f"greedy: draw {shown} >= epsilon {eps}"


def planning_line(u: Update, names: tuple[str, ...]) -> str:
    """What a planner did after its real update: ``planned 5 updates (queue 12); largest Q(12, South)
    -1.00 -> -2.98, ...``, each change written with the decimals it needs to show."""
    p = u.planned
    queue = "" if p.queued < 0 else f" (queue {p.queued:,})"
    how = "on the model, pairs drawn at random" if u.algorithm == "dyna-q" else "on the model, largest change first"
    if p.count == 0:
        return f"planned nothing{queue}: " + ("no change above the threshold" if p.queued >= 0 else "no planning steps")
    changes = "; ".join(f"Q({s}, {names[a]}) {_change(old, new)}" for s, a, old, new in p.largest)
    return f"planned {counted_updates(p.count)} {how}{queue}; largest {changes}"


def counted_updates(n: int) -> str:
    return f"{n:,} update" + ("" if n == 1 else "s")


def _change(old: float, new: float) -> str:
    """``old -> new`` at the fewest decimals (two at least) that show them apart (when they differ)."""
    d = next((d for d in range(2, MAX_DECIMALS) if figure(old, d) != figure(new, d) or old == new), None)
    return f"{figure(old, d)} -> {figure(new, d)}"


def aside(u: Update, names: tuple[str, ...]) -> str | None:
    """What this algorithm drew or did besides the update, or None: SARSA's a' (taken next), Double
    Q's coin, the planners' planning (and a pair's first try, with optimism)."""
    if u.planned is not None:
        first = "first try: from q-init, not the optimism it held; " if u.first_try else ""
        return first + planning_line(u, names)
    if u.algorithm == "sarsa" and u.next_action >= 0:
        ends = "the episode ends here, so it is not taken" if u.truncated else "it is the next step's action"
        return f"a' = {names[u.next_action]} drawn now ({_draw(u.next_explored, u.next_draw, u.epsilon)}); {ends}"
    if u.algorithm == "double-q":
        mine, other = TABLES[u.table], TABLES[1 - u.table]
        side = "<" if u.table == 0 else ">="
        return f"coin {u.coin:.2f} {side} {COIN_A:g}: {mine} learns, {other} evaluates; the agent acts on their mean"
    return None
