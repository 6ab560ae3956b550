"""The presenter's rings beside the class file: a follower's watch wakes at a ring and only then."""

from __future__ import annotations

import os
import select
import sys

import pytest

from taxi_tui.engine.teaching import class_signal
from taxi_tui.engine.teaching.class_db import ClassDB

pytestmark = pytest.mark.skipif(sys.platform != "linux", reason="inotify is Linux's")


def readable(watch, seconds: float = 0.5) -> bool:
    return bool(select.select([watch], [], [], seconds)[0])


def test_the_presenters_page_rings_the_watch_and_a_students_row_does_not(tmp_path):
    db = ClassDB.in_folder(tmp_path)
    watch = db.watch()
    try:
        assert watch is not None and not readable(watch, 0.05)  # watching does not ring
        db.set_page(db.open_session("student"), 2, True)
        assert not readable(watch, 0.05)
        db.set_lead(1, {"seed": 0})
        db.set_lead(2, {"seed": 0})
        assert readable(watch)
        watch.drain()  # two rings before a read are one
        assert not readable(watch, 0.05)
    finally:
        watch.close()


def test_a_link_in_place_of_the_signal_is_neither_followed_nor_written(tmp_path):
    target = tmp_path / "elsewhere"
    target.write_text("kept")
    db_path = tmp_path / "class.sqlite3"
    os.symlink(target, class_signal.signal_path(db_path))
    assert not class_signal.ring(class_signal.signal_path(db_path))
    assert class_signal.watch(class_signal.signal_path(db_path)) is None
    assert target.read_text() == "kept"


def test_where_there_is_no_inotify_there_is_no_watch(tmp_path, monkeypatch):
    monkeypatch.setattr(class_signal.sys, "platform", "darwin")
    assert class_signal.watch(tmp_path / "signal") is None
