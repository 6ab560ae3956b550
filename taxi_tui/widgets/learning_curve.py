"""A learning curve: per-episode return and steps as sparklines, binned to the widget's width."""

from __future__ import annotations

import numpy as np
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.reactive import reactive
from textual.widgets import Sparkline, Static

from taxi_tui.engine.qlearning import Curves


def bin_means(values: np.ndarray, bins: int) -> list[float]:
    """The mean of each of ``bins`` nearly equal consecutive slices of ``values`` (fewer if it is short)."""
    values = np.asarray(values, dtype=np.float64)
    if values.size == 0 or bins < 1:
        return []
    return [float(chunk.mean()) for chunk in np.array_split(values, min(bins, values.size))]


#: (key, title, id) of each sparkline, top to bottom.
SERIES = (("returns", "return", "curve-returns"), ("steps", "steps", "curve-steps"),
          ("penalties", "penalties", "curve-penalties"))


class LearningCurve(Vertical):
    """Sparklines of return, steps and penalties per episode; each bar is the mean of its episodes."""

    DEFAULT_CSS = """
    LearningCurve {
        height: auto;
        .curve-title { color: $text-muted; }
        Sparkline { height: 3; margin-bottom: 1; }
        #curve-penalties { height: 2; }
        #curve-returns > .sparkline--max-color { color: $success; }
        #curve-returns > .sparkline--min-color { color: $error 70%; }
        #curve-steps > .sparkline--max-color, #curve-penalties > .sparkline--max-color { color: $error; }
        #curve-steps > .sparkline--min-color, #curve-penalties > .sparkline--min-color { color: $success 70%; }
    }
    """

    curves: reactive[Curves | None] = reactive(None, init=False)

    def __init__(self, curves: Curves | None = None, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.set_reactive(LearningCurve.curves, curves)

    def compose(self) -> ComposeResult:
        yield Static("Learning curve: no run yet", id="curve-heading", classes="curve-title")
        for _key, title, node_id in SERIES:
            yield Static(title, id=f"{node_id}-title", classes="curve-title")
            yield Sparkline([], summary_function=max, id=node_id)

    def on_mount(self) -> None:
        self._show()

    def on_resize(self) -> None:
        self._show()

    def watch_curves(self) -> None:
        self._show()

    def _show(self) -> None:
        curves = self.curves
        width = max(self.content_size.width, 1)
        if curves is None:
            self.query_one("#curve-heading", Static).update("Learning curve: no run yet")
            for _key, title, node_id in SERIES:
                self.query_one(f"#{node_id}-title", Static).update(title)
                self.query_one(f"#{node_id}", Sparkline).data = []
            return
        episodes = len(curves.returns)
        per_bar = max(episodes / width, 1.0)
        self.query_one("#curve-heading", Static).update(
            f"Learning curve: {episodes:,} episodes, each bar the mean of {per_bar:,.0f}"
        )
        for key, title, node_id in SERIES:
            data = bin_means(getattr(curves, key), width)
            label = title
            if data:
                label = (f"{title} per episode: {data[0]:.1f} at first, {data[-1]:.1f} at the end "
                         f"(bars from {min(data):.1f} to {max(data):.1f})")
            self.query_one(f"#{node_id}-title", Static).update(label)
            self.query_one(f"#{node_id}", Sparkline).data = data
