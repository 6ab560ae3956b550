"""SVG snapshots of the teaching screens: a lesson page, the comparison mid-run, runs compared by
their curves. Seeded, on a fake clock or paused, so every run draws the same."""

from __future__ import annotations

from dataclasses import replace

from helpers import SIZE, FakeClock

from taxi_tui.app import TaxiApp
from taxi_tui.engine.teaching.comparison import SideBySide
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.teaching.lesson import load_pages
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.training import train_and_save
from taxi_tui.screens.compare import CompareScreen
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.settings import PlaySettings, TeachSettings


def test_lesson_learning_page_at_80x24(snap_compare, isolated_saves, lesson_materials):
    async def open_page(pilot) -> None:
        screen = LessonScreen(load_pages(), start=4, materials=lesson_materials, clock=FakeClock())
        await pilot.app.push_screen(screen)
        await pilot.pause()
        await pilot.press("n", "n", "n")
        await pilot.pause()

    assert snap_compare(TaxiApp(PlaySettings(saves=isolated_saves)), terminal_size=(80, 24), run_before=open_page)


def test_lesson_comparison_page_on_a_projector(snap_compare, isolated_saves, lesson_materials):
    async def open_page(pilot) -> None:
        screen = LessonScreen(load_pages(), start=7, materials=lesson_materials, clock=FakeClock())
        await pilot.app.push_screen(screen)
        await pilot.pause()

    assert snap_compare(TaxiApp(PlaySettings(saves=isolated_saves)), terminal_size=(200, 55), run_before=open_page)


def test_comparison_mid_run(snap_compare, isolated_saves, optimal_qtable):
    async def play(pilot) -> None:
        screen = CompareScreen(SideBySide(EnvConfig(), optimal_qtable, 10, 0), clock=FakeClock())
        await pilot.app.push_screen(screen)
        screen.board.playing = False
        screen.action_next_episode()
        screen.action_next_episode()
        screen.board.play(8)
        await pilot.pause()

    assert snap_compare(TaxiApp(PlaySettings(saves=isolated_saves)), terminal_size=SIZE, run_before=play)


def test_three_runs_compared_by_their_curves(snap_compare, isolated_saves):
    isolated_saves.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, alpha, gamma in (("tutorial", 0.1, 0.6), ("alpha-1", 1.0, 0.6), ("alpha-1-gamma-0.99", 1.0, 0.99)):
        config = replace(preset("tutorial", seed=0, episodes=1500), preset=None, alpha=Schedule(alpha),
                         gamma=Schedule(gamma))
        paths.append(train_and_save(config, isolated_saves, path=isolated_saves / f"{name}.npz").table.path)
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="curves", env=EnvConfig(), chosen=tuple(paths)))
    assert snap_compare(app, terminal_size=SIZE)
