"""The guided lesson: pages of text, each beside a live board doing what the page describes.

A page (a Markdown file, see :mod:`taxi_tui.engine.teaching.lesson`) names what its board does: drive, edit
the state, read the reward table, watch the random agent, learn update by update, watch the map
fill in, train, compare, tune, reach the optimum. PageDown and PageUp (what a presentation clicker
sends) and the buttons turn pages; every board keeps its state, so going back finds it as it was.
``x`` opens the page's board full screen (the same session: it goes on there), and closing that
screen comes back to the lesson where it was.
"""

from __future__ import annotations

from dataclasses import replace

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.screen import ActiveBinding
from textual.widgets import Button, Footer, Header, Static

from taxi_tui.engine.errors import TaxiTuiError, printable
from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, make_env
from taxi_tui.engine.rl.episode import Tally
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.teaching.lesson import DRIVE_KINDS, HUMAN_KINDS, LEARN_KINDS, Materials, Page, page_config
from taxi_tui.messages import ScreenRequested
from taxi_tui.screens.board import BoardScreen
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
from taxi_tui.widgets.learn_view import LearnFrame, LearnView
from taxi_tui.widgets.lesson_deck import LessonDeck
from taxi_tui.widgets.lesson_page import LivePage
from taxi_tui.widgets.taxi_grid import TaxiGrid

#: The lesson's own keys, first in the footer: pages, exploring, then the board's.
LESSON_KEYS = [
    Binding("pagedown", "page(1)", "Next", key_display="PgDn",
            tooltip="The next page (a presentation clicker sends this)."),
    Binding("pageup", "page(-1)", "Prev", key_display="PgUp", tooltip="The previous page."),
    Binding("x", "explore", "Explore", tooltip="Open this page's board full screen; closing it comes back here."),
    Binding("n", "advance", "Step", tooltip="One step of the agent, or one Q-update."),
    Binding("r", "next_episode", "Next trip", tooltip="Start another trip."),
    Binding("g", "plot_next", "Plot", tooltip="Plot the next measure."),
    Binding("p", "pickup", "Pick", tooltip="Pick the passenger up (action 4); in the state editor, the next place."),
    Binding("d", "dropoff", "Drop", tooltip="Drop the passenger off (action 5); in the editor, the next destination."),
    *(Binding(key, f"move('{direction}')", direction.capitalize(), show=False, tooltip=f"Move {direction}.")
      for key, direction in (("up", "north"), ("down", "south"), ("left", "west"), ("right", "east"))),
]
#: Seconds an agent's finished trip stays on the board before the next one starts.
HOLD_SECONDS = 2.0
#: The screen ``x`` opens for each kind of page.
EXPLORE = {**{kind: "drive" for kind in DRIVE_KINDS}, "learn": "learn", "map": "learn", "train": "train",
           "hyper": "train", "compare": "compare"}


