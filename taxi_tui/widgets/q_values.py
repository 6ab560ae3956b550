"""The Q-values of the current state: each action by name, its value, a bar; the greedy one marked."""

from __future__ import annotations

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.widgets.panel import Panel

BAR_WIDTH = 8
BEST = "◀ best"


def bar(value: float, low: float, high: float, width: int = BAR_WIDTH) -> str:
    """A bar from ``low`` (one block) to ``high`` (``width`` blocks), padded with a light shade."""
    if high <= low:
        filled = width
    else:
        filled = 1 + round((value - low) / (high - low) * (width - 1))
    return "█" * filled + "░" * (width - filled)


class QValues(Panel):
    """Q(state, ·) of a loaded table. Feed it ``values`` (None: no table), ``mask`` and ``state``.

    The greedy action (the first of the best, as the greedy agent picks) is highlighted and marked
    ``◀ best``; actions that leave the state unchanged are dimmed and marked ``·``.
    """

    TITLE = "Q-values"
    COMPONENT_CLASSES = Panel.COMPONENT_CLASSES | {"q-values--bar", "q-values--best"}

    DEFAULT_CSS = """
    QValues {
        & > .q-values--bar { color: $primary; }
        & > .q-values--best { color: $text-success; background: $success 20%; text-style: bold; }
    }
    """

    values: reactive[tuple[float, ...] | None] = reactive(None)
    mask: reactive[tuple[int, ...]] = reactive(tuple)
    state: reactive[int] = reactive(0)
    #: Why there is no table, shown instead of the values.
    missing: reactive[str] = reactive("No Q-table loaded.")

    def __init__(self, action_names: tuple[str, ...], **kwargs) -> None:
        super().__init__(**kwargs)
        self.action_names = action_names

    def rows(self) -> list[Content]:
        if self.values is None:
            return [self.line(self.missing, "muted")]
        values = self.values
        low, high = min(values), max(values)
        best = values.index(high)
        width = max(len(n) for n in self.action_names)
        rows = []
        for i, (name, value) in enumerate(zip(self.action_names, values)):
            masked = i < len(self.mask) and not self.mask[i]
            label = f"{i} {name.ljust(width)} {value:7.2f} "
            if i == best:
                rows.append(Content.assemble(
                    (label, self.component_style("q-values--best")),
                    (bar(value, low, high), self.component_style("q-values--bar")),
                    (" " + BEST, self.style("strong")),
                ))
            elif masked:
                rows.append(Content.assemble((label + bar(value, low, high) + " ·", self.style("muted"))))
            else:
                rows.append(Content.assemble(
                    (label, self.style("value")),
                    (bar(value, low, high), self.component_style("q-values--bar")),
                ))
        return rows
