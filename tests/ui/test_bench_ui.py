"""The UI benchmark runs headless (its figures are read by people, not asserted here)."""

from __future__ import annotations


def test_measure_ui_runs_headless_and_starts_without_numba():
    from taxi_tui.cli.bench_ui import format_ui, measure_ui

    result = measure_ui(keys=4, playback_seconds=0.5, pty=False)
    assert result["startup_headless"]["numba_imported"] is False
    assert result["startup_headless"]["seconds"] < 10
    assert result["key_to_frame_ms"]["n"] == 4
    assert result["playback"]["steps"] > 0
    assert len(format_ui(result)) >= 3
