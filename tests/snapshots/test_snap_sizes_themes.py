"""Every teaching screen at 80x24 and 120x40 in the three themes (issue 18): drive, learn, every
lesson page, compare, curves and quiz. One app per screen (the lesson: two), resized and re-themed
in place, so the 96 pictures cost seven app starts, not 96.

Each picture is one SVG under ``__snapshots__/test_snap_sizes_themes/``, named
``test[screen-WxH-theme]``. Update with ``pytest tests/snapshots/test_snap_sizes_themes.py
--snapshot-update``; render the changed ones (``chromium --headless --screenshot``) and look at
them before committing.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import pytest
from helpers import SIZE, FakeClock, wait_for
from pytest_textual_snapshot import SVGImageExtension, normalize_svg
from rich.text import Text

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.teaching.comparison import SideBySide
from taxi_tui.engine.teaching.lesson import load_pages
from taxi_tui.engine.training import train_and_save
from taxi_tui.screens.compare import CompareScreen
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.settings import LearnSettings, PlaySettings, TeachSettings
from taxi_tui.widgets.curves_plot import CurvesPlot, RunsPlot

SIZES = ((80, 24), SIZE)
THEMES = ("textual-dark", "textual-light", "taxi-high-contrast")


#: Where this module's pictures are recorded.
RECORDED = Path(__file__).parent / "__snapshots__" / Path(__file__).stem


@dataclass
class Pictures:
    """A test's SVG snapshot, and each picture it recorded (None for one not recorded yet)."""

    assertion: object
    recorded: Callable[[str], str | None]


@pytest.fixture
def svg(snapshot, request):
    def recorded(name: str) -> str | None:
        path = RECORDED / f"{request.node.name}[{name}].svg"
        return normalize_svg(path.read_text(encoding="utf-8")) if path.is_file() else None

    return Pictures(snapshot.use_extension(SVGImageExtension), recorded)


async def settle(pilot) -> None:
    # Waiting for the animations starts by waiting for the screen, as a pause would: each wait
    # walks every widget of the screen (a lesson's every page built so far).
    await pilot.wait_for_scheduled_animations()
    await pilot.pause()


async def still(pilot, recorded: str | None = None) -> str:
    """The screen once two pictures in a row agree: a page's Markdown and its layout settle a few
    frames after it is shown (at most a second). A first picture equal to the one ``recorded`` is
    as good: a screen still moving would not be that picture by chance."""
    shown = pilot.app.export_screenshot(title="taxi-tui")
    if recorded is not None and normalize_svg(shown) == recorded:
        return shown
    for _ in range(20):
        await settle(pilot)
        again = pilot.app.export_screenshot(title="taxi-tui")
        if again == shown:
            break
        shown = again
    return shown


def steps(views: int) -> list[tuple[int, str, tuple[int, int]]]:
    """The (view, theme, size) of each picture in turn. One view: each size in every theme (a plot's
    tick labels depend on the sizes it was drawn at before, textual-plotext#5, so this order is the
    recorded one). Several (the lesson's pages, whose plots are stand-ins): every view in one theme,
    then every view back in the next, the sizes going there and back, because a new theme restyles
    every widget of every screen (each page built so far), the dearest change: 2 a lesson half
    instead of 12."""
    if views == 1:
        return [(0, theme, size) for size in SIZES for theme in THEMES]
    order, sizes = [], list(SIZES)
    for turn, theme in enumerate(THEMES):
        for view in range(views) if turn % 2 == 0 else reversed(range(views)):
            order += [(view, theme, size) for size in sizes]
            sizes.reverse()
    return order


