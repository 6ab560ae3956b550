"""What a Q-table is and how it was learned (``i`` on the drive screen): its header, its summary,
and its learning curves, saved with it."""

from __future__ import annotations

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Static

from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS
from taxi_tui.engine.rl.envs import describe_env
from taxi_tui.engine.errors import printable
from taxi_tui.engine.files.storage import QTable
from taxi_tui.engine.tables import evaluation_rows, work_text
from taxi_tui.widgets.curves_plot import CurvesPlot


def header_rows(table: QTable) -> list[tuple[str, str]]:
    """(label, value) rows of a table's header: env, training, work done, then its summary."""
    meta, train = table.meta, table.meta.train
    rows = [("file", table.name), ("env", describe_env(meta.env)), ("algorithm", ALGORITHM_LABELS[meta.algorithm])]
    if train is not None:
        rows.append(("training", f"{'preset ' + train.preset if train.preset else 'custom'}; alpha "
                                 f"{train.alpha.describe()}; gamma {train.gamma.describe()}; epsilon "
                                 f"{train.epsilon.describe()}; Q starts at {train.q_init:g}; seed {train.seed}"))
    if meta.episodes is not None:
        rows.append(("episodes", f"{meta.episodes:,}" + (" (cancelled)" if meta.cancelled else "")
                     + (f", {work_text(meta)}" if meta.env_steps else "")))
    if meta.created:
        rows.append(("created", printable(meta.created)))
    return rows + evaluation_rows(meta.summary)


class TableInfo(ModalScreen[None]):
    """A table's header and summary, and its curves when it was saved with them."""

    BINDINGS = [Binding("escape,i", "dismiss", "Close", key_display="esc"),
                Binding("g", "plot_next", "Plot", tooltip="Plot the next measure.")]

    DEFAULT_CSS = """
    TableInfo {
        align: center middle;
        #info { width: 90%; max-width: 120; height: 90%; border: thick $accent; background: $surface; padding: 0 1; }
        #info-head { height: auto; margin-bottom: 1; }
        .info-plot { height: 1fr; min-height: 8; }
        #info-note { height: auto; color: $text-muted; }
    }
    """

    def __init__(self, table: QTable) -> None:
        super().__init__()
        self.table = table

    def compose(self) -> ComposeResult:
        grid = Table.grid(padding=(0, 2))
        grid.add_column(style="bold", no_wrap=True)
        grid.add_column(ratio=1)
        for label, value in header_rows(self.table):
            grid.add_row(Text(printable(label)), Text(printable(value)))
        summary = self.table.meta.summary
        optimum = None if summary is None else summary.optimum_return
        with Vertical(id="info"):
            yield Static(grid, id="info-head")
            if self.table.curves is None:
                yield Static("This table was saved without learning curves.", id="info-note")
            else:
                yield CurvesPlot(optimum=optimum, measure="greedy", classes="info-plot")
                yield CurvesPlot(optimum=optimum, measure="returns", classes="info-plot")
                yield Static("g or a click: the next measure (return, steps, penalties, greedy return). esc closes.",
                             id="info-note")

    def on_mount(self) -> None:
        for plot in self.query(CurvesPlot):
            plot.curves = self.table.curves

    def action_plot_next(self) -> None:
        plots = list(self.query(CurvesPlot))
        if plots:
            plots[-1].next_measure()
