"""The Learn screen's panels: each update with its numbers put in, and what the run stands at."""

from __future__ import annotations

import textwrap

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.engine.rl.qlearning import Update
from taxi_tui.widgets.panel import Panel, signed

#: The most decimals an update line uses before it gives up checking its own arithmetic.
MAX_DECIMALS = 8


def num(value: float) -> str:
    """A number as the update panel writes it: two decimals, or two significant digits when tiny."""
    if value != 0 and abs(value) < 0.005:
        return f"{value:.2g}"
    return f"{value:.2f}".rstrip("0").rstrip(".") if float(value).is_integer() else f"{value:.2f}"


def figure(value: float, decimals: int | None) -> str:
    """``value`` at ``decimals`` (whole numbers without a point; a tiny value in two significant
    digits); ``decimals`` None: exactly (the shortest text that reads back as the same float)."""
    value = float(value)
    if decimals is None:
        return repr(value)
    if value.is_integer():
        return f"{value:.0f}"
    if abs(value) < 0.5 * 10.0 ** -decimals:
        return f"{value:.2g}"
    return f"{value:.{decimals}f}"


def _parts(u: Update, decimals: int | None) -> dict[str, str]:
    return {name: figure(getattr(u, name), decimals)
            for name in ("alpha", "old_q", "reward", "gamma", "next_max", "new_q")}


def _adds_up(u: Update, decimals: int) -> bool:
    """Whether the update worked by hand from its printed operands gives its printed result."""
    f = {name: float(text) for name, text in _parts(u, decimals).items()}
    target = f["reward"] + (0.0 if u.terminated else f["gamma"] * f["next_max"])
    return figure((1 - f["alpha"]) * f["old_q"] + f["alpha"] * target, decimals) == figure(u.new_q, decimals)


def line_decimals(u: Update) -> int:
    """The fewest decimals (two at least) at which the update line's arithmetic gives its result."""
    return next((d for d in range(2, MAX_DECIMALS) if _adds_up(u, d)), MAX_DECIMALS)


def formula(u: Update, names: tuple[str, ...], exact: bool = False) -> str:
    """``Q(328, north) <- (1 - 0.10) * -0.59 + 0.10 * (-1 + 0.60 * max Q(228) = -0.41) = -0.62``, with
    as many decimals as the hand check needs (:func:`line_decimals`), or ``exact``: every digit."""
    f = _parts(u, None if exact else line_decimals(u))
    target = f["reward"] if u.terminated else \
        f"{f['reward']} + {f['gamma']} * max Q({u.next_state}) = {f['next_max']}"
    return (f"Q({u.state}, {names[u.action]}) <- (1 - {f['alpha']}) * {f['old_q']} + {f['alpha']} * "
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
    draw, epsilon = compared(u.draw, u.epsilon)
    if u.explored:
        return f"explored: draw {draw} < epsilon {epsilon}"
    why = f"greedy: draw {draw} >= epsilon {epsilon}"
    if names is not None and len(u.tied) > 1:
        why += f"; tie: drew {names[u.action]} among {', '.join(names[a] for a in u.tied)}"
    return why


class UpdatePanel(Panel):
    """The last few updates, newest first, each with the numbers put into the update rule.

    Feed it ``updates`` (oldest first, as :class:`~taxi_tui.engine.rl.learning.LearnSession` keeps them).
    """

    TITLE = "Updates (newest first)"

    updates: reactive[tuple[Update, ...]] = reactive(tuple, always_update=True)
    #: Every digit of each number (the shortest text that reads back as the very float), not just enough.
    exact: reactive[bool] = reactive(False)

    def __init__(self, action_names: tuple[str, ...], shown: int = 4, **kwargs) -> None:
        super().__init__(**kwargs)
        self.action_names = action_names
        self.shown = shown

    def rows(self) -> list[Content]:
        if not self.updates:
            return [self.line("No update yet: n takes one step and learns from it, space plays.", "muted")]
        width = max(20, self.size.width - 2)
        rows: list[Content] = []
        for k, u in enumerate(reversed(self.updates[-self.shown:])):
            head = (f"episode {u.episode + 1} step {u.t}: {u.state} {self.action_names[u.action]} -> {u.next_state}, "
                    f"reward {signed(u.reward)}; {choice(u, self.action_names)}")
            ends = " | terminated: no bootstrap" if u.terminated else " | truncated: still bootstraps" \
                if u.truncated else ""
            style = "value" if k == 0 else "muted"
            rows += [self.line(line, "label" if k == 0 else "muted") for line in textwrap.wrap(head, width)]
            rows += [self.line(line, "strong" if k == 0 else style)
                     for line in textwrap.wrap(formula(u, self.action_names, self.exact) + ends, width, subsequent_indent="  ")]
        return rows


class LearnStats(Panel):
    """Episode and step, the schedules' values now, cells visited, the last episode, the greedy policy.

    Feed it the reactives below.
    """

    TITLE = "Learning"

    episode: reactive[int] = reactive(0)
    episodes: reactive[int] = reactive(0)
    step: reactive[int] = reactive(0)
    schedule: reactive[tuple[float, float, float]] = reactive((0.0, 0.0, 0.0))
    visited: reactive[tuple[int, int]] = reactive((0, 0))
    last: reactive[tuple[float, int, int] | None] = reactive(None)
    greedy: reactive[float | None] = reactive(None)
    optimum: reactive[float | None] = reactive(None)

    def __init__(self, penalty_name: str = "penalties", **kwargs) -> None:
        super().__init__(**kwargs)
        self.penalty_name = penalty_name

    def rows(self) -> list[Content]:
        alpha, gamma, epsilon = self.schedule
        done, cells = self.visited
        rows = [
            # Once every episode is done there is no next one to be in.
            self.pair("Episode", f"{self.episode + 1:,} of {self.episodes:,}" if self.episode < self.episodes
                      else f"all {self.episodes:,} done"),
            self.pair("Step", str(self.step)),
            self.pair("alpha / gamma", f"{num(alpha)} / {num(gamma)}"),
            self.pair("epsilon", num(epsilon)),
            self.pair("Cells visited", f"{done:,} of {cells:,} ({done / max(cells, 1):.0%})"),
        ]
        if self.last is not None:
            ret, steps, pens = self.last
            rows.append(self.pair("Last episode", f"{signed(ret)} in {steps} steps, {pens} {self.penalty_name}"))
        if self.greedy is not None:
            best = "" if self.optimum is None else f" (optimum {self.optimum:.2f})"
            rows.append(self.pair("Greedy return", f"{self.greedy:.2f}{best}",
                                  value_style="strong" if self.optimum is not None and self.greedy >= self.optimum - 1e-6
                                  else "value"))
        return rows
