"""``--export``, ``--svg`` and ``--png``: pictures that open (Pillow, xml.etree) with what they must show."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from helpers import run_cli

from taxi_tui.export.palette import palette

PIL = pytest.importorskip("PIL.Image")

ASSETS = Path(__file__).resolve().parents[2] / "assets"
REPLAY = ASSETS / "replay-taxi-v4-human-from-328.json"
SVG = "{http://www.w3.org/2000/svg}"


def texts(path: Path) -> list[str]:
    """The text of every ``<text>`` of an SVG (parsing it is the check that it is well-formed)."""
    return [t.text or "" for t in ET.parse(path).getroot().iter(f"{SVG}text")]


def _rgb(colour: str) -> tuple[int, int, int]:
    return tuple(int(colour[i:i + 2], 16) for i in (1, 3, 5))


def test_a_replay_becomes_a_gif_with_a_frame_per_step(capsys, tmp_path):
    out = tmp_path / "episode.gif"
    result = run_cli(capsys, "replay", REPLAY, "--export", out)
    assert result.returncode == 0, result.stderr
    with PIL.open(out) as gif:
        assert gif.format == "GIF" and gif.n_frames == 13  # the start and each of the 12 steps
        assert gif.size[0] >= 300
        gif.seek(7)  # the passenger aboard: the loaded taxi's colour, exactly, though the first frame lacks it
        colours = {colour for _, colour in gif.convert("RGB").getcolors(1 << 16)}
        assert _rgb(palette("textual-dark")["taxi-loaded"]) in colours
        gif.seek(gif.n_frames - 1)
        assert gif.info["duration"] > 1000  # the end stays on screen before the loop
    assert "13 frames" in result.stdout
    assert not list(tmp_path.glob(".*.tmp"))  # written through a temporary name


def test_one_step_of_a_replay_as_svg_shows_the_counter_the_marks_and_the_pads(capsys, tmp_path):
    out = tmp_path / "step.svg"
    assert run_cli(capsys, "replay", REPLAY, "--export", out, "--step", 2, "--theme", "taxi-high-contrast").returncode == 0
    shown = texts(out)
    # Step 2 is the wrong pickup: -1 then -10.
    assert "Step 2 / 12" in shown and "reward -11" in shown and "1 penalty" in shown
    assert {"R", "G", "Y", "B", "●", "★", "taxi!"} <= set(shown)
    assert "pickup -10 (penalty)" in shown


@pytest.mark.parametrize(("args", "says"), [
    (("--export", "x.mp4"), "unknown suffix .mp4"),
    (("--export", "x.gif", "--step", "3"), "--step picks the one frame of an .svg"),
    (("--export", "x.svg", "--step", "13"), "steps 0 (the start) to 12"),
    (("--export", "x.svg", "--theme", "solarized"), "no theme 'solarized'"),
    (("--export", "x.svg", "--theme", "ansi-dark"), "no theme 'ansi-dark' for a picture"),
    (("--export", "x.nowhere/e.svg"), "is no such folder"),  # a typo makes no folder
])
def test_a_wrong_export_is_one_line_and_exit_2(capsys, tmp_path, args, says):
    args = [str(tmp_path / a) if a.startswith("x.") else a for a in args]
    result = run_cli(capsys, "replay", REPLAY, *args)
    assert result.returncode == 2 and says in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1
    assert not any(tmp_path.iterdir())


def test_the_policy_map_as_svg_and_png(capsys, tmp_path, optimal_qtable):
    svg, png = tmp_path / "map.svg", tmp_path / "map.png"
    result = run_cli(capsys, "policy", "--qtable", optimal_qtable.path, "--svg", svg, "--png", png)
    assert result.returncode == 0, result.stderr
    shown = texts(svg)
    assert "passenger at Y, destination R" in shown
    assert "p" in shown and "15.0" in shown  # Y: pick up, worth the 20 less the 5 steps after it
    assert {"R", "G", "Y", "B"} <= set(shown)
    with PIL.open(png) as image:
        assert image.format == "PNG" and image.size[0] >= 300


def test_curves_as_svg_plot_each_run_and_name_it(capsys, tmp_path, optimal_qtable):
    from taxi_tui.engine.files.storage import save_qtable
    from taxi_tui.engine.rl.qlearning import Curves

    returns = np.linspace(-400.0, 7.0, 200)
    curves = Curves(returns, np.full(200, 20), np.zeros(200, dtype=np.int64),
                    greedy_episodes=np.arange(20, 201, 20), greedy_returns=np.linspace(-200.0, 7.9, 10))
    meta = {"env": optimal_qtable.env.to_json(), "train": None}
    tables = [save_qtable(tmp_path / f"run{i}.npz", optimal_qtable.q, meta, curves=curves) for i in (1, 2)]
    out = tmp_path / "curves.svg"
    result = run_cli(capsys, "curves", *tables, "--svg", out)
    assert result.returncode == 0, result.stderr
    shown = " ".join(texts(out))
    assert "greedy return (exact)" in shown and "training return (moving average)" in shown
    assert "run1.npz" in shown and "run2.npz" in shown
    lines = ET.parse(out).getroot().iter(f"{SVG}polyline")
    # A line per run on each of the two plots (and the axes and grid lines besides).
    assert sum(1 for line in lines if line.get("stroke-width") == "2.5") == 4
    assert run_cli(capsys, "curves", *tables, "--svg", tmp_path / "c.png").returncode == 2


def test_without_dejavu_the_marks_are_shapes_and_ascii_not_empty_boxes(monkeypatch):
    from taxi_tui.export import raster
    from taxi_tui.export.scene import Label, Scene

    monkeypatch.setattr(raster, "font_file", lambda bold: None)
    raster.font.cache_clear()
    try:
        scene = Scene(120, 40, "#000000", [Label(20, 20, "★", "#ff00ff", 30), Label(80, 20, "taxi●", "#ffffff", 14)])
        image = raster.paint(scene)
    finally:
        raster.font.cache_clear()
    assert image.getpixel((20, 20)) == (255, 0, 255)  # the star's middle, filled
    assert "taxi●".translate(raster.ASCII_MARKS) == "taxio"


def test_two_screenshots_in_one_second_get_two_names(tmp_path):
    from datetime import datetime

    from taxi_tui.export.screenshot import save_screenshot_svg

    when = datetime(2025, 1, 2, 3, 4, 5)
    first, second = (save_screenshot_svg(f"<svg>{i}</svg>", tmp_path, "DriveScreen", when) for i in (1, 2))
    assert (first.name, second.name) == ("screenshot-drivescreen-20250102-030405.svg",
                                         "screenshot-drivescreen-20250102-030405-2.svg")
    assert first.read_text() == "<svg>1</svg>"


def test_a_gif_of_more_frames_than_memory_can_hold_is_refused_before_any_is_drawn(capsys, tmp_path, monkeypatch):
    # Every frame is held until the file is written: a 100,000-step replay asked for about 50 GB.
    from taxi_tui.export import replay_export

    monkeypatch.setattr(replay_export, "MAX_GIF_FRAMES", 12)  # the replay here has 13
    result = run_cli(capsys, "replay", REPLAY, "--export", tmp_path / "long.gif")
    assert result.returncode == 2 and "at most 12 frames and this replay has 13" in result.stderr
    assert ".cast" in result.stderr and not any(tmp_path.iterdir())


def test_a_cast_of_more_steps_than_it_can_record_in_minutes_is_refused_before_any(capsys, tmp_path, monkeypatch):
    # The viewer draws each step (about 70 ms and 11 KB): 100,000 steps took two hours and a gigabyte.
    from taxi_tui.export import replay_export

    monkeypatch.setattr(replay_export, "MAX_CAST_STEPS", 11)  # the replay here has 12
    result = run_cli(capsys, "replay", REPLAY, "--export", tmp_path / "long.cast")
    assert result.returncode == 2 and "at most 11 steps and this replay has 12" in result.stderr
    assert not any(tmp_path.iterdir())
