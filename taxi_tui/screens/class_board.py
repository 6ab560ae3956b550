"""The class board, for the presenter: each student's name, page, whether they follow, quiz score
and best trained table, read from the class file once a second (the tutorial's grid search as a
class game: who finds the best hyperparameters?)."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.widgets import DataTable, Header, Static

from taxi_tui.engine.teaching.class_db import Seat
from taxi_tui.screens.base import TaxiScreen
from taxi_tui.widgets.class_watch import class_file
from taxi_tui.widgets.key_bar import KeyBar

COLUMNS = ("Name", "Page", "Following", "Quiz", "Best return", "Steps", "Greedy/optimum", "Episodes")
#: Seconds between two reads of the class (a board to glance at, not a live feed).
REFRESH_SECONDS = 1.0


def own_rewards(best: dict | None) -> bool:
    """Whether a best table was trained on rewards of the student's own (its return is on another scale)."""
    return bool(best and best.get("rewards"))


def best_cells(best: dict | None) -> tuple[str, str, str, str]:
    """A best table's figures as the board shows them ("" where there is none)."""
    if not best:
        return ("", "", "", "")
    share = best.get("optimal_share")
    mark = " (own rewards)" if own_rewards(best) else ""
    return (f"{best['return']:.2f}{mark}", f"{best['steps']:.1f}", "" if share is None else f"{100 * share:.0f}%",
            f"{best.get('episodes', '')}")


def board_rows(report: dict) -> list[tuple[str, ...]]:
    """The students connected now, best return first (then quiz score), as the board's rows; a table
    trained on rewards of one's own comes after those on the env's (a delivery worth 1,000 is no
    better a table)."""
    students = [s for s in report["sessions"] if s["role"] == "student" and s["connected"]]
    students.sort(key=lambda s: (own_rewards(s["best"]), -(s["best"] or {}).get("return", float("-inf")),
                                 -s["score"], s["id"]))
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
        #: The rows shown (the table is made again only when they change).
        self._rows: list[tuple[str, ...]] | None = None

    def compose(self) -> ComposeResult:
        yield Header()
        yield Static(id="class-board-note", markup=False)
        yield DataTable(cursor_type="row", zebra_stripes=True)
        yield KeyBar()

    def on_mount(self) -> None:
        self.title = "taxi-tui: the class"
        self.query_one(DataTable).add_columns(*COLUMNS)
        self.set_interval(REFRESH_SECONDS, self.refresh_board)
        self.refresh_board()

    def refresh_board(self) -> None:
        with class_file(self):
            self._refresh_board()

    def _refresh_board(self) -> None:
        report = self.db.report(connected_only=True)
        rows = board_rows(report)
        if rows != self._rows:
            self._rows = rows
            self._show_rows(rows)
        asked = len(report["questions"])
        self.query_one("#class-board-note", Static).update(Text(
            f"{len(rows)} student{'s' * (len(rows) != 1)} connected · {asked} question{'s' * (asked != 1)} asked · "
            "best table: the best greedy return a student trained (steps, share of start states where it is optimal)"))

    def _show_rows(self, rows: list[tuple[str, ...]]) -> None:
        """Show ``rows`` with the cursor and the scroll where they were: a class longer than the
        projector's screen is read a screenful at a time, and a board made again from the top each
        second would never let the rows below the first screenful be read."""
        table = self.query_one(DataTable)
        cursor, scrolled = table.cursor_row, table.scroll_y
        table.clear()
        for row in rows:
            table.add_row(*(Text(cell) for cell in row))
        if rows:
            table.move_cursor(row=min(cursor, len(rows) - 1), scroll=False)
        # Once the table has measured its new rows (it scrolls no further than they reach).
        table.call_after_refresh(table.scroll_to, y=scrolled, animate=False)

    def action_close(self) -> None:
        self.dismiss()
