"""The stats panel: the tutorial's counters, updated on every step."""

from __future__ import annotations

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.engine.episode import StepRecord, Tally
from taxi_tui.widgets.panel import Panel, signed


class StatsPanel(Panel):
    """Episode number, timesteps, penalties, rewards (last and total), reward per move, wall bumps,
    last action. Feed it ``tally``, ``last`` and ``episode``."""

    TITLE = "Stats"

    tally: reactive[Tally] = reactive(Tally)
    last: reactive[StepRecord | None] = reactive(None)
    episode: reactive[int] = reactive(1)

    def __init__(self, action_names: tuple[str, ...], **kwargs) -> None:
        super().__init__(**kwargs)
        self.action_names = action_names

    def rows(self) -> list[Content]:
        tally, last = self.tally, self.last
        action = "-" if last is None else f"{self.action_names[last.action]} ({last.action})"
        return [
            self.pair("Episode", str(self.episode)),
            self.pair("Timesteps", str(tally.timesteps)),
            self.pair("Penalties", str(tally.penalties), value_style="bad" if tally.penalties else "value"),
            self.pair("Reward (last)", "-" if last is None else signed(last.reward)),
            self.pair("Reward (total)", signed(tally.total_reward)),
            self.pair("Reward per move", f"{tally.reward_per_move:.2f}"),
            self.pair("Wall bumps", str(tally.bumps)),
            self.pair("Last action", action),
        ]
