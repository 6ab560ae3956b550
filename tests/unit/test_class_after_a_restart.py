"""What a class file keeps, and what it must not keep, when a server restarts or a tab reloads; and
what ``taxi-tui class`` makes of names a student typed."""

from __future__ import annotations

import csv

import pytest
from helpers import run_cli

from taxi_tui.cli.class_report import csv_text
from taxi_tui.engine.teaching.class_db import ClassDB, ClassError

ACTIONS = ["South", "North", "East", "West", "Pickup", "Dropoff"]
Q = [0.0] * 6


def class_with_a_question(tmp_path):
    db = ClassDB.in_folder(tmp_path)
    db.set_lead(6, {"env": {"id": "Taxi-v4"}, "seed": 0})
    ana = db.open_session("student")
    db.set_name(ana, "Ana")
    return db, ana, db.pose(6, 328, {"id": "Taxi-v4"}, ACTIONS, [0], Q)


def test_a_restarted_server_puts_the_last_classes_question_away_and_keeps_its_answers(tmp_path):
    db, ana, question = class_with_a_question(tmp_path)
    db.answer(question, ana, 0)
    db.close_all()  # what a server starting does
    assert db.lead().question is None and db.lead().page == 6
    assert db.report()["questions"][0]["counts"]["South"] == 1  # the record is the class's, after it


def test_a_student_back_after_a_reload_keeps_their_name_and_is_counted_once(tmp_path):
    db, ana, question = class_with_a_question(tmp_path)
    db.answer(question, ana, 0)
    db.close_session(ana)  # the tab reloaded: a new row
    again = db.open_session("student")
    assert db.set_name(again, "Ana") == "Ana"
    other = db.open_session("student")
    assert db.set_name(other, "ana") == "ana 2"  # still no two alike among those connected
    db.answer(question, again, 1)
    tally = db.tally(question)
    assert tally.counts[:2] == (0, 1) and tally.answered == ("Ana",) and tally.waiting == ("ana 2",)
    assert db.counts(question) == (2, 2, 1)  # the presenter's line and the tally agree


def test_a_question_keeps_the_whole_env_its_state_belongs_to(tmp_path):
    db = ClassDB.in_folder(tmp_path)
    lake = {"id": "FrozenLake-v1", "kwargs": {"map_name": "8x8", "is_slippery": False}, "rewards": {"goal": 2.0}}
    asked = db.question(db.pose(0, 40, lake, ACTIONS[:4], [1], Q[:4]))
    assert asked.env == "FrozenLake-v1" and asked.config == lake
    # A class file of an older version kept only the id.
    db.db.execute("UPDATE questions SET env = 'Taxi-v4'")
    assert db.question(asked.id).config == {"id": "Taxi-v4"}


def test_a_name_that_looks_like_markup_or_a_formula_is_text_in_the_report(tmp_path, capsys, monkeypatch):
    db = ClassDB.in_folder(tmp_path)
    for wanted in ("[/]", "[link=http://x]hi", '=HYPERLINK("x")', "-2+3"):
        db.set_name(db.open_session("student"), wanted)
    rows = list(csv.reader(csv_text(db.report()).splitlines()))
    assert [row[2] for row in rows[1:]] == ["[/]", "[link=http://x]hi", '\'=HYPERLINK("x")', "'-2+3"]
    monkeypatch.setattr("sys.stdout.isatty", lambda: True)  # the rich table a terminal gets
    out = run_cli(capsys, "class", "--saves", str(tmp_path))
    assert out.returncode == 0 and "[/]" in out.stdout and "[link=http://x" in out.stdout


@pytest.mark.parametrize("where", ["folder", "missing"])
def test_a_csv_that_cannot_be_written_is_one_line(tmp_path, capsys, where):
    class_with_a_question(tmp_path)
    target = tmp_path if where == "folder" else tmp_path / "no-such" / "class.csv"
    out = run_cli(capsys, "class", "--saves", str(tmp_path), "--csv", str(target))
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "cannot write" in out.stderr
    assert "Traceback" not in out.stderr


def test_a_damaged_row_is_one_line_not_a_traceback(tmp_path, capsys):
    db, ana, _ = class_with_a_question(tmp_path)
    db.db.execute("UPDATE sessions SET best = '{not json' WHERE id = ?", (ana,))
    out = run_cli(capsys, "class", "--saves", str(tmp_path), "--json")
    assert out.returncode == 2 and "damaged" in out.stderr and "Traceback" not in out.stderr
    with pytest.raises(ClassError):
        from taxi_tui.engine.teaching.class_db import read_report

        read_report(tmp_path)


def test_a_table_trained_on_rewards_of_ones_own_is_not_the_class_best(tmp_path):
    from taxi_tui.screens.class_board import board_rows

    db = ClassDB.in_folder(tmp_path)
    ana, bo = db.open_session("student"), db.open_session("student")
    db.set_name(ana, "Ana")
    db.set_name(bo, "Bo")
    assert db.record_best(ana, {"return": 7.5, "steps": 13.0, "rewards": {}})
    assert db.record_best(bo, {"return": 990.0, "steps": 13.0, "rewards": {"delivery": 1000.0}})
    assert db.record_best(bo, {"return": 7.0, "steps": 14.0, "rewards": {}})  # the env's rewards come first
    assert not db.record_best(bo, {"return": 2000.0, "steps": 13.0, "rewards": {"delivery": 3000.0}})
    rows = board_rows(db.report())
    assert [row[0] for row in rows] == ["Ana", "Bo"] and rows[1][4] == "7.00"
    db.record_best(ana, {"return": 9.0, "steps": 13.0, "rewards": {}})
    carla = db.open_session("student")
    db.set_name(carla, "Carla")
    db.record_best(carla, {"return": 990.0, "steps": 13.0, "rewards": {"delivery": 1000.0}})
    assert board_rows(db.report())[-1][:1] + board_rows(db.report())[-1][4:5] == ("Carla", "990.00 (own rewards)")
