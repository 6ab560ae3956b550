"""The guided lesson as a presenter clicks through it: every page forward and back, one live widget
exercised on each, the board kept as it was left, exploring full screen and coming back."""

from __future__ import annotations

import pytest
from helpers import FakeClock, wait_for
from textual.selection import Selection
from textual.widgets import Markdown, Static

from taxi_tui.engine.rl.envs import decode_state
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.teaching.lesson import Materials, load_pages
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.tables import comparison_rows
from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.learn import LearnScreen
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.widgets.curves_plot import CurvesPlot, RunsPlot
from taxi_tui.widgets.learn_panels import UpdatePanel
from taxi_tui.widgets.lesson_text import LessonText
from taxi_tui.widgets.reward_table import RewardTable
from taxi_tui.widgets.state_panel import StatePanel
from taxi_tui.widgets.stats import StatsPanel
from taxi_tui.widgets.taxi_grid import TaxiGrid

SMALL, LARGE = (80, 24), (200, 55)


def live(screen):
    return screen._live()


def title(screen) -> str:
    return str(screen.query_one("#lesson-title", Static).render())


async def play(screen, pilot, seconds: float = 1.0) -> None:
    """Let the page's board play ``seconds`` of its fake clock."""
    board = screen.board
    for _ in range(int(seconds * 10)):
        board.clock.advance(0.1)
        board.tick()
    await pilot.pause()


async def press(pilot, *keys: str) -> None:
    """Press ``keys`` and let the page's panels follow: its Board says what it did in a message."""
    await pilot.press(*keys)
    await pilot.pause()


async def check_drive(screen, pilot):
    await press(pilot, "right")
    assert screen.session.episode.tally.timesteps == 1
    assert live(screen).query_one(StatsPanel).tally.timesteps == 1


async def check_editor(screen, pilot):
    before = screen.session.episode.state
    await press(pilot, "e", "up", "enter")
    state = screen.session.episode.state
    assert state != before and decode_state(screen.session.env, state).row == decode_state(
        screen.session.env, before).row - 1
    assert live(screen).query_one(StatePanel).state == state


async def check_reward(screen, pilot):
    await press(pilot, "down")
    table = live(screen).query_one(RewardTable)
    assert table.state == screen.session.episode.state == 428  # south of 328, as the page says


async def check_random(screen, pilot):
    assert screen.board.playing
    await play(screen, pilot, 1.0)
    assert screen.session.episode.tally.timesteps > 100  # the page plays fast: 250 steps per second


async def check_learn(screen, pilot):
    await press(pilot, "n", "n", "n")
    assert screen.session.t == 3
    panel = live(screen).query_one(UpdatePanel)
    assert len(panel.updates) == 3 and "Q(" in panel.render().plain


async def check_train(screen, pilot):
    plot = live(screen).query_one(CurvesPlot)
    assert plot.curves is not None and plot.measure == "greedy"
    await pilot.press("space", "n")  # pause, then one greedy step
    assert screen.session.driver == "q" and screen.session.episode.tally.timesteps >= 1
    await pilot.press("g")
    assert plot.measure == "returns"


async def check_map(screen, pilot):
    assert screen.board.map_on and live(screen).query_one(TaxiGrid).policy is not None
    await play(screen, pilot, 1.0)
    assert screen.session.episode >= 10  # whole episodes per step: 20 per second


async def check_compare(screen, pilot):
    text = live(screen).query_one(".lesson-figures", Static).content
    figures = screen.materials.comparison
    rows = comparison_rows([figures["random_unbounded"], figures["q"]], figures["optimum"], short=True,
                           spread_row=True)
    # The table shown is the comparison's figures (eval --json's, see test_compare_screen), cell by cell.
    assert [list(column.cells) for column in text.columns] == [list(column) for column in zip(*rows)]


async def check_hyper(screen, pilot):
    plot = live(screen).query_one(RunsPlot)
    assert len(plot.runs) == 3
    await pilot.press("g")
    assert plot.measure == "returns"


async def check_optimum(screen, pilot):
    text = str(live(screen).query_one(".lesson-figures", Static).content)
    assert "7.93" in text and "13.07" in text and "threshold: 8" in text
    await play(screen, pilot, 2.0)
    assert screen.session.episode.tally.timesteps >= 1


