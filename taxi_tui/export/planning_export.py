"""``taxi-tui bench --planning --svg OUT``: env steps to optimal, drawn as Sutton & Barto's figure
8.2 compares Dyna-Q with Q-learning: for each learner, the share of seeds whose greedy policy has
been optimal (from every start state) by each number of real env steps, on a log axis, so a
learner that needs 40 times fewer steps shows as a curve far to the left.
"""

from __future__ import annotations

import math
from functools import partial
from pathlib import Path

import numpy as np

from taxi_tui.engine.errors import printable
from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS
from taxi_tui.export.curves_scene import Series, draw_panel, figure_scene
from taxi_tui.export.files import suffix_of, write_text_picture
from taxi_tui.export.palette import Palette, palette
from taxi_tui.export.scene import Scene
from taxi_tui.export.vector import svg_text
from taxi_tui.widgets.curves_plot import RUN_COLOURS

def check_out(out: Path) -> None:
    """Refuse an ``out`` that is not an .svg before the minutes of measuring.

    Raises:
        ExportError: naming the option and the suffix.
    """
    suffix_of(out, (".svg",), "--svg")


def log_ticks(steps: list[int]) -> list[tuple[float, str]]:
    """The log axis's ticks (their logs and texts): 1, 2 and 5 times each power of ten, from the
    power below the fewest steps to the first tick at or above the most."""
    power = 10 ** math.floor(math.log10(max(min(steps), 1)))
    values = [power]
    while values[-1] < max(steps):
        # 1 -> 2 -> 5 -> 10: doubled, except after a 2.
        values.append(values[-1] * 5 // 2 if str(values[-1])[0] == "2" else values[-1] * 2)
    return [(math.log10(v), f"{v:,}") for v in values]


def reached_share(steps: list[int | None], x_low: float, x_high: float) -> tuple[np.ndarray, np.ndarray]:
    """The share of seeds (in %) optimal by each env step, as a staircase over log10(steps): it
    rises by one seed's share at each seed's count; seeds that never got there keep it below 100."""
    done = sorted(s for s in steps if s is not None)
    x, y, share = [x_low], [0.0], 0.0
    for count in done:
        x += [math.log10(count)] * 2
        y += [share, share + 100.0 / len(steps)]
        share = y[-1]
    return np.array(x + [x_high]), np.array(y + [share])


def planning_scene(data: dict, pal: Palette) -> Scene:
    """One panel per env of ``data`` (what ``bench_planning.measure_planning`` returns), a line per
    learner in the run colours, the legend with each learner's median and worst env steps."""
    first, last = data["seeds"]
    envs = data["envs"]
    everyone = [s for rows in envs.values() for r in rows for s in r["steps"] if s is not None]
    ticks = log_ticks(everyone or [1, 10])
    colours = [pal[RUN_COLOURS[i % len(RUN_COLOURS)]] for i in range(max(len(rows) for rows in envs.values()))]
    title = f"Env steps until the greedy policy is optimal: seeds {first}-{last}"
    legend = []
    for i, row in enumerate(next(iter(envs.values()))):
        figures = "; ".join(f"{env_id} median {_steps(rows[i]['median'])}, worst {_steps(rows[i]['worst'])}"
                            for env_id, rows in envs.items())
        legend.append(f"{ALGORITHM_LABELS[row['algorithm']]} ({row['preset']} preset): {figures}")
    draws = [partial(draw_panel, name=f"{printable(env_id)}: share of {len(rows[0]['steps'])} seeds optimal by then",
                     series=[Series(*reached_share(r["steps"], ticks[0][0], ticks[-1][0]), colour)
                             for r, colour in zip(rows, colours)],
                     optimum=None, pal=pal, x_label="env steps (log scale)", x_ticks=ticks, y_unit="%")
             for env_id, rows in envs.items()]
    return figure_scene(title, draws, [(printable(label), colour) for label, colour in zip(legend, colours)], pal)


def export_planning(data: dict, out: Path, theme: str = "textual-dark") -> str:
    """Write the figure of ``data`` to ``out``; returns what was written.

    Raises:
        ExportError: for ``out`` not an .svg, or a failed write.
    """
    check_out(out)
    scene = planning_scene(data, palette(theme))
    write_text_picture(out, svg_text(scene, "env steps to optimal"))
    return f"wrote {printable(out)}: env steps to optimal, {len(data['envs'])} env(s)"


def _steps(value: float | None) -> str:
    return "-" if value is None else "never" if value == float("inf") else f"{value:,.0f}"
