"""``taxi-tui bench --ui`` prints the first frame beside a minimal Textual app's, and their ratio."""

from __future__ import annotations

from taxi_tui.cli.bench_ui import format_ui

PLAYBACK = {"target_steps_per_s": 60, "achieved_steps_per_s": 60.0, "frames_per_s": 60.0,
            "steps_behind_first_third": 1.0, "steps_behind_last_third": 1.0, "dropped_steps": 0,
            "mean_queued_messages_first_third": 0.0, "mean_queued_messages_last_third": 0.0,
            "max_queued_messages": 1, "key_to_frame_ms_while_playing": {"n": 0}}


def test_the_first_frame_is_printed_with_the_minimal_app_s_and_the_ratio():
    result = {
        "first_frame_ratio": {"headless": 1.25, "pty": 1.4, "headless_cpu": 1.2},
        "startup_headless": {"seconds": 0.5, "cpu_seconds": 0.36, "numba_imported": False, "runs": [0.5, 0.6, 0.4]},
        "minimal_headless": {"seconds": 0.4, "cpu_seconds": 0.3, "numba_imported": False, "runs": [0.4, 0.4, 0.4]},
        "startup_pty": {"seconds": 0.7, "command": "taxi-tui play", "runs": [0.7, 0.7, 0.7]},
        "minimal_pty": {"seconds": 0.5, "command": "a minimal Textual app", "runs": [0.5, 0.5, 0.5]},
        "key_to_frame_ms": {"n": 0},
        "playback": PLAYBACK,
    }
    lines = format_ui(result)
    assert lines[0] == ("start to first frame (run_test): 0.500 s, a minimal Textual app 0.400 s: 1.25x; "
                        "CPU 0.360 s against 0.300 s: 1.20x; numba imported: False (median of 3)")
    assert lines[1] == "start to first frame (in a pty): 0.700 s, a minimal Textual app 0.500 s: 1.40x (median of 3)"
