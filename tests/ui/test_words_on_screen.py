"""What a class sees whole (issue 18): the lesson's text reachable by key at 80x24, the footer's last
cell, the seed and the goal at 80 columns, the compare table's name, the curves table's last
column, help without a legend where there is no grid, "1 penalty"."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from helpers import SIZE, FakeClock, wait_for
from rich.console import Console
from textual.app import App
from textual.screen import Screen
from textual.widgets import DataTable

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.qlearning import Curves, preset
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.tables import comparison_rows
from taxi_tui.screens.curves import COLUMNS
from taxi_tui.engine.teaching.lesson import load_pages
from taxi_tui.engine.training import train_and_save
from taxi_tui.screens.help import HelpScreen, key_displays
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.settings import TeachSettings
from taxi_tui.widgets.banner import EpisodeBanner
from taxi_tui.widgets.bindings import declared_bindings
from taxi_tui.widgets.curves_plot import CurvesPlot, RunsPlot
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.learn_panels import LearnStats
from taxi_tui.widgets.legend import GridLegend
from taxi_tui.widgets.lesson_board import LessonBoard
from taxi_tui.widgets.status_bar import StatusBar

SMALL = (80, 24)


def lines_of(renderable, width: int) -> list[str]:
    console = Console(width=width, record=True, color_system=None)
    console.print(renderable)
    return console.export_text().splitlines()


async def test_the_lesson_at_80x24_scrolls_by_key_and_its_tables_labels_stay_whole(make_app, lesson_materials):
    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        screen = LessonScreen(load_pages(), materials=lesson_materials, clock=FakeClock())
        await app.push_screen(screen)
        await wait_for(pilot, lambda: screen.board is not None, "page 1's board")
        text = screen.query_one("#text-0")
        assert text.max_scroll_y > 0  # the page is longer than its room at 80x24
        await pilot.press("j")
        await pilot.pause()
        assert text.scroll_y > 0
        await pilot.press("k")
        await pilot.pause()
        assert text.scroll_y == 0
        # The palette's key ends the line, in full: no key drawn under it.
        bar = screen.query_one(KeyBar)
        assert bar.render().plain.rstrip().endswith("^p palette") and bar.drawn[-1].action == "command_palette"
        faster = next(b for b in declared_bindings(LessonBoard) if b.action == "faster")
        assert key_displays(app, faster) == ["+", "="]
        await screen.action_page(7)
        await wait_for(pilot, lambda: screen.query("#live-7 .lesson-figures")
                       and screen.query_one("#live-7 .lesson-figures").content_size.width, "page 8's figures")
        figures = screen.query_one("#live-7 .lesson-figures")
        shown = lines_of(figures.content, figures.content_size.width)
        for label, *_ in comparison_rows([lesson_materials.comparison["q"]], None, short=True, spread_row=True):
            assert any(line.lstrip().startswith(label.lstrip()) for line in shown), (label, shown)


async def test_the_drive_screen_at_80_columns_keeps_the_seed_and_the_goal(make_app):
    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        await pilot.pause()
        bar = app.screen.query_one(StatusBar)
        bar.driver, bar.agent = "Q-agent (qtable-taxi-v4-custom-seed1-20261217-181018.npz)", True
        await pilot.pause()
        status = bar.render().plain
        assert "Seed 0" in status and len(status) <= bar.content_size.width
        # A name said shorter before one cut short: "epsilon-gr…" said less than "ε-greedy".
        bar.driver, bar.seed = "epsilon-greedy agent", 1677936353
        await pilot.pause()
        status = bar.render().plain
        assert "Driver ε-greedy · " in status and "Seed 1677936353" in status and "…" not in status
        assert "-10" in bar.app.screen.query_one(EpisodeBanner).render().plain
        # Help explains the grid where there is one, and not over a screen without one (the Train screen).
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen) and app.screen.query(GridLegend)
        await pilot.press("escape")
        await app.push_screen(Screen())
        app.action_help()
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen) and not app.screen.query(GridLegend)


async def test_compare_names_its_table_and_counts_every_fast_forwarded_step(isolated_saves, optimal_qtable):
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="compare", qtable=optimal_qtable, episodes=2, seed=0))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        screen.board.playing = False
        title = screen.query_one("#board-q .side-title")
        assert optimal_qtable.name in title.render().plain.splitlines()
        assert title.content_size.width >= max(map(len, title.render().plain.splitlines()))
        await pilot.press("f")
        note = str(screen.query_one("#compare-note").content)
        assert f"{screen.side.fast_forwarded:,} in all" in note


async def test_the_curves_table_shows_its_last_column_and_an_exact_greedy_return(isolated_saves):
    isolated_saves.mkdir(parents=True, exist_ok=True)
    chosen = []
    for name, episodes in (("short", 200), ("long", 400)):
        config = replace(preset("tutorial", seed=0, episodes=episodes), preset=None, alpha=Schedule(1.0))
        chosen.append(train_and_save(config, isolated_saves, path=isolated_saves / f"{name}.npz").table.path)
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="curves", env=EnvConfig(), chosen=tuple(chosen)))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        grid = app.screen.query_one(DataTable)
        assert grid.virtual_size.width <= grid.scrollable_content_region.width
        assert str(grid.get_row_at(0)[COLUMNS.index("greedy return")]).endswith("exact")
        await pilot.press("x")
        assert app.screen.query_one(RunsPlot).share
        # At 80x24 the table scrolls sideways: the results come first, in view beside the run's name.
        await pilot.resize_terminal(80, 24)
        await pilot.pause()
        results = COLUMNS.index("optimal") + 1
        shown = sum(column.get_render_width(grid) for column in list(grid.columns.values())[:results])
        assert shown <= grid.scrollable_content_region.width


class StatsApp(App):
    def compose(self):
        yield LearnStats(("penalty", "penalties"))


async def test_one_penalty_is_one_penalty():
    app = StatsApp()
    async with app.run_test(size=(60, 12)) as pilot:
        stats = app.query_one(LearnStats)
        stats.last = (-12.0, 3, 1)
        await pilot.pause()
        shown = "\n".join(row.plain for row in stats.rows())
        assert "1 penalty" in shown and "penalties" not in shown and "3 steps" in shown


class NarrowPlotApp(App):
    CSS = "CurvesPlot { width: 40; height: 12; }"

    def compose(self):
        yield CurvesPlot(optimum=7.93)


async def test_a_narrow_plot_keeps_a_title_that_fits():
    """plotext draws no title at all where it does not fit: at 80x24 some plots had none."""
    app = NarrowPlotApp()
    async with app.run_test(size=(60, 14)) as pilot:
        plot = app.query_one(CurvesPlot)
        returns = np.linspace(-200, 8, 1000)
        plot.curves = Curves(returns, np.full(1000, 13.0), np.zeros(1000), greedy_episodes=np.array([500, 1000]),
                             greedy_returns=np.array([-3.0, 7.93]))
        for measure in ("returns", "greedy"):
            plot.measure = measure
            await pilot.pause()
            title = plot.render().plain.splitlines()[0].strip()
            assert title.startswith("return per episode" if measure == "returns" else "greedy return (exact)")
