"""The classroom in a real browser: headless Chromium (Debian's ``chromium``, driven by Playwright)
opens the page with every request outside this machine refused, waits for the grid, drives the
taxi with the keyboard and checks the counters, and saves a screenshot (the README's, when
TAXI_TUI_ASSETS names a folder)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from urllib.parse import parse_qs, urlparse

import pytest
from served import CODE, HEIGHT, WIDTH, Tab, counter, wait_until


def chromium() -> str | None:
    """Chromium's executable: $TAXI_TUI_CHROMIUM, the system's, or Playwright's own download."""
    for candidate in (os.environ.get("TAXI_TUI_CHROMIUM"), shutil.which("chromium"),
                      shutil.which("chromium-browser"), shutil.which("google-chrome")):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    return None


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium, one per module: a launch costs two seconds (each test opens its own page)."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("no browser test: playwright is not installed (pip install '.[test]')")
    executable = chromium()
    with sync_playwright() as playwright:
        if executable is None and not Path(playwright.chromium.executable_path).exists():
            pytest.skip("no browser test: no Chromium here (apt-get install chromium, or "
                        "python -m playwright install chromium)")
        launched = playwright.chromium.launch(executable_path=executable, args=["--no-sandbox"])
        yield launched
        launched.close()


class Frames(Tab):
    """The screen the page draws, kept from the websocket frames the page receives."""

    def __init__(self) -> None:
        super().__init__(ws=None, width=WIDTH, height=HEIGHT)

    def opened(self, ws) -> None:
        """The page sizes the terminal to the window and says so in the websocket's address."""
        query = parse_qs(urlparse(ws.url).query)
        self.screen.resize(lines=int(query["height"][0]), columns=int(query["width"][0]))
        ws.on("framereceived", self.received)

    def received(self, payload) -> None:
        if isinstance(payload, bytes):  # the page's own messages to it are text
            super().received(payload)


def open_room(browser, room, width: int, height: int, route=None):
    """A page of ``width`` x ``height`` pixels on ``room`` (``route``: what may load), the screen it
    draws, and ``showing(text)``: whether that screen shows ``text`` now."""
    page = browser.new_page(viewport={"width": width, "height": height})
    if route is not None:
        page.route("**/*", route)
    screen = Frames()
    page.on("websocket", screen.opened)
    page.goto(f"{room.base}/?code={CODE}")

    def showing(text: str) -> bool:
        page.wait_for_timeout(100)
        return text in screen.text

    return page, screen, showing


def test_a_student_drives_the_taxi_in_chromium_offline(classroom, browser, tmp_path):
    room = classroom(command=("play", "--seed", "0"))  # options pass through to each session
    outside: list[str] = []

    def only_this_machine(route) -> None:
        if route.request.url.startswith(room.base):
            route.continue_()
        else:  # a classroom without internet: nothing may come from outside
            outside.append(route.request.url)
            route.abort()

    page, screen, showing = open_room(browser, room, 1500, 950, only_this_machine)
    wait_until(lambda: showing("Timesteps"), 60, "the grid in the browser")
    assert counter(screen, "Timesteps") == "0" and counter(screen, "Penalties") == "0"
    page.focus("#terminal textarea")  # xterm.js's keyboard input (a click would land on the grid)
    page.keyboard.press("ArrowDown")
    wait_until(lambda: showing("Timesteps       1"), 20, "the move to count")
    page.keyboard.press("p")  # a pickup where there is no passenger
    wait_until(lambda: counter(screen, "Penalties") == "1" or showing("never"), 20, "the penalty to count")
    assert counter(screen, "Timesteps") == "2" and counter(screen, "Reward (last)") == "-10"
    assert outside == []
    assert page.evaluate("document.fonts.check('16px \"Roboto Mono\"')")  # the local font, loaded
    page.wait_for_timeout(500)
    shot = tmp_path / "screenshot-serve.png"
    page.screenshot(path=str(shot))
    assert shot.stat().st_size > 20_000  # a drawn page, not a blank one
    if os.environ.get("TAXI_TUI_ASSETS"):
        shutil.copy(shot, Path(os.environ["TAXI_TUI_ASSETS"]) / "screenshot-serve.png")
    page.close()
    wait_until(lambda: room.app_processes() == [], 15, "the closed tab's app to end")
