"""A bordered panel that renders a few rows of text: the base of the stats, state and table panels."""

from __future__ import annotations

from textual.content import Content
from textual.reactive import reactive
from textual.style import Style
from textual.widget import Widget


class Panel(Widget):
    """A view with a border title, drawn from its reactives by :meth:`rows`.

    Subclasses style their text with component classes (``panel--label``, ``panel--value`` ...),
    so themes restyle them like the grid. Rows are Textual ``Content`` (cheaper to draw than Rich
    text, which matters at 60 steps per second).
    """

    COMPONENT_CLASSES = {"panel--label", "panel--value", "panel--strong", "panel--muted", "panel--bad"}

    DEFAULT_CSS = """
    Panel {
        height: auto;
        border: round $foreground 30%;
        border-title-color: $text-accent;
        border-title-style: bold;
        padding: 0 1;
        /* Rows are drawn with partial styles: "auto" colours ($text) would have no background to
           contrast with, so the foreground variables are used. */
        & > .panel--label { color: $foreground 65%; }
        & > .panel--value { color: $foreground; text-style: bold; }
        & > .panel--strong { color: $text-success; text-style: bold; }
        & > .panel--muted { color: $foreground 40%; }
        & > .panel--bad { color: $text-error; text-style: bold; }
    }
    """

    TITLE = ""

    #: Said instead of the rows while there is nothing true to show yet ("" for the rows).
    note: reactive[str] = reactive("")

    def on_mount(self) -> None:
        if self.TITLE and not self.border_title:
            self.border_title = self.TITLE

    def style(self, name: str) -> Style:
        """A component style of this panel (``"label"``, ``"value"``, ``"strong"``, ...)."""
        return self.component_style(f"panel--{name}")

    def component_style(self, component: str) -> Style:
        return self.get_visual_style(component, partial=True)

    _shown_rows = -1

    def render(self) -> Content:
        rows = [self.line(self.note, "muted")] if self.note else self.rows()
        if len(rows) != self._shown_rows:
            # The height is "auto": lay out again only when the number of rows changes, not on
            # every step (rows are kept within the panel's width, so they do not wrap).
            self._shown_rows = len(rows)
            self.call_later(self.refresh, layout=True)
        return Content("\n").join(rows)

    def rows(self) -> list[Content]:
        """The panel's lines; subclasses fill them in."""
        return []

    def pair(self, label: str, value: str, width: int = 16, value_style: str = "value") -> Content:
        """One ``label   value`` row."""
        return Content.assemble((label.ljust(width), self.style("label")), (value, self.style(value_style)))

    def line(self, text: str, style: str) -> Content:
        """One row of text in a component style."""
        return Content.styled(text, self.style(style))


def counted(n: int, names: tuple[str, str]) -> str:
    """``1 penalty``, ``2 penalties``."""
    return f"{n:,} {names[0] if n == 1 else names[1]}"


def signed(value: float) -> str:
    """A reward as the tutorial prints it: whole numbers without a decimal point, a sign when positive."""
    text = f"{value:+,.0f}" if float(value).is_integer() else f"{value:+,.2f}"
    return text if value > 0 else text.lstrip("+")
