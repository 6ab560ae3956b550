"""The open dialog: the replays and Q-tables in the saves folder, with their summaries.

:func:`saved_files` reads the folder without Textual; :class:`OpenDialog` shows it and returns the
chosen path (the app opens it). Broken files are listed too, with the reason they cannot be opened.
Every cell is plain text: names and fields come from files, never markup.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import DataTable, Static

from taxi_tui.engine.rl.envs import describe_env
from taxi_tui.engine.errors import TaxiTuiError, printable
from taxi_tui.engine.files.replay import list_replays
from taxi_tui.engine.files.saves import list_qtables, modified
from taxi_tui.engine.files.storage import QTable, load_qtable

COLUMNS = ("Kind", "Env", "Driver / training", "Steps", "Penalties", "Reward", "Saved", "File")


@dataclass(frozen=True)
class SavedFile:
    """One row of the dialog: a replay or a Q-table, summarised (``error`` when it cannot be read)."""

    path: Path
    kind: str
    driver: str = ""
    env: str = ""
    steps: str = ""
    penalties: str = ""
    reward: str = ""
    date: str = ""
    error: str | None = None

    def cells(self) -> tuple[Text, ...]:
        name = printable(self.path.name)
        if self.error:
            cells = (self.kind, "", "cannot be opened", "", "", "", self.date, f"{name}: {printable(self.error)}")
        else:
            cells = (self.kind, self.env, self.driver, self.steps, self.penalties, self.reward, self.date, name)
        return tuple(Text(printable(c)) for c in cells)


def file_time(path: Path, recorded: str | None = None) -> str:
    """When the file was made, to the second (two runs a minute apart look different): the time it
    records, else when it was last written."""
    if recorded:
        try:
            return datetime.fromisoformat(recorded.replace("+0000", "+00:00")).strftime("%Y-%m-%d %H:%M:%S")
        except ValueError:
            pass
    stamp = modified(path)
    return datetime.fromtimestamp(stamp).strftime("%Y-%m-%d %H:%M:%S") if stamp else ""


def _qtable_row(path: Path, table: QTable) -> SavedFile:
    meta, summary = table.meta, table.meta.summary
    how = f"trained: {meta.preset or 'custom'}" + (" (cancelled)" if meta.cancelled else "")
    if summary is not None and summary.optimal_starts is not None:
        how += f", optimal {summary.optimal_starts}/{summary.total_starts}"
    return SavedFile(
        path, "Q-table", how, describe_env(meta.env),
        "" if meta.episodes is None else f"{meta.episodes:,} ep.",
        "" if summary is None else f"{summary.mean_penalties:.2f}/ep.",
        "" if summary is None else f"{summary.mean_return:.2f}/ep.",
        file_time(path, meta.created),
    )


def saved_files(folder: Path | str) -> list[SavedFile]:
    """Replays (newest first), then Q-tables (newest first), in ``folder``."""
    rows = []
    for item in list_replays(folder):
        r = item.replay
        if r is None:
            rows.append(SavedFile(item.path, "replay", error=item.error, date=file_time(item.path)))
            continue
        s = r.summary
        rows.append(SavedFile(
            item.path, "replay", "+".join(d.kind for d in r.drivers), describe_env(r.env),
            str(s.timesteps) + (" ✔" if s.delivered else ""), str(s.penalties), f"{s.total_reward:g}",
            file_time(item.path, r.created),
        ))
    for path in list_qtables(folder):
        try:
            rows.append(_qtable_row(path, load_qtable(path)))
        except TaxiTuiError as exc:
            rows.append(SavedFile(path, "Q-table", error=str(exc).removeprefix(f"{printable(path)}: "),
                                  date=file_time(path)))
    return rows


class OpenDialog(ModalScreen[Path | None]):
    """Lists :func:`saved_files` of ``folder``; ``enter`` (or a click) returns the chosen path."""

    DEFAULT_CSS = """
    OpenDialog {
        align: center middle;
        #dialog {
            width: 98%;
            max-width: 180;
            height: 85%;
            border: thick $primary;
            background: $surface;
            padding: 0 1;
        }
        #dialog-title { height: 1; text-style: bold; color: $text-accent; }
        #files { height: 1fr; }
        #detail { height: auto; color: $text; }
        #detail.-error { color: $text-error; }
        #dialog-hint { height: auto; color: $text-muted; }
    }
    """

    BINDINGS = [
        Binding("escape", "dismiss_none", "Cancel", tooltip="Close the dialog without opening anything."),
        Binding("enter", "open", "Open", tooltip="Open the highlighted replay or Q-table.", show=True),
    ]

    def __init__(self, folder: Path | str) -> None:
        super().__init__()
        self.folder = Path(folder)
        self.files = saved_files(self.folder)

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Static(Text(f"Open from {printable(self.folder)}"), id="dialog-title")
            yield DataTable(cursor_type="row", zebra_stripes=True, id="files")
            yield Static(id="detail", markup=False)
            yield Static(id="dialog-hint", markup=False)

    def on_mount(self) -> None:
        table = self.query_one(DataTable)
        table.add_columns(*COLUMNS)
        for index, item in enumerate(self.files):
            table.add_row(*item.cells(), key=str(index))
        hint = self.query_one("#dialog-hint", Static)
        if self.files:
            hint.update("enter or click: open  ·  esc: cancel  ·  ✔ delivered  ·  Q-tables: greedy evaluation per "
                        "episode, optimal start states")
        else:
            hint.update(
                f"No replays or Q-tables in {printable(self.folder)} yet: ctrl+s saves the current episode, "
                "taxi-tui record and taxi-tui train make more.  esc: close"
            )
        table.focus()

    def _item(self, key: str | None) -> SavedFile | None:
        try:
            return self.files[int(key or "")]
        except (ValueError, IndexError):
            return None

    @on(DataTable.RowHighlighted)
    def row_highlighted(self, event: DataTable.RowHighlighted) -> None:
        # The table cuts long names and errors; the line below shows the highlighted one in full.
        item = self._item(event.row_key.value)
        detail = self.query_one("#detail", Static)
        if item is not None:
            detail.update(printable(item.path) + (f": {printable(item.error)}" if item.error else ""))
            detail.set_class(item.error is not None, "-error")

    @on(DataTable.RowSelected)
    def row_selected(self, event: DataTable.RowSelected) -> None:
        event.stop()
        item = self._item(event.row_key.value)
        if item is not None:
            self.dismiss(item.path)

    def action_open(self) -> None:
        table = self.query_one(DataTable)
        if table.row_count:
            item = self._item(table.coordinate_to_cell_key(table.cursor_coordinate).row_key.value)
            if item is not None:
                self.dismiss(item.path)

    def action_dismiss_none(self) -> None:
        self.dismiss(None)
