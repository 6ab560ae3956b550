"""Runs compared by their curves: two to four saved Q-tables on one plot with a legend, with their
hyperparameters and evaluation side by side. The tutorial's "tune the hyperparameters" made visible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.screen import Screen
from textual.widgets import DataTable, Header, SelectionList, Static

from taxi_tui.engine.errors import SaveError, printable
from taxi_tui.engine.files.saves import list_qtables
from taxi_tui.engine.files.storage import QTable, load_qtable
from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS, DEFAULT_ALGORITHM
from taxi_tui.engine.rl.envs import EnvConfig, describe_env
from taxi_tui.engine.rl.evaluate import Summary
from taxi_tui.engine.tables import count_cell
from taxi_tui.widgets.curves_plot import RunsPlot
from taxi_tui.widgets.key_bar import KeyBar

MAX_RUNS = 4
#: Tables listed from the saves folder, the newest first (a class's folder can hold hundreds).
MAX_LISTED = 200
#: The results first after the run's name: at 80 columns they are what stays in view.
COLUMNS = ("run", "greedy return", "optimal", "episodes", "env steps", "planning updates", "alpha", "gamma",
           "epsilon", "Q0")
#: The two columns of a planner's work, shown only while a planner's run is in the table: without
#: them the table's last column stays in view at 120 columns.
WORK_COLUMNS = slice(4, 6)


def run_label(table: QTable) -> str:
    """A short name for the legend: preset or the hyperparameters that tell runs apart."""
    train = table.meta.train
    if train is None:
        return printable(table.name)[:24]
    # Runs of other algorithms than Q-learning say which (two runs with the same settings told apart).
    algorithm = "" if train.algorithm == DEFAULT_ALGORITHM else f" {ALGORITHM_LABELS.get(train.algorithm, '?')}"
    if train.preset:
        # From the file: escaped here, so the list, the legend and the table all show it as text.
        return f"{printable(train.preset)[:24]} seed {train.seed}{algorithm}"
    return f"a{train.alpha.describe()} g{train.gamma.describe()} e{train.epsilon.describe()}"[:28] + algorithm


def greedy_cell(summary: Summary) -> str:
    """The greedy policy's return: exact where the env is deterministic (the mean over every start
    state) or its table ``P`` is exact (policy evaluation), else the sampled mean with its episodes
    and a 95% interval. A sample of 100 episodes can read 8.05 beside an optimum of 7.93; the exact
    figure never beats the optimum."""
    if summary.sweep_return is not None:
        return f"{summary.sweep_return:.2f} exact"
    if summary.greedy_value is not None:
        return f"{summary.greedy_value:.2f} exact"
    half = 1.96 * summary.std_return / math.sqrt(max(summary.eval_episodes, 1))
    return f"{summary.mean_return:.2f} ± {half:.2f} (n={summary.eval_episodes})"


def optimal_cell(summary: Summary) -> str:
    """Start states where the greedy policy is optimal, else its share of the optimum's value."""
    if summary.optimal_starts is not None:
        return f"{summary.optimal_starts}/{summary.total_starts}"
    if summary.attained is None:
        return ""
    return f"{summary.attained:.0%} of it" if summary.attained >= 0 else "a loss"


def columns(planners: bool) -> tuple[str, ...]:
    """The table's columns: a planner's work among them only when ``planners``."""
    return COLUMNS if planners else COLUMNS[:WORK_COLUMNS.start] + COLUMNS[WORK_COLUMNS.stop:]


def run_cells(label: str, table: QTable, planners: bool = True) -> tuple[Text, ...]:
    meta = table.meta
    train, summary = meta.train, meta.summary
    cells = [label, "" if summary is None else greedy_cell(summary), "" if summary is None else optimal_cell(summary),
             count_cell(meta.episodes), count_cell(meta.env_steps), count_cell(meta.planning_updates)]
    if train is None:
        cells += ["", "", "", ""]
    else:
        cells += [train.alpha.describe(), train.gamma.describe(), train.epsilon.describe(), f"{train.q_init:g}"]
    if not planners:
        del cells[WORK_COLUMNS]
    return tuple(Text(printable(c)) for c in cells)


def _option(table: QTable, index: int, picked: bool) -> tuple[Text, int, bool]:
    """The table as an entry of the list to pick from."""
    return _prompt(table, picked), index, picked


def _prompt(table: QTable, picked: bool) -> Text:
    """The entry's text, marked when it is on the plot: the list's own box shows an X for every
    entry, picked or not, told apart by its colour alone (on a projector, every run looked picked)."""
    return Text(f"{'✓' if picked else ' '} {run_label(table)}: {table.name}")


