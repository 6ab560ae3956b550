"""The page built beforehand waits laid out, unseen and out of the keys' reach: turning to it moves
it into place, with nothing of it sized (and so laid out and drawn) again."""

from __future__ import annotations

from helpers import FakeClock, wait_for

from taxi_tui.engine.teaching.lesson import Materials, Page
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.widgets import lesson_deck

#: Three pages of the cheapest kind (a board to drive): the deck's staging, not the pages, is tested.
PAGES = [Page(f"Page {n}", f"Text {n}.", "drive", state=328) for n in range(1, 4)]


def sizes(widget) -> dict:
    return {node: node.size for node in (widget, *widget.query("*"))}


async def test_the_next_page_waits_laid_out_and_unseen_and_the_turn_sizes_nothing(make_app, optimal_qtable,
                                                                                     monkeypatch):
    monkeypatch.setattr(lesson_deck, "PREBUILD_AFTER", 3600.0)  # built here, when the test says
    monkeypatch.setattr(lesson_deck, "DRAW_STAGED_AFTER", 0.1)
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen = LessonScreen(PAGES, materials=Materials(table=optimal_qtable, comparison={}, hyper=[]),
                              clock=FakeClock())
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
        assert app.export_screenshot() == seen  # nothing of it seen
        await pilot.pause(0.2)  # its lines drawn ahead
        assert app.export_screenshot() == seen
        assert not set(staged.query("*")) & set(screen.focus_chain)  # nor its keys in reach
        before = sizes(staged)
        await pilot.press("pagedown")
        await wait_for(pilot, lambda: screen.index == 1 and app.screen.focused is staged.board, "the turn")
        await pilot.pause()
        assert sizes(staged) == before and staged.region.y == deck.region.y
