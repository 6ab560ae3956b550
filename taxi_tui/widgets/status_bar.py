"""One line above the grid: who drives, playing or paused, speed, time limit, what is going on."""

from __future__ import annotations

from rich.text import Text
from textual.reactive import reactive
from textual.widget import Widget

from taxi_tui.widgets.wording import fitting


def speed_label(speed: float) -> str:
    return f"{speed:g} step/s" if speed == 1 else f"{speed:g} steps/s"


def short_names(driver: str) -> list[str]:
    """``driver``'s name, then shorter ones that say nearly as much (the longest first):
    "epsilon-greedy agent, learning", "ε-greedy agent, learning", "ε-greedy, learning", "ε-greedy"."""
    names = [driver]
    greek = driver.replace("epsilon-", "ε-")
    for name in (greek, greek.replace(" agent", ""), greek.replace(" agent", "").partition(",")[0]):
        if name and name not in names:
            names.append(name)
    return names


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
        width = self.content_size.width
        parts = self._parts("  ·  ", "Time limit ")
        if width and sum(len(text) for text, _ in parts) > width:
            # Narrow (80 columns): tighter words first, then a shorter name for the driver (cut
            # short only as a last resort: "epsilon-gr…" said less than "ε-greedy"), so the seed stays.
            parts = self._parts(" · ", "Limit ")
            others = sum(len(text) for text, _ in parts) - len(parts[1][0])
            driver = fitting(max(1, width - others), *short_names(parts[1][0]))
            over = others + len(driver) - width
            if over > 0 and len(driver) > 8:
                driver = driver[:max(7, len(driver) - over - 1)] + "…"
            parts[1] = (driver, parts[1][1])
        return Text.assemble(*parts)

    def _parts(self, sep: str, limit_label: str) -> list[tuple[str, object]]:
        key = self.get_component_rich_style("status-bar--key")
        value = self.get_component_rich_style("status-bar--value")
        parts: list[tuple[str, object]] = [("Driver ", key), (self.driver, value)]
        if self.agent:
            parts += [(sep, key), ("▶ playing" if self.playing else "❚❚ paused", value),
                      (sep, key), (speed_label(self.speed), value)]
        parts += [(sep + "Seed ", key), (str(self.seed), value)]
        if self.limit is not None:  # None until the session exists (the first frame comes before it)
            limit = f"{self.limit} steps" if self.limit else "none"
            parts += [(sep + limit_label, key), (limit + (f" ({self.limit_note})" if self.limit_note else ""), value)]
        if self.note:
            parts += [(sep, key), (self.note, self.get_component_rich_style("status-bar--note"))]
        return parts
