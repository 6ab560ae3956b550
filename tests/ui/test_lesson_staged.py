"""The page built beforehand waits laid out, unseen and out of the keys' reach: turning to it moves
it into place, with nothing of it sized (and so laid out and drawn) again."""

from __future__ import annotations

import pytest
from helpers import FakeClock, wait_for
from textual.screen import ModalScreen

from taxi_tui.engine.teaching.lesson import Materials, Page
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.widgets import lesson_deck

#: Three pages of the cheapest kind (a board to drive): the deck's staging, not the pages, is tested.
PAGES = [Page(f"Page {n}", f"Text {n}.", "drive", state=328) for n in range(1, 4)]


def lesson(optimal_qtable, pages=PAGES) -> LessonScreen:
    return LessonScreen(pages, materials=Materials(table=optimal_qtable, comparison={}, hyper=[]), clock=FakeClock())


def sizes(widget) -> dict:
    return {node: node.size for node in (widget, *widget.query("*"))}


async def show_staged(app, pilot, optimal_qtable):
    """The lesson on its first page, the next one built beforehand: (the screen, the staged page,
    the screen as it was before that page was built)."""
    screen = lesson(optimal_qtable)
    await app.push_screen(screen)
    deck = screen._deck
    await wait_for(pilot, lambda: deck.live(0) is not None and deck.live(0).board is not None
                   and deck.live(0).size.height > 0, "the first page")
    await pilot.pause()
    seen = app.export_screenshot()
    await deck._prebuild(1)
    staged = deck.live(1)
    await wait_for(pilot, lambda: staged.size == deck.live(0).size, "the next page laid out", timeout=3)
    await pilot.pause()
    return screen, staged, seen


@pytest.fixture
def staging(monkeypatch):
    monkeypatch.setattr(lesson_deck, "PREBUILD_AFTER", 3600.0)  # built here, when the test says
    monkeypatch.setattr(lesson_deck, "DRAW_STAGED_AFTER", 0.1)


async def test_the_next_page_waits_laid_out_and_unseen_and_the_turn_sizes_nothing(make_app, optimal_qtable,
                                                                                     staging):
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen, staged, seen = await show_staged(app, pilot, optimal_qtable)
        deck = screen._deck
        assert app.export_screenshot() == seen  # nothing of it seen
        await pilot.pause(0.2)  # its lines drawn ahead
        assert app.export_screenshot() == seen
        assert not set(staged.query("*")) & set(screen.focus_chain)  # nor its keys in reach
        before = sizes(staged)
        await pilot.press("pagedown")
        await wait_for(pilot, lambda: screen.index == 1 and app.screen.focused is staged.board, "the turn")
        await pilot.pause()
        assert sizes(staged) == before and staged.region.y == deck.region.y


async def test_the_turn_sends_the_page_and_not_the_whole_screen_again(make_app, optimal_qtable, staging):
    # Textual repaints the whole screen at each change of focus, and the turn focuses the new
    # page's board: a second frame, of every line, after the one that showed the page.
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen, staged, _ = await show_staged(app, pilot, optimal_qtable)
        await pilot.pause(0.2)
        frames = []
        display = app._display  # a probe of what reaches the terminal, as bench_ui's

        def counted(shown, update) -> None:
            if update is not None:
                frames.append(type(update).__name__)
            display(shown, update)

        app._display = counted
        await pilot.press("pagedown")
        await wait_for(pilot, lambda: screen.index == 1 and app.screen.focused is staged.board, "the turn")
        await pilot.pause(0.2)
        assert frames and "LayoutUpdate" not in frames, frames  # no frame of the whole screen



async def test_nothing_is_built_ahead_while_a_screen_is_over_the_lesson(make_app, optimal_qtable, monkeypatch):
    # Sixty students join at once, each asked a name over the lesson: their first screens first.
    monkeypatch.setattr(lesson_deck, "PREBUILD_AFTER", 0.1)
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen = lesson(optimal_qtable)
        await app.push_screen(screen)
        deck = screen._deck
        await app.push_screen(ModalScreen())
        await pilot.pause(0.4)
        assert deck.live(1) is None
        app.pop_screen()
        await wait_for(pilot, lambda: deck.live(1) is not None, "the next page built once the lesson is back")


async def test_the_turn_draws_no_line_of_the_staged_page_nor_of_the_switchers_again(make_app, optimal_qtable,
                                                                                  staging):
    # Moving the staged page into place is a change of where, not of what: Textual's style setters
    # had every line of the page (and of both switchers, as their page changed) drawn again.
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen, staged, _ = await show_staged(app, pilot, optimal_qtable)
        await pilot.pause(0.2)
        deck = screen._deck
        watched = [deck.query_one("#live"), deck.query_one("#lesson-texts"), staged, deck.query_one("#text-1")]
        drawn = []
        for widget in watched:
            def counted(y, widget=widget, inner=widget.render_line):
                drawn.append(widget)
                return inner(y)
            widget.render_line = counted
        await pilot.press("pagedown")
        await wait_for(pilot, lambda: screen.index == 1 and app.screen.focused is staged.board, "the turn")
        await pilot.pause(0.2)
        assert drawn == [], {w.id for w in drawn}


@pytest.mark.parametrize("in_class", [True, False])
async def test_a_students_tab_builds_the_page_after_an_agents_page_with_it(make_app, optimal_qtable, staging,
                                                                           in_class):
    # The agent's page plays on every tab of the class: the page after it is built before it comes.
    pages = [PAGES[0], Page("Random", "Text.", "random", state=328), PAGES[2]]
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen = lesson(optimal_qtable, pages)
        await app.push_screen(screen)
        deck = screen._deck
        deck.ahead_of_agents = in_class
        await wait_for(pilot, lambda: deck.live(0) is not None and deck.live(0).board is not None, "the first page")
        await deck._prebuild(1)
        assert deck._staged == 1
        if not in_class:
            assert deck.live(2) is None
            return
        after = deck.live(2)
        assert after is not None and after.board is not None and not after.display and not after.staged
        deck.prebuild_after = 0.1
        await pilot.press("pagedown")
        await wait_for(pilot, lambda: screen.index == 1 and deck._staged == 2, "the page after it staged", timeout=3)
