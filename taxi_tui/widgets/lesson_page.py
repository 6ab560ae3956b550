"""One lesson page's live side: its Board (with a plot or the optimum's figures under it), a page of
figures, or a note saying what the page waits for until the lesson has prepared it.

The page owns its engine object (through its Board) and shows it: the Board plays, steps, draws the
map and edits the state, and says so in messages; the page draws the frames on its panels.
"""

from __future__ import annotations

import time
from typing import Callable

from textual import on
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import Static

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, EnvConfig
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.teaching.lesson import (
    DRIVE_KINDS, HUMAN_KINDS, LEARN_KINDS, Materials, Page, optimum_table, optimum_text, page_config, page_session,
)
from taxi_tui.engine.teaching.race import RACE_PAIR
from taxi_tui.widgets.board import Board, BoardMessage
from taxi_tui.widgets.curves_plot import CurvesPlot
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
from taxi_tui.widgets.learn_view import LearnFrame, LearnView
from taxi_tui.widgets.lesson_board import LessonBoard, LessonDriveSource, LessonLearnSource
from taxi_tui.widgets.lesson_figures import ComparisonFigures, HyperFigures
from taxi_tui.widgets.race_figures import RaceFigures

#: Which panels a board page shows: (on a small terminal, on a large one).
PANELS = {
    "drive": (("stats",), ("stats", "state")),
    "editor": (("state",), ("state", "rewards")),
    "reward": (("rewards",), ("rewards", "state")),
    "random": (("stats",), ("stats", "state")),
    "train": ((), ("stats", "q")),
    "optimum": ((), ("q", "stats")),
    "next": (("stats",), ("stats", "state")),
}
#: What a page that waits for the lesson's materials says meanwhile.
WAITING = {"train": "Training the tutorial's table (100,000 episodes, about a second)…",
           "compare": "Playing the tutorial's 100 episodes with both agents (a few seconds)…",
           "hyper": "Training three runs to compare (about a second)…"}
BROKEN = "This page's board could not be made (see the message)."
#: The pages where an agent drives or learns on its own: they play as soon as they are shown.
AGENT_KINDS = ("random", "train", "optimum", "next", "map")


def optimum_return(config: EnvConfig) -> float:
    """The optimum's mean return, the line a page's plot is drawn against."""
    return optimum_table(config)[1].mean_return


def panel_classes(page: Page, small: bool) -> str:
    """The classes of a page's live side: its kind and the panels it shows at this size."""
    shown = PANELS.get(page.live, ((), ()))[0 if small else 1]
    return " ".join(["live", f"-live-{page.live}", *(f"-show-{panel}" for panel in shown)])


