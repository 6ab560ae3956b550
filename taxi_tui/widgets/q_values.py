"""The Q-values of the current state: each action by name, its value, a bar; the greedy one marked."""

from __future__ import annotations

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.widgets.panel import Panel

BAR_WIDTH = 8
BEST = "◀ best"
#: Marks each of several actions of exactly the same best value: a greedy agent draws among them
#: (the short one where the long one does not fit beside the bar).
TIED = "◀ tied best"
TIED_SHORT = "◀ tied"


def bar(value: float, low: float, span: float, width: int = BAR_WIDTH) -> str:
    """A bar of ``value - low`` (one block for the lowest), ``width`` blocks for a difference of
    ``span``, padded with a light shade: differences much smaller than ``span`` look small."""
    filled = 1 + round(min(max((value - low) / span, 0.0), 1.0) * (width - 1)) if span > 0 else 1
    return "█" * filled + "░" * (width - filled)


def figure(value: float, decimals: int = 2) -> str:
    """A Q-value in 8 characters (more with more decimals): ``decimals`` decimals, or a short
    exponent for tiny and huge values."""
    if value != 0 and (abs(value) >= 1e5 or abs(value) < 0.5 * 10.0 ** -decimals):
        return f"{value:8.1e}"
    return f"{value:8.{decimals}f}"


def telling_decimals(values: tuple[float, ...], most: int = 6) -> int:
    """The fewest decimals (two at least) at which the best value reads apart from every other one:
    far from the passenger, with gamma 0.6, every move reads -2.43 at two."""
    high = max(values)
    others = [v for v in values if v != high]
    for d in range(2, most):
        if all(figure(v, d) != figure(high, d) for v in others):
            return d
    return most


class QValues(Panel):
    """Q(state, ·) of a loaded table. Feed it ``values`` (None: no table), ``mask`` and ``state``.

    The best action is highlighted and marked ``◀ best``; on an exact tie every tied action is, and
    marked ``◀ tied best`` (the agents draw among them); actions that leave the state unchanged are
    dimmed and marked ``·``.
    """

    TITLE = "Q-values"
    COMPONENT_CLASSES = Panel.COMPONENT_CLASSES | {"q-values--bar", "q-values--best", "q-values--changed"}

    DEFAULT_CSS = """
    QValues {
        & > .q-values--bar { color: $primary; }
        & > .q-values--best { color: $text-success; background: $success 20%; text-style: bold; }
        & > .q-values--changed { color: $text-warning; background: $warning 20%; text-style: bold; }
    }
    """

    values: reactive[tuple[float, ...] | None] = reactive(None)
    mask: reactive[tuple[int, ...]] = reactive(tuple)
    state: reactive[int] = reactive(0)
    #: The action whose value was just updated (the Learn screen), highlighted; None for none.
    changed: reactive[int | None] = reactive(None)
    #: Why there is no table, shown instead of the values.
    missing: reactive[str] = reactive("No Q-table loaded.")

    def __init__(self, action_names: tuple[str, ...], reward_scale: float = 1.0, **kwargs) -> None:
        super().__init__(**kwargs)
        self.action_names = action_names
        self.reward_scale = reward_scale

    def rows(self) -> list[Content]:
        if self.values is None:
            return [self.line(self.missing, "muted")]
        values = self.values
        low, high = min(values), max(values)
        span = max(high - low, self.reward_scale)
        best = {i for i, value in enumerate(values) if value == high}
        decimals = telling_decimals(values)
        width = max(len(n) for n in self.action_names)
        labels = [f"{i} {name.ljust(width)}{figure(value, decimals)} "
                  for i, (name, value) in enumerate(zip(self.action_names, values))]
        mark = BEST if len(best) == 1 else TIED
        room = self.content_size.width
        if mark == TIED and room and max(len(labels[i]) for i in best) + BAR_WIDTH + 1 + len(TIED) > room:
            mark = TIED_SHORT
        rows = []
        for i, (label, value) in enumerate(zip(labels, values)):
            masked = i < len(self.mask) and not self.mask[i]
            if i == self.changed:
                rows.append(Content.assemble(
                    (label, self.component_style("q-values--changed")),
                    (bar(value, low, span), self.component_style("q-values--bar")),
                    (" ◆ updated" + (" " + mark if i in best else ""), self.component_style("q-values--changed")),
                ))
            elif i in best:
                rows.append(Content.assemble(
                    (label, self.component_style("q-values--best")),
                    (bar(value, low, span), self.component_style("q-values--bar")),
                    (" " + mark, self.style("strong")),
                ))
            elif masked:
                rows.append(Content.assemble((label + bar(value, low, span) + " ·", self.style("muted"))))
            else:
                rows.append(Content.assemble(
                    (label, self.style("value")),
                    (bar(value, low, span), self.component_style("q-values--bar")),
                ))
        rows.append(self.line(f"bars: above the lowest; full = {span:.3g}", "muted"))
        return rows
