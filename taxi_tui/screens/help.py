"""The help screen (``?``): every key of the screen below (inherited ones included) and of the app,
what each does there, what the screen is about, and what the grid's marks mean."""

from __future__ import annotations

from dataclasses import replace

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

from taxi_tui.widgets.legend import GridLegend


def key_displays(app, binding: Binding) -> list[str]:
    """How each of ``binding``'s keys is written: its own ``key_display`` for the first, then the others."""
    keys = [key.strip() for key in binding.key.split(",")]
    shown = [binding.key_display or app.get_key_display(replace(binding, key=keys[0], key_display=None))]
    for key in keys[1:]:
        display = app.get_key_display(replace(binding, key=key, key_display=None))
        if display not in shown:
            shown.append(display)
    return shown


def key_table(app, bindings: list[tuple[Binding, str]]) -> Table:
    """A table of key, action and description for (binding, where) pairs."""
    table = Table(box=None, pad_edge=False, show_header=True, header_style="bold", expand=True)
    table.add_column("Key", no_wrap=True, style="bold")
    table.add_column("Action", no_wrap=True)
    table.add_column("What it does", ratio=1)
    for binding, where in bindings:
        table.add_row(" ".join(key_displays(app, binding)), binding.description,
                      binding.tooltip + (f" ({where})" if where else ""))
    return table


class HelpScreen(ModalScreen[None]):
    """Lists the bindings it is given, then the screen's own text and the grid's legend (where the
    screen below has a grid)."""

    BINDINGS = [
        Binding("escape,question_mark", "dismiss", "Close help", key_display="esc"),
    ]

    DEFAULT_CSS = """
    HelpScreen {
        align: center middle;
        #help {
            width: 90%;
            max-width: 110;
            height: 90%;
            border: thick $accent;
            background: $surface;
            padding: 1 2;
        }
        #help > Static { margin-bottom: 1; }
        #help-title { text-style: bold; color: $text-accent; }
    }
    """

    def __init__(self, bindings: list[tuple[Binding, str]], family: str | None = "taxi", text: str = "") -> None:
        """``family``: the env family whose grid the screen below shows (None: it shows no grid, and
        the help has no legend)."""
        super().__init__()
        self.bindings = bindings
        self.family = family
        self.text = text

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="help"):
            yield Static("taxi-tui: keys (esc or ? closes this help)", id="help-title")
            yield Static(key_table(self.app, self.bindings), id="help-keys")
            if self.text:
                yield Static(Text(self.text), id="help-about")
            if self.family is not None:
                yield Static(Text("What the grid shows", style="bold"))
                yield GridLegend(self.family)
            yield Static("Every action is also in the command palette (ctrl+p).", id="help-palette")
