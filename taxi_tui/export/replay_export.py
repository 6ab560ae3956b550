"""``taxi-tui replay FILE --export OUT``: the replay as an animated GIF, an asciinema cast of the
replay viewer, or one step as an SVG."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from taxi_tui.engine.errors import printable
from taxi_tui.engine.files.replay import Replay, ReplayCheck
from taxi_tui.export.files import (
    ExportError,
    suffix_of,
    write_picture,
    write_text_picture,
)
from taxi_tui.export.palette import palette
from taxi_tui.export.replay_frames import ReplayFrames

SUFFIXES = (".gif", ".cast", ".svg")
#: How long a GIF shows its last frame before it loops, in milliseconds.
LAST_FRAME_MS = 2500
#: The most frames a GIF is made of: every frame is held in memory until the file is written
#: (about half a megabyte each; a random agent's 3,461 steps took 1.8 GB), and a replay may hold
#: 100,000 steps.
MAX_GIF_FRAMES = 1000
#: The most steps a cast records: the viewer draws each one (about 70 ms, 11 KB of text held until
#: the file is written), so 100,000 steps took two hours and a gigabyte; 5,000 take about 6 minutes.
MAX_CAST_STEPS = 5000


def export_replay(replay: Replay, check: ReplayCheck, out: Path, *, step: int | None, theme: str, speed: float,
                  saves: Path, on_progress: Callable[[int, int], None] | None = None) -> str:
    """Write ``replay`` to ``out`` (by its suffix); returns what was written, in one line.
    ``on_progress(steps done, steps)``: called as a cast records the viewer step by step.

    Raises:
        ExportError: for an unknown suffix, a ``step`` out of range or given for no SVG, a failed write.
    """
    suffix = suffix_of(out, SUFFIXES, "--export")
    n = len(replay.steps)
    if step is not None and suffix != ".svg":
        raise ExportError(f"--step picks the one frame of an .svg; a {suffix} shows every step")
    if step is not None and not 0 <= step <= n:
        raise ExportError(f"--step {step}: the replay has steps 0 (the start) to {n}")
    if suffix == ".cast":
        if n > MAX_CAST_STEPS:  # refused before the viewer (and Textual) is loaded
            raise ExportError(f"a cast records at most {MAX_CAST_STEPS:,} steps and this replay has {n:,}: "
                              "export one step as an .svg (--step N)")
        from taxi_tui.export.cast import record_cast

        write_text_picture(out, record_cast(replay, check, saves, speed, on_progress))
        return f"wrote {printable(out)}: an asciinema recording of the viewer, {n} steps at {speed:g} a second"
    frames = ReplayFrames(replay, palette(theme))
    if suffix == ".svg":
        from taxi_tui.export.vector import svg_text

        position = n if step is None else step
        title = f"{replay.env.id}: step {position} of {n}"
        write_text_picture(out, svg_text(frames.scene(position), title))
        return f"wrote {printable(out)}: step {position} of {n}, {frames.width} x {frames.height} px"
    from taxi_tui.export.raster import require_pillow, write_gif

    require_pillow()
    if n + 1 > MAX_GIF_FRAMES:
        cast = "as a .cast (the viewer, step by step) or " if n <= MAX_CAST_STEPS else ""
        raise ExportError(f"a GIF holds at most {MAX_GIF_FRAMES:,} frames and this replay has {n + 1:,}: "
                          f"export it {cast}one step as an .svg (--step N)")
    scenes = [frames.scene(p) for p in range(n + 1)]
    durations = [round(1000 / speed)] * n + [LAST_FRAME_MS]
    write_picture(out, lambda f: write_gif(f, scenes, durations))
    return f"wrote {printable(out)}: {n + 1} frames, {frames.width} x {frames.height} px"
