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
    question = db.pose(1, 328, {"id": DEFAULT_ENV_ID}, ACTIONS, [0], [1.0, 0.5, 0.0, 0.0, -9.0, -9.0])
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


async def test_a_question_about_a_lake_of_the_lessons_own_map_shows_that_map(make_app, tmp_path):
    # A question kept only its env's id: an 8x8 lake's state 40 was no state of the 4x4 one made again.
    from taxi_tui.engine.teaching.class_db import Seat
    from taxi_tui.widgets.taxi_grid import TaxiGrid

    db = ClassDB.in_folder(tmp_path)
    db.set_lead(0, {"env": {"id": "FrozenLake-v1"}, "seed": 0})
    lake = {"id": "FrozenLake-v1", "kwargs": {"map_name": "8x8", "is_slippery": False}}
    question = db.question(db.pose(0, 40, lake, ACTIONS[:4], [1], [0.0] * 4))
    student = db.open_session("student")
    db.set_name(student, "Ana")
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        await app.push_screen(ClassQuestionScreen(Seat(db, student, "student"), question))
        await pilot.pause()
        grid = app.screen.query_one(TaxiGrid)
        assert (grid.grid.rows, grid.grid.cols) == (8, 8) and app.screen.sub_title == "FrozenLake-v1, state 40"


async def test_the_class_board_stays_where_the_presenter_scrolled_it(make_app, tmp_path):
    # It read the class each second and began again at the top: the rows below the first screenful
    # could not be read on a projector.
    from textual.widgets import DataTable

    from taxi_tui.engine.teaching.class_db import Seat
    from taxi_tui.screens.class_board import ClassBoardScreen

    db = ClassDB.in_folder(tmp_path)
    teacher = db.open_session("teacher")
    for n in range(40):
        db.set_name(db.open_session("student"), f"S{n}")
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        board = ClassBoardScreen(Seat(db, teacher, "teacher"))
        await app.push_screen(board)
        await pilot.pause()
        table = board.query_one(DataTable)
        table.move_cursor(row=30)
        await pilot.pause()
        scrolled = table.scroll_y
        db.set_page(db.open_session("student"), 2, following=False)  # the class changed: the rows are made again
        board.refresh_board()
        await pilot.pause()
        await pilot.pause()
        assert table.row_count == 41 and table.cursor_row == 30 and scrolled > 0 and table.scroll_y == scrolled
