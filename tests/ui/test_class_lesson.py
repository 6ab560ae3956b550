"""The lesson served to a class, in one app: a student's tab follows the presenter's page (written
to the class file as the presenter's tab writes it), leaves with f and comes back, answers a posed
question with one key and sees the reveal; then the presenter's tab leads, asks the class and sees
the tally, and opens the class board."""

from __future__ import annotations

import gc

import pytest
from helpers import FakeClock, wait_for
from textual.widgets import DataTable, Input

from taxi_tui.engine.rl.envs import DEFAULT_ENV_ID, EnvConfig
from taxi_tui.engine.teaching.class_db import (
    DB_ENV_VAR,
    SESSION_ENV_VAR,
    ClassDB,
    forget_class_seat,
)
from taxi_tui.engine.teaching.lesson import Materials, Page
from taxi_tui.screens.class_board import ClassBoardScreen
from taxi_tui.screens.class_name import ClassNameScreen
from taxi_tui.screens.class_quiz import ClassQuestionScreen, ClassTallyScreen
from taxi_tui.screens.lesson import LessonScreen
from taxi_tui.widgets.class_bar import ClassBar

ENV = DEFAULT_ENV_ID
#: Five pages of the cheapest kind (a board to drive): the class's moves, not the pages, are tested.
PAGES = [Page(f"Page {n}", f"Text {n}.", "drive", state=328) for n in range(1, 6)]
ACTIONS = ["South", "North", "East", "West", "Pickup", "Dropoff"]


@pytest.fixture
def seated(tmp_path, monkeypatch):
    """``seat(role)``: a row in a class file, and this process's seat in it."""
    db = ClassDB.in_folder(tmp_path)

    def seat(role: str) -> int:
        session = db.open_session(role)
        monkeypatch.setenv(DB_ENV_VAR, str(db.path))
        monkeypatch.setenv(SESSION_ENV_VAR, str(session))
        forget_class_seat()
        return session

    yield db, seat
    forget_class_seat()
    gc.unfreeze()  # a student's tab froze what it held: the tests after this one collect as usual


def bar_text(screen) -> str:
    return str(screen.query_one(ClassBar).render())


async def test_a_student_follows_answers_and_the_presenter_leads_and_tallies(make_app, optimal_qtable, seated):
    db, seat = seated
    teacher = db.open_session("teacher")
    db.set_name(teacher, "Teacher")
    db.set_lead(2, {"env": {"id": ENV}, "seed": 0})
    # Nothing for the pages to wait for (their kind shows none of it): no training behind the test.
    materials = Materials(table=optimal_qtable, comparison={}, hyper=[])
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        student = seat("student")
        screen = LessonScreen(PAGES, materials=materials, clock=FakeClock())
        await app.push_screen(screen)
        # A late joiner: asked for a name, and on the presenter's page.
        await wait_for(pilot, lambda: isinstance(app.screen, ClassNameScreen), "the name prompt")
        app.screen.query_one(Input).value = "Ana\x1b[31m"
        await pilot.press("enter")
        await wait_for(pilot, lambda: app.screen is screen and screen.index == 2, "the presenter's page")
        # The bar says the name at its next poll (a quarter of a second).
        await wait_for(pilot, lambda: "Ana [31m · following" in bar_text(screen), "the name on the bar")
        assert db.name(student) == "Ana [31m" and "Ana [31m · following the teacher" in bar_text(screen)
        # The presenter's keys do nothing on a student's tab.
        await pilot.press("a", "c")
        assert db.lead().question is None and app.screen is screen
        # The presenter turns the page: the tab follows; its own page keys are the presenter's.
        db.set_lead(4, {"env": {"id": ENV}, "seed": 0})
        await wait_for(pilot, lambda: screen.index == 4, "the page the presenter turned to")
        await pilot.press("pagedown")
        assert screen.index == 4 and db.report()["sessions"][1]["page"] == 5
        # f: on its own, it turns its own pages; f again: back on the presenter's.
        await pilot.press("f", "pageup")
        await wait_for(pilot, lambda: screen.index == 3, "its own page")
        assert not db.report()["sessions"][1]["following"] and "on your own" in bar_text(screen)
        await pilot.press("f")
        await wait_for(pilot, lambda: screen.index == 4, "back on the presenter's page")
        # A question: shown, answered with one key, revealed.
        question = db.pose(4, 328, {"id": ENV}, ACTIONS, [0], [1.0, 0.5, 0.0, 0.0, -9.0, -9.0])
        await wait_for(pilot, lambda: isinstance(app.screen, ClassQuestionScreen), "the question")
        # The bar and the question's screen listen to one watch of the file (inotify's are few).
        await wait_for(pilot, lambda: app.screen._watch.watching, "the question's watch")
        assert app.screen._watch._rings is screen.class_bar._watch._rings
        await pilot.press("down")
        assert db.my_answer(question, student) == 0
        db.reveal(question)
        await wait_for(pilot, lambda: "Right: you said South" in str(app.screen.query_one("#class-quiz-verdict").render()),
                       "the reveal")
        db.put_away()
        await wait_for(pilot, lambda: app.screen is screen, "the question put away")
        app.pop_screen()

        # The presenter's tab: it lands on the class's page, leads, asks and tallies.
        seat("teacher")
        presenter = LessonScreen(PAGES, materials=materials, clock=FakeClock())
        await app.push_screen(presenter)
        await wait_for(pilot, lambda: presenter.index == 4, "the presenter's tab on the class's page")
        await pilot.press("pageup")
        await wait_for(pilot, lambda: db.lead().page == 3, "the class led to page 4")
        assert db.lead().settings["env"]["id"] == ENV
        await wait_for(pilot, lambda: "1 student connected · 0 following" in bar_text(presenter), "the counts")
        await pilot.press("a")
        await wait_for(pilot, lambda: isinstance(app.screen, ClassTallyScreen), "the tally")
        asked = db.lead().question
        db.answer(asked, student, 3)
        await wait_for(pilot, lambda: "1 of 1 answered" in str(app.screen.query_one("#class-quiz-verdict").render()),
                       "the tally of one answer")
        await pilot.press("r")
        assert db.question(asked).revealed and app.screen.query_one("#class-quiz-q").values is not None
        await pilot.press("escape")
        assert db.lead().question is None
        await pilot.press("c")
        await wait_for(pilot, lambda: isinstance(app.screen, ClassBoardScreen), "the class board")
        table = app.screen.query_one(DataTable)
        assert table.row_count == 1 and str(table.get_row_at(0)[0]) == "Ana [31m"


