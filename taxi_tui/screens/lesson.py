"""The guided lesson: pages of text, each beside a live board doing what the page describes.

A page (a Markdown file, see :mod:`taxi_tui.engine.teaching.lesson`) names what its board does: drive, edit
the state, read the reward table, watch the random agent, learn update by update, watch the map
fill in, train, compare, tune, reach the optimum. PageDown and PageUp (what a presentation clicker
sends) and the buttons turn pages; every board keeps its state, so going back finds it as it was.
``x`` opens the page's board full screen (the same session: it goes on there), and closing that
screen comes back to the lesson where it was.

Served to a class (:mod:`taxi_tui.classroom`), a :class:`~taxi_tui.widgets.class_bar.ClassBar`
says who is following: a student's tab turns to the presenter's page by itself (``f`` leaves and
follows again), and the presenter asks the class the quiz's question about the board (``a``) and
opens the class board (``c``).

The screen is a composition: a :class:`~taxi_tui.widgets.lesson_deck.LessonDeck` of page texts beside
a switcher of live pages, each page with its own Board
(:class:`~taxi_tui.widgets.lesson_page.LivePage`); the screen turns the pages and opens them full screen.
"""

from __future__ import annotations

import numpy as np
from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import Button, Header, Static

from taxi_tui.engine.errors import printable
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.teaching.class_db import class_seat
from taxi_tui.engine.teaching.lesson import DRIVE_KINDS, Materials, Page, page_config
from taxi_tui.engine.teaching.page_settings import (
    SettingsError,
    board_settings,
    read_settings,
    settings_note,
)
from taxi_tui.messages import ScreenRequested
from taxi_tui.screens.base import TaxiScreen
from taxi_tui.widgets.class_bar import ClassBar
from taxi_tui.widgets.class_watch import class_file
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.lesson_board import LessonBoard
from taxi_tui.widgets.lesson_deck import PREBUILD_IN_CLASS, PREBUILD_SPREAD, LessonDeck
from taxi_tui.widgets.lesson_page import LivePage

#: The screen ``x`` opens for each kind of page.
EXPLORE = {**{kind: "drive" for kind in DRIVE_KINDS}, "learn": "learn", "map": "learn", "train": "train-tutorial",
           "hyper": "train-tutorial", "compare": "compare", "race": "race"}
TEXT = Binding.Group("Text", compact=True)
#: Lines one press of j or k scrolls the page's text: a few, so the reader keeps their place.
TEXT_STEP = 4
#: The keys of a lesson served to a class: the students' and the presenter's.
STUDENT_KEYS = ("follow",)
TEACHER_KEYS = ("ask_class", "class_board")


#: The lesson's keys (the board's own come from its Board).
LESSON_KEYS = [
    Binding("pagedown", "page(1)", "Next", key_display="PgDn",
            tooltip="The next page (a presentation clicker sends this)."),
    Binding("pageup", "page(-1)", "Prev", key_display="PgUp", tooltip="The previous page."),
    Binding("j", "scroll_text(1)", "Text down", group=TEXT, key_display="j",
            tooltip="Scroll the page's text down (the arrows are the board's, PageDown turns the page)."),
    Binding("k", "scroll_text(-1)", "Text up", group=TEXT, key_display="k", tooltip="Scroll the page's text up."),
    Binding("x", "explore", "Explore", tooltip="Open this page's board full screen; closing it comes back here."),
    Binding("escape", "close", "Close", tooltip="Close the lesson and go back to the screen it was opened from."),
    Binding("f", "follow", "Follow", tooltip="Explore on your own, or follow the teacher's page again."),
    Binding("a", "ask_class", "Ask the class",
            tooltip="Pose the quiz's question about this board's state to every following tab."),
    Binding("c", "class_board", "Class", tooltip="The class board: names, pages, quiz scores, best tables."),
]


