"""The end-of-episode banner: how the episode ended and its summary."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from taxi_tui.engine.rl.envs import penalty_names
from taxi_tui.engine.rl.episode import StepRecord
from taxi_tui.widgets.panel import counted, signed
from taxi_tui.widgets.wording import fitting


def outcome(family: str, last: StepRecord, short: bool = False) -> tuple[str, bool]:
    """A headline for an ended episode and whether it reached its goal (``short``: for a narrow banner,
    the steps said beside it)."""
    if last.truncated:
        return ("Time limit" if short else f"Time limit: stopped after {last.t} timesteps"), False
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


#: What to do once an episode ends, longest first (the drive screen's; a screen may give its own).
NEXT_EPISODE = ("Press r for the next episode.", "r: next episode")


def goal_text(family: str, width: int) -> str:
    """The longest wording of ``family``'s goal whose lines fit in ``width`` cells (else the shortest)."""
    wordings = GOALS.get(family, ("",))
    return next((text for text in wordings if max(map(len, text.split("\n"))) <= width), wordings[-1])


def summaries(family: str, last: StepRecord) -> tuple[str, ...]:
    """How an ended episode went, in one line, longest first: the banner has two lines, and a
    summary that wrapped pushed the next step's hint out of it."""
    headline, success = outcome(family, last)
    mark = "✔ " if success else "✖ "
    tally = last.tally
    names = penalty_names(family)
    penalties = [] if names is None else [counted(tally.penalties, names)]
    reward = signed(tally.total_reward)
    counts = " · ".join([counted(tally.timesteps, ("timestep", "timesteps")), *penalties])
    steps = counted(tally.timesteps, ("step", "steps"))
    short = mark + outcome(family, last, short=True)[0]
    return (f"{mark}{headline}  {counts} · reward {reward} ({tally.reward_per_move:.2f} per move)",
            f"{mark}{headline}  {counts} · reward {reward}",
            f"{short}  {' · '.join([steps, *penalties, reward])}",
            f"{short}  {steps} · {reward}")


class EpisodeBanner(Widget):
    """Under the grid, always the same size (so the grid never moves): the goal while an episode
    runs, how it ended once ``last`` ends it (terminated or truncated).

    ``hint`` says what to do next, its wordings longest first (the drive screen: press r). Each line
    is the longest wording that fits, cut with an ellipsis if none does: a line does not wrap, so
    the hint is never pushed out.
    """

    DEFAULT_CSS = """
    EpisodeBanner {
        height: 4;
        border: round $foreground 25%;
        color: $text-muted;
        padding: 0 1;
        text-align: center;
        text-wrap: nowrap;
        text-overflow: ellipsis;
        &.-ended { border: heavy $warning; background: $warning 15%; color: $text; }
        &.-success { border: heavy $success; background: $success 15%; color: $text; }
    }
    """

    last: reactive[StepRecord | None] = reactive(None, repaint=False)
    hint: reactive[tuple[str, ...]] = reactive(NEXT_EPISODE)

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
        width = self.content_size.width
        if last is None or not (last.terminated or last.truncated):
            return Text(goal_text(self.family, width))
        return Text.assemble(
            (fitting(width, *summaries(self.family, last)), "bold"), "\n", (fitting(width, *self.hint), "italic"))
