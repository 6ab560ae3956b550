"""A student's name, typed while the tab's app is busy: the keys reach the field all at once, and
the name kept is the one typed (issue 20: under load a tab joined as "Student N")."""

from __future__ import annotations

from helpers import wait_for
from textual import events
from textual.widgets import Input

from taxi_tui.engine.teaching.class_db import ClassDB, Seat
from taxi_tui.screens.class_name import ClassNameScreen

#: What a browser sends for "clear the field, type Ana, Enter" (the test in Chromium types this).
KEYS = [("end", None), *[("backspace", None)] * 12, ("A", "A"), ("n", "n"), ("a", "a"), ("enter", "\r")]


async def test_a_name_typed_in_one_burst_is_the_name_kept(make_app, tmp_path):
    db = ClassDB.in_folder(tmp_path)
    session = db.open_session("student")
    app = make_app()
    async with app.run_test(size=(120, 40)) as pilot:
        dialog = ClassNameScreen(Seat(db, session, "student"))
        await app.push_screen(dialog)
        await wait_for(pilot, lambda: isinstance(app.focused, Input), "the name field's focus")
        # Each key is posted before the app has handled the one before, as a loaded tab's keys
        # arrive: Textual inserts a letter at once but runs a bound key (backspace, enter) only once
        # the key has bubbled back up to the app, so the letters overtook the backspaces, which then
        # deleted them, and enter kept an empty field ("Student N").
        for key, character in KEYS:
            app.post_message(events.Key(key, character))
        await wait_for(pilot, lambda: app.screen is not dialog, "the name kept")
        assert db.name(session) == "Ana"
    db.close()
