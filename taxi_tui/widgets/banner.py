"""The end-of-episode banner: how the episode ended and its summary."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from taxi_tui.engine.episode import StepRecord
from taxi_tui.widgets.panel import signed


def outcome(family: str, last: StepRecord) -> tuple[str, bool]:
    """A headline for an ended episode and whether it reached its goal."""
    if last.truncated:
        return f"Time limit: stopped after {last.t} timesteps", False
    if family == "taxi":
        return "Delivered!", True
    if family == "frozenlake":
        return ("Reached the goal!", True) if last.reward > 0 else ("Fell into a hole", False)
    return "Reached the goal!", True


class EpisodeBanner(Widget):
    """Shown when ``last`` ends the episode (terminated or truncated), hidden otherwise.

    ``hint`` says what to do next (the drive screen: press r).
    """

    DEFAULT_CSS = """
    EpisodeBanner {
        height: auto;
        display: none;
        border: heavy $warning;
        background: $warning 15%;
        padding: 0 1;
        text-align: center;
        &.-shown { display: block; }
        &.-success { border: heavy $success; background: $success 15%; }
    }
    """

    last: reactive[StepRecord | None] = reactive(None, repaint=False)
    hint: reactive[str] = reactive("Press r for the next episode.")

    def __init__(self, family: str, **kwargs) -> None:
        super().__init__(**kwargs)
        self.family = family

    def watch_last(self, last: StepRecord | None) -> None:
        ended = last is not None and (last.terminated or last.truncated)
        if ended or self.has_class("-shown"):  # a hidden banner need not repaint on every step
            self.set_class(ended, "-shown")
            self.set_class(ended and outcome(self.family, last)[1], "-success")
            self.refresh()

    def render(self) -> Text:
        last = self.last
        if last is None or not (last.terminated or last.truncated):
            return Text()
        headline, success = outcome(self.family, last)
        tally = last.tally
        mark = "✔ " if success else "✖ "
        return Text.assemble(
            (mark + headline, "bold"),
            f"  {tally.timesteps} timesteps · {tally.penalties} penalties · "
            f"reward {signed(tally.total_reward)} ({tally.reward_per_move:.2f} per move)\n",
            (self.hint, "italic"),
        )
