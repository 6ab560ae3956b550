"""The Grid search tab: the lists to search, a progress bar and the ranked table.

The panel runs its own search in a thread worker (the search starts its own processes, on all
cores by default). The worker posts the run's news to the panel from its thread (``post_message`` is
thread-safe): :class:`SearchPanel.Progressed`, then :class:`SearchPanel.Finished`, which the panel
shows and lets bubble up to the screen. A ranked row selected posts :class:`SearchPanel.ConfigChosen`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

from textual import on, work
from textual.app import ComposeResult
from textual.containers import Grid, Horizontal, Vertical
from textual.message import Message
from textual.widgets import Button, DataTable, Input, Label, ProgressBar, Select, Static
from textual.worker import Worker, WorkerState, get_current_worker

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.errors import TaxiTuiError, printable
from taxi_tui.engine.fields import ALGORITHM_CHOICES, SEARCH_FIELDS, build_space
from taxi_tui.engine.rl.algorithms import DEFAULT_ALGORITHM
from taxi_tui.engine.rl.qlearning import TrainConfig
from taxi_tui.engine.rl.search import SearchRow, SearchSpace
from taxi_tui.engine.tables import SEARCH_COLUMNS, search_row_cells
from taxi_tui.widgets.ordered_input import OrderedInput
from taxi_tui.widgets.train_panel import SHORT_ROWS


class SearchPanel(Vertical):
    """The search's fields, progress and results."""

    class ConfigChosen(Message):
        """A ranked row was selected: train with its hyperparameters."""

        def __init__(self, config: TrainConfig) -> None:
            super().__init__()
            self.config = config

    @dataclass
    class Progressed(Message):
        """Run number ``run`` has finished ``done`` of its ``total`` training runs."""

        run: int
        done: int
        total: int

    @dataclass
    class Finished(Message):
        """Run number ``run`` ended: ``rows`` ranked best first (those finished when it was
        cancelled), or ``error`` saying why it failed."""

        run: int
        rows: list[SearchRow]
        cancelled: bool
        error: str | None = None

    def __init__(self, env: EnvConfig, *, workers: int | None = None, id: str | None = None) -> None:
        super().__init__(id=id)
        self.env = env
        self.workers_default = workers
        self.rows: list[SearchRow] = []
        self._worker: Worker | None = None
        self._run = 0
        # Until the run's Finished is shown: Textual marks a cancelled thread worker as ended at
        # once, while its search is still stopping its processes.
        self._searching = False

    def compose(self) -> ComposeResult:
        with Grid(id="search-grid"):
            for field, (label, default) in SEARCH_FIELDS.items():
                yield Label(label)
                if field == "s-workers" and self.workers_default is not None:
                    default = str(self.workers_default)
                yield OrderedInput(default, id=field, placeholder=f"all {os.cpu_count() or 1} cores"
                            if field == "s-workers" else "")
            yield Label("algorithm")
            yield Select(ALGORITHM_CHOICES, allow_blank=False, value=DEFAULT_ALGORITHM, id="s-algorithm")
        with Horizontal(classes="buttons"):
            yield Button("Run search", id="search-run", variant="primary", action="screen.search")
            yield Button("Cancel", id="search-cancel", action="screen.cancel", disabled=True)
        yield ProgressBar(total=1, id="search-progress", show_eta=False)
        yield Static("Lists are comma-separated; each grid point trains with seeds 0..seeds-1.",
                     id="search-status", markup=False)
        table = DataTable(id="search-table", cursor_type="row", zebra_stripes=True)
        table.add_columns(*(title for title, _, _ in SEARCH_COLUMNS))
        yield table

    def on_resize(self) -> None:
        # A short terminal: the form at three lines a field left the results below the fold.
        self.set_class(self.size.height < SHORT_ROWS, "-short")

    def focus_first(self) -> None:
        """Focus the first list (alpha)."""
        self.query_one("#s-alpha").focus()

    @property
    def running(self) -> bool:
        """A search runs (or is stopping) and has not yet reported its end."""
        return self._searching

    def values(self) -> dict[str, str]:
        """The fields as typed, and the algorithm chosen (``s-algorithm``)."""
        return {**{field: self.query_one(f"#{field}", Input).value for field in SEARCH_FIELDS},
                "s-algorithm": str(self.query_one("#s-algorithm", Select).value)}

    def set_values(self, **values: str) -> None:
        """Set fields by id without the ``s-`` prefix and with ``_`` for ``-`` (``q_init="0,3"``)."""
        for key, value in values.items():
            self.query_one(f"#s-{key.replace('_', '-')}", Input).value = value

    def _status(self, text: str) -> None:
        self.query_one("#search-status", Static).update(text)

    def start(self) -> bool:
        """Read the fields and run the grid in a thread; False (and the reason shown) if they do not parse."""
        if self.running:
            return False
        try:
            space, workers = build_space(self.env, self.values())
        except TaxiTuiError as exc:
            self._status(str(exc))
            self.notify(str(exc), title="Cannot search", severity="error")
            return False
        total = len(space.configs()) * space.seeds
        self.query_one("#search-progress", ProgressBar).update(total=total, progress=0)
        cores = workers or os.cpu_count() or 1
        self._status(f"Searching: 0/{total} runs on {min(cores, total)} processes…")
        self._run += 1
        self._searching = True
        self._worker = self._search(space, workers, self._run)
        self._sync()
        return True

    def cancel(self) -> None:
        if self._worker is not None:
            self._worker.cancel()

    def _sync(self) -> None:
        self.query_one("#search-run", Button).disabled = self.running
        self.query_one("#search-cancel", Button).disabled = not self.running

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        # Not a project error (those are caught in the worker): still one Finished, with the reason.
        if event.state == WorkerState.ERROR and event.worker is self._worker:
            error = event.worker.error
            reason = f"{type(error).__name__}: {printable(error)[:200]}"
            self.post_message(self.Finished(self._run, [], False, reason))

    def _post(self, message: Progressed | Finished) -> None:
        if message.run == self._run:  # an older run's news is no news
            self.post_message(message)

    @work(thread=True, exclusive=True, group="search", exit_on_error=False)
    def _search(self, space: SearchSpace, workers: int | None, run: int) -> None:
        from taxi_tui.engine.rl.search import run_search

        worker = get_current_worker()
        try:
            rows = run_search(space, workers, should_stop=lambda: worker.is_cancelled,
                              on_progress=lambda done, total: self._post(self.Progressed(run, done, total)))
        except TaxiTuiError as exc:
            self._post(self.Finished(run, [], False, str(exc)))
            return
        self._post(self.Finished(run, rows, worker.is_cancelled))

    @on(Progressed)
    def _progressed(self, event: Progressed) -> None:
        event.stop()  # the panel's own news: the bar and the status line show it
        if event.run != self._run:
            return
        self.query_one("#search-progress", ProgressBar).update(progress=event.done)
        self._status(f"Searching: {event.done}/{event.total} runs…")

    @on(Finished)
    def _finished(self, event: Finished) -> None:
        if event.run != self._run or not self._searching:
            event.stop()  # a run already reported (or replaced) tells the screen nothing
            return
        self._searching = False
        if event.error is not None:
            self._status(f"Search failed: {event.error}")
            self.notify(event.error, title="Search failed", severity="error")
        else:
            self.show_rows(event.rows)
            self._status(f"{'Cancelled: ' if event.cancelled else ''}{len(event.rows)} configurations ranked by "
                         "reward per step. Select a row (enter) to copy it into the Train tab.")
        self._sync()

    def show_rows(self, rows: list[SearchRow]) -> None:
        self.rows = rows
        table = self.query_one(DataTable)
        table.clear()
        for rank, row in enumerate(rows, 1):
            table.add_row(*search_row_cells(rank, row), key=str(rank - 1))

    @on(DataTable.RowSelected, "#search-table")
    def _row_selected(self, event: DataTable.RowSelected) -> None:
        event.stop()
        index = int(event.row_key.value)
        if 0 <= index < len(self.rows):
            self.post_message(self.ConfigChosen(self.rows[index].config))
