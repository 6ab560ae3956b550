"""Escape goes back to the screen below; on the only screen it does nothing and is not shown (q
quits). It had quit the app: a reflexive second escape, the first one cancelling the state editor,
ended a Learn screen's run in front of a class."""

from __future__ import annotations

import pytest
from helpers import SIZE

from taxi_tui.screens.compare import CompareScreen
from taxi_tui.screens.curves import CurvesScreen
from taxi_tui.screens.learn import LearnScreen
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.screens.quiz import QuizScreen
from taxi_tui.screens.race import RaceScreen
from taxi_tui.screens.replay_viewer import ReplayViewer


@pytest.mark.parametrize("screen", [LessonScreen, CompareScreen, CurvesScreen, RaceScreen, LearnScreen, QuizScreen,
                                    ReplayViewer], ids=lambda s: s.__name__)
def test_no_escape_says_it_quits(screen):
    (escape,) = [b for b in screen.BINDINGS if b.key == "escape"]
    assert "quit" not in escape.tooltip


async def test_escape_on_the_only_screen_keeps_the_app_and_is_not_in_the_footer(isolated_saves):
    from test_learn_screen import learn_app

    app = learn_app(isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        assert isinstance(app.screen, LearnScreen)
        assert "close" not in {b.action for _, b, enabled, _ in app.screen.active_bindings.values() if enabled}
        await pilot.press("e", "escape", "escape")  # the editor opened, cancelled, then a second escape
        await pilot.pause()
        assert app.is_running and isinstance(app.screen, LearnScreen)
