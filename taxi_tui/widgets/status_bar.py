"""One line above the grid: who drives, playing or paused, speed, time limit, what is going on."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget


def speed_label(speed: float) -> str:
    return f"{speed:g} step/s" if speed == 1 else f"{speed:g} steps/s"


class StatusBar(Widget):
    """Feed it ``driver`` (a label), ``playing``, ``speed``, ``limit`` (0: none), ``seed`` and ``note``."""

    COMPONENT_CLASSES = {"status-bar--key", "status-bar--value", "status-bar--note"}

    DEFAULT_CSS = """
    StatusBar {
        height: 1;
        background: $panel;
        padding: 0 1;
        & > .status-bar--key { color: $text-muted; }
        & > .status-bar--value { color: $text; text-style: bold; }
        & > .status-bar--note { color: $text-warning; text-style: bold; }
    }
    """

    driver: reactive[str] = reactive("you")
    agent: reactive[bool] = reactive(False)
    playing: reactive[bool] = reactive(False)
    speed: reactive[float] = reactive(5.0)
    #: None: not known yet (the env is still being made), and not shown.
    limit: reactive[int | None] = reactive(200)
    #: Where the limit comes from when it is not the env's ("the app's own").
    limit_note: reactive[str] = reactive("")
    seed: reactive[int] = reactive(0)
    note: reactive[str] = reactive("")

    def render(self) -> Text:
        key = self.get_component_rich_style("status-bar--key")
        value = self.get_component_rich_style("status-bar--value")
        parts: list[tuple[str, object]] = [("Driver ", key), (self.driver, value)]
        if self.agent:
            parts += [("  ·  ", key), ("▶ playing" if self.playing else "❚❚ paused", value),
                      ("  ·  ", key), (speed_label(self.speed), value)]
        if self.limit is not None:
            limit = f"{self.limit} steps" if self.limit else "none"
            parts += [("  ·  Time limit ", key), (limit + (f" ({self.limit_note})" if self.limit_note else ""), value)]
        parts += [("  ·  Seed ", key), (str(self.seed), value)]
        if self.note:
            parts += [("  ·  ", key), (self.note, self.get_component_rich_style("status-bar--note"))]
        return Text.assemble(*parts)
