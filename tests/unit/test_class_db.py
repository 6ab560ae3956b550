"""The class file: rows per tab, names de-duplicated, the presenter's page, answers bounded and
tallied, and everything still there when the file is opened again (a restarted server)."""

from __future__ import annotations

import csv
import json
from types import SimpleNamespace

import pytest
from helpers import run_cli

from taxi_tui.engine.rl.envs import DEFAULT_ENV_ID
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.teaching.class_db import (
    DB_ENV_VAR,
    SESSION_ENV_VAR,
    Changes,
    ClassDB,
    ClassError,
    class_figures,
    forget_class_seat,
    read_report,
    record_in_class,
    seat_from_environment,
)

ACTIONS = ["South", "North", "East", "West", "Pickup", "Dropoff"]


def test_a_class_kept_across_a_restart(tmp_path):
    db = ClassDB.in_folder(tmp_path)
    assert db.db.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    teacher = db.open_session("teacher")
    db.set_lead(2, {"env": {"id": "Taxi-v3"}, "seed": 0})
    ana, ana2, bo = (db.open_session("student") for _ in range(3))
    assert db.lead().page == 2 and db.report()["sessions"][1]["page"] == 3  # a late joiner starts on the lead's page
    assert db.set_name(ana, "Ana") == "Ana"
    assert db.set_name(ana2, " ana\x1b\n") == "ana 2"  # control characters out, a taken name numbered
    assert db.set_name(bo, "x" * 100) == "x" * 24
    db.set_page(bo, 4, following=False)
    question = db.pose(2, 328, {"id": "Taxi-v3"}, ACTIONS, [0], [1.0, 0.0, 0.0, 0.0, -9.0, -9.0])
    assert db.lead().question == question
    db.answer(question, ana, 0)
    db.answer(question, bo, 1)
    db.answer(question, bo, 3)  # a change of mind replaces the row
    with pytest.raises(ClassError):
        db.answer(question, ana, 6)  # no seventh choice
    tally = db.tally(question)
    assert tally.counts == (1, 0, 0, 1, 0, 0) and len(tally.answered) == 2 and tally.waiting == (db.name(ana2),)
    db.reveal(question)
    with pytest.raises(ClassError):
        db.answer(question, ana2, 0)  # too late
    assert db.record_best(ana, {"return": 7.5, "steps": 13.0}) and not db.record_best(ana, {"return": 7.0, "steps": 9.0})
    db.close_all()
    db.close()
    report = read_report(tmp_path)
    by_name = {s["name"]: s for s in report["sessions"]}
    assert by_name["Ana"]["score"] == 1 and by_name["Ana"]["best"]["return"] == 7.5
    assert by_name["x" * 24]["following"] is False and by_name["x" * 24]["page"] == 5
    assert report["sessions"][0]["role"] == "teacher" and teacher == report["sessions"][0]["id"]
    assert report["questions"][0]["counts"] == {"South": 1, "North": 0, "East": 0, "West": 1, "Pickup": 0,
                                                "Dropoff": 0}
    assert report["questions"][0]["right"] == ["South"] and report["questions"][0]["answered"] == 2


def test_a_seat_only_from_the_servers_variables(tmp_path):
    assert seat_from_environment({}) is None
    db = ClassDB.in_folder(tmp_path)
    session = db.open_session("student")
    env = {DB_ENV_VAR: str(db.path), SESSION_ENV_VAR: str(session)}
    seat = seat_from_environment(env)
    assert seat.session == session and not seat.teacher
    assert seat_from_environment({**env, SESSION_ENV_VAR: "99"}) is None
    assert seat_from_environment({**env, SESSION_ENV_VAR: "1; DROP TABLE sessions"}) is None
    with pytest.raises(ClassError):
        read_report(tmp_path / "nowhere")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "class.sqlite3").write_bytes(b"not a database" * 100)
    with pytest.raises(ClassError):
        read_report(tmp_path / "bad")


def test_a_students_training_is_their_best_and_taxi_tui_class_prints_the_class(tmp_path, monkeypatch, capsys):
    db = ClassDB.in_folder(tmp_path)
    session = db.open_session("student")
    db.set_name(session, "Bo")
    monkeypatch.setenv(DB_ENV_VAR, str(db.path))
    monkeypatch.setenv(SESSION_ENV_VAR, str(session))
    forget_class_seat()
    # What train_and_save hands over (a real training costs seconds here: its two results, as they are).
    result = SimpleNamespace(config=preset("fast", seed=0, episodes=300), episodes_done=300)
    summary = SimpleNamespace(mean_return=7.9, mean_timesteps=13.1, optimum_return=8.0, optimal_starts=300,
                              total_starts=400)
    try:
        record_in_class(class_figures(result, summary))
        record_in_class(class_figures(result, SimpleNamespace(**{**vars(summary), "mean_return": -200.0})))
    finally:
        forget_class_seat()
    best = db.report()["sessions"][0]["best"]
    assert best["episodes"] == 300 and best["env"] == DEFAULT_ENV_ID and best["optimal_share"] == 0.75
    assert best["return"] == 7.9  # the worse table after it is not the best
    question = db.pose(0, 328, {"id": DEFAULT_ENV_ID}, ACTIONS, [0], [0.0] * 6)
    db.answer(question, session, 0)
    out = run_cli(capsys, "class", "--saves", str(tmp_path), "--json", "--csv", str(tmp_path / "class.csv"))
    assert out.returncode == 0
    report = json.loads(out.stdout)
    assert set(report) == {"sessions", "questions"}
    (bo,) = report["sessions"]
    assert bo["name"] == "Bo" and bo["role"] == "student" and bo["page"] == 1 and bo["following"] is True
    assert bo["answers"] == [{"question": question, "choice": "South", "right": True}] and bo["best"] == best
    rows = list(csv.reader((tmp_path / "class.csv").open()))
    assert rows[0][:3] == ["id", "role", "name"] and rows[1][2] == "Bo"
    text = run_cli(capsys, "class", "--saves", str(tmp_path))
    assert "Bo" in text.stdout and "question 1" in text.stdout


def test_changes_are_another_tabs_writes_not_its_own(tmp_path):
    mine, theirs = ClassDB.in_folder(tmp_path), ClassDB.in_folder(tmp_path)
    changes = Changes(mine)
    assert changes.new()  # the first look: nothing seen yet
    assert not changes.new()
    theirs.set_lead(1, {"env": {"id": DEFAULT_ENV_ID}, "seed": 0})
    assert changes.new() and not changes.new()
    mine.set_lead(2, {"env": {"id": DEFAULT_ENV_ID}, "seed": 0})
    assert not changes.new()  # a tab's own write: what it wrote, it knows