#: A board that learns (its rewards are what a teacher edits: x opens it full screen, where the
#: Learn screen's rewards field changes the same session), then one to drive.
SETTINGS_PAGES = [Page("Learning", "Text.", "learn"), Page("Driving", "Text.", "drive", state=328)]


def settings(rewards: dict, seed: int = 0) -> dict:
    return {"env": EnvConfig(rewards=rewards).to_json(), "seed": seed}


async def test_the_presenters_board_settings_reach_the_followers_not_a_student_on_their_own(
        make_app, optimal_qtable, seated):
    db, seat = seated
    materials = Materials(table=optimal_qtable, comparison={}, hyper=[])
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        # The presenter's learner takes other rewards (as the Learn screen's field gives them): the
        # class file has them at the bar's next poll, the page and the question posed unchanged.
        seat("teacher")
        presenter = LessonScreen(SETTINGS_PAGES, materials=materials, clock=FakeClock())
        await app.push_screen(presenter)
        await wait_for(pilot, lambda: db.lead() is not None and presenter.session is not None, "the presenter's page")
        asked = db.pose(0, 328, {"id": ENV}, ACTIONS, [0], [0.0] * 6)
        presenter.session.set_rewards({"delivery": 30.0})
        await wait_for(pilot, lambda: db.lead().settings["env"].get("rewards") == {"delivery": 30.0},
                       "the edited rewards in the class file")
        assert db.lead().page == 0 and db.lead().question == asked
        app.pop_screen()

        # A student's tab on the page the presenter shows: its board runs on the presenter's
        # rewards and seed, and its line says so.
        db.set_lead(1, settings({"delivery": 30.0}, seed=3))
        db.set_name(seat("student"), "Ana")
        gc.unfreeze()
        screen = LessonScreen(SETTINGS_PAGES, start=1, materials=materials, clock=FakeClock())
        await app.push_screen(screen)
        said = "the teacher's rewards step=-1 delivery=30 illegal=-10, seed 3"
        await wait_for(pilot, lambda: said in bar_text(screen), "the line saying so")
        assert screen.session.config.rewards == {"delivery": 30.0} and screen.session.seed == 3
        # The tab's built pages are kept out of the collector's rounds (a full one fell on a turn).
        assert gc.get_freeze_count() > 0
        # The presenter changes them on the page they share: the board follows.
        db.set_settings(settings({"delivery": 40.0}))
        await wait_for(pilot, lambda: "the teacher's rewards step=-1 delivery=40 illegal=-10 ·" in bar_text(screen),
                       "the new rewards")
        assert screen.session.config.rewards == {"delivery": 40.0} and screen.session.seed == 0
        # On their own (f), the student keeps theirs; back (f), they take the presenter's.
        await pilot.press("f")
        db.set_settings(settings({"illegal": -20.0}, seed=5))
        screen.class_bar.poll()
        await pilot.pause()
        assert screen.session.config.rewards == {"delivery": 40.0} and "on your own" in bar_text(screen)
        await pilot.press("f")
        await wait_for(pilot, lambda: "illegal=-20, seed 5" in bar_text(screen), "the presenter's settings, back")
        assert screen.session.config.rewards == {"illegal": -20.0} and screen.session.seed == 5