class LessonScreen(BoardScreen):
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

    BINDINGS = [
        # Speed keys work but stay out of the footer: a page's keys come first there.
        Binding("plus,equals_sign", "faster", "Faster", show=False, tooltip="Play faster."),
        Binding("minus", "slower", "Slower", show=False, tooltip="Play slower."),
        *LESSON_KEYS,
    ]

    def __init__(self, pages: list[Page], *, start: int = 0, materials: Materials | None = None, clock=None) -> None:
        super().__init__(clock=clock)
        self.pages = pages
        self.index = min(max(start, 0), len(pages) - 1)
        self.materials = materials or Materials()
        self._envs: dict[str, object] = {}
        self._hold: float | None = None
        #: Whether each page left had its map on (a page shows it as it was left).
        self._maps: dict[int, bool] = {}
        #: The speed each page left played at (its header's at first).
        self._speeds: dict[int, float] = {}

    @property
    def active_bindings(self) -> dict[str, ActiveBinding]:
        # The presenter's keys lead the footer (a small terminal cuts it short), whatever has focus.
        bindings = super().active_bindings
        own = {binding.action for binding in LESSON_KEYS}
        return {**{key: b for key, b in bindings.items() if b.binding.action in own}, **bindings}

    # Pages.
    @property
    def page(self) -> Page:
        return self.pages[self.index]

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
        yield LessonDeck(self.pages, self.materials, id="lesson-body")
        yield Footer(compact=True)

    async def on_mount(self) -> None:
        self.title = "taxi-tui: lesson"
        await self.show_page()

    async def action_page(self, delta: int) -> None:
        """Turn ``delta`` pages (the board of the page left keeps its state)."""
        index = min(max(self.index + delta, 0), len(self.pages) - 1)
        if index != self.index:
            self._maps[self.index], self._speeds[self.index] = self.map_on, self.speed
            self.index = index
            await self.show_page()

    @on(Button.Pressed, "#lesson-prev")
    async def _prev(self) -> None:
        await self.action_page(-1)

    @on(Button.Pressed, "#lesson-next")
    async def _next(self) -> None:
        await self.action_page(1)

    async def show_page(self) -> None:
        """Show the current page: its title, its text and its board (built the first time)."""
        page, index = self.page, self.index
        self.playing = False
        self._hold = None
        self.editing = False
        self.query_one("#lesson-title", Static).update(
            Text(f"Page {index + 1} of {len(self.pages)} · {printable(page.title)}"))
        self.query_one("#lesson-prev", Button).disabled = index == 0
        self.query_one("#lesson-next", Button).disabled = index == len(self.pages) - 1
        self.sub_title = printable(page.env)
        await self.query_one(LessonDeck).show(index)
        self._enter_board()

    def _live(self, index: int | None = None) -> LivePage | None:
        """Page ``index``'s live side, the current page's by default (None before it is built)."""
        decks = self.query(LessonDeck)
        return decks.first().live(self.index if index is None else index) if decks else None

    @on(LessonDeck.PageFilled)
    def _filled(self, event: LessonDeck.PageFilled) -> None:
        if event.index == self.index:
            self._enter_board()

    def _enter_board(self) -> None:
        """The page's board as it starts: its map, and playing if an agent drives it."""
        page = self.page
        if not self._has_board():
            self.refresh_bindings()
            return
        self.map_source = "learned"
        if page.live == "map" and self.index not in self._maps:
            # One slice throughout, the passenger in the taxi: the values spread back from the destination.
            self.map_slice = (TAXI_IN_TAXI, 0)
        elif page.live != "map":
            self.map_slice = None
        self.set_reactive(BoardScreen.map_on, self._maps.get(self.index, page.map))
        self.speed = self._speeds.get(self.index, page.speed)
        self._show()
        if not self.map_on:
            self.board_grid().policy = None
        if page.live in ("random", "train", "optimum", "next", "map"):
            self.playing = self.can_play()
        self.refresh_bindings()

    def closing(self) -> None:
        self.query_one(LessonDeck).stop_preparing()

    # The board (for the map and the editor).
    def _has_board(self) -> bool:
        live = self._live()
        return live is not None and live.has_board and bool(live.query(TaxiGrid))

    def board_grid(self) -> TaxiGrid:
        return self._live().query_one(TaxiGrid)

    def board_env(self):
        session = self.session
        if session is not None:
            return session.env
        return self._envs.setdefault(self.page.env, make_env(page_config(self.page)))

    def board_config(self):
        session = self.session
        return session.config.env if isinstance(session, LearnSession) else page_config(self.page)

    def board_table(self):
        session = self.session
        if isinstance(session, LearnSession):
            return session.q, session.start_value
        if isinstance(session, DriveSession) and session.qtable is not None:
            train = session.qtable.meta.train
            return session.q, None if train is None else train.q_init
        return None, None

    def board_state(self) -> int:
        session = self.session
        return session.shown_state if isinstance(session, LearnSession) else session.episode.state

    def apply_state(self, state: int) -> None:
        session = self.session
        try:
            session.put(state) if isinstance(session, LearnSession) else session.start_at(state)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        self._show()

    def board_changed(self) -> None:
        if self._has_board():
            self._show()

    def show_map(self) -> None:
        if self._has_board():
            super().show_map()

    def map_shown(self, view) -> None:
        for board in self._live().query(Dashboard):
            board.show_map_legend(view)
        for board in self._live().query(LearnView):
            board.show_map(view)

    # Showing.
    def _drive_frame(self, session: DriveSession) -> BoardFrame:
        episode = session.episode
        if self.editing and self.edit_parts is not None:
            frame = BoardFrame.of(session.env, self.edited_state(), Tally(), None, session.episode_number, session.q)
            return replace(frame, editing=True)
        return BoardFrame.of(session.env, episode.state, episode.tally, episode.last, session.episode_number, session.q)

    def _show(self) -> None:
        session, live = self.session, self._live()
        if live is None:
            return
        if isinstance(session, DriveSession):
            for board in live.query(Dashboard):
                board.frame = self._drive_frame(session)
        elif isinstance(session, LearnSession):
            editing = self.edited_state() if self.editing and self.edit_parts else None
            for board in live.query(LearnView):
                board.frame = LearnFrame.of(session, editing)
        if self.map_on:
            self.show_map()

    def on_screen_resume(self) -> None:
        # Back from exploring: the session may have gone on there.
        if self._has_board():
            self._show()
        self.refresh_bindings()

    # Keys.
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        kind, session = self.page.live, self.session
        board = session is not None and self._live() is not None
        if action in ("toggle_map", "edit_state"):
            return board and (action == "toggle_map" or kind in HUMAN_KINDS + LEARN_KINDS)
        mapped = self.check_map(action)
        if mapped is not None:
            return mapped and board
        if action == "page":
            return 0 <= self.index + int(parameters[0]) < len(self.pages)
        if action in ("move", "pickup", "dropoff"):
            return self.editing or (kind in HUMAN_KINDS and board and not session.episode.done)
        if action in ("toggle_play", "advance", "faster", "slower"):
            return board and (kind in LEARN_KINDS or kind not in HUMAN_KINDS) and not self.editing
        if action == "next_episode":
            return board and kind in DRIVE_KINDS
        if action == "plot_next":
            live = self._live()
            return live is not None and bool(live.query(".lesson-curves"))
        if action == "explore":
            return kind in EXPLORE and (board or kind in ("hyper", "compare"))
        return True

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        if action == "page":
            return "This is the last page." if int(parameters[0]) > 0 else "This is the first page."
        if self.editing:
            return "The state editor is open: enter puts the taxi there, esc cancels."
        session = self.session
        if action in ("move", "pickup", "dropoff") and isinstance(session, DriveSession):
            if session.episode.done:
                return "The trip is over: r starts another."
            return "An agent drives on this page: x opens its board to drive yourself."
        return None

    def take_action(self, action: int) -> None:
        """You drive the page's taxi: one ``env.step``."""
        session = self.session
        if isinstance(session, DriveSession) and not session.episode.done:
            session.step(action)
            self._show()
            self.refresh_bindings()

    def action_next_episode(self) -> None:
        """Another trip (the next episode of the page's seeded sequence)."""
        session = self.session
        if isinstance(session, DriveSession):
            session.next_episode()
            self._hold = None
            self._show()
            if self.page.live not in HUMAN_KINDS:
                self.playing = True
            self.refresh_bindings()

    def action_plot_next(self) -> None:
        for plot in self._live().query(".lesson-curves"):
            plot.next_measure()

    def action_explore(self) -> None:
        """Open the page's board full screen: the same session goes on there."""
        self.playing = False
        kind, session = self.page.live, self.session
        config = session.config.env if isinstance(session, LearnSession) else page_config(self.page)
        self.post_message(ScreenRequested(EXPLORE[kind], config, session=session if kind not in ("train", "hyper")
                                          else None, table=self.materials.table))

    # Playing.
    def can_play(self) -> bool:
        session, kind = self.session, self.page.live
        if session is None or self.editing or kind in HUMAN_KINDS:
            return False
        if isinstance(session, LearnSession):
            return not session.done
        return kind != "random" or not session.episode.done

    def play_steps(self, steps: int) -> int:
        session, kind = self.session, self.page.live
        if session is None:
            return 0
        if isinstance(session, LearnSession):
            return self._learn_steps(session, steps, whole_episodes=kind == "map")
        if session.episode.done:
            if kind == "random":
                return 0
            # A finished trip stays on the board a moment, then the next one starts.
            if self._hold is None:
                self._hold = self.clock() + HOLD_SECONDS
            elif self.clock() >= self._hold:
                self._hold = None
                session.next_episode()
                self._show()
            return steps
        taken = 0
        while taken < steps and not session.episode.done:
            session.agent_step()
            taken += 1
        self._show()
        return taken

    def _learn_steps(self, session: LearnSession, steps: int, whole_episodes: bool) -> int:
        taken = session.advance(steps, whole_episodes)
        if taken:
            self._show()
        return taken

    def action_advance(self) -> None:
        """One step (pausing playback)."""
        if self.can_play():
            self.playing = False
            self.play_steps(1)
