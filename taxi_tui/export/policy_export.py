"""``taxi-tui policy --svg OUT`` (or ``--png OUT``): the policy and value map of a slice as a picture."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import numpy as np

from taxi_tui.engine.errors import printable
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.rl.policy import PolicySlice, value_bins
from taxi_tui.export.files import suffix_of, write_picture, write_text_picture
from taxi_tui.export.palette import palette
from taxi_tui.export.policy_scene import policy_scene
from taxi_tui.widgets.map_layer import MapView


def export_policy(env: gym.Env, cut: PolicySlice, differs: np.ndarray | None, title: str, out: Path, kind: str,
                  theme: str) -> str:
    """Write the map of ``cut`` to ``out`` (``kind`` ``.svg`` or ``.png``); returns what was written.

    Raises:
        ExportError: for ``out`` without the suffix of ``kind``, or a failed write.
    """
    suffix_of(out, (kind,), f"--{kind[1:]}")
    view = MapView(cut, value_bins(cut.values, ~cut.terminal & ~cut.fresh), differs)
    scene = policy_scene(view, GridMap.from_env(env), printable(title), palette(theme))
    if kind == ".svg":
        from taxi_tui.export.vector import svg_text

        write_text_picture(out, svg_text(scene, title))
    else:
        from taxi_tui.export.raster import require_pillow, write_png

        require_pillow()
        write_picture(out, lambda f: write_png(f, scene))
    return f"wrote {printable(out)}: the policy map, {scene.width} x {scene.height} px"