async def pictures(pilot, svg, name: str, show=None) -> None:
    """``name`` at each size in each theme; ``show`` is a list of coroutines that each bring a view
    (a lesson page) and return its name."""
    app = pilot.app
    shown, label = None, name
    for view, theme, (width, height) in steps(1 if show is None else len(show)):
        if show is None:
            # One view as it was recorded: resized to each new size, then themed (a plot's ticks
            # follow the sizes and themes it was drawn in before).
            if (width, height) != tuple(app.size):
                await pilot.resize_terminal(width, height)
            app.theme = theme
        else:
            # A page is built the first time it is shown, in the first theme, and must follow the
            # themes and sizes that come after, as a teacher changes them.
            if view != shown:
                shown, label = view, await show[view](pilot)
            # Themed, then resized only to a new size: a new theme alone must restyle the page
            # (no layout comes with it when a teacher picks one from the palette).
            app.theme = theme
            if (width, height) != tuple(app.size):
                await pilot.resize_terminal(width, height)
        await settle(pilot)
        app.clear_notifications()
        picture = f"{label}-{width}x{height}-{theme}"
        assert svg.assertion(name=picture) == await still(pilot, svg.recorded(picture))


async def test_drive(svg, isolated_saves, optimal_qtable):
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves, qtable=optimal_qtable))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("up", "left", "down", "down", "p", "up")
        await pictures(pilot, svg, "drive")


async def test_learn(svg, isolated_saves):
    app = TaxiApp(LearnSettings(saves=isolated_saves, config=preset("tutorial", seed=0)))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press(*["n"] * 30)
        await pictures(pilot, svg, "learn")


async def lesson_pictures(svg, saves, materials, pages: range, monkeypatch) -> None:
    # A page's plot is shown as its place and size, not plotext's drawing: its tick labels differ
    # from run to run at the same size (textual-plotext#5). The curves screen's pictures and tests
    # check the plots themselves.
    for plot in (CurvesPlot, RunsPlot):
        monkeypatch.setattr(plot, "render", lambda self: Text(f"[a plot, {self.size.width}x{self.size.height}]"))
    app = TaxiApp(PlaySettings(saves=saves))
    async with app.run_test(size=SIZE) as pilot:
        screen = LessonScreen(load_pages(), start=pages.start, materials=materials, clock=FakeClock())
        await app.push_screen(screen)

        def page(index: int):
            async def show(pilot) -> str:
                await screen.action_page(index - screen.index)
                await wait_for(pilot, lambda: screen._live() is not None, f"page {index + 1}")
                return f"lesson-{index + 1:02d}"
            return show

        await pictures(pilot, svg, "lesson", [page(i) for i in pages])


# The lesson in two halves: each half on its own worker.
async def test_lesson_first_pages(svg, isolated_saves, lesson_materials, monkeypatch):
    await lesson_pictures(svg, isolated_saves, lesson_materials, range(6), monkeypatch)


async def test_lesson_last_pages(svg, isolated_saves, lesson_materials, monkeypatch):
    await lesson_pictures(svg, isolated_saves, lesson_materials, range(6, len(load_pages())), monkeypatch)


async def test_compare(svg, isolated_saves, optimal_qtable):
    app = TaxiApp(PlaySettings(saves=isolated_saves))
    async with app.run_test(size=SIZE) as pilot:
        screen = CompareScreen(SideBySide(EnvConfig(), optimal_qtable, 10, 0), clock=FakeClock())
        await app.push_screen(screen)
        screen.board.playing = False
        screen.action_next_episode()
        screen.board.play(8)
        await pictures(pilot, svg, "compare")


async def test_curves(svg, isolated_saves):
    isolated_saves.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, alpha, episodes in (("tutorial", 0.1, 600), ("alpha-1", 1.0, 300)):
        config = replace(preset("tutorial", seed=0, episodes=episodes), preset=None, alpha=Schedule(alpha))
        paths.append(train_and_save(config, isolated_saves, path=isolated_saves / f"{name}.npz").table.path)
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="curves", env=EnvConfig(), chosen=tuple(paths)))
    async with app.run_test(size=SIZE) as pilot:
        await pictures(pilot, svg, "curves")


async def test_quiz(svg, isolated_saves, optimal_qtable):
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="quiz", qtable=optimal_qtable, seed=1))
    async with app.run_test(size=SIZE) as pilot:
        await pictures(pilot, svg, "quiz")
