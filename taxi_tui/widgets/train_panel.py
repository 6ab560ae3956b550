"""The Train tab: the form, a live progress line, and the run's summary, curves and file.

The panel's :class:`~taxi_tui.widgets.train_runner.TrainRunner` runs the training through the
engine's one pipeline (:func:`~taxi_tui.engine.training.train_and_save`); the panel shows its
progress and posts :class:`TrainPanel.Trained` when a run ends (finished, cancelled, or trained but
not saved), :class:`TrainPanel.Failed` when it cannot.
"""

from __future__ import annotations

import time
from pathlib import Path

from rich.table import Table
from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.containers import Horizontal, VerticalScroll
from textual.message import Message
from textual.widgets import Button, ProgressBar, Static

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.errors import printable
from taxi_tui.engine.fields import FormError
from taxi_tui.engine.rl.qlearning import TrainConfig, default_config, preset
from taxi_tui.engine.tables import summary_rows, summary_title
from taxi_tui.engine.training import TrainedTable
from taxi_tui.widgets.curves_plot import CurvesPlot
from taxi_tui.widgets.train_form import TrainForm
from taxi_tui.widgets.train_runner import TrainRunner


def summary_table(trained: TrainedTable) -> Table:
    """The run's summary as a two-column table (the title on top), values wrapping in their column."""
    # Text, not str: a Rich table parses str cells as markup, and the rows name files.
    table = Table(box=None, show_header=False, pad_edge=False, expand=True,
                  title=Text(printable(summary_title(trained)), style="bold"), title_justify="left")
    table.add_column(style="bold", no_wrap=True)
    table.add_column(ratio=1, overflow="fold")
    for label, value in summary_rows(trained, timing=False):
        table.add_row(Text(printable(label)), Text(printable(value)))
    return table


#: The plots are drawn again at most this often while a run goes on.
PLOT_EVERY = 0.5
#: A panel of the Train screen shorter than this (80x24) takes a line per field and button (the
#: ``-short`` class; the screen's CSS): at three lines a field, what the run shows fell below the fold.
SHORT_ROWS = 30


def per_second(rate: float) -> str:
    """A rate such as ``14.7 million`` or ``52,310``, for the live line."""
    return f"{rate / 1e6:.1f} million" if rate >= 1e6 else f"{rate:,.0f}"


