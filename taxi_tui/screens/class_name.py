"""A student's first word to the class: the name the class board and the tally show (plain text,
bounded, made unique by the class file: a second "Ana" is "Ana 2")."""

from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Static

from taxi_tui.engine.teaching.class_db import NAME_CHARS, Seat
from taxi_tui.widgets.class_watch import class_file
from taxi_tui.widgets.ordered_input import OrderedInput


class ClassNameScreen(ModalScreen[str]):
    """Asks for a display name; Enter keeps it (the one offered, when left as it is)."""

    DEFAULT_CSS = """
    ClassNameScreen {
        align: center middle;
        #class-name { width: 50; height: auto; padding: 1 2; background: $panel; border: round $primary; }
        #class-name Static { margin: 0 0 1 0; }
    }
    """

    BINDINGS = [("escape", "keep", "Keep this name")]

    def __init__(self, seat: Seat) -> None:
        super().__init__()
        self.seat = seat

    def compose(self) -> ComposeResult:
        with Vertical(id="class-name"):
            yield Static(Text("Your name for the class (the teacher sees it on the class board), then Enter:"))
            yield OrderedInput(value=f"Student {self.seat.session}", max_length=NAME_CHARS, id="class-name-input")

    def on_mount(self) -> None:
        # Not left to AUTO_FOCUS: a served tab whose page has not had the keyboard yet is an app
        # without focus, and Textual then focuses nothing; the name's keys would reach no field.
        self.query_one(Input).focus()

    def on_input_submitted(self, event: Input.Submitted) -> None:
        self.keep(event.value)

    def action_keep(self) -> None:
        self.keep(self.query_one(Input).value)

    def keep(self, wanted: str) -> None:
        """Take ``wanted`` (the field as enter found it, not as later keys left it) and close."""
        with class_file(self):
            name = self.seat.db.set_name(self.seat.session, wanted)
            self.notify(f"You are {name} in this class.", timeout=3)
            self.dismiss(name)
