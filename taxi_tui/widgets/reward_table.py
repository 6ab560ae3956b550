"""The reward table ``P[state]``: for each action, probability, next state, reward, done."""

from __future__ import annotations

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.widgets.panel import Panel, signed

#: One outcome of an action, as gymnasium's ``P`` holds it: (probability, next state, reward, done).
Outcome = tuple[float, int, float, bool]


def outcomes_of(table: dict, state: int) -> tuple[tuple[Outcome, ...], ...]:
    """``env.unwrapped.P[state]`` as a tuple (by action) of tuples of outcomes."""
    return tuple(
        tuple((float(p), int(s2), float(r), bool(d)) for p, s2, r, d in table[state][a])
        for a in sorted(table[state])
    )


class RewardTable(Panel):
    """``P[state]``, one row per outcome. Feed it ``state`` and ``outcomes``."""

    TITLE = "P[state]"

    state: reactive[int] = reactive(0)
    outcomes: reactive[tuple[tuple[Outcome, ...], ...]] = reactive(tuple)

    def __init__(self, action_names: tuple[str, ...], **kwargs) -> None:
        super().__init__(**kwargs)
        self.action_names = action_names

    def watch_state(self, state: int) -> None:
        title = f"P[{state}]"
        if self.border_title != title:
            self.border_title = title

    def rows(self) -> list[Content]:
        width = max(len(n) for n in self.action_names) + 2
        head = f"{'action'.ljust(width)} {'prob':>4} {'next':>4} {'reward':>6} done"
        rows = [self.line(head, "label")]
        for a, outs in enumerate(self.outcomes):
            for k, (p, s2, r, done) in enumerate(outs):
                name = f"{a} {self.action_names[a]}" if k == 0 else ""
                line = f"{name.ljust(width)} {p:4.2f} {s2:4d} {signed(r):>6} {'yes' if done else 'no'}"
                style = "strong" if done and r > 0 else "bad" if r <= -10 else "value"
                rows.append(self.line(line, style))
        return rows
