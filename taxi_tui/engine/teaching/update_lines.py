"""Each learning update written out with its numbers put in, as the Learn screen and the lesson show it.

One rule per algorithm (see :mod:`taxi_tui.engine.rl.algorithms`): the target names what it
bootstraps on, and a second line says what only that algorithm draws (SARSA's next action, Double
Q's coin). Plain strings: the panels style them.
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


def bootstrap(u: Update, names: tuple[str, ...]) -> str:
    """What the target takes from s', with its value: ``max Q(228) = -0.41`` and the like."""
    s2 = u.next_state
    if u.algorithm == "sarsa":
        return f"Q({s2}, {names[u.next_action]}) = {num(u.next_max)}"
    if u.algorithm == "expected-sarsa":
        e = u.epsilon
        return (f"E Q({s2}) = {num(e)} * mean {num(u.next_mean)} + {num(1.0 - e)} * max {num(u.next_best)} "
                f"= {num(u.next_max)}")
    if u.algorithm == "double-q":
        mine, other = TABLES[u.table], TABLES[1 - u.table]
        return f"{other}({s2}, argmax {mine} = {names[u.next_action]}) = {num(u.next_max)}"
    return f"max Q({s2}) = {num(u.next_max)}"


def formula(u: Update, names: tuple[str, ...]) -> str:
    """``Q(328, north) <- (1 - 0.1) * -0.59 + 0.1 * (-1 + 0.6 * max Q(228) = -0.41) = -0.62``."""
    target = num(u.reward) if u.terminated else f"{num(u.reward)} + {num(u.gamma)} * {bootstrap(u, names)}"
    table = TABLES[u.table] if u.algorithm == "double-q" else "Q"
    return (f"{table}({u.state}, {names[u.action]}) <- (1 - {num(u.alpha)}) * {num(u.old_q)} + {num(u.alpha)} * "
            f"({target}) = {num(u.new_q)}")


def choice(u: Update) -> str:
    """Why the action was taken: the draw against epsilon."""
    return _draw(u.explored, u.draw, u.epsilon)


def _draw(explored: bool, draw: float, epsilon: float) -> str:
    if explored:
        return f"explored: draw {draw:.2f} < epsilon {num(epsilon)}"
    return f"greedy: draw {draw:.2f} >= epsilon {num(epsilon)}"


def aside(u: Update, names: tuple[str, ...]) -> str | None:
    """What this algorithm drew besides the action, or None: SARSA's a' (taken next), Double Q's coin."""
    if u.algorithm == "sarsa" and u.next_action >= 0:
        ends = "the episode ends here, so it is not taken" if u.truncated else "it is the next step's action"
        return f"a' = {names[u.next_action]} drawn now ({_draw(u.next_explored, u.next_draw, u.epsilon)}); {ends}"
    if u.algorithm == "double-q":
        mine, other = TABLES[u.table], TABLES[1 - u.table]
        side = "<" if u.table == 0 else ">="
        return f"coin {u.coin:.2f} {side} {COIN_A:g}: {mine} learns, {other} evaluates; the agent acts on their mean"
    return None