class CurvesScreen(Screen):
    """Pick up to four tables of ``env`` in the saves folder; see their curves together."""

    DEFAULT_CSS = """
    CurvesScreen {
        background: $background;
        #curves-body { height: 1fr; }
        /* Narrow enough that the table beside it shows its last column at 120 columns. */
        #curves-pick { width: 34; height: 1fr; border: round $foreground 30%; }
        #curves-right { width: 1fr; height: 1fr; }
        #curves-runs { height: auto; max-height: 8; }
        #curves-note { height: auto; color: $text-muted; padding: 0 1; }
    }
    """

    BINDINGS = [
        Binding("g", "measure", "Greedy/training", tooltip="Plot the greedy return or the training return."),
        Binding("x", "share", "Episodes/share",
                tooltip="x axis: the episode, or each run's share of its own episodes (runs of different lengths)."),
        Binding("escape", "close", "Close", tooltip="Close the comparison of curves and go back."),
    ]

    @dataclass
    class TablesRead(Message):
        """The saves folder's other tables of the env, read in a thread."""

        tables: list[QTable]

    def __init__(self, env: EnvConfig, folder: Path, chosen: tuple[Path, ...] = ()) -> None:
        super().__init__()
        self.env = env
        self.folder = folder
        # The tables named on the command line (at most four) are read now, the folder's later.
        self.tables: list[QTable] = self._read(chosen)
        self.chosen = set(chosen)
        self.reading = True

    def _read(self, paths) -> list[QTable]:
        tables = []
        for path in paths:
            try:
                table = load_qtable(path)
            except SaveError:
                continue
            if table.env.same_env(self.env):
                tables.append(table)
        return tables

    def _read_folder(self) -> None:
        # A class's saves folder can hold hundreds of tables: read in a thread, the newest first, so
        # the screen answers meanwhile (reading them all on the UI thread held its first frame).
        paths = [p for p in list_qtables(self.folder) if p not in self.chosen][:MAX_LISTED]
        self.post_message(self.TablesRead(self._read(paths)))

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="curves-body"):
            yield SelectionList[int](*(_option(t, i, True) for i, t in enumerate(self.tables)), id="curves-pick")
            with Vertical(id="curves-right"):
                yield RunsPlot(id="curves-plot")
                yield DataTable(id="curves-runs", cursor_type="none", zebra_stripes=True)
                yield Static(id="curves-note", markup=False)
        yield KeyBar()

    def on_mount(self) -> None:
        self.title = "taxi-tui: runs compared by their curves"
        self.sub_title = describe_env(self.env)
        self._set_optimum()
        self._show()
        # The table's names are in the runs' colours on the plot, which follow the theme.
        self.app.theme_changed_signal.subscribe(self, lambda _theme: self._show())
        self.run_worker(self._read_folder, thread=True, exclusive=True, name="read the saved tables")

    def _set_optimum(self) -> None:
        summaries = [t.meta.summary for t in self.tables if t.meta.summary is not None]
        self.query_one(RunsPlot).optimum = summaries[0].optimum_return if summaries else None

    def on_curves_screen_tables_read(self, message: TablesRead) -> None:
        self.reading = False
        picker = self.query_one(SelectionList)
        first = len(self.tables)
        self.tables.extend(message.tables)
        picker.add_options(_option(t, first + i, False) for i, t in enumerate(message.tables))
        self._set_optimum()
        self._show()

    @on(SelectionList.SelectedChanged)
    def _chosen(self) -> None:
        picker = self.query_one(SelectionList)
        if len(picker.selected) > MAX_RUNS:
            picker.deselect(picker.selected[-1])
            self.notify(f"At most {MAX_RUNS} runs on one plot.", severity="warning")
            return
        self._show()

    def _show(self) -> None:
        picker = self.query_one(SelectionList)
        chosen = set(picker.selected)
        for index in range(picker.option_count):
            value = picker.get_option_at_index(index).value
            picker.replace_option_prompt_at_index(index, _prompt(self.tables[value], value in chosen))
        picked = [self.tables[i] for i in picker.selected]
        self.query_one(RunsPlot).runs = tuple((run_label(t), t.curves) for t in picked if t.curves is not None)
        grid = self.query_one(DataTable)
        planners = any(t.meta.planning_updates is not None for t in picked)
        grid.clear(columns=True)
        grid.add_columns(*columns(planners))
        plotted = [t for t in picked if t.curves is not None]
        colours = dict(zip(map(id, plotted), RunsPlot.colours_of(self.app.theme_variables, len(plotted))))
        for t in picked:
            cells = run_cells(run_label(t), t, planners)
            colour = colours.get(id(t))
            first = Text(f"■ {cells[0].plain}", style=colour) if colour else Text(f"  {cells[0].plain} (no curves)")
            grid.add_row(first, *cells[1:])
        note = self.query_one("#curves-note", Static)
        if not self.tables and self.reading:
            note.update("Reading the saved tables…")
        elif not self.tables:
            note.update(f"No saved tables for {describe_env(self.env)} yet: train some (ctrl+t, taxi-tui train).")
        elif len(picked) < 2:
            note.update("Choose two to four runs on the left (space or a click). g: greedy or training return.")
        else:
            note.update("g or a click on the plot: greedy return (exact) or training return (moving average); "
                        "x: episodes or each run's share of its own.")

    def action_share(self) -> None:
        plot = self.query_one(RunsPlot)
        plot.share = not plot.share

    def action_measure(self) -> None:
        self.query_one(RunsPlot).next_measure()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        # As a TaxiScreen's: escape only goes back, and is not shown on the only screen (q quits).
        return len(self.app.screen_stack) > 1 if action == "close" else True

    def action_close(self) -> None:
        if len(self.app.screen_stack) > 1:
            self.dismiss()
