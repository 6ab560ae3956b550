"""One lesson page's live side: its board (with a plot or the optimum's figures beside it), a page of
figures, or a note saying what the page waits for until the lesson has prepared it."""

from __future__ import annotations

from textual.containers import Vertical
from textual.widgets import Static

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.teaching.lesson import (
    DRIVE_KINDS, LEARN_KINDS, Materials, Page, optimum_table, optimum_text, page_session,
)
from taxi_tui.widgets.curves_plot import CurvesPlot
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
from taxi_tui.widgets.learn_view import LearnFrame, LearnView
from taxi_tui.widgets.lesson_figures import ComparisonFigures, HyperFigures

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


def optimum_return(config: EnvConfig) -> float:
    """The optimum's mean return, the line a page's plot is drawn against."""
    return optimum_table(config)[1].mean_return


def panel_classes(page: Page, small: bool) -> str:
    """The classes of a page's live side: its kind and the panels it shows at this size."""
    shown = PANELS.get(page.live, ((), ()))[0 if small else 1]
    return " ".join(["live", f"-live-{page.live}", *(f"-show-{panel}" for panel in shown)])


class LivePage(Vertical):
    """Page number ``number``'s live side. It makes the page's engine object (a drive session or a learner)
    once, when what it needs is ready, and keeps it: paging away and back finds it as it was."""

    def __init__(self, page: Page, number: int, *, small: bool, **kwargs) -> None:
        super().__init__(classes=panel_classes(page, small), **kwargs)
        self.page = page
        self.number = number
        self.small = small
        self.session: DriveSession | LearnSession | None = None
        #: Whether the page still waits for the lesson's materials (its note says for what).
        self.waiting = True
        self._made = False

    def fit(self, small: bool) -> None:
        """Show the panels of the small or the large layout."""
        self.small = small
        self.set_classes(panel_classes(self.page, small))

    @property
    def has_board(self) -> bool:
        """Whether the page shows a live board (not figures, not a note)."""
        return self.session is not None and not self.waiting

    async def fill(self, materials: Materials) -> None:
        """Show what the page has from ``materials``: its board and figures, or what it waits for."""
        page = self.page
        self.waiting = not materials.ready_for(page.live)
        if not self.waiting and not self._made:
            self._made = True
            try:
                self.session = page_session(page, materials.table)
            except TaxiTuiError as exc:
                self.notify(f"Page {self.number}: {exc}", title="Lesson", severity="error")
        await self.remove_children()
        if self.waiting or (self.session is None and page.live in DRIVE_KINDS + LEARN_KINDS):
            await self.mount(Static(WAITING.get(page.live, BROKEN), classes="lesson-note", markup=False))
            return
        await self.mount_all(self._widgets(materials))

    def _widgets(self, materials: Materials):
        page, session = self.page, self.session
        if isinstance(session, DriveSession):
            episode = session.episode
            frame = BoardFrame.of(session.env, episode.state, episode.tally, episode.last, session.episode_number,
                                  session.q)
            yield Dashboard(session.env, frame, classes="lesson-board")
            if page.live == "train":
                plot = CurvesPlot(optimum=optimum_return(session.config), measure="greedy", classes="lesson-curves")
                plot.curves = materials.table.curves
                yield plot
            if page.live == "optimum":
                yield Static(optimum_text(session.config), classes="lesson-figures", markup=False)
        elif isinstance(session, LearnSession):
            yield LearnView(session.env, LearnFrame.of(session), optimum=optimum_return(session.config.env),
                            updates_shown=1 if self.small else 4, classes="lesson-board")
        elif page.live == "compare":
            yield ComparisonFigures(materials.comparison)
        elif page.live == "hyper":
            yield HyperFigures(materials.hyper, optimum_return(EnvConfig()))
