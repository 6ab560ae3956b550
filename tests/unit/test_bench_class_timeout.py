"""The class bench never waits for ever: a class that has not ended within its time gives a line
saying so, and the bench goes on (once, a class whose tabs the server had closed left it waiting,
idle, with no figures, until it was stopped)."""

from __future__ import annotations

import asyncio

from taxi_tui.cli import bench_class


def test_a_class_that_never_ends_is_cut_and_said(monkeypatch):
    async def never(*args):
        await asyncio.sleep(3600)

    class Server:
        pid = 0

    monkeypatch.setattr(bench_class, "_measure", never)
    monkeypatch.setattr(bench_class, "RUN_TIMEOUT", 0.05)
    monkeypatch.setattr(bench_class.subprocess, "Popen", lambda *args, **kwargs: Server())
    monkeypatch.setattr(bench_class, "wait_listening", lambda *args: None)
    monkeypatch.setattr(bench_class, "stop_server", lambda server: None)
    monkeypatch.setattr(bench_class.time, "sleep", lambda seconds: None)
    data = bench_class.measure_presenter((3,))
    assert data == {"runs": [{"students": 3, "timed_out_s": 0.05}]}
    assert bench_class.format_presenter(data)[1:] == ["    3 students: no figures, the class had not ended after 0.05 s"]


def test_each_class_has_a_server_and_a_saves_folder_of_its_own(monkeypatch):
    # A presenter lands on the class's page: on a shared server the second class began on the
    # first's last page, whose agent plays on every tab, and never ended.
    classes = []

    async def measure(port, code, teacher, students, saves, server, turn_gap):
        classes.append((saves, server))
        return {"students": students}

    class Server:
        def __init__(self, *args, **kwargs) -> None:
            self.pid = id(self)

    monkeypatch.setattr(bench_class, "_measure", measure)
    monkeypatch.setattr(bench_class.subprocess, "Popen", Server)
    monkeypatch.setattr(bench_class, "wait_listening", lambda *args: None)
    monkeypatch.setattr(bench_class, "stop_server", lambda server: None)
    assert bench_class.measure_presenter((2, 3)) == {"runs": [{"students": 2}, {"students": 3}]}
    assert len({saves for saves, _ in classes}) == len({server for _, server in classes}) == 2


def test_the_presenter_figures_say_each_page_apart():
    # The page after the random agent's took seconds where the others took one: a median hid it.
    run = {"students": 60, "presenter_drawn_s": 0.8, "materials_kept_s": 4.0, "all_drawn_s": 12.0,
           "cpu_per_tab_s": 0.4, "reach_median_ms": 600.0, "reach_max_ms": 3900.0, "never_reached": 0,
           "tabs_closed": 0, "reach_by_page_ms": {2: (560.0, 840.0), 5: (3600.0, 3900.0)}}
    lines = bench_class.format_presenter({"runs": [run]})
    assert lines[2] == "      page by page, median (max): 2 560 (840) ms, 5 3600 (3900) ms"


def test_the_presenter_figures_say_how_long_the_presenter_stayed_on_each_page():
    # A page's reach depends on whether the tabs built it meanwhile: the pace is part of the figure.
    run = {"students": 60, "presenter_drawn_s": 0.8, "materials_kept_s": 4.0, "all_drawn_s": 12.0,
           "reach_median_ms": 600.0, "reach_max_ms": 900.0, "never_reached": 0, "tabs_closed": 0, "turn_gap_s": 15.0}
    lines = bench_class.format_presenter({"runs": [run]})
    assert lines[0].startswith("the presenter turns 5 pages of the lesson, 15 s on each;")
