"""The open dialog: the replays and Q-tables in the saves folder, with their summaries.

:func:`iter_saved_files` reads the folder without Textual; :class:`OpenDialog` lists it in a
thread, row batches appearing as they are read, and returns the chosen path (the app opens it). Broken files are listed too, with the reason they cannot be opened.
Every cell is plain text: names and fields come from files, never markup.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from rich.text import Text
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.message import Message
from textual.screen import ModalScreen
from textual.widgets import DataTable, Static
from textual.worker import get_current_worker

from taxi_tui.engine.errors import printable
from taxi_tui.engine.files.replay import REPLAY_SUFFIX, replay_reader
from taxi_tui.engine.files.saves import QTABLE_READER, header_env, modified
from taxi_tui.engine.files.saves_index import Listed, list_headers
from taxi_tui.engine.files import QTABLE_SUFFIX
from taxi_tui.engine.rl.envs import describe_env

#: Rows the listing posts at once (or what it has after a tenth of a second).
LISTED_BATCH = 250
#: Rows read between two pauses of the listing's thread.
YIELD_EVERY = 25
#: Rows the table is given at a time, and how near its last row the cursor comes before the next page.
SHOWN_PAGE = 200
SHOWN_AHEAD = 20
COLUMNS = ("Kind", "Env", "Driver / training", "Steps", "Penalties", "Reward", "Saved", "File")


def shows_up_to(table: DataTable, column: int) -> bool:
    """Whether ``table`` shows its columns up to ``column`` (0-based) whole, as it is scrolled."""
    end = sum(c.get_render_width(table) for c in list(table.columns.values())[:column + 1])
    return end <= table.scroll_x + table.scrollable_content_region.width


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


def _qtable_row(listed: Listed) -> SavedFile:
    h = listed.header
    summary = h["summary"]
    how = f"trained: {h['preset'] or 'custom'}" + (" (cancelled)" if h["cancelled"] else "")
    if summary is not None and summary["optimal_starts"] is not None:
        how += f", optimal {summary['optimal_starts']}/{summary['total_starts']}"
    return SavedFile(
        listed.path, "Q-table", how, describe_env(header_env(h)),
        "" if h["episodes"] is None else f"{h['episodes']:,} ep.",
        "" if summary is None else f"{summary['mean_penalties']:.2f}/ep.",
        "" if summary is None else f"{summary['mean_return']:.2f}/ep.",
        file_time(listed.path, h["created"]),
    )


def _replay_row(listed: Listed) -> SavedFile:
    h = listed.header
    return SavedFile(
        listed.path, "replay", "+".join(h["drivers"]), describe_env(header_env(h)),
        str(h["timesteps"]) + (" ✔" if h["delivered"] else ""), str(h["penalties"]), f"{h['total_reward']:g}",
        file_time(listed.path, h["created"]),
    )


def iter_saved_files(folder: Path | str, should_stop: Callable[[], bool] | None = None) -> Iterator[SavedFile]:
    """Replays (newest first), then Q-tables (newest first), in ``folder``: each file read once
    and its header kept in the folder's index (see :mod:`taxi_tui.engine.files.saves_index`)."""
    readers = {REPLAY_SUFFIX: replay_reader(folder), QTABLE_SUFFIX: QTABLE_READER}
    for listed in list_headers(folder, readers, should_stop):
        kind = "replay" if listed.path.name.endswith(REPLAY_SUFFIX) else "Q-table"
        if "error" in listed.header:
            yield SavedFile(listed.path, kind, error=listed.header["error"], date=file_time(listed.path))
        else:
            yield _replay_row(listed) if kind == "replay" else _qtable_row(listed)


