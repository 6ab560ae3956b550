"""A one-line timeline of an episode: where playback is, penalties, and the first divergent step.

A view: the screen sets ``position``, ``length``, ``penalties`` and ``divergence``; a click, a drag
or a key on the focused timeline posts :class:`Timeline.Scrubbed` with the position asked for,
and the screen decides what to show.
"""

from __future__ import annotations

from rich.text import Text
from textual import events
from textual.binding import Binding
from textual.message import Message
from textual.reactive import reactive
from textual.widget import Widget

CURSOR = "●"
DIVERGENCE = "✖"
PENALTY = "╳"
PLAYED = "━"
AHEAD = "─"


def column_of(position: int, length: int, width: int) -> int:
    """The column (0..width-1) that shows ``position`` of a timeline of ``length`` steps."""
    if length <= 0 or width <= 1:
        return 0
    return round(position / length * (width - 1))


def position_at(x: int, length: int, width: int) -> int:
    """The position (0..length) a click at column ``x`` asks for."""
    if width <= 1:
        return 0
    return max(0, min(length, round(x / (width - 1) * length)))


class Timeline(Widget, can_focus=True):
    """Positions 0..``length`` (0: the start state, k: after k steps).

    ``penalties`` are the positions right after a penalised step, ``divergence`` the position after
    the first step that does not re-simulate (None: the file matches). Marks are glyphs as well as
    colours: ``●`` playback, ``✖`` divergence, ``╳`` penalty.
    """

    COMPONENT_CLASSES = {"timeline--played", "timeline--ahead", "timeline--cursor", "timeline--penalty",
                         "timeline--divergence"}

    DEFAULT_CSS = """
    Timeline {
        height: 1;
        width: 1fr;
        & > .timeline--played { color: $primary; }
        & > .timeline--ahead { color: $foreground 30%; }
        & > .timeline--cursor { color: $accent; text-style: bold; }
        & > .timeline--penalty { color: $text-warning; }
        & > .timeline--divergence { color: $text-error; text-style: bold; }
        &:focus > .timeline--cursor { color: $text; background: $accent; }
    }
    """

    BINDINGS = [
        Binding("left", "nudge(-1)", "Back", show=False, tooltip="One step back along the timeline."),
        Binding("right", "nudge(1)", "Forward", show=False, tooltip="One step forward along the timeline."),
        Binding("pageup,ctrl+left", "nudge(-10)", "10 back", show=False, tooltip="Ten steps back."),
        Binding("pagedown,ctrl+right", "nudge(10)", "10 forward", show=False, tooltip="Ten steps forward."),
    ]

    position: reactive[int] = reactive(0)
    length: reactive[int] = reactive(0)
    penalties: reactive[tuple[int, ...]] = reactive(tuple)
    divergence: reactive[int | None] = reactive(None)

    class Scrubbed(Message):
        """The user asked for ``position`` (by a click, a drag or a key)."""

        def __init__(self, timeline: Timeline, position: int) -> None:
            super().__init__()
            self.timeline = timeline
            self.position = position

        @property
        def control(self) -> Timeline:
            return self.timeline

    def __init__(self, length: int = 0, **kwargs) -> None:
        super().__init__(**kwargs)
        self.set_reactive(Timeline.length, length)
        self._dragging = False

    def render(self) -> Text:
        width = self.size.width
        if width <= 0:
            return Text()
        style = lambda name: self.get_component_rich_style(f"timeline--{name}")  # noqa: E731
        here = column_of(self.position, self.length, width)
        chars = [(PLAYED, style("played")) if x < here else (AHEAD, style("ahead")) for x in range(width)]
        for p in self.penalties:
            chars[column_of(p, self.length, width)] = (PENALTY, style("penalty"))
        if self.divergence is not None:
            chars[column_of(self.divergence, self.length, width)] = (DIVERGENCE, style("divergence"))
        chars[here] = (CURSOR, style("cursor"))
        return Text.assemble(*chars)

    def ask(self, position: int) -> None:
        """Post a request for ``position`` (clamped to the timeline)."""
        self.post_message(self.Scrubbed(self, max(0, min(self.length, position))))

    def action_nudge(self, steps: int) -> None:
        self.ask(self.position + steps)

    def on_mouse_down(self, event: events.MouseDown) -> None:
        self._dragging = True
        self.capture_mouse()
        self.ask(position_at(event.x, self.length, self.size.width))

    def on_mouse_move(self, event: events.MouseMove) -> None:
        if self._dragging:
            self.ask(position_at(event.x, self.length, self.size.width))

    def on_mouse_up(self, event: events.MouseUp) -> None:
        if self._dragging:
            self._dragging = False
            self.release_mouse()
