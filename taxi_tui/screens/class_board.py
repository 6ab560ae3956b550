"""The class board, for the presenter: each student's name, page, whether they follow, quiz score
and best trained table, read from the class file once a second (the tutorial's grid search as a
class game: who finds the best hyperparameters?)."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.widgets import DataTable, Footer, Header, Static

from taxi_tui.engine.teaching.class_db import Seat
from taxi_tui.screens.base import TaxiScreen

COLUMNS = ("Name", "Page", "Following", "Quiz", "Best return", "Steps", "Greedy/optimum", "Episodes")
#: Seconds between two reads of the class (a board to glance at, not a live feed).
REFRESH_SECONDS = 1.0


def best_cells(best: dict | None) -> tuple[str, str, str, str]:
    """A best table's figures as the board shows them ("" where there is none)."""
    if not best:
        return ("", "", "", "")
    share = best.get("optimal_share")
    return (f"{best['return']:.2f}", f"{best['steps']:.1f}", "" if share is None else f"{100 * share:.0f}%",
            f"{best.get('episodes', '')}")


def board_rows(report: dict) -> list[tuple[str, ...]]:
    """The students connected now, best return first (then quiz score), as the board's rows."""
    students = [s for s in report["sessions"] if s["role"] == "student" and s["connected"]]
    students.sort(key=lambda s: (-(s["best"] or {}).get("return", float("-inf")), -s["score"], s["id"]))
    return [(s["name"] or f"#{s['id']}", str(s["page"]), "yes" if s["following"] else "no",
             f"{s['score']}/{len(s['answers'])}", *best_cells(s["best"])) for s in students]


class ClassBoardScreen(TaxiScreen):
    """The class, a row per student connected."""

    DEFAULT_CSS = """
    ClassBoardScreen {
        layout: vertical;
        background: $background;
        #class-board-note { height: auto; padding: 0 1; color: $text-muted; }
        DataTable { height: 1fr; }
    }
    """

    BINDINGS = [Binding("escape", "close", "Close", tooltip="Back to the lesson.")]

    def __init__(self, seat: Seat) -> None:
        super().__init__()
        self.db = seat.db

    def compose(self) -> ComposeResult:
        yield Header()
        yield Static(id="class-board-note", markup=False)
        yield DataTable(cursor_type="row", zebra_stripes=True)
        yield Footer(compact=True)

    def on_mount(self) -> None:
        self.title = "taxi-tui: the class"
        self.query_one(DataTable).add_columns(*COLUMNS)
        self.set_interval(REFRESH_SECONDS, self.refresh_board)
        self.refresh_board()

    def refresh_board(self) -> None:
        report = self.db.report(connected_only=True)
        rows = board_rows(report)
        table = self.query_one(DataTable)
        table.clear()
        for row in rows:
            table.add_row(*(Text(cell) for cell in row))
        asked = len(report["questions"])
        self.query_one("#class-board-note", Static).update(Text(
            f"{len(rows)} student{'s' * (len(rows) != 1)} connected · {asked} question{'s' * (asked != 1)} asked · "
            "best table: the best greedy return a student trained (steps, share of start states where it is optimal)"))

    def action_close(self) -> None:
        self.dismiss()
