"""Learning curves as real plots (textual-plotext): axes, episode numbers on x, each episode's value
and a moving average over a window that suits the run's length; or the greedy policy's exact
expected return as training went, against the optimum.

A click (or the screen's key) shows the next measure. The plot is drawn again only when its data
or its measure changes: a plotext drawing costs tens of milliseconds.
"""

from __future__ import annotations

import math

import numpy as np
from textual.color import Color
from textual.reactive import reactive
from textual_plotext import PlotextPlot

from taxi_tui.engine.rl.qlearning import Curves
from taxi_tui.widgets.wording import fitting

MEASURES = ("returns", "steps", "penalties", "greedy")
TITLES = {"returns": "return per episode", "steps": "steps per episode", "penalties": "{penalties} per episode",
          "greedy": "greedy return (exact)"}
#: A plot draws at most this many points per series (longer runs: means of consecutive episodes).
MAX_POINTS = 400
#: The columns of a plot a title may not take: plotext centres it on the canvas, right of the y
#: axis's numbers, and draws no title at all where it would not fit.
TITLE_MARGIN = 10


def window_for(episodes: int) -> int:
    """The moving average's window: about a 25th of the run, at least 1, at most 5,000 episodes."""
    return int(max(1, min(5000, round(episodes / 25))))


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Means of each ``window`` consecutive values (``len(values) - window + 1`` of them)."""
    values = np.asarray(values, dtype=np.float64)
    if window <= 1 or len(values) < window:
        return values
    sums = np.cumsum(np.concatenate([[0.0], values]))
    return (sums[window:] - sums[:-window]) / window


def thinned(x: np.ndarray, y: np.ndarray, points: int = MAX_POINTS) -> tuple[list[float], list[float]]:
    """At most ``points`` (x, y) pairs: means of consecutive ones when there are more."""
    x, y = np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if len(x) <= points:
        return x.tolist(), y.tolist()
    parts = np.array_split(np.arange(len(x)), points)
    return [float(x[p].mean()) for p in parts], [float(y[p].mean()) for p in parts]


def round_ticks(low: float, high: float, most: int = 6) -> list[float]:
    """At most ``most`` round values (1, 2 or 5 times a power of ten apart) from ``low`` to ``high``:
    an axis reads 25,000 and 50,000, not 25015 and 50010."""
    if not high > low:
        return [low]
    span = (high - low) / max(1, most - 1)
    power = 10.0 ** math.floor(math.log10(span))
    step = next(m * power for m in (1, 2, 5, 10) if m * power >= span)
    first = math.ceil(low / step) * step
    return [first + k * step for k in range(int((high - first) / step + 1e-9) + 1)]


def tick_labels(ticks: list[float], unit: str = "") -> list[str]:
    """The ticks' texts: thousands separated, as many decimals as their spacing needs (none for
    episodes), ``unit`` after each."""
    step = ticks[1] - ticks[0] if len(ticks) > 1 else 1.0
    decimals = max(0, -math.floor(math.log10(step) + 1e-9)) if step < 1 else 0
    return [f"{t:,.{decimals}f}{unit}" for t in ticks]


def set_round_xticks(plt, low: float, high: float, unit: str = "") -> None:
    """Round ticks on the x axis of ``plt`` from ``low`` to ``high`` (``unit`` after each label)."""
    ticks = round_ticks(low, high)
    plt.xticks(ticks, tick_labels(ticks, unit))


def set_round_yticks(plt, *series) -> None:
    """Round ticks on the y axis of ``plt``, over the values of every series drawn."""
    values = np.concatenate([np.asarray(s, dtype=np.float64).ravel() for s in series]) if series else np.empty(0)
    values = values[np.isfinite(values)]
    if len(values):
        ticks = round_ticks(float(values.min()), float(values.max()), most=5)
        plt.yticks(ticks, tick_labels(ticks))


class MeasurePlot(PlotextPlot):
    """A plot of one measure at a time (``measure``): a click shows the next one. Subclasses draw
    (``_draw``) and say what comes next (``next_measure``)."""

    def __init__(self, *, optimum: float | None = None, id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.optimum = optimum

    def on_mount(self) -> None:
        super().on_mount()
        # Not mounted yet while on_mount runs (_draw would skip): draw once it is.
        self.call_after_refresh(self._draw)
        # The lines take the theme's colours when drawn: a new theme draws them again (or the
        # screen's legend, in the new colours, would name lines still in the old ones).
        self.app.theme_changed_signal.subscribe(self, lambda _theme: self._draw())

    def watch_measure(self) -> None:
        self._draw()

    def on_resize(self) -> None:
        self._draw()  # the title's wording depends on the width

    def on_click(self) -> None:
        self.next_measure()

    def _title(self, plt, *wordings: str) -> None:
        """The longest of ``wordings`` that fits above the plot, else the last one cut with an
        ellipsis (a narrow plot, at 80x24, showed no title: plotext leaves out one too long)."""
        room = max(8, self.size.width - TITLE_MARGIN)
        text = fitting(room, *wordings)
        plt.title(text if len(text) <= room else text[:room - 1] + "…")

    def next_measure(self) -> None:
        raise NotImplementedError

    def _draw(self) -> None:
        raise NotImplementedError


class CurvesPlot(MeasurePlot):
    """One measure of a run's curves. Feed it ``curves``; ``measure`` picks which one is drawn."""

    DEFAULT_CSS = """
    CurvesPlot { height: 1fr; min-height: 8; }
    """

    curves: reactive[Curves | None] = reactive(None, always_update=True, repaint=False)
    measure: reactive[str] = reactive("returns", repaint=False)

    def __init__(self, *, optimum: float | None = None, penalty_name: str = "penalties", measure: str = "returns",
                 id: str | None = None, classes: str | None = None) -> None:
        super().__init__(optimum=optimum, id=id, classes=classes)
        self.penalty_name = penalty_name
        self.set_reactive(CurvesPlot.measure, measure)

    def watch_curves(self) -> None:
        self._draw()

    def next_measure(self) -> None:
        """Show the next measure (return, steps, penalties, greedy return)."""
        self.measure = MEASURES[(MEASURES.index(self.measure) + 1) % len(MEASURES)]

    def _colour(self, variable: str) -> tuple[int, int, int]:
        return Color.parse(self.app.theme_variables[variable]).rgb

    def _draw(self) -> None:
        if not self.is_mounted:
            return
        plt = self.plt
        plt.clear_figure()
        title = TITLES[self.measure].format(penalties=self.penalty_name)
        curves = self.curves
        if curves is None or not len(curves.returns):
            self._title(plt, f"{title}: no episodes yet", title)
        elif self.measure == "greedy":
            self._draw_greedy(plt, curves, title)
        else:
            self._draw_episodes(plt, curves, title)
        plt.xlabel("episode")
        self.refresh()

    def _draw_episodes(self, plt, curves: Curves, title: str) -> None:
        values = np.asarray(getattr(curves, self.measure), dtype=np.float64)
        per = curves.per_point
        x = (np.arange(len(values)) + 0.5) * per if per > 1 else np.arange(1, len(values) + 1)
        # No plotext legend: drawn inside the plot, it hides the lines under it (the optimum's). The
        # title says what the lines are.
        plt.plot(*thinned(x, values), color=self._colour("foreground-darken-3"))
        window = window_for(len(values))
        lines = "each episode" if per == 1 else f"means of {per:,}"
        mean = ""
        if window > 1:
            average = moving_average(values, window)
            plt.plot(*thinned(x[window - 1:], average), color=self._colour("accent"))
            mean = f"mean over {window * per:,}"
            lines += f", and their {mean}"
        optimum = ""
        if self.measure == "returns" and self.optimum is not None:
            plt.horizontal_line(self.optimum, color=self._colour("success"))
            optimum = f"optimum {self.optimum:.2f}"
        set_round_xticks(plt, float(x[0]), float(x[-1]))
        set_round_yticks(plt, values, [self.optimum] if optimum else [])
        self._title(plt, f"{title} ({'; '.join(filter(None, (lines, optimum)))})",
                    f"{title} ({'; '.join(filter(None, (mean, optimum)))})" if mean or optimum else title, title)

    def _draw_greedy(self, plt, curves: Curves, title: str) -> None:
        if curves.greedy_episodes is None or not len(curves.greedy_episodes):
            self._title(plt, f"{title}: not measured for this run", f"{title}: not measured")
            return
        plt.plot(curves.greedy_episodes.tolist(), curves.greedy_returns.tolist(), color=self._colour("accent"),
                 marker="dot")
        # The axis spans the run exactly: plotext's own range depends on what it drew before.
        plt.xlim(float(curves.greedy_episodes[0]), float(curves.greedy_episodes[-1]))
        set_round_xticks(plt, float(curves.greedy_episodes[0]), float(curves.greedy_episodes[-1]))
        set_round_yticks(plt, curves.greedy_returns, [] if self.optimum is None else [self.optimum])
        wordings = (title,)
        if self.optimum is not None:
            plt.horizontal_line(self.optimum, color=self._colour("success"))
            wordings = (f"{title}, optimum {self.optimum:.2f}", title)
        self._title(plt, *wordings)


