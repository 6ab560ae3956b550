"""The env-steps-to-optimal figure (bench --planning --svg) drawn from a small made-up result."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from helpers import run_cli

from taxi_tui.export.files import ExportError
from taxi_tui.export.planning_export import export_planning, log_ticks, reached_share

SVG = "{http://www.w3.org/2000/svg}"


def row(algorithm: str, preset: str, steps: list[int | None]) -> dict:
    known = sorted(np.inf if s is None else s for s in steps)
    return {"algorithm": algorithm, "preset": preset, "steps": steps, "median": known[len(known) // 2],
            "worst": known[-1]}


FAKE = {"seeds": [1000, 1003], "envs": {"Taxi-v4": [
    row("q-learning", "fast", [90_000, 120_000, None, 100_000]),
    row("dyna-q", "planning", [5_600, 6_300, 5_000, 5_900]),
    row("prioritized-sweeping", "planning", [3_300, 3_700, 3_400, 3_500]),
]}}


def test_the_share_of_seeds_climbs_a_seed_at_a_time_and_stops_short_for_those_never_optimal():
    x, y = reached_share([100, None, 1_000, 10], 0.0, 4.0)
    assert x.tolist() == [0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 3.0, 4.0]
    assert y.tolist() == [0.0, 0.0, 25.0, 25.0, 50.0, 50.0, 75.0, 75.0]
    assert [label for _, label in log_ticks([3_300, 120_000])] == [
        "1,000", "2,000", "5,000", "10,000", "20,000", "50,000", "100,000", "200,000"]
    assert [label for _, label in log_ticks([300, 400])] == ["100", "200", "500"]


def test_the_figure_has_a_line_per_learner_and_names_each_with_its_figures(tmp_path):
    out = tmp_path / "planning.svg"
    assert "wrote" in export_planning(FAKE, out)
    root = ET.parse(out).getroot()
    shown = " ".join(t.text or "" for t in root.iter(f"{SVG}text"))
    assert "Q-learning (fast preset): Taxi-v4 median 120,000, worst never" in shown
    assert "Prioritized sweeping (planning preset): Taxi-v4 median 3,500, worst 3,700" in shown
    assert "env steps (log scale)" in shown and "100%" in shown
    assert sum(1 for line in root.iter(f"{SVG}polyline") if line.get("stroke-width") == "2.5") == 3
    with pytest.raises(ExportError):
        export_planning(FAKE, tmp_path / "planning.png")


def test_bench_refuses_a_figure_without_its_figures_before_measuring(capsys, tmp_path):
    result = run_cli(capsys, "bench", "--svg", tmp_path / "planning.svg")
    assert result.returncode == 2 and "give --planning too" in result.stderr
    result = run_cli(capsys, "bench", "--planning", "--svg", tmp_path / "planning.png")
    assert result.returncode == 2 and "unknown suffix .png" in result.stderr