class LessonScreen(TaxiScreen):
    """Click through ``pages``; each page's board is live."""

    AUTO_FOCUS = ""

    DEFAULT_CSS = """
    LessonScreen {
        layout: vertical;
        background: $background;
        #lesson-bar { height: 1; background: $boost; }
        #lesson-title { width: 1fr; height: 1; padding: 0 1; text-style: bold; color: $text-accent; }
        #lesson-bar Button { margin: 0 0 0 1; min-width: 10; }
    }
    """

    BINDINGS = LESSON_KEYS
    #: The order of the footer: help and quit (as on every screen), the presenter's keys (they lead
    #: it though the board has focus), then the page's, then the board's.
    FOOTER_FIRST = ("help", "quit", "follow", "ask_class", "class_board", "page", "scroll_text", "explore",
                    "advance", "next_trip", "plot_next", "pickup", "dropoff")

    def __init__(self, pages: list[Page], *, start: int = 0, materials: Materials | None = None, clock=None) -> None:
        super().__init__()
        self.pages = pages
        self.index = min(max(start, 0), len(pages) - 1)
        self.materials = materials
        self.clock = clock
        #: This tab's seat in a served class (None: not served to one).
        self.seat = class_seat()
        # Kept, not queried: a query walks every page built so far, and the bar and the deck are
        # asked for at each poll, key and footer refresh (a follower's page switch spent a fifth
        # of its time in such walks).
        self._bar: ClassBar | None = None
        self._deck: LessonDeck | None = None

    # Pages.
    @property
    def page(self) -> Page:
        return self.pages[self.index]

    @property
    def board(self) -> LessonBoard | None:
        """The current page's board (None for a page of figures, or while it waits)."""
        live = self._live()
        return None if live is None else live.board

    @property
    def session(self) -> DriveSession | LearnSession | None:
        """The current page's engine object (None while it waits, or for a page of figures)."""
        live = self._live()
        return None if live is None else live.session

    @property
    def sessions(self) -> dict[int, DriveSession | LearnSession | None]:
        """The engine object of every page built so far, by page index."""
        return {index: live.session for index in range(len(self.pages)) if (live := self._live(index)) is not None}

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="lesson-bar"):
            yield Static(id="lesson-title", markup=False)
            for button_id, label in (("lesson-prev", "◀ Prev"), ("lesson-next", "Next ▶")):
                button = Button(label, id=button_id, compact=True)
                button.can_focus = False  # the page's keys (space, arrows) stay the board's
                yield button
        if self.materials is None:
            shared = getattr(self.app, "lesson_materials", None)
            self.materials = shared() if shared is not None else Materials()
        if self.seat is not None:
            self._bar = ClassBar(self.seat, settings=self.page_settings, pages=len(self.pages))
            yield self._bar
        self._deck = LessonDeck(self.pages, self.materials, clock=self.clock, id="lesson-body")
        if self.seat is not None and not self.seat.teacher:
            # Each tab of the class a little apart (by its seat: no randomness), after the turn is drawn.
            apart = (self.seat.session % 8) / 8
            self._deck.prebuild_after = PREBUILD_IN_CLASS + PREBUILD_SPREAD * apart
            self._deck.freeze_built = True
            self._deck.ahead_of_agents = True
        yield self._deck
        yield KeyBar()

    async def on_mount(self) -> None:
        self.title = "taxi-tui: lesson"
        await self.show_page()

    def _live(self, index: int | None = None) -> LivePage | None:
        """Page ``index``'s live side, the current page's by default (None before it is built)."""
        deck = self._deck
        return None if deck is None else deck.live(self.index if index is None else index)

    async def action_page(self, delta: int) -> None:
        """Turn ``delta`` pages (the board of the page left keeps its state)."""
        index = min(max(self.index + delta, 0), len(self.pages) - 1)
        if index != self.index and not self.following:
            self.index = index
            await self.show_page()

    @on(Button.Pressed, "#lesson-prev")
    async def _prev(self) -> None:
        await self.action_page(-1)

    @on(Button.Pressed, "#lesson-next")
    async def _next(self) -> None:
        await self.action_page(1)

    async def show_page(self, settings: dict | None = None) -> None:
        """Show the current page: its title, its text and its board (built the first time), the
        board on ``settings`` where given (the presenter's, in a class) and not on them already."""
        page, index = self.page, self.index
        self.query_one("#lesson-title", Static).update(
            Text(f"Page {index + 1} of {len(self.pages)} · {printable(page.title)}"))
        self._buttons()
        self.sub_title = printable(page.env)
        self._tell_class()  # now, not once the page is built: the class turns with the presenter
        live = await self._deck.show(index)
        if live is None:
            return  # the app quits
        if settings is not None and index == self.index:
            await self._run_on(live, settings)
        if index == self.index:  # not turned again meanwhile
            live.enter()
            self._tell_class()  # the built board's own settings
        self.refresh_bindings()

    async def _run_on(self, live: LivePage, settings: dict) -> None:
        """Make the page's board run on ``settings``, if it does not already."""
        try:
            config, seed = read_settings(settings, self.page.env)
        except SettingsError as exc:
            self.notify(f"This page keeps its own settings: {exc}", title="Class", severity="warning")
            return
        if (config, seed) != self._board_on():
            await live.run_on(config, seed, self.materials)

    def _differs(self, settings: dict) -> bool:
        """Whether the page's board runs on other settings than ``settings`` (or cannot run on them)."""
        try:
            return read_settings(settings, self.page.env) != self._board_on()
        except SettingsError:
            return True  # the page is shown again, and says why it keeps its own

    def _tell_class(self) -> None:
        if self._bar is not None:
            self._bar.showing(self.index, self.page_settings(), self._led_note())

    def _led_note(self) -> str:
        """What the follower's line says of the settings the page's board took from the presenter."""
        live = self._live()
        if live is None or live.led is None:
            return ""
        return settings_note(*live.led, page_config(self.page))

    def _buttons(self) -> None:
        index, led = self.index, self.following
        self.query_one("#lesson-prev", Button).disabled = led or index == 0
        self.query_one("#lesson-next", Button).disabled = led or index == len(self.pages) - 1

    def page_settings(self) -> dict:
        """What the page's board runs on (env with its rewards, seed): the class sees the same."""
        return board_settings(*self._board_on())

    def _board_on(self) -> tuple[EnvConfig, int]:
        session = self.session
        if isinstance(session, LearnSession):
            return session.config.env, session.config.seed
        if isinstance(session, DriveSession):
            return session.config, session.seed
        live = self._live()
        return live.led if live is not None and live.led else (page_config(self.page), 0)

    @property
    def class_bar(self) -> ClassBar | None:
        return self._bar

    @property
    def presenting(self) -> bool:
        """Whether this is the presenter's tab (the server gave it the teacher's row)."""
        return self.seat is not None and self.seat.teacher

    @property
    def following(self) -> bool:
        """Whether this tab follows the presenter (the page keys are theirs then)."""
        bar = self.class_bar
        return bar is not None and not bar.teacher and bar.following

    @on(ClassBar.PageLed)
    async def _led(self, event: ClassBar.PageLed) -> None:
        if not 0 <= event.page < len(self.pages):
            return
        # Another page, or the presenter's board changed on this one (a reward edited, the seed).
        if event.page != self.index or (event.settings is not None and self._differs(event.settings)):
            self.index = event.page
            await self.show_page(event.settings)

    @on(ClassBar.QuestionPosed)
    def _posed(self) -> None:
        self.post_message(ScreenRequested("class-question"))

    def action_follow(self) -> None:
        """Leave the presenter to explore on your own, or follow their page again."""
        follows = self.class_bar.toggle_following()
        self.notify("Following the teacher." if follows else "On your own: the page keys are yours (f follows again).",
                    timeout=3)
        self._buttons()
        self.refresh_bindings()

    def action_ask_class(self) -> None:
        """Pose the quiz's question about this page's board to the class, and watch the tally."""
        if not self.presenting:
            return  # (the key is hidden too; this holds for the palette and whatever else runs actions)
        from taxi_tui.engine.rl.envs import action_names, make_env
        from taxi_tui.engine.teaching.lesson import optimum_table
        from taxi_tui.engine.teaching.quiz import Quiz, class_question

        session = self.session
        config = page_config(self.page) if session is None else EnvConfig.from_json(self.page_settings()["env"])
        env = make_env(config) if session is None else session.env
        q = optimum_table(config)[0].q
        here = None
        if isinstance(session, DriveSession) and not session.episode.done:
            here = session.episode.state
        state, rights = class_question(Quiz(env, q, q, np.random.default_rng()), here)
        names = [name.capitalize() for name in action_names(env)]
        with class_file(self):
            self.seat.db.pose(self.index, state, config.to_json(), names, list(rights),
                              [float(v) for v in q[state]])
            self.post_message(ScreenRequested("class-tally"))

    def action_class_board(self) -> None:
        """The class board: each student's name, page, following, quiz score and best table."""
        if not self.presenting:
            return
        self.post_message(ScreenRequested("class-board"))

    @on(LessonDeck.PageFilled)
    def _filled(self, event: LessonDeck.PageFilled) -> None:
        # The page waited for the lesson's materials: now it has its board and figures.
        if event.index == self.index:
            self._live().enter()
            self.refresh_bindings()

    def on_screen_resume(self) -> None:
        # Back from exploring: the session may have gone on there (its rewards changed, for the class too).
        live = self._live()
        if live is not None:
            live.show()
        self._tell_class()
        self.refresh_bindings()

    # Keys.
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action in STUDENT_KEYS:
            return self.seat is not None and not self.seat.teacher
        if action in TEACHER_KEYS:
            return self.presenting
        if action == "close":
            # Not shown on the only screen; a class's tab dims it, to say that q quits.
            return True if self.stacked else None if self.seat is not None else False
        if action == "page":
            return not self.following and 0 <= self.index + int(parameters[0]) < len(self.pages)
        if action == "explore":
            kind = self.page.live
            return kind in EXPLORE and (self.board is not None or kind in ("hyper", "compare", "race"))
        return True

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        if action == "close":
            return "In a class, escape keeps this tab: q quits it (and ends its session)."
        if action == "page":
            if self.following:
                return "You follow the teacher's page: f explores on your own."
            return "This is the last page." if int(parameters[0]) > 0 else "This is the first page."
        return None

    def action_scroll_text(self, direction: int) -> None:
        """Scroll the page's text (a small terminal shows only part of it) ``direction`` steps down."""
        self.query_one(LessonDeck).scroll_text(direction * TEXT_STEP)

    def action_explore(self) -> None:
        """Open the page's board full screen: the same session goes on there."""
        live = self._live()
        live.leave()
        kind, session = self.page.live, live.session
        config = session.config.env if isinstance(session, LearnSession) else page_config(self.page)
        self.post_message(ScreenRequested(EXPLORE[kind], config, session=session if kind not in ("train", "hyper", "race")
                                          else None, table=self.materials.table))

    def action_close(self) -> None:
        """Close the lesson: back to the screen it was opened from (none: it stays)."""
        live = self._live()
        if live is not None:
            live.leave()
        self.query_one(LessonDeck).stop_preparing()
        self.leave()