async def check_next(screen, pilot):
    assert screen.session.config.id == "FrozenLake-v1"
    await play(screen, pilot, 1.0)
    assert screen.session.episode.tally.timesteps >= 1 or screen.session.index >= 1


CHECKS = {"drive": check_drive, "editor": check_editor, "reward": check_reward, "random": check_random,
          "learn": check_learn, "train": check_train, "map": check_map, "compare": check_compare,
          "hyper": check_hyper, "optimum": check_optimum, "next": check_next}


@pytest.mark.parametrize("size", [SMALL, LARGE], ids=["80x24", "200x55"])
async def test_every_page_forward_and_back_with_its_board_live(make_app, lesson_materials, size):
    """PageDown and PageUp turn the pages, and the buttons do too, disabled at the edges (they take
    the second page and leave it): one lesson built at each size checks both."""
    app = make_app()
    async with app.run_test(size=size) as pilot:
        screen = LessonScreen(load_pages(), materials=lesson_materials, clock=FakeClock())
        await app.push_screen(screen)
        await pilot.pause()
        pages = screen.pages
        assert [p.live for p in pages] == list(CHECKS)  # the package's lesson has one page of each kind
        assert screen.query_one("#lesson-prev").disabled
        for number, page in enumerate(pages, start=1):
            if number == 2:
                await pilot.click("#lesson-next")
            elif number > 2:
                await pilot.press("pagedown")
            # The page is shown once its live side is (a page built ahead is there before the turn).
            await wait_for(pilot, lambda: screen.index == number - 1 and live(screen) is not None
                           and live(screen).display, f"page {number}")
            assert title(screen) == f"Page {number} of {len(pages)} · {page.title}"
            assert screen.query_one(f"#text-{number - 1}").display
            await CHECKS[page.live](screen, pilot)
        assert screen.query_one("#lesson-next").disabled
        await pilot.press("pagedown")  # past the last page: nothing happens
        assert screen.index == len(pages) - 1
        steps_on_first_page = screen.sessions[0].episode.tally.timesteps
        for number in range(len(pages) - 1, 0, -1):
            if number > 1:
                await pilot.press("pageup")
            else:
                assert not screen.query_one("#lesson-prev").disabled
                await pilot.click("#lesson-prev")
                await wait_for(pilot, lambda: screen.index == 0, "page 1")
            assert title(screen).startswith(f"Page {number} of")
        # The first page's board is as it was left.
        assert screen.sessions[0].episode.tally.timesteps == steps_on_first_page == 1
        assert live(screen).query_one(StatsPanel).tally.timesteps == 1


async def test_a_page_is_left_to_explore_and_the_lesson_resumes_where_it_was(make_app, lesson_materials):
    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        screen = LessonScreen(load_pages(), materials=lesson_materials, clock=FakeClock())
        await app.push_screen(screen)
        await pilot.pause()
        await pilot.press("right", "x")
        await wait_for(pilot, lambda: isinstance(app.screen, DriveScreen), "the drive screen")
        assert app.screen.session is screen.sessions[0]  # the same episode goes on there
        await pilot.press("down")
        await pilot.press("escape")
        await wait_for(pilot, lambda: app.screen is screen, "back to the lesson")
        assert screen.index == 0 and screen.session.episode.tally.timesteps == 2
        assert live(screen).query_one(StatsPanel).tally.timesteps == 2
        # The learning page opens the Learn screen with its learner (reached at once: the pages
        # between are another test's).
        await screen.action_page(4)
        await pilot.press("n", "x")
        await wait_for(pilot, lambda: isinstance(app.screen, LearnScreen), "the Learn screen")
        assert app.screen.session is screen.session and isinstance(screen.session, LearnSession)
        await pilot.press("n", "escape")
        await wait_for(pilot, lambda: app.screen is screen, "back to the lesson")
        assert screen.session.t == 2 and title(screen).startswith("Page 5 of")
        # Escape closes the lesson itself: back to the drive screen it was opened from.
        await pilot.press("escape")
        await wait_for(pilot, lambda: isinstance(app.screen, DriveScreen), "the drive screen")