def saved_files(folder: Path | str) -> list[SavedFile]:
    """Every row of :func:`iter_saved_files`."""
    return list(iter_saved_files(folder))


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

    class FilesListed(Message):
        """Some more rows of the folder, read in the listing's thread (``done``: the last of them)."""

        def __init__(self, files: list[SavedFile], done: bool) -> None:
            super().__init__()
            self.files = files
            self.done = done

    def __init__(self, folder: Path | str) -> None:
        super().__init__()
        self.folder = Path(folder)
        #: The rows so far, in the table's order (a row's key is its index here).
        self.files: list[SavedFile] = []
        #: Whether the whole folder has been listed.
        self.listed = False

    def compose(self) -> ComposeResult:
        with Vertical(id="dialog"):
            yield Static(Text(f"Open from {printable(self.folder)}"), id="dialog-title")
            yield DataTable(cursor_type="row", zebra_stripes=True, id="files")
            yield Static(id="detail", markup=False)
            yield Static(id="dialog-hint", markup=False)

    def on_mount(self) -> None:
        table = self.query_one(DataTable)
        table.add_columns(*COLUMNS)
        self.query_one("#dialog-hint", Static).update("Reading the saves folder ...  esc: cancel")
        table.focus()
        self._list_files()

    @work(thread=True, exclusive=True)
    def _list_files(self) -> None:
        # Off the UI thread: a folder of 10,000 files read for the first time takes seconds. Rows
        # are posted (never awaited) in batches, so the dialog answers keys between them.
        worker = get_current_worker()
        batch: list[SavedFile] = []
        sent = time.monotonic()
        for item in iter_saved_files(self.folder, should_stop=lambda: worker.is_cancelled):
            batch.append(item)
            if len(batch) % YIELD_EVERY == 0:
                # This thread and the UI share the GIL: a pause now and then lets keys through at
                # once instead of after the whole listing (3 s per key under load, without).
                time.sleep(0.002)
            if len(batch) >= LISTED_BATCH or time.monotonic() - sent > 0.1:
                self.post_message(self.FilesListed(batch, done=False))
                batch, sent = [], time.monotonic()
        if not worker.is_cancelled:
            self.post_message(self.FilesListed(batch, done=True))

    @on(FilesListed)
    def files_listed(self, event: FilesListed) -> None:
        self.files.extend(event.files)
        self.listed = event.done
        # A page beyond the cursor: a cursor already at the last row shown gets the new ones too.
        self._show_rows(max(SHOWN_PAGE, self.query_one(DataTable).cursor_row + SHOWN_PAGE))

    def _show_rows(self, wanted: int) -> None:
        """Give the table rows up to ``wanted`` (never more than a page at once), and say how many."""
        table = self.query_one(DataTable)
        # A table measures every row it is given: 10,000 at once were seconds of a frozen dialog,
        # so rows go in a page at a time, as the cursor nears the last one shown.
        for index in range(table.row_count, min(len(self.files), wanted, table.row_count + SHOWN_PAGE)):
            table.add_row(*self.files[index].cells(), key=str(index))
        hint = self.query_one("#dialog-hint", Static)
        shown = "" if table.row_count == len(self.files) else f"{table.row_count:,} shown, more as you scroll  ·  "
        if not self.listed:
            hint.update(f"Reading the saves folder: {len(self.files):,} files so far ...  {shown}esc: cancel")
        elif self.files:
            hint.update(f"{len(self.files):,} files  ·  {shown}enter or click: open  ·  esc: cancel  ·  ✔ delivered  ·  "
                        "Q-tables: greedy evaluation per episode, optimal start states")
        else:
            hint.update(
                f"No replays or Q-tables in {printable(self.folder)} yet: ctrl+s saves the current episode, "
                "taxi-tui record and taxi-tui train make more.  esc: close"
            )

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
        table = self.query_one(DataTable)
        if event.cursor_row >= table.row_count - SHOWN_AHEAD:
            self._show_rows(table.row_count + SHOWN_PAGE)
        if item is not None:
            said = printable(item.path) + (f": {printable(item.error)}" if item.error else "")
            if item.error is None and not shows_up_to(table, COLUMNS.index("Saved")):
                # Narrow (80 columns): the reward and the date are off to the right of the table.
                said = f"reward {printable(item.reward)} · saved {printable(item.date)} · {said}"
            detail.update(said)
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
