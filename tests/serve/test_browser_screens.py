"""The drive, learn and lesson screens in Chromium at 1280x800, a projector's size (issue 18): each
shows its words whole there (the goal's last sentence, the Learning panel's rows), and each is
saved as a screenshot to look at (to $TAXI_TUI_ASSETS when set)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from served import wait_until
from test_browser import browser, open_room  # noqa: F401 (browser: the fixture)

#: The screens on one worker, one after the other: they share one browser (the module's).
pytestmark = pytest.mark.xdist_group("browser-screens")

#: (command, what its screen must show whole at 1280x800, the keys pressed first).
SCREENS = {
    "drive": (("play", "--seed", "0"), "-10.", ""),  # the goal's last words, in either wording
    "learn": (("learn", "--seed", "0"), "Greedy return", "k"),
    "lesson": (("lesson",), "Page 1 of 11", ""),
}


@pytest.mark.parametrize("name", list(SCREENS))
def test_a_screen_in_chromium_at_1280x800(classroom, browser, tmp_path, name):  # noqa: F811
    command, whole, keys = SCREENS[name]
    page, screen, showing = open_room(browser, classroom(command=command), 1280, 800)
    wait_until(lambda: showing("taxi-tui"), 60, f"the {name} screen in the browser")
    page.focus("#terminal textarea")
    for key in keys:  # learn: skip ahead, so the last episode and the greedy return are there
        page.keyboard.press(key)
    try:
        wait_until(lambda: showing(whole), 30, f"{whole!r} on the {name} screen")
    except AssertionError as exc:
        raise AssertionError(f"{exc}; the screen:\n{screen.text}") from None
    if name == "learn":
        assert "Last episode" in screen.text  # not hidden under "Cells visited"
    page.wait_for_timeout(500)
    shot = tmp_path / f"browser-{name}-1280x800.png"
    page.screenshot(path=str(shot))
    assert shot.stat().st_size > 20_000
    if os.environ.get("TAXI_TUI_ASSETS"):
        shutil.copy(shot, Path(os.environ["TAXI_TUI_ASSETS"]) / shot.name)
    page.close()