async def ana_follows(app, pilot, db, seat, table) -> LessonScreen:
    """A presenter on page 1, and this tab a student named Ana following them: the lesson, its bar drawn."""
    db.set_name(db.open_session("teacher"), "Teacher")
    db.set_lead(0, {"env": {"id": ENV}, "seed": 0})
    db.set_name(seat("student"), "Ana")
    screen = LessonScreen(PAGES, materials=Materials(table=table, comparison={}, hyper=[]), clock=FakeClock())
    await app.push_screen(screen)
    await wait_for(pilot, lambda: "Ana · following" in bar_text(screen), "the student's bar")
    return screen


async def test_a_follower_reads_nothing_until_the_presenter_rings_and_turns_at_the_ring(
        make_app, optimal_qtable, seated, monkeypatch):
    from taxi_tui.widgets import class_watch

    monkeypatch.setattr(class_watch, "SLOW_POLL_SECONDS", 600.0)  # no poll within the test: only the ring
    db, seat = seated
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen = await ana_follows(app, pilot, db, seat, optimal_qtable)
        bar = screen.query_one(ClassBar)
        assert bar._watch.watching
        await pilot.pause(0.3)  # the tab's own row written
        statements = []
        bar.db.db.set_trace_callback(statements.append)
        db.set_page(db.open_session("student"), 0, True)  # another student's row: no ring
        await pilot.pause(0.35)
        assert statements == [], statements
        assert getattr(app, "ticks_held_until", 0.0) == 0.0
        db.set_lead(1, {"env": {"id": ENV}, "seed": 0})
        await wait_for(pilot, lambda: screen.index == 1, "the page the presenter turned to", timeout=3.0)
        assert any(s.startswith("SELECT") for s in statements)
        assert app.ticks_held_until > 0.0  # the ring held the agents' ticks for the turn
        bar.db.db.set_trace_callback(None)
    assert not [key for key in class_watch._rings if key[0] == db.signal]  # closed with the app


async def test_a_follower_that_cannot_watch_polls_and_reads_no_row_until_another_tab_writes(
        make_app, optimal_qtable, seated, monkeypatch):
    monkeypatch.setattr(ClassDB, "watch", lambda self: None)  # no inotify here (another system, or none left)
    db, seat = seated
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen = await ana_follows(app, pilot, db, seat, optimal_qtable)
        bar = screen.query_one(ClassBar)
        assert not bar._watch.watching
        await pilot.pause(0.3)
        statements = []
        bar.db.db.set_trace_callback(statements.append)
        await pilot.pause(0.35)  # three polls or more
        assert statements and set(statements) == {"PRAGMA data_version"}
        db.set_lead(1, {"env": {"id": ENV}, "seed": 0})
        await wait_for(pilot, lambda: screen.index == 1, "the page the presenter turned to")
        assert any(s.startswith("SELECT") for s in statements)
        bar.db.db.set_trace_callback(None)


async def test_escape_keeps_a_class_tab_and_says_that_q_quits(make_app, optimal_qtable, seated, monkeypatch):
    # The lesson is a served tab's only screen: escape (pressed to close a question, twice) ended it.
    monkeypatch.setattr(LessonScreen, "stacked", property(lambda self: False))
    db, seat = seated
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        screen = await ana_follows(app, pilot, db, seat, optimal_qtable)
        await pilot.press("escape")
        await pilot.pause()
        assert app.is_running and app.screen is screen
        assert any("q quits" in n.message for n in app._notifications)
