"""``taxi-tui curves --svg OUT``: saved runs' learning curves as an SVG, as the app's comparison
plots them."""

from __future__ import annotations

from pathlib import Path

from taxi_tui.engine.errors import printable
from taxi_tui.engine.files.storage import QTable
from taxi_tui.engine.rl.envs import describe_env
from taxi_tui.engine.tables import work_text
from taxi_tui.export.curves_scene import curves_scene
from taxi_tui.export.files import ExportError, suffix_of, write_text_picture
from taxi_tui.export.palette import palette
from taxi_tui.export.vector import svg_text


def export_curves(tables: list[QTable], out: Path, theme: str) -> str:
    """Write the curves of ``tables`` (those that have curves) to ``out``; returns what was written.

    Raises:
        ExportError: for no table with curves, ``out`` not an .svg, or a failed write.
    """
    from taxi_tui.screens.curves import run_label

    suffix_of(out, (".svg",), "--svg")
    plotted = [t for t in tables if t.curves is not None]
    if not plotted:
        raise ExportError("no curves to plot: none of these tables holds its training curves")
    summaries = [t.meta.summary for t in plotted if t.meta.summary is not None]
    optimum = summaries[0].optimum_return if summaries else None
    # The legend says what each run cost: env steps, and a planner's planning updates apart.
    runs = [(", ".join(filter(None, (f"{run_label(t)}: {printable(t.name)}", work_text(t.meta)))), t.curves)
            for t in plotted]
    title = f"{describe_env(plotted[0].env)}: {len(runs)} {'run' if len(runs) == 1 else 'runs'} compared"
    scene = curves_scene(runs, optimum, printable(title), palette(theme))
    write_text_picture(out, svg_text(scene, title))
    return f"wrote {printable(out)}: the curves of {len(runs)} {'run' if len(runs) == 1 else 'runs'}"
