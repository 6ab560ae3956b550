"""Saved runs' learning curves as a scene: the greedy return (exact) and the training return (a
moving average), one line per run in the colours the app's comparison gives them, the optimum as
a dashed line, and the runs named under the plots."""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial
from typing import Callable

import numpy as np

from taxi_tui.engine.rl.qlearning import Curves
from taxi_tui.export.palette import Palette
from taxi_tui.export.scene import Label, Line, Rect, Scene, text_width
from taxi_tui.widgets.curves_plot import (
    RUN_COLOURS,
    moving_average,
    round_ticks,
    thinned,
    tick_labels,
    window_for,
)

WIDTH, PANEL, MARGIN, LEFT = 900, 300, 16, 90
TITLE, TICK, LEGEND = 17, 13, 15


@dataclass(frozen=True)
class Series:
    """One run's line on a panel: x, y and the run's colour."""

    x: np.ndarray
    y: np.ndarray
    colour: str


def curves_scene(runs: list[tuple[str, Curves]], optimum: float | None, title: str, pal: Palette) -> Scene:
    """The two panels of ``runs`` (label and curves each) under ``title``, the legend below them."""
    colours = [pal[RUN_COLOURS[i % len(RUN_COLOURS)]] for i in range(len(runs))]
    greedy = [Series(np.asarray(c.greedy_episodes, float), np.asarray(c.greedy_returns, float), colour)
              for (_, c), colour in zip(runs, colours) if c.greedy_episodes is not None and len(c.greedy_episodes)]
    training = []
    for (_, c), colour in zip(runs, colours):
        values = np.asarray(c.returns, dtype=np.float64)
        if len(values):
            window = window_for(len(values))
            x = (np.arange(1, len(values) + 1) * c.per_point)[window - 1:]
            training.append(Series(x.astype(float), moving_average(values, window), colour))
    panels = [("greedy return (exact)", greedy)] if greedy else []
    panels.append(("training return (moving average)", training))
    draws = [partial(draw_panel, name=name, series=series, optimum=optimum, pal=pal) for name, series in panels]
    return figure_scene(title, draws, [(label, colour) for (label, _), colour in zip(runs, colours)], pal)


def figure_scene(title: str, panels: list[Callable[..., None]], legend: list[tuple[str, str]], pal: Palette) -> Scene:
    """A figure: ``title`` on top, the panels one under the other (each drawn by its callable,
    given the scene and its top), and the legend's (label, colour) rows under them; as wide as the
    title and the labels need."""
    width = int(max(WIDTH, 2 * MARGIN + text_width(title, TITLE + 2),
                    *(2 * MARGIN + 30 + text_width(label, LEGEND) for label, _ in legend)))
    height = 44 + len(panels) * PANEL + 16 + len(legend) * 24 + MARGIN
    scene = Scene(width, height, pal["background"])
    scene.add(Label(MARGIN, 22, title, pal["text"], TITLE + 2, bold=True, anchor="l"))
    for i, draw in enumerate(panels):
        draw(scene, top=44 + i * PANEL)
    y = 44 + len(panels) * PANEL + 16
    for label, colour in legend:
        scene.add(Rect(MARGIN, y - 8, 18, 16, colour), Label(MARGIN + 28, y, label, pal["text"], LEGEND, anchor="l"))
        y += 24
    return scene


def draw_panel(scene: Scene, name: str, series: list[Series], optimum: float | None, top: float,
               pal: Palette, x_label: str = "episode", x_ticks: list[tuple[float, str]] | None = None,
               y_unit: str = "") -> None:
    """One plot: its title, axes with round ticks, a line per run and the optimum. ``x_ticks``
    (value, text) set the x axis and its span (a log axis: the values' logs, the texts their
    numbers); else round ticks from 0 to the largest x. ``y_unit`` follows each y tick."""
    left, right = LEFT, scene.width - MARGIN - 24
    plot_top, bottom = top + 34, top + PANEL - 44
    heading = name + (f", optimum {optimum:.2f} (dashed)" if optimum is not None else "")
    scene.add(Label(MARGIN, top + 14, heading if series else f"{name}: no curves in these tables", pal["text"],
                    TITLE, anchor="l"))
    if not series:
        return
    xs = np.concatenate([s.x for s in series])
    ys = np.concatenate([s.y for s in series] + ([np.array([optimum])] if optimum is not None else []))
    ys = ys[np.isfinite(ys)]
    x_low, x_high = (x_ticks[0][0], x_ticks[-1][0]) if x_ticks else (0.0, float(xs.max()) or 1.0)
    y_ticks = round_ticks(float(ys.min()), float(ys.max()), most=5)
    y_low, y_high = min(y_ticks[0], float(ys.min())), max(y_ticks[-1], float(ys.max()))
    if y_high - y_low < 1e-9:
        y_low, y_high = y_low - 1, y_high + 1

    def at(x: float, y: float) -> tuple[float, float]:
        return (left + (x - x_low) / (x_high - x_low) * (right - left),
                bottom - (y - y_low) / (y_high - y_low) * (bottom - plot_top))

    for tick, label in zip(y_ticks, tick_labels(y_ticks, y_unit)):
        _, y = at(x_low, tick)
        scene.add(Line(((left, y), (right, y)), pal["gap"], 1, dash=True),
                  Label(left - 8, y, label, pal["muted"], TICK, anchor="r"))
    if x_ticks is None:
        rounded = round_ticks(x_low, x_high)
        x_ticks = list(zip(rounded, tick_labels(rounded)))
    for tick, label in x_ticks:
        x, _ = at(tick, y_low)
        scene.add(Line(((x, bottom), (x, bottom + 5)), pal["muted"], 1),
                  Label(x, bottom + 16, label, pal["muted"], TICK))
    scene.add(Line(((left, plot_top), (left, bottom), (right, bottom)), pal["muted"], 1.5),
              Label((left + right) / 2, bottom + 34, x_label, pal["muted"], TICK))
    if optimum is not None:
        scene.add(Line((at(x_low, optimum), at(x_high, optimum)), pal["text"], 1.5, dash=True))
    for s in series:
        x, y = thinned(s.x, s.y)
        scene.add(Line(tuple(at(a, b) for a, b in zip(x, y)), s.colour, 2.5))
