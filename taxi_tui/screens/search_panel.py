"""The Grid search tab: the lists to search, a progress bar and the ranked table.

:func:`build_space` (no widgets) turns the fields into a :class:`SearchSpace`; the ranked rows get
the cells ``taxi-tui search`` prints (:func:`taxi_tui.engine.report.search_row_cells`).
"""

from __future__ import annotations

import os

from textual import on
from textual.app import ComposeResult
from textual.containers import Grid, Horizontal, Vertical
from textual.message import Message
from textual.widgets import Button, DataTable, Input, Label, ProgressBar, Static

from taxi_tui.engine.envs import EnvConfig
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.qlearning import TrainConfig
from taxi_tui.engine.report import SEARCH_COLUMNS, search_row_cells
from taxi_tui.engine.search import SearchRow, SearchSpace

#: Field id -> (label, default), as ``taxi-tui search`` defaults them.
FIELDS = {
    "s-alpha": ("alpha", "0.1,0.5,1"),
    "s-gamma": ("gamma", "0.6,0.9,0.99"),
    "s-epsilon": ("epsilon", "0.1"),
    "s-epsilon-decay": ("epsilon schedules", "constant"),
    "s-q-init": ("initial Q", "0"),
    "s-episodes": ("episodes", "3000"),
    "s-seeds": ("seeds", "3"),
    "s-workers": ("workers", ""),
}


def _floats(label: str, text: str) -> tuple[float, ...]:
    try:
        values = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise TaxiTuiError(f"{label}: expected comma-separated numbers, got {text!r}") from None
    if not values:
        raise TaxiTuiError(f"{label}: expected at least one number")
    return values


def _count(label: str, text: str) -> int:
    try:
        value = int(text.strip())
    except ValueError:
        raise TaxiTuiError(f"{label}: expected a whole number, got {text!r}") from None
    if value < 1:
        raise TaxiTuiError(f"{label}: must be at least 1, got {value}")
    return value


def build_space(env: EnvConfig, values: dict[str, str]) -> tuple[SearchSpace, int | None]:
    """The grid and the number of worker processes (None: all cores) the fields describe.

    Raises:
        TaxiTuiError: for a field that does not parse, or a grid point the config refuses.
    """
    specs = tuple(x.strip() for x in values["s-epsilon-decay"].split(",") if x.strip()) or ("constant",)
    space = SearchSpace(
        env=env, episodes=_count("episodes", values["s-episodes"]),
        alphas=_floats("alpha", values["s-alpha"]), gammas=_floats("gamma", values["s-gamma"]),
        epsilons=_floats("epsilon", values["s-epsilon"]), epsilon_decays=specs,
        q_inits=_floats("initial Q", values["s-q-init"]), seeds=_count("seeds", values["s-seeds"]),
    )
    space.configs()  # every grid point is checked before any process starts
    workers = _count("workers", values["s-workers"]) if values["s-workers"].strip() else None
    return space, workers


class SearchPanel(Vertical):
    """The search's fields, progress and results; posts :class:`ConfigChosen` for a selected row."""

    class ConfigChosen(Message):
        """A ranked row was selected: train with its hyperparameters."""

        def __init__(self, config: TrainConfig) -> None:
            super().__init__()
            self.config = config

    def __init__(self, env: EnvConfig, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.env = env
        self.rows: list[SearchRow] = []

    def compose(self) -> ComposeResult:
        with Grid(id="search-grid"):
            for field, (label, default) in FIELDS.items():
                yield Label(label)
                yield Input(default, id=field, placeholder=f"all {os.cpu_count() or 1} cores"
                            if field == "s-workers" else "")
        with Horizontal(classes="buttons"):
            yield Button("Run search", id="search-run", variant="primary")
            yield Button("Cancel", id="search-cancel")
        yield ProgressBar(total=1, id="search-progress", show_eta=False)
        yield Static("Lists are comma-separated; each grid point trains with seeds 0..seeds-1.",
                     id="search-status")
        table = DataTable(id="search-table", cursor_type="row", zebra_stripes=True)
        table.add_columns(*(title for title, _, _ in SEARCH_COLUMNS))
        yield table

    def values(self) -> dict[str, str]:
        return {field: self.query_one(f"#{field}", Input).value for field in FIELDS}

    def set_values(self, **values: str) -> None:
        """Set fields by id without the ``s-`` prefix and with ``_`` for ``-`` (``q_init="0,3"``)."""
        for key, value in values.items():
            self.query_one(f"#s-{key.replace('_', '-')}", Input).value = value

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