class TrainPanel(Horizontal):
    """Form and buttons on the left, the run on the right (one column on narrow terminals)."""

    class Trained(Message):
        """A run ended with a table: ``problem`` says why it was not saved (None: it was)."""

        def __init__(self, trained: TrainedTable, problem: str | None) -> None:
            super().__init__()
            self.trained = trained
            self.problem = problem

    class Failed(Message):
        """A run could not train (``message`` says why)."""

        def __init__(self, message: str) -> None:
            super().__init__()
            self.message = message

    def __init__(self, env: EnvConfig, saves: Path, *, preset_name: str | None = None, id: str | None = None) -> None:
        """``preset_name``: the preset the form starts on (None: the env's default)."""
        super().__init__(id=id)
        self.env = env
        self.preset_name = preset_name
        self.saves = Path(saves)
        self.trained: TrainedTable | None = None
        self._plotted = 0.0
        self._by_steps = False

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="train-left"):
            start = default_config(self.env) if self.preset_name is None else preset(self.preset_name, env=self.env)
            yield TrainForm(self.env, start, id="train-form")
            with Horizontal(classes="buttons"):
                yield Button("Start", id="train-start", variant="primary", action="screen.start")
                yield Button("Cancel", id="train-cancel", disabled=True, action="screen.cancel")
                yield Button("Drive with it", id="train-drive", variant="success", disabled=True,
                             action="screen.drive")
        with VerticalScroll(id="train-right"):
            yield ProgressBar(total=1, id="train-progress", show_eta=False)
            yield Static("Press Start (ctrl+r) to train.", id="train-live", markup=False)
            yield Static("", id="train-summary")
            yield CurvesPlot(measure="greedy", id="train-greedy", classes="train-plot")
            yield CurvesPlot(measure="returns", id="train-curve", classes="train-plot")
            yield Static("", id="train-saved", markup=False)
        yield TrainRunner()

    def on_resize(self) -> None:
        # Side by side needs the form's 58 columns and room for the curves; else one column.
        self.set_class(self.size.width < 110, "-narrow")
        self.set_class(self.size.height < SHORT_ROWS, "-short")

    def focus_first(self) -> None:
        """Focus the form's first field (the preset)."""
        self.query_one(TrainForm).query_one("#preset").focus()

    @property
    def running(self) -> bool:
        return self.query_one(TrainRunner).running

    def start(self) -> bool:
        """Read the form and train in a thread; False when the form has problems (they are shown)."""
        if self.running:
            return False
        form = self.query_one(TrainForm)
        try:
            config = form.read().with_seed()
        except FormError as exc:
            self.notify(str(exc), title="Cannot train", severity="error")
            return False
        self.trained = None
        # A limit on env steps is what ends such a run (its episodes are only a cap): the bar counts them.
        self._by_steps = config.env_steps is not None
        self.query_one("#train-progress", ProgressBar).update(total=config.env_steps or config.episodes, progress=0)
        limit = "" if config.env_steps is None else f" or {config.env_steps:,} env steps"
        self._live(f"Training {config.episodes:,} episodes{limit} (seed {config.seed}, {form.trainer} trainer)…")
        self.query_one("#train-summary", Static).update("")
        self.query_one("#train-saved", Static).update("")
        for plot in self.query(CurvesPlot):
            plot.curves = None
        self._plotted = 0.0
        self.query_one(TrainRunner).start(config, self.saves, trainer=form.trainer, optimum=True)
        self._sync()
        return True

    def cancel(self) -> None:
        self.query_one(TrainRunner).cancel()

    def fill(self, config: TrainConfig) -> None:
        self.query_one(TrainForm).fill(config)

    def _live(self, text: str) -> None:
        self.query_one("#train-live", Static).update(text)

    def _sync(self) -> None:
        self.query_one("#train-start", Button).disabled = self.running
        self.query_one("#train-cancel", Button).disabled = not self.running
        self.query_one("#train-drive", Button).disabled = self.trained is None or self.running

    @on(TrainRunner.OptimumKnown)
    def _optimum(self, event: TrainRunner.OptimumKnown) -> None:
        for plot in self.query(CurvesPlot):
            plot.optimum = event.value

    @on(TrainRunner.Progressed)
    def _progress(self, event: TrainRunner.Progressed) -> None:
        p = event.progress
        self.query_one("#train-progress", ProgressBar).update(progress=p.env_steps if self._by_steps else p.episodes_done)
        now = time.monotonic()
        if p.curves is not None and now - self._plotted >= PLOT_EVERY:
            self._plotted = now
            for plot in self.query(CurvesPlot):
                plot.curves = p.curves
        rate = per_second(p.env_steps / p.seconds) if p.seconds > 0 else "-"
        self._live(f"{p.episodes_done:,} / {p.episodes_total:,} episodes · {p.env_steps:,} env steps · {rate} steps/s")

    @on(TrainRunner.Failed)
    def _run_failed(self, event: TrainRunner.Failed) -> None:
        event.stop()
        self._failed(event.message)

    @on(TrainRunner.Trained)
    def _run_trained(self, event: TrainRunner.Trained) -> None:
        event.stop()
        self._trained(event.trained, event.problem)

    def _failed(self, message: str) -> None:
        self._live(f"Training failed: {message}")
        self.notify(message, title="Training failed", severity="error")
        self._sync()
        self.post_message(self.Failed(message))

    def _trained(self, trained: TrainedTable, problem: str | None) -> None:
        result = trained.result
        self.trained = trained
        self.query_one("#train-progress", ProgressBar).update(
            progress=result.env_steps if self._by_steps else result.episodes_done)
        self.query_one("#train-summary", Static).update(summary_table(trained))
        state = "Cancelled" if result.cancelled else "Done"
        self._live(f"{state}: {result.episodes_done:,} episodes · {result.env_steps:,} env steps in "
                   f"{result.seconds:.2f} s · {per_second(result.steps_per_second)} steps/s")
        for plot in self.query(CurvesPlot):
            plot.curves = trained.curves
        if self.has_class("-narrow"):  # the run is below the form: bring it into view
            self.query_one("#train-right").scroll_visible(animate=False, top=True)
        saved = self.query_one("#train-saved", Static)
        summary = trained.summary
        saved.set_class(bool(problem) or result.cancelled or (summary is not None and summary.optimal is False),
                        "-warning")
        if problem:
            saved.update(Text(f"Not saved: {printable(problem)}"))
            self.notify(problem, title="Not saved", severity="error")
        else:
            verdict = self._verdict(trained)
            kept = "Saved (marked cancelled)" if result.cancelled else "Saved"
            saved.update(Text(f"{verdict}{kept} to {printable(trained.path)}. Drive with it: ctrl+d."))
        self._sync()
        self.post_message(self.Trained(trained, problem))

    @staticmethod
    def _verdict(trained: TrainedTable) -> str:
        summary = trained.summary
        if summary is None or summary.optimal is None:
            return ""
        if summary.optimal:
            return f"Optimal from all {summary.total_starts} start states. "
        return f"Not optimal: {summary.optimal_starts}/{summary.total_starts} start states optimal. "
