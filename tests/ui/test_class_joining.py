"""A student joining a class whose presenter has a question open: the name typed while the tab's
app is busy is the name kept (issue 20: under load a tab joined as "Student N"), and then the
open question is shown (a late joiner was never shown it, though the tally waited for them)."""

from __future__ import annotations

from helpers import FakeClock, wait_for
from textual import events
from textual.widgets import Input

from taxi_tui.engine.rl.envs import DEFAULT_ENV_ID
from taxi_tui.engine.teaching.class_db import (
    DB_ENV_VAR,
    SESSION_ENV_VAR,
    ClassDB,
    forget_class_seat,
)
from taxi_tui.engine.teaching.lesson import Materials, Page
from taxi_tui.screens.class_name import ClassNameScreen
from taxi_tui.screens.class_quiz import ClassQuestionScreen
from taxi_tui.screens.lesson import LessonScreen

PAGES = [Page(f"Page {n}", f"Text {n}.", "drive", state=328) for n in range(1, 3)]
ACTIONS = ["South", "North", "East", "West", "Pickup", "Dropoff"]
#: What a browser sends for "clear the field, type Ana, Enter" (the test in Chromium types this).
KEYS = [("end", None), *[("backspace", None)] * 12, ("A", "A"), ("n", "n"), ("a", "a"), ("enter", "\r")]


async def test_a_late_joiner_keeps_the_name_typed_in_a_burst_then_sees_the_open_question(
        make_app, optimal_qtable, tmp_path, monkeypatch):
    db = ClassDB.in_folder(tmp_path)
    db.set_name(db.open_session("teacher"), "Teacher")
    db.set_lead(1, {"env": {"id": DEFAULT_ENV_ID}, "seed": 0})
    question = db.pose(1, 328, DEFAULT_ENV_ID, ACTIONS, [0], [1.0, 0.5, 0.0, 0.0, -9.0, -9.0])
    student = db.open_session("student")
    monkeypatch.setenv(DB_ENV_VAR, str(db.path))
    monkeypatch.setenv(SESSION_ENV_VAR, str(student))
    forget_class_seat()
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        materials = Materials(table=optimal_qtable, comparison={}, hyper=[])
        await app.push_screen(LessonScreen(PAGES, materials=materials, clock=FakeClock()))
        await wait_for(pilot, lambda: isinstance(app.focused, Input), "the name field's focus")
        dialog = app.screen
        assert isinstance(dialog, ClassNameScreen)
        # Each key is posted before the app has handled the one before, as a loaded tab's keys
        # arrive: Textual inserts a letter at once but runs a bound key (backspace, enter) only once
        # the key has bubbled back up to the app, so the letters overtook the backspaces, which then
        # deleted them, and enter kept an empty field ("Student N").
        for key, character in KEYS:
            app.post_message(events.Key(key, character))
        await wait_for(pilot, lambda: app.screen is not dialog, "the name kept")
        assert db.name(student) == "Ana"
        await wait_for(pilot, lambda: isinstance(app.screen, ClassQuestionScreen), "the open question")
        assert app.screen.asked.id == question
        # Its header's title watchers run after its mount: the app ended before them failed on them.
        await pilot.pause()
    forget_class_seat()
    db.close()
