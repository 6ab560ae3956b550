"""The class in Chromium (issue 20's "done means"): a presenter's tab and three students' tabs on one
``taxi-tui serve lesson``. The presenter turns three pages and every student's tab follows (read
from the screens and from ``taxi-tui class --json``); a student leaves and comes back; a question
is posed, two students answer, the tally shows 2 of 3 answered with the counts; the server
restarts and ``taxi-tui class --json`` still has the answers. Screenshots of the presenter's
screen and a student's are saved (to $TAXI_TUI_ASSETS when set)."""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from served import CODE, wait_until
from test_browser import Frames, browser  # noqa: F401 (browser: the fixture)

TEACHER = "teach-9876"
NAMES = ("Ana", "Bo", "Cy")
#: A line of the tally: the action's number and name, its bar, its count.
BAR = re.compile(r"\d (South|North|East|West|Pickup|Dropoff) +█* *(\d+)")


def class_json(saves: Path) -> dict:
    done = subprocess.run([sys.executable, "-m", "taxi_tui", "class", "--saves", str(saves), "--json"],
                          capture_output=True, text=True, timeout=60, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def open_tab(browser, room, query: str):  # noqa: F811
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    screen = Frames()
    page.on("websocket", screen.opened)
    page.goto(f"{room.base}/?code={CODE}{query}")
    return page, screen


def shows(page, screen, text: str) -> bool:
    page.wait_for_timeout(100)
    return text in screen.text


def wait_on(page, screen, text: str, seconds: float, what: str) -> None:
    """Wait for ``text`` on the tab's screen; the screen in the failure when it never shows."""
    try:
        wait_until(lambda: shows(page, screen, text), seconds, what)
    except AssertionError as exc:
        raise AssertionError(f"{exc}; the screen:\n{screen.text}") from None


def type_name(page, screen, name: str) -> None:
    """Type ``name`` in the name field and Enter. A tab that loaded in the background may take the
    first keys before its field has the focus back (they reach nothing): then it is typed again."""
    page.bring_to_front()  # the keyboard is the page's in front
    for _ in range(3):
        page.focus("#terminal textarea")
        page.keyboard.press("End")
        for _ in range(12):
            page.keyboard.press("Backspace")
        page.keyboard.type(name)
        try:
            wait_until(lambda: shows(page, screen, f"▊  {name} "), 10, f"{name} in the name field")
        except AssertionError:
            continue
        page.keyboard.press("Enter")
        return
    raise AssertionError(f"{name} never reached the name field; the screen:\n{screen.text}")


# Opt-in (TAXI_TUI_CLASS_BROWSER=1): four tabs' apps and Chromium take over a minute on two cores.
@pytest.mark.skipif(not os.environ.get("TAXI_TUI_CLASS_BROWSER"),
                    reason="the class in Chromium: set TAXI_TUI_CLASS_BROWSER=1 (it takes over a minute)")
def test_a_class_follows_the_presenter_answers_a_question_and_keeps_it(classroom, browser, tmp_path):  # noqa: F811
    room = classroom("--teacher-code", TEACHER, command=("lesson",))
    assert any("teacher=YOUR-TEACHER-CODE" in line for line in room.banner)  # the code given is not printed
    teacher, teacher_screen = open_tab(browser, room, f"&teacher={TEACHER}")
    wait_on(teacher, teacher_screen, "Presenter ·", 90, "the presenter's lesson")
    students = []
    for name in NAMES:
        page, screen = open_tab(browser, room, "")
        students.append((page, screen))
    for (page, screen), name in zip(students, NAMES):
        wait_on(page, screen, "Your name for the class", 90, f"{name}'s name prompt")
        type_name(page, screen, name)
    for (page, screen), name in zip(students, NAMES):
        wait_on(page, screen, f"{name} · following the teacher", 30, f"{name} following")
    teacher.focus("#terminal textarea")
    wait_on(teacher, teacher_screen, "3 students connected · 3 following", 30, "the class counted")

    for number in (2, 3, 4):  # the presenter turns three pages; every tab follows
        teacher.keyboard.press("PageDown")
        for (page, screen), name in zip(students, NAMES):
            wait_on(page, screen, f"Page {number} of", 30, f"{name} on page {number}")
    pages = {s["name"]: s["page"] for s in class_json(room.saves)["sessions"]}
    assert pages == {"Teacher": 4, "Ana": 4, "Bo": 4, "Cy": 4}

    cy, cy_screen = students[2]
    cy.keyboard.press("f")  # Cy explores alone, then follows again
    wait_on(cy, cy_screen, "Cy · on your own", 20, "Cy on their own")
    wait_until(lambda: shows(teacher, teacher_screen, "3 students connected · 2 following")
               or not class_json(room.saves)["sessions"][3]["following"], 20, "Cy counted as not following")
    cy.keyboard.press("f")
    wait_on(cy, cy_screen, "Cy · following the teacher", 20, "Cy following again")

    teacher.keyboard.press("a")  # the presenter asks the class
    wait_on(teacher, teacher_screen, "0 of 3 answered", 30, "the tally")
    for page, screen in students:
        wait_on(page, screen, "What would the agent do here?", 30, "the question on a tab")
    for (page, _), key in zip(students[:2], ("ArrowDown", "ArrowUp")):
        page.keyboard.press(key)
    wait_on(teacher, teacher_screen, "2 of 3 answered", 30, "two answers tallied")
    tally = {m[1]: m[2] for line in teacher_screen.screen.display if (m := BAR.search(line))}
    assert tally["South"] == "1" and tally["North"] == "1" and tally["East"] == "0", teacher_screen.text
    assert "Not answered yet: Cy" in teacher_screen.text
    teacher.wait_for_timeout(300)
    shots = {"presenter": (teacher, tmp_path / "class-presenter.png"),
             "student": (students[0][0], tmp_path / "class-student.png")}
    for page, shot in shots.values():
        page.screenshot(path=str(shot))
        assert shot.stat().st_size > 20_000
        if os.environ.get("TAXI_TUI_ASSETS"):
            shutil.copy(shot, Path(os.environ["TAXI_TUI_ASSETS"]) / shot.name)
    for page in (teacher, *(p for p, _ in students)):
        page.close()

    saves = room.saves
    assert room.stop() == 0
    again = classroom("--teacher-code", TEACHER, command=("lesson",))
    report = class_json(saves)
    answers = {s["name"]: [a["choice"] for a in s["answers"]] for s in report["sessions"]}
    assert answers["Ana"] == ["South"] and answers["Bo"] == ["North"] and answers["Cy"] == []
    assert report["questions"][0]["answered"] == 2 and not any(s["connected"] for s in report["sessions"])
    again.stop()
