"""The book's figure for two algorithms: the online return per episode of each, averaged over
several runs, on one plot, with each one's figures under it in its colour. The widget runs the
runs in its own thread worker (the compiled trainer: about a second) and posts :class:`RaceFigures.Averaged`.
"""

from __future__ import annotations

from dataclasses import dataclass

from rich.text import Text
from textual import work
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.message import Message
from textual.widgets import Static

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.qlearning import Curves
from taxi_tui.engine.teaching.race import RUNS, race, race_lines
from taxi_tui.engine.teaching.race import RaceFigures as Figures
from taxi_tui.widgets.curves_plot import RunsPlot


class RaceFigures(Vertical):
    """``algorithms`` on ``env``, ``runs`` runs each with the book's settings, averaged."""

    DEFAULT_CSS = """
    RaceFigures { height: 1fr; }
    RaceFigures RunsPlot { height: 1fr; min-height: 8; }
    RaceFigures Static { height: auto; padding: 0 1; color: $text-muted; }
    """

    @dataclass
    class Averaged(Message):
        """The runs are done: ``figures`` per algorithm, in order."""

        figures: list[Figures]

    def __init__(self, env: EnvConfig, algorithms: tuple[str, ...], runs: int = RUNS, **kwargs) -> None:
        super().__init__(**kwargs)
        self.env, self.algorithms, self.runs = env, algorithms, runs
        self.figures: list[Figures] | None = None

    def compose(self) -> ComposeResult:
        yield RunsPlot()
        yield Static(f"Averaging {self.runs} runs of each …", markup=False)

    def on_mount(self) -> None:
        self.query_one(RunsPlot).measure = "returns"
        self._average()

    @work(thread=True, exclusive=True, group="race")
    def _average(self) -> None:
        try:
            figures = race(self.env, self.algorithms, self.runs)
        except TaxiTuiError as exc:
            self.app.call_from_thread(self.query_one(Static).update, f"No averages: {exc}")
            return
        self.app.call_from_thread(self._show, figures)

    def _show(self, figures: list[Figures]) -> None:
        self.figures = figures
        plot = self.query_one(RunsPlot)
        plot.runs = tuple((f"{f.label}, mean of {self.runs} runs", Curves(f.online, f.online * 0, f.online * 0))
                          for f in figures)
        text = Text()
        for i, line in enumerate(race_lines(figures)):
            text.append(("\n" if i else "") + line, style=plot.run_colour(i))
        self.query_one(Static).update(text)
        self.post_message(self.Averaged(figures))
