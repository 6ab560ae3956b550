"""The UI benchmark runs headless (its figures are read by people, not asserted here). Its quick
form leaves out the lesson, whose paging is checked on its own: three pages at one size, without
waiting between them."""

from __future__ import annotations


def test_measure_ui_runs_headless_and_starts_without_numba():
    from taxi_tui.cli.bench_ui import format_ui, measure_ui

    result = measure_ui(keys=4, playback_seconds=1.0, pty=False, key_seconds=0.5, lesson=False)
    assert result["startup_headless"]["numba_imported"] is False
    assert result["startup_headless"]["seconds"] < 10
    assert result["key_to_frame_ms"]["n"] == 4
    assert result["playback"]["steps"] > 0
    assert len(format_ui(result)) >= 3


def test_the_lesson_is_paged_and_reported(tmp_path, lesson_materials):
    from taxi_tui.cli.bench_ui import format_ui, lesson_pages
    from taxi_tui.engine.teaching.lesson import load_pages

    first = load_pages()[:3]  # boards that are quick to build: the paging is under test, not the pages
    # A page turn is a few frames; a loaded machine may take seconds, and a page left out would
    # make it look as if the paging had failed.
    (pages,) = lesson_pages(tmp_path, lesson_materials, sizes=((80, 24),), settle=0.05, pages=first, timeout=30)
    for visit in ("first_visit_ms", "again_ms"):
        assert pages[visit]["n"] == 2 and pages[visit]["slowest_page"] in [page.live for page in first[1:]]
    quick = {"startup_headless": {"seconds": 1.0, "numba_imported": False}, "key_to_frame_ms": {"n": 0},
             "playback": {"target_steps_per_s": 60, "achieved_steps_per_s": 60, "frames_per_s": 60,
                          "steps_behind_first_third": 0, "steps_behind_last_third": 0, "dropped_steps": 0,
                          "mean_queued_messages_first_third": 0, "mean_queued_messages_last_third": 0,
                          "max_queued_messages": 0, "key_to_frame_ms_while_playing": {"n": 0}},
             "lesson": [pages]}
    assert format_ui(quick)[-1].startswith("lesson page to page at 80x24: first visit median ")
