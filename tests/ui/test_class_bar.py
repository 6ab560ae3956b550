"""The class's line on a served lesson at 80 columns: its counts and its keys whole, not cut off."""

from __future__ import annotations

import pytest
from helpers import wait_for
from textual.app import App, ComposeResult

from taxi_tui.engine.teaching.class_db import ClassDB, Seat
from taxi_tui.widgets.class_bar import ClassBar


class BarApp(App):
    def __init__(self, seat: Seat) -> None:
        super().__init__()
        self.seat = seat

    def compose(self) -> ComposeResult:
        yield ClassBar(self.seat)


@pytest.mark.parametrize(("width", "says"), [
    (80, "Presenter · 12 students · 11 following · 3 of 12 answered · a: ask  c: class"),
    (120, "Presenter · 12 students connected · 11 following · 3 of 12 answered · a: ask the class  c: class board"),
])
async def test_the_presenters_line_fits_its_counts_and_keys_in_the_width(tmp_path, width, says):
    db = ClassDB.in_folder(tmp_path)
    teacher = db.open_session("teacher")
    db.set_name(teacher, "Teacher")
    students = [db.open_session("student") for _ in range(12)]
    for n, student in enumerate(students):
        db.set_name(student, f"S{n}")
    db.set_lead(0, {"env": {"id": "Taxi-v4"}, "seed": 0})
    question = db.pose(0, 328, {"id": "Taxi-v4"}, ["South"] * 6, [0], [0.0] * 6)
    for student in students[:3]:
        db.answer(question, student, 0)
    db.set_page(students[0], 0, following=False)
    app = BarApp(Seat(db, teacher, "teacher"))
    async with app.run_test(size=(width, 10)) as pilot:
        bar = app.query_one(ClassBar)
        await wait_for(pilot, lambda: "answered" in str(bar.render()), "the counts")
        bar.poll()
        assert str(bar.render()) == says


async def test_the_line_fits_itself_again_when_the_window_is_resized(tmp_path):
    # A poll of a class file nobody changed reads nothing and says nothing again.
    db = ClassDB.in_folder(tmp_path)
    teacher = db.open_session("teacher")
    db.set_name(teacher, "Teacher")
    db.set_lead(0, {"env": {"id": "Taxi-v4"}, "seed": 0})
    app = BarApp(Seat(db, teacher, "teacher"))
    async with app.run_test(size=(120, 10)) as pilot:
        bar = app.query_one(ClassBar)
        await pilot.pause(0.3)
        assert "a: ask the class" in str(bar.render())
        await pilot.resize_terminal(60, 10)
        await pilot.pause(0.3)  # three polls
        assert str(bar.render()) == "Presenter · 0 students · 0 following · a: ask  c: class"


async def test_a_students_tab_plays_at_the_class_share_and_the_presenters_at_its_own(tmp_path):
    from taxi_tui.engine.pacer import class_ticks_per_second

    db = ClassDB.in_folder(tmp_path)
    teacher = db.open_session("teacher")
    db.set_name(teacher, "Teacher")
    db.set_lead(0, {"env": {"id": "Taxi-v4"}, "seed": 0})
    students = [db.open_session("student") for _ in range(30)]
    db.set_name(students[0], "Ana")
    for role, session in (("student", students[0]), ("teacher", teacher)):
        app = BarApp(Seat(db, session, role))
        app.max_ticks_per_second = 15
        async with app.run_test(size=(120, 10)) as pilot:
            await pilot.pause(0.2)
            expected = class_ticks_per_second(30) if role == "student" else 15
            assert app.max_ticks_per_second == expected < 15 or role == "teacher"
            if role == "student":
                server = ClassDB.in_folder(tmp_path)  # another process's writes, as the server's are
                for student in students[10:]:
                    server.close_session(student)
                await wait_for(pilot, lambda: app.max_ticks_per_second == class_ticks_per_second(10),
                               "the share of a class of ten")


class PagedBarApp(App):
    """The bar as a lesson of ``pages`` pages makes it, noting which pages it is told to follow."""

    def __init__(self, seat: Seat, pages: int) -> None:
        super().__init__()
        self.seat, self.pages, self.led = seat, pages, []

    def compose(self) -> ComposeResult:
        yield ClassBar(self.seat, pages=self.pages)

    def on_class_bar_page_led(self, event: ClassBar.PageLed) -> None:
        self.led.append(event.page)


async def test_a_presenter_back_on_a_shorter_lesson_leads_from_its_own_page(tmp_path):
    # The class file kept the last lesson's page 7; this lesson has 4: the presenter's page 1 is the class's.
    db = ClassDB.in_folder(tmp_path)
    db.set_lead(6, {"env": {"id": "Taxi-v4"}, "seed": 0})
    teacher = db.open_session("teacher")
    app = PagedBarApp(Seat(db, teacher, "teacher"), pages=4)
    async with app.run_test(size=(120, 10)):
        bar = app.query_one(ClassBar)
        bar.showing(0, {"env": {"id": "Taxi-v4"}, "seed": 0})
        assert db.lead().page == 0


async def test_a_class_file_that_fails_is_a_notification_and_the_tab_goes_on(tmp_path, monkeypatch):
    import sqlite3

    db = ClassDB.in_folder(tmp_path)
    db.set_lead(0, {"env": {"id": "Taxi-v4"}, "seed": 0})
    student = db.open_session("student")
    db.set_name(student, "Ana")
    app = PagedBarApp(Seat(db, student, "student"), pages=4)
    async with app.run_test(size=(120, 10)) as pilot:
        bar = app.query_one(ClassBar)

        def full(*args):
            raise sqlite3.OperationalError("database or disk is full")

        monkeypatch.setattr(db, "set_page", full)
        monkeypatch.setattr(db, "lead", full)
        bar.showing(1, {"env": {"id": "Taxi-v4"}, "seed": 0})
        bar._watch.poll()
        bar._watch.poll()  # said once, not at every poll
        await pilot.pause(0.2)
        said = [n.message for n in app._notifications]
        assert app.is_running and len(said) == 1 and "disk is full" in said[0]
