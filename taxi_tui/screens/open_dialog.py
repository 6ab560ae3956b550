"""The open dialog: the replays and Q-tables in the saves folder, with their summaries.

:func:`saved_files` reads the folder without Textual; :class:`OpenDialog` shows it and returns the
chosen path; :func:`open_chosen` opens that path in the running app, turning a bad file into a
notification (the app keeps running).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from textual import on
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import DataTable, Static

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.replay import list_replays, load_replay, resimulate
from taxi_tui.engine.storage import list_qtables, load_qtable

COLUMNS = ("Kind", "Driver", "Env", "Steps", "Penalties", "Reward", "Date", "File")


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

    def cells(self) -> tuple[str, ...]:
        if self.error:
            return (self.kind, "", "", "", "", "", "", f"{self.path.name}: {self.error}")
        return (self.kind, self.driver, self.env, self.steps, self.penalties, self.reward, self.date, self.path.name)


def _env_label(env: dict[str, Any] | Any) -> str:
    if not isinstance(env, dict):
        return "?"
    kwargs = env.get("kwargs") or {}
    return " ".join([str(env.get("id", "?")), *(f"{k}={v}" for k, v in kwargs.items())])


def _date(text: Any) -> str:
    return str(text).replace("T", " ")[:16] if text else ""


def saved_files(folder: Path | str) -> list[SavedFile]:
    """Replays (newest first), then Q-tables (newest first), in ``folder``."""
    rows = []
    for item in list_replays(folder):
        r = item.replay
        if r is None:
            rows.append(SavedFile(item.path, "replay", error=item.error))
            continue
        s = r.summary
        rows.append(SavedFile(
            item.path, "replay", r.driver.kind, _env_label({"id": r.env.id, "kwargs": r.env.kwargs}),
            str(s.timesteps) + (" ✔" if s.delivered else ""), str(s.penalties), f"{s.total_reward:g}",
            _date(r.created),
        ))
    for path in list_qtables(folder):
        try:
            meta = load_qtable(path).meta
        except TaxiTuiError as exc:
            rows.append(SavedFile(path, "Q-table", error=str(exc).removeprefix(f"{path}: ")))
            continue
        greedy = ((meta.get("evaluation") or {}).get("greedy")) or {}
        preset = (meta.get("train") or {}).get("preset") or "custom"
        penalties, reward = greedy.get("mean_penalties"), greedy.get("mean_return")
        rows.append(SavedFile(
            path, "Q-table", f"trained: {preset}", _env_label(meta.get("env")),
            f"{meta.get('episodes', '?'):,} ep." if isinstance(meta.get("episodes"), int) else "",
            "" if penalties is None else f"{penalties:.2f}/ep.",
            "" if reward is None else f"{reward:.2f}/ep.",
            _date(meta.get("created")),
        ))
    return rows


class OpenDialog(ModalScreen[Path | None]):
    """Lists :func:`saved_files` of ``folder``; ``enter`` (or a click) returns the chosen path."""

    DEFAULT_CSS = """
    OpenDialog {
        align: center middle;
        #dialog {
            width: 96%;
            max-width: 160;
            height: 80%;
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
            yield Static(f"Open from {self.folder}", id="dialog-title")
            yield DataTable(cursor_type="row", zebra_stripes=True, id="files")
            yield Static(id="detail")
            yield Static(id="dialog-hint")

    def on_mount(self) -> None:
        table = self.query_one(DataTable)
        table.add_columns(*COLUMNS)
        for item in self.files:
            table.add_row(*item.cells(), key=str(item.path))
        hint = self.query_one("#dialog-hint", Static)
        if self.files:
            hint.update("enter or click: open  ·  esc: cancel  ·  ✔ delivered  ·  Q-tables: greedy evaluation per episode")
        else:
            hint.update(
                f"No replays or Q-tables in {self.folder} yet: ctrl+s saves the current episode, "
                "taxi-tui record and taxi-tui train make more.  esc: close"
            )
        table.focus()

    @on(DataTable.RowHighlighted)
    def row_highlighted(self, event: DataTable.RowHighlighted) -> None:
        # The table cuts long names and errors; the line below shows the highlighted one in full.
        item = next((f for f in self.files if str(f.path) == event.row_key.value), None)
        detail = self.query_one("#detail", Static)
        if item is not None:
            detail.update(f"{item.path}" + (f": {item.error}" if item.error else ""))
            detail.set_class(item.error is not None, "-error")

    @on(DataTable.RowSelected)
    def row_selected(self, event: DataTable.RowSelected) -> None:
        event.stop()
        self.dismiss(Path(str(event.row_key.value)))

    def action_open(self) -> None:
        table = self.query_one(DataTable)
        if table.row_count:
            self.dismiss(Path(str(table.coordinate_to_cell_key(table.cursor_coordinate).row_key.value)))

    def action_dismiss_none(self) -> None:
        self.dismiss(None)


def open_chosen(app: App, path: Path | None, saves: Path | str | None = None) -> None:
    """Open ``path`` in ``app``: a replay in the viewer, a Q-table for the screen's agents.

    A file that cannot be used becomes an error notification; the app keeps running. A Q-table is
    handed to the current screen's ``use_qtable`` when it has one.
    """
    if path is None:
        return
    from taxi_tui.screens.replay_viewer import ReplayViewer

    try:
        if path.suffix == ".npz":
            qtable = load_qtable(path)
            use = getattr(app.screen, "use_qtable", None)
            if use is None:
                app.notify(f"{path.name} is a Q-table: open it from the drive screen to drive with it.")
                return
            use(qtable)
            return
        replay = load_replay(path, saves=saves)
        check = resimulate(replay)
    except TaxiTuiError as exc:
        app.notify(str(exc), title="Cannot open", severity="error", timeout=8)
        return
    app.push_screen(ReplayViewer(replay, check, saves=saves))


def show_open_dialog(app: App, saves: Path | str) -> None:
    """Push the open dialog over the current screen and open what it returns."""
    app.push_screen(OpenDialog(saves), lambda path: open_chosen(app, path, saves))