#: The colours the runs of a comparison take, in order (theme variables).
RUN_COLOURS = ("accent", "success", "primary", "error", "secondary", "warning")


class RunsPlot(MeasurePlot):
    """Several runs on one plot, each in its colour (:meth:`colours_of`): their greedy return (exact)
    or their training return (a moving average). Feed it ``runs`` (pairs of a label and the run's
    curves). The legend is the screen's: a table of the runs, each name in its colour (inside the
    plot, plotext's legend hides the lines it covers)."""

    DEFAULT_CSS = """
    RunsPlot { height: 1fr; min-height: 8; }
    """

    runs: reactive[tuple[tuple[str, Curves], ...]] = reactive(tuple, always_update=True, repaint=False)
    measure: reactive[str] = reactive("greedy", repaint=False)
    #: Whether x is each run's share of its own length (runs of 1,000 and 100,000 episodes side by
    #: side), not the episode number.
    share: reactive[bool] = reactive(False, repaint=False)

    def watch_share(self) -> None:
        self._draw()

    def watch_runs(self) -> None:
        self._draw()

    def next_measure(self) -> None:
        """Switch between the greedy return and the training return."""
        self.measure = "returns" if self.measure == "greedy" else "greedy"

    def run_colour(self, index: int) -> str:
        return self.colours_of(self.app.theme_variables, index + 1)[index]

    @staticmethod
    def colours_of(theme_variables: dict[str, str], runs: int) -> list[str]:
        """The colours of the first ``runs`` runs on the plot (for a legend outside it)."""
        return [theme_variables[RUN_COLOURS[i % len(RUN_COLOURS)]] for i in range(runs)]

    def _draw(self) -> None:
        if not self.is_mounted:
            return
        plt = self.plt
        plt.clear_figure()
        drawn, right, drawn_y = 0, 0.0, []
        # No label: the legend is the screen's table of runs, each in its colour (inside, it hides lines).
        for i, (_, curves) in enumerate(self.runs):
            colour = Color.parse(self.run_colour(i)).rgb
            length = max(1, len(curves.returns) * curves.per_point)
            scale = 100.0 / length if self.share else 1.0
            if self.measure == "greedy":
                if curves.greedy_episodes is None or not len(curves.greedy_episodes):
                    continue
                x, y = np.asarray(curves.greedy_episodes, dtype=np.float64), curves.greedy_returns
            else:
                values = np.asarray(curves.returns, dtype=np.float64)
                if not len(values):
                    continue
                window = window_for(len(values))
                x, y = (np.arange(1, len(values) + 1) * curves.per_point)[window - 1:], moving_average(values, window)
            plt.plot(*thinned(x * scale, y), color=colour)
            drawn_y.append(y)
            right = max(right, float(x[-1]) * scale)
            drawn += 1
        if self.optimum is not None and drawn:
            plt.horizontal_line(self.optimum, color=Color.parse(self.app.theme_variables["foreground-darken-3"]).rgb)
        what = "greedy return (exact)" if self.measure == "greedy" else "training return (moving average)"
        optimum = f", optimum {self.optimum:.2f}" if self.optimum is not None else ""
        if drawn:
            self._title(plt, what + optimum, what, what.split(" (")[0])
        else:
            self._title(plt, what + ": no curves in these tables", "no curves in these tables")
        if drawn:
            plt.xlim(0.0, right)
            set_round_xticks(plt, 0.0, right, "%" if self.share else "")
            set_round_yticks(plt, *drawn_y, [] if self.optimum is None else [self.optimum])
        plt.xlabel("share of each run's episodes" if self.share else "episode")
        self.refresh()