async def test_pages_that_wait_for_the_tutorials_table_are_built_when_it_is_ready(make_app, lesson_materials):
    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        # Everything but the table is there: the lesson trains it (a second) as it opens.
        waiting = Materials(comparison=lesson_materials.comparison, hyper=lesson_materials.hyper)
        screen = LessonScreen(load_pages(), start=5, materials=waiting, clock=FakeClock())
        await app.push_screen(screen)
        await wait_for(pilot, lambda: bool(live(screen) and live(screen).query(".lesson-board")),
                       "the training page's board", timeout=60)
        assert isinstance(screen.session, DriveSession) and screen.session.qtable is waiting.table
        assert live(screen).query_one(CurvesPlot).curves is not None


async def test_a_teachers_own_pages_are_text_not_markup(make_app, tmp_path, lesson_materials):
    """Both ways a page's text is drawn: by one LessonText (paragraphs, lists), or by Markdown (a
    page with a heading); neither reads the text as markup or lets a control character through."""
    folder = tmp_path / "pages"
    folder.mkdir()
    (folder / "01-mine.md").write_text("---\ntitle: [b]Mine[/b]\nlive: drive\n---\nHello [red]class[/red]\x1b[2J.\n")
    (folder / "02-head.md").write_text("---\ntitle: Two\nlive: drive\n---\n# [b]Head[/b]\n\nHi [red]you[/red]\x1b[2J.\n")
    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        screen = LessonScreen(load_pages(folder), materials=lesson_materials, clock=FakeClock())
        await app.push_screen(screen)
        await pilot.pause()
        assert title(screen) == "Page 1 of 2 · [b]Mine[/b]"
        text = screen.query_one(LessonText)
        assert "[red]class[/red]" in text.source and "\x1b" not in text.source
        assert "Hello [red]class[/red][2J." in text.get_selection(Selection(None, None))[0]
        await pilot.press("pagedown")
        await wait_for(pilot, lambda: screen.query(Markdown), "page 2's Markdown")
        markdown = screen.query_one(Markdown)
        assert "[red]you[/red]" in markdown.source and "\x1b" not in markdown.source


async def test_the_lesson_opened_again_reuses_what_it_computed(make_app, lesson_materials):
    """h, esc, h: the second lesson has the first one's table, comparison and runs (it once computed
    them all again: seconds before the pages that show them could be drawn)."""
    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        first = app.lesson_materials()
        first.table, first.comparison, first.hyper = (lesson_materials.table, lesson_materials.comparison,
                                                      lesson_materials.hyper)
        for _ in range(2):
            await pilot.press("h")
            await wait_for(pilot, lambda: isinstance(app.screen, LessonScreen), "the lesson")
            assert app.screen.materials is first
            await pilot.press("escape")
            await wait_for(pilot, lambda: isinstance(app.screen, DriveScreen), "back to the drive screen")


async def test_the_cliffs_drive_page_offers_no_pickup_or_dropoff(make_app):
    """The lesson's board keys are Taxi's: on the cliff p and d were in the footer and did nothing."""
    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        screen = LessonScreen(load_pages(lesson="cliff"), materials=Materials(), clock=FakeClock())
        await app.push_screen(screen)
        def shown() -> set[str]:
            return {ab.binding.action for ab in screen.active_bindings.values() if ab.binding.show}

        await wait_for(pilot, lambda: screen.board is not None and "toggle_map" in shown(), "the cliff's board keys")
        assert not shown() & {"pickup", "dropoff"}


async def test_the_training_page_opens_train_on_the_tutorials_hyperparameters(make_app, lesson_materials):
    # The page is about alpha 0.1, gamma 0.6, epsilon 0.1: Train opened on the env's default preset
    # (alpha 1, epsilon 0.95 for Taxi) in front of the class.
    from textual.widgets import Select

    from taxi_tui.screens.train import TrainScreen

    app = make_app()
    async with app.run_test(size=SMALL) as pilot:
        screen = LessonScreen(load_pages(), start=5, materials=lesson_materials, clock=FakeClock())
        await app.push_screen(screen)
        await wait_for(pilot, lambda: screen.board is not None, "the training page's board")
        await pilot.press("x")
        await wait_for(pilot, lambda: isinstance(app.screen, TrainScreen), "the Train screen")
        await pilot.pause()
        assert app.screen.query_one("#preset", Select).value == "tutorial"
