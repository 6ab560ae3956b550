"""The Learn screen's panels: each update with its numbers put in, and what the run stands at."""

from __future__ import annotations

import textwrap

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS, DEFAULT_ALGORITHM
from taxi_tui.engine.rl.qlearning import Update
from taxi_tui.engine.teaching.update_lines import aside, choice, formula, num
from taxi_tui.widgets.panel import Panel, counted, signed


class UpdatePanel(Panel):
    """The last few updates, newest first, each with the numbers put into the update rule.

    Feed it ``updates`` (oldest first, as :class:`~taxi_tui.engine.rl.learning.LearnSession` keeps them).
    """

    TITLE = "Updates (newest first)"

    updates: reactive[tuple[Update, ...]] = reactive(tuple, always_update=True)
    #: Every digit of each number (the shortest text that reads back as the very float), not just enough.
    exact: reactive[bool] = reactive(False)

    def __init__(self, action_names: tuple[str, ...], shown: int = 4, algorithm: str = DEFAULT_ALGORITHM,
                 **kwargs) -> None:
        super().__init__(**kwargs)
        self.action_names = action_names
        self.shown = shown
        self.show_algorithm(algorithm)

    def show_algorithm(self, algorithm: str) -> None:
        """Name the algorithm in the title (but the default, the one every page of the lesson teaches)."""
        self.border_title = self.TITLE if algorithm == DEFAULT_ALGORITHM else \
            f"{ALGORITHM_LABELS[algorithm]} updates (newest first)"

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
                     for line in textwrap.wrap(formula(u, self.action_names, self.exact) + ends, width,
                                               subsequent_indent="  ")]
            note = aside(u, self.action_names)
            if note is not None:
                rows += [self.line(line, style) for line in textwrap.wrap(note, width, subsequent_indent="  ")]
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
    #: The planners: (env steps, planning updates, pairs tried, queue or -1).
    planning: reactive[tuple[int, int, int, int] | None] = reactive(None)

    def __init__(self, penalty_names: tuple[str, str] | None = ("penalty", "penalties"), **kwargs) -> None:
        super().__init__(**kwargs)
        #: What the env's penalty counter counts (one, many), or None where it counts nothing.
        self.penalty_names = penalty_names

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
        if self.planning is not None:
            steps, planned, pairs, queued = self.planning
            # Real steps and planning updates are counted apart: planning costs no env step.
            rows.append(self.pair("Env steps", f"{steps:,}; planned {planned:,} updates"))
            rows.append(self.pair("Model", f"{pairs:,} pairs tried" + ("" if queued < 0 else f", {queued:,} queued")))
        if self.last is not None:
            ret, steps, pens = self.last
            # Two rows, not one that wraps: the panel's height follows its number of rows.
            rows.append(self.pair("Last episode", f"{signed(ret)} in {counted(steps, ('step', 'steps'))}"))
            if self.penalty_names is not None:
                rows.append(self.pair("", counted(pens, self.penalty_names)))
        if self.greedy is not None:
            best = "" if self.optimum is None else f" (optimum {self.optimum:.2f})"
            rows.append(self.pair("Greedy return", f"{self.greedy:.2f}{best}",
                                  value_style="strong" if self.optimum is not None and self.greedy >= self.optimum - 1e-6
                                  else "value"))
        return rows