class LivePage(Vertical):
    """Page number ``number``'s live side. It makes the page's engine object (a drive session or a
    learner) once, when what it needs is ready, and keeps it in its Board: paging away and back finds
    it as it was, map, speed and all."""

    BINDINGS = [
        Binding("r", "next_trip", "Next trip", tooltip="Start another trip."),
        Binding("g", "plot_next", "Plot", tooltip="Plot the next measure."),
    ]

    def __init__(self, page: Page, number: int, *, small: bool, clock: Callable[[], float] | None = None,
                 **kwargs) -> None:
        super().__init__(classes=panel_classes(page, small), **kwargs)
        self.page = page
        self.number = number
        self.small = small
        self.clock = clock or time.monotonic
        self.session: DriveSession | LearnSession | None = None
        #: Whether the page still waits for the lesson's materials (its note says for what).
        self.waiting = True
        self._made = False
        #: The board's view (a Dashboard or a LearnView) once shown: kept, as a query walked the
        #: page's widgets three times a tick of an agent's play.
        self._view_shown: Dashboard | LearnView | None = None
        #: The env and seed the board runs on, when not the page's own (the presenter's, in a class).
        self.led: tuple[EnvConfig, int] | None = None
        #: Whether the page waits off the screen, built beforehand (its keys out of reach meanwhile).
        self.staged = False

    def allow_focus(self) -> bool:
        return self.can_focus and not self.staged

    def allow_focus_children(self) -> bool:
        return self.can_focus_children and not self.staged

    def fit(self, small: bool) -> None:
        """Show the panels of the small or the large layout."""
        self.small = small
        self.set_classes(panel_classes(self.page, small))

    @property
    def board(self) -> LessonBoard | None:
        """The page's board (None for a page of figures, or while it waits)."""
        boards = self.query_children(LessonBoard)
        return boards.first() if boards else None

    async def fill(self, materials: Materials) -> None:
        """Show what the page has from ``materials``: its board and figures, or what it waits for."""
        self.waiting = not materials.ready_for(self.page.live)
        if not self.waiting and not self._made:
            self._made = True
            self.session = self._make(materials, self.led)
        await self._show_made(materials)

    async def run_on(self, config: EnvConfig, seed: int, materials: Materials) -> None:
        """Make the page's board again, on ``config`` from ``seed`` (a page still waiting makes it so
        once its materials are there; settings that cannot be made leave the board as it is)."""
        if not self._made:
            self.led = (config, seed)
            return
        session = self._make(materials, (config, seed))
        if session is not None:
            self.led, self.session = (config, seed), session
            await self._show_made(materials)

    def _make(self, materials: Materials, led: tuple[EnvConfig, int] | None) -> DriveSession | LearnSession | None:
        config, seed = (None, 0) if led is None else led
        try:
            return page_session(self.page, materials.table, config, seed)
        except TaxiTuiError as exc:
            self.notify(f"Page {self.number}: {exc}", title="Lesson", severity="error")
            return None

    async def _show_made(self, materials: Materials) -> None:
        page = self.page
        await self.remove_children()
        self._view_shown = None
        # A page without a board takes the keys itself (g plots the next measure); a board page's Board does.
        self.can_focus = self.session is None
        if self.waiting or (self.session is None and page.live in DRIVE_KINDS + LEARN_KINDS):
            await self.mount(Static(WAITING.get(page.live, BROKEN), classes="lesson-note", markup=False))
            return
        # The figures first and the board's view last: a page whose view is there is whole.
        await self.mount_all(self._figures(materials))
        if self.session is not None:
            board = LessonBoard(self._source(), speed=page.speed, clock=self.clock)
            board.set_reactive(Board.map_on, page.map)
            if page.live == "map":
                # One slice throughout, the passenger in the taxi: the values spread back from the destination.
                board.map.slice = (TAXI_IN_TAXI, 0)
            await self.mount(board, before=0)
            self._view_shown = self._view()
            await board.mount(self._view_shown)

    def _source(self) -> LessonDriveSource | LessonLearnSource:
        if isinstance(self.session, LearnSession):
            return LessonLearnSource(self.session, self.page.live)
        return LessonDriveSource(self.session, self.page.live, self.clock)

    def _view(self) -> Dashboard | LearnView:
        session = self.session
        if isinstance(session, LearnSession):
            # As wide as the page shown beside it (this one is not laid out yet).
            return LearnView(session.env, LearnFrame.of(session), optimum=optimum_return(session.config.env),
                             width=self.parent.size.width or None,
                             algorithm=session.config.algorithm, updates_shown=1 if self.small else 4,
                             classes="lesson-board")
        return Dashboard(session.env, BoardFrame.of_drive(self.session), classes="lesson-board")

    def _figures(self, materials: Materials):
        page, session = self.page, self.session
        if page.live == "train":
            plot = CurvesPlot(optimum=optimum_return(session.config), measure="greedy", classes="lesson-curves")
            plot.curves = materials.table.curves
            yield plot
        elif page.live == "optimum":
            yield Static(optimum_text(session.config), classes="lesson-figures", markup=False)
        elif page.live == "compare":
            yield ComparisonFigures(materials.comparison)
        elif page.live == "hyper":
            yield HyperFigures(materials.hyper, optimum_return(EnvConfig()))
        elif page.live == "race":
            yield RaceFigures(page_config(page), RACE_PAIR)

    # Entering and leaving.
    def enter(self) -> None:
        """The page is shown: its board takes the keys, and an agent's page plays."""
        board = self.board
        if board is None:
            self.focus()
            return
        # Focused now, not after the next frame as ``focus()`` does: the turn's frame shows the
        # page with its keys, where the focus coming later cost a second frame and a second footer.
        self.screen.set_focus(board, scroll_visible=False)
        self.show()
        if self.page.live in AGENT_KINDS:
            board.playing = board.source.can_play()

    def leave(self) -> None:
        """The page is turned: its board stops where it is."""
        board = self.board
        if board is not None:
            board.playing = False
            board.editing = False
            if isinstance(board.source, LessonDriveSource):
                board.source.hold = None

    # Showing.
    def show(self) -> None:
        """Show the session as it is now, map and all (it may have gone on elsewhere: explored full screen)."""
        board = self.board
        if board is not None:
            self._draw(board)
            board.show_map()

    def _draw(self, board: LessonBoard) -> None:
        edited, view = board.edited_state, self._view_shown
        if isinstance(view, LearnView) and isinstance(self.session, LearnSession):
            view.frame = LearnFrame.of(self.session, edited)
        elif isinstance(view, Dashboard):
            view.frame = BoardFrame.of_drive(self.session, edited)

    @on(Board.Stepped)
    @on(Board.SteppedBack)
    @on(Board.StateEdited)
    @on(Board.StatePut)
    def _board_moved(self, event: BoardMessage) -> None:
        # The Board has drawn its map already: the panels follow.
        self._draw(event.board)

    @on(Board.MapChanged)
    def _map_changed(self, event: Board.MapChanged) -> None:
        view = self._view_shown
        if isinstance(view, Dashboard):
            view.show_map_legend(event.view)
        elif isinstance(view, LearnView):
            view.show_map(event.view)

    # Keys.
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "next_trip":
            return isinstance(self.session, DriveSession) and self.board is not None
        if action == "plot_next":
            return bool(self.query(".lesson-curves"))
        return True

    def action_next_trip(self) -> None:
        """Another trip (the next episode of the page's seeded sequence)."""
        board = self.board
        board.source.next_trip()
        self.show()
        if self.page.live not in HUMAN_KINDS:
            board.playing = True
        self.screen.refresh_bindings()

    def action_plot_next(self) -> None:
        for plot in self.query(".lesson-curves"):
            plot.next_measure()
