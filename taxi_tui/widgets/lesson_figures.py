"""The lesson's pages of figures: the tutorial's evaluation (a table and bars) and the
hyper-parameter runs (their curves and the return each ended with)."""

from __future__ import annotations

from rich import box
from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from taxi_tui.engine.rl.envs import family_of
from taxi_tui.engine.rl.qlearning import TrainResult
from taxi_tui.engine.tables import comparison_rows
from taxi_tui.engine.teaching.lesson import random_text
from taxi_tui.widgets.curves_plot import RunsPlot

#: The bars of the comparison page: (measure, its key, how it is written).
BARS = (("steps per trip", "mean_timesteps", "{:,.2f}"), ("penalties per episode", "mean_penalties", "{:,.2f}"))
BAR_WIDTH = 60


def comparison_bars(figures: dict) -> Text:
    """The tutorial's two telling measures as bars: the random agent's against the Q-agent's and the
    optimum's (a sliver beside it: that is the lesson)."""
    text = Text()
    for title, key, fmt in BARS:
        values = {"random agent": figures["random_unbounded"][key], "Q-agent": figures["q"][key],
                  "optimum": 0.0 if key == "mean_penalties" else figures["optimum"].get(key)}
        top = max(v for v in values.values() if v is not None) or 1.0
        text.append(f"\n{title}\n", style="bold")
        for name, value in values.items():
            if value is not None:
                bar = "█" * int(round(BAR_WIDTH * value / top)) or "▏"
                text.append(f"  {name:<13}{bar} {fmt.format(value)}\n")
    return text


class FittingTable(Table):
    """A table that, where its columns would not fit, gives up its outer edge and the padding
    doubled between its columns before Rich cuts its last column off: at 80x24 the evaluation
    page's table was two columns too wide, and its optimum read "optimu" and "7.9" in front of a
    class. Where it fits it is drawn as any table."""

    def __rich_console__(self, console, options):
        self.show_edge, self.collapse_padding = True, False
        if self.__rich_measure__(console, options).minimum > options.max_width:
            self.show_edge, self.collapse_padding = False, True
        yield from super().__rich_console__(console, options)


def comparison_table(figures: dict) -> Table:
    """The comparison's figures (``Comparison.to_json()``) as the tutorial's table, row by row."""
    title = f"{figures['episodes']} episodes from seed {figures['seed']}, the same for both agents"
    table = FittingTable(title=title, title_justify="left", box=box.SIMPLE_HEAD, expand=True, pad_edge=False)
    rows = comparison_rows([figures["random_unbounded"], figures["q"]], figures["optimum"], short=True,
                           family=family_of(figures["env"]["id"]), spread_row=True)
    table.add_column("measure", no_wrap=True)
    for k, head in enumerate(("random", "Q-agent", "optimum"), start=1):
        # A narrow page wraps "-9,469.86 ± 8,774.22" at its spaces, never inside a number.
        widest = max(len(word) for row in rows for word in row[k].split())
        table.add_column(head, justify="right", min_width=max(widest, len(head)))
    for row in rows:
        table.add_row(*row)
    return table


def hyper_table(runs: list[tuple[str, TrainResult]], colours: list[str]) -> Table:
    """The runs, each in its colour on the plot, and the greedy return each ended with."""
    table = Table(box=box.SIMPLE_HEAD, expand=True, pad_edge=False)
    table.add_column("run (its colour on the plot)")
    table.add_column("greedy return at the end", justify="right")
    for (label, run), colour in zip(runs, colours):
        returns = run.curves.greedy_returns
        table.add_row(Text(f"■ {label}", style=colour), f"{returns[-1]:.2f}" if len(returns) else "")
    return table


class ComparisonFigures(Vertical):
    """The evaluation page: the random agent against the Q-agent, as a table and as bars."""

    DEFAULT_CSS = """
    ComparisonFigures { height: auto; }
    """

    def __init__(self, figures: dict, **kwargs) -> None:
        super().__init__(**kwargs)
        self.figures = figures

    def compose(self) -> ComposeResult:
        yield Static(comparison_table(self.figures), classes="lesson-figures")
        yield Static(random_text(self.figures), classes="lesson-note")
        yield Static(comparison_bars(self.figures), classes="lesson-bars")
        yield Static("x plays both agents side by side, episode by episode.", classes="lesson-note")


class HyperFigures(Vertical):
    """The hyper-parameter page: the runs' curves on one plot, and the table of how each ended."""

    DEFAULT_CSS = """
    HyperFigures { height: 1fr; }
    """

    def __init__(self, runs: list[tuple[str, TrainResult]], optimum: float, **kwargs) -> None:
        super().__init__(**kwargs)
        self.runs = runs
        self.optimum = optimum

    def compose(self) -> ComposeResult:
        plot = RunsPlot(optimum=self.optimum, classes="lesson-curves")
        plot.runs = tuple((label, run.curves) for label, run in self.runs)
        yield plot
        self._legend = Static(self._table(), classes="lesson-figures")
        yield self._legend

    def on_mount(self) -> None:
        # The table names each run in its line's colour: it follows a theme change as the plot does
        # (built in one theme and shown in another, the names kept the old theme's colours).
        self.app.theme_changed_signal.subscribe(self, lambda _theme: self._legend.update(self._table()))

    def _table(self) -> Table:
        return hyper_table(self.runs, RunsPlot.colours_of(self.app.theme_variables, len(self.runs)))
