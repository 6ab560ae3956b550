"""The end-of-episode banner: how the episode ended and its summary."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from taxi_tui.engine.rl.envs import penalty_names
from taxi_tui.engine.rl.episode import StepRecord
from taxi_tui.widgets.panel import counted, signed


def outcome(family: str, last: StepRecord) -> tuple[str, bool]:
    """A headline for an ended episode and whether it reached its goal."""
    if last.truncated:
        return f"Time limit: stopped after {last.t} timesteps", False
    if family == "taxi":
        return "Delivered!", True
    if family == "frozenlake":
        return ("Reached the goal!", True) if last.reward > 0 else ("Fell into a hole", False)
    return "Reached the goal!", True


#: What the banner says while an episode runs: the goal and what it costs, per family, in two lines;
#: the shorter wording where the longer would wrap and lose its last line to the banner's height.
GOALS = {
    "taxi": (("Goal: pick the passenger ● up and drop them at ★ for +20.\n"
              "Each step costs -1; a pickup or dropoff that is not allowed costs -10."),
             "Goal: pick up ●, drop at ★: +20.\nStep -1; wrong pickup or dropoff -10."),
    "frozenlake": (("Goal: cross the ice from S to G (reward 1) without falling into a hole ○.\n"
                    "Steps are free; on slippery ice a move may slide to either side."),
                   "Goal: S to G (+1), not into a hole ○.\nSteps free; ice may slide you aside."),
    "cliffwalking": (("Goal: walk from S to G. Each step costs -1;\n"
                      "stepping onto the cliff ▒ costs -100 and sends you back to the start."),
                     "Goal: walk from S to G. Step -1;\nthe cliff ▒ costs -100, back to S."),
}


def goal_text(family: str, width: int) -> str:
    """The longest wording of ``family``'s goal whose lines fit in ``width`` cells (else the shortest)."""
    wordings = GOALS.get(family, ("",))
    return next((text for text in wordings if max(map(len, text.split("\n"))) <= width), wordings[-1])


class EpisodeBanner(Widget):
    """Under the grid, always the same size (so the grid never moves): the goal while an episode
    runs, how it ended once ``last`` ends it (terminated or truncated).

    ``hint`` says what to do next (the drive screen: press r).
    """

    DEFAULT_CSS = """
    EpisodeBanner {
        height: 4;
        border: round $foreground 25%;
        color: $text-muted;
        padding: 0 1;
        text-align: center;
        &.-ended { border: heavy $warning; background: $warning 15%; color: $text; }
        &.-success { border: heavy $success; background: $success 15%; color: $text; }
    }
    """

    last: reactive[StepRecord | None] = reactive(None, repaint=False)
    hint: reactive[str] = reactive("Press r for the next episode.")

    def __init__(self, family: str, **kwargs) -> None:
        super().__init__(**kwargs)
        self.family = family

    def watch_last(self, last: StepRecord | None) -> None:
        ended = last is not None and (last.terminated or last.truncated)
        if ended or self.has_class("-ended"):  # a running episode's banner need not repaint on every step
            self.set_class(ended, "-ended")
            self.set_class(ended and outcome(self.family, last)[1], "-success")
            self.refresh()

    def render(self) -> Text:
        last = self.last
        if last is None or not (last.terminated or last.truncated):
            return Text(goal_text(self.family, self.content_size.width))
        headline, success = outcome(self.family, last)
        tally = last.tally
        mark = "✔ " if success else "✖ "
        names = penalty_names(self.family)
        counts = [counted(tally.timesteps, ("timestep", "timesteps"))]
        if names is not None:
            counts.append(counted(tally.penalties, names))
        return Text.assemble(
            (mark + headline, "bold"),
            f"  {' · '.join(counts)} · reward {signed(tally.total_reward)} ({tally.reward_per_move:.2f} per move)\n",
            (self.hint, "italic"),
        )
