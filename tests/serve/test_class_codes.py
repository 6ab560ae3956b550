"""The teacher code on a served lesson: separate from the join code, checked the same way, never
logged nor passed to the apps; the tab that brings it is the presenter's row in the class file,
every other tab a student's."""

from __future__ import annotations

from pathlib import Path

import aiohttp
from served import CODE, wait_until

from taxi_tui.engine.teaching.class_db import DB_ENV_VAR, SESSION_ENV_VAR, read_report

TEACHER = "teach-5150"


def environment(pid: int) -> dict[str, str]:
    raw = Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
    return dict(item.decode().partition("=")[::2] for item in raw if item)


async def test_the_teacher_code_makes_the_presenter_and_only_it(classroom):
    room = classroom("--teacher-code", TEACHER, command=("lesson",), env={"TAXI_TUI_TEACHER_CODE": "ignored-1"})
    # A code the teacher gave is not printed (a terminal's output may end in a log): its place is.
    assert any(f"?code={CODE}&teacher=YOUR-TEACHER-CODE" in line for line in room.banner)
    assert not any(TEACHER in line for line in room.banner)
    async with aiohttp.ClientSession(cookie_jar=aiohttp.CookieJar(unsafe=True)) as http:
        for wrong in ("", "wrong-code", TEACHER[:-1], CODE):
            async with http.get(f"{room.base}/?code={CODE}&teacher={wrong}") as response:
                assert response.status == 403 and "teacher code" in await response.text(), wrong
        async with http.get(f"{room.base}/?teacher={TEACHER}") as response:
            assert response.status == 403  # the join code is still needed
        student = await http.ws_connect(room.ws_url())
        wait_until(lambda: len(room.app_processes()) == 1, 30, "the student's app")
        async with http.get(f"{room.base}/?code={CODE}&teacher={TEACHER}") as response:
            assert response.status == 200  # and the cookie it sets makes this browser's tabs the presenter's
        teacher = await http.ws_connect(room.ws_url())
        wait_until(lambda: len(room.app_processes()) == 2, 30, "the presenter's app")
        # A child of the fork server is listed from its fork; /proc shows its own environment a
        # moment later, once it has taken the tab's.
        wait_until(lambda: all(DB_ENV_VAR in environment(pid) for pid in room.app_processes()), 15,
                   "the apps' own environments")
        for pid in room.app_processes():
            env = environment(pid)
            assert "TAXI_TUI_TEACHER_CODE" not in env and "TAXI_TUI_CODE" not in env
            assert TEACHER not in "\0".join(env.values())
            assert Path(env[DB_ENV_VAR]).parent == room.saves and env[SESSION_ENV_VAR].isdigit()
        roles = [(s["role"], s["connected"]) for s in read_report(room.saves)["sessions"]]
        assert roles == [("student", True), ("teacher", True)]
        await student.close()
        await teacher.close()
        wait_until(lambda: room.app_processes() == [], 15, "the apps to end")
    # The server marks a tab gone once its app has ended: a moment after the process is.
    wait_until(lambda: not any(s["connected"] for s in read_report(room.saves)["sessions"]), 10,
               "the tabs marked gone")
    assert not any(s["connected"] for s in read_report(room.saves)["sessions"])
    room.stop()
    log = room.process.stderr.read()
    assert TEACHER not in log and "teacher=<hidden>" in log


def test_a_teacher_code_is_always_there_never_the_join_code_and_only_for_the_lesson(tmp_path, capsys):
    import argparse

    import pytest
    from helpers import run_cli

    from taxi_tui.cli.serve import teacher_code
    from taxi_tui.engine.errors import TaxiTuiError

    none = argparse.Namespace(teacher_code=None, teacher_code_file=None)
    made = {teacher_code(none, "room-12", environ={}) for _ in range(10)}
    assert len(made) == 10 and "room-12" not in made
    assert teacher_code(none, None, environ={"TAXI_TUI_TEACHER_CODE": "from-env-1"}) == "from-env-1"
    (tmp_path / "code").write_text("from-file-2\n")
    assert teacher_code(argparse.Namespace(teacher_code=None, teacher_code_file=tmp_path / "code"), None,
                        environ={}) == "from-file-2"
    for bad, join in (("room-12", "room-12"), ("a b", None), ("[b]x", None)):
        with pytest.raises(TaxiTuiError, match="--teacher-code"):
            teacher_code(argparse.Namespace(teacher_code=bad, teacher_code_file=None), join, environ={})
    done = run_cli(capsys, "serve", "--saves", str(tmp_path), "--teacher-code", "teach-1", "play")
    assert done.returncode == 2 and "serve lesson" in done.stderr and len(done.stderr.strip().splitlines()) == 1
