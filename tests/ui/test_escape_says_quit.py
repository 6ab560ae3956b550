"""A screen whose escape quits the app when it is the only screen says so in its key's text (the
help screen shows it): the lesson's said "Close the lesson and go back", and quit."""

from __future__ import annotations

import pytest

from taxi_tui.screens.compare import CompareScreen
from taxi_tui.screens.curves import CurvesScreen
from taxi_tui.screens.learn import LearnScreen
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.screens.quiz import QuizScreen
from taxi_tui.screens.race import RaceScreen


@pytest.mark.parametrize("screen", [LessonScreen, CompareScreen, CurvesScreen, RaceScreen, LearnScreen, QuizScreen],
                         ids=lambda s: s.__name__)
def test_an_escape_that_quits_when_alone_says_so(screen):
    (escape,) = [b for b in screen.BINDINGS if b.key == "escape"]
    assert "quit, when it is the only" in escape.tooltip
