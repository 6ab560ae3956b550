"""The stats panel: the tutorial's counters, updated on every step, named as the env counts them."""

from __future__ import annotations

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.engine.rl.envs import penalty_names
from taxi_tui.engine.rl.episode import StepRecord, Tally
from taxi_tui.widgets.panel import Panel, signed


class StatsPanel(Panel):
    """Episode number, timesteps, penalties (CliffWalking: falls), rewards (last and total), reward
    per move, wall bumps, slips (where moves slip) and the last action. Feed it ``tally``, ``last``,
    ``episode`` and ``slip`` (what the last slip did, or "")."""

    TITLE = "Stats"

    tally: reactive[Tally] = reactive(Tally)
    last: reactive[StepRecord | None] = reactive(None)
    episode: reactive[int] = reactive(1)
    slip: reactive[str] = reactive("")

    def __init__(self, action_names: tuple[str, ...], family: str = "taxi", slippery: bool = False,
                 **kwargs) -> None:
        super().__init__(**kwargs)
        self.action_names = action_names
        self.family = family
        self.slippery = slippery

    def rows(self) -> list[Content]:
        tally, last = self.tally, self.last
        action = "-" if last is None else f"{self.action_names[last.action]} ({last.action})"
        rows = [
            self.pair("Episode", str(self.episode)),
            self.pair("Timesteps", f"{tally.timesteps:,}"),
        ]
        names = penalty_names(self.family)
        if names is not None:
            rows.append(self.pair(names[1].capitalize(), f"{tally.penalties:,}",
                                  value_style="bad" if tally.penalties else "value"))
        rows += [
            self.pair("Reward (last)", "-" if last is None else signed(last.reward)),
            self.pair("Reward (total)", signed(tally.total_reward)),
            self.pair("Reward per move", f"{tally.reward_per_move:.2f}"),
            self.pair("Wall bumps" if self.family == "taxi" else "Edge bumps", f"{tally.bumps:,}"),
        ]
        if self.slippery:
            rows.append(self.pair("Slips", str(tally.slips)))
        rows.append(self.pair("Last action", action))
        if self.slip:
            rows.append(self.line(f"  {self.slip}", "bad"))
        return rows
