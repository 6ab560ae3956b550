"""The guided lesson: pages of text, each beside a live board doing what the page describes.

A page (a Markdown file, see :mod:`taxi_tui.engine.teaching.lesson`) names what its board does: drive, edit
the state, read the reward table, watch the random agent, learn update by update, watch the map
fill in, train, compare, tune, reach the optimum. PageDown and PageUp (what a presentation clicker
sends) and the buttons turn pages; every board keeps its state, so going back finds it as it was.
``x`` opens the page's board full screen (the same session: it goes on there), and closing that
screen comes back to the lesson where it was.
"""

from __future__ import annotations

import asyncio
from dataclasses import replace
from functools import partial

from rich import box
from rich.table import Table
from rich.text import Text
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingsMap
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.widgets import Button, ContentSwitcher, Footer, Header, Markdown, Static
from textual.css.query import NoMatches
from textual.timer import Timer
from textual.widget import MountError
from textual.worker import Worker, WorkerState, get_current_worker

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, EnvConfig, make_env
from taxi_tui.engine.rl.episode import Tally
from taxi_tui.engine.errors import TaxiTuiError, printable
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.teaching.lesson import (
    DRIVE_KINDS, HUMAN_KINDS, LEARN_KINDS, Materials, Page, optimum_table, page_config, page_session, prepare,
)
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.tables import comparison_rows
from taxi_tui.messages import ScreenRequested
from taxi_tui.screens.board import BoardScreen
from taxi_tui.widgets.curves_plot import CurvesPlot, RunsPlot
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
from taxi_tui.widgets.learn_view import LearnFrame, LearnView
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
#: Seconds after a page is shown that the next one is built (in the background of the talk).
PREBUILD_AFTER = 0.6
#: Seconds an agent's finished trip stays on the board before the next one starts.
HOLD_SECONDS = 2.0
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
#: The screen ``x`` opens for each kind of page.
EXPLORE = {**{kind: "drive" for kind in DRIVE_KINDS}, "learn": "learn", "map": "learn", "train": "train",
           "hyper": "train", "compare": "compare"}
WAITING = {"train": "Training the tutorial's table (100,000 episodes, about a second)…",
           "compare": "Playing the tutorial's 100 episodes with both agents (a few seconds)…",
           "hyper": "Training three runs to compare (about a second)…"}


#: The bars of the comparison page: (measure, its key, how it is written).
BARS = (("steps per trip", "mean_timesteps", "{:,.2f}"), ("penalties per episode", "mean_penalties", "{:,.2f}"))
BAR_WIDTH = 60


def comparison_bars(figures: dict) -> Text:
    """The tutorial's two telling measures as bars: the random agent's against the Q-agent's and the
    optimum's (a sliver beside it: that is the lesson)."""
    text = Text()
    for title, key, fmt in BARS:
        values = {"random agent": figures["random_unbounded"][key], "Q-agent": figures["q"][key],
                  "optimum": 0.0 if key == "mean_penalties" else figures["optimum"].get(key)}
        top = max(v for v in values.values() if v is not None) or 1.0
        text.append(f"\n{title}\n", style="bold")
        for name, value in values.items():
            if value is not None:
                bar = "█" * int(round(BAR_WIDTH * value / top)) or "▏"
                text.append(f"  {name:<13}{bar} {fmt.format(value)}\n")
    return text


def page_text(page: Page) -> str:
    """A page's Markdown, control characters taken out (it is a teacher's file: text, not code)."""
    return "".join(c for c in page.text if c in "\n\t" or c.isprintable())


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
        #lesson-body { height: 1fr; }
        #lesson-texts { width: 40%; min-width: 34; max-width: 76; height: 1fr; }
        .lesson-text { height: 1fr; padding: 0 1 0 0; scrollbar-size-vertical: 1; }
        .lesson-text Markdown { margin: 0; padding: 0 1; }
        #live { width: 1fr; height: 1fr; }
        .live { width: 1fr; height: 1fr; }
        .lesson-note { height: auto; padding: 0 1; color: $text-muted; }
        .lesson-figures { height: auto; padding: 0 1; }
        .lesson-bars { height: auto; padding: 0 1; color: $text-accent; }
        &.-small .lesson-bars { display: none; }
        .lesson-curves { height: 1fr; min-height: 8; }
        .live Dashboard StatsPanel, .live Dashboard StatePanel, .live Dashboard QValues,
        .live Dashboard RewardTable { display: none; }
        .live.-show-stats Dashboard StatsPanel { display: block; }
        .live.-show-state Dashboard StatePanel { display: block; }
        .live.-show-q Dashboard QValues { display: block; }
        .live.-show-rewards Dashboard RewardTable { display: block; }
        .live.-live-map UpdatePanel, .live.-live-map QValues { display: none; }
        &.-small .live Dashboard { layout: vertical; }
        &.-small .live Dashboard #grid-column { width: 1fr; height: 1fr; min-height: 9; }
        &.-small .live Dashboard #panels { width: 1fr; height: auto; max-height: 12; }
        &.-small .live Dashboard .panel-column { width: 1fr; }
        &.-small .live LearnView { layout: vertical; }
        &.-small .live LearnView #learn-left { height: 1fr; min-height: 11; }
        &.-small .live LearnView #learn-right { width: 1fr; height: 1fr; }
        &.-small .live.-live-train .lesson-curves { height: 9; min-height: 6; }
        &.-small .live.-live-learn LearnStats { display: none; }
        &.-small .live EpisodeBanner, &.-small .live GridLegend { display: none; }
    }
    """

    BINDINGS = [
        # Speed keys work but stay out of the footer: a page's keys come first there.
        Binding("plus,equals_sign", "faster", "Faster", show=False, tooltip="Play faster."),
        Binding("minus", "slower", "Slower", show=False, tooltip="Play slower."),
    ]

    def __init__(self, pages: list[Page], *, start: int = 0, materials: Materials | None = None, clock=None) -> None:
        super().__init__(clock=clock)
        self._bindings = BindingsMap.merge([BindingsMap(LESSON_KEYS), self._bindings])
        self.pages = pages
        self.index = min(max(start, 0), len(pages) - 1)
        self.materials = materials or Materials()
        self.sessions: dict[int, DriveSession | LearnSession | None] = {}
        self._envs: dict[str, object] = {}
        self._hold: float | None = None
        self._optimum: dict[str, float] = {}
        #: Whether each page left had its map on (a page shows it as it was left).
        self._maps: dict[int, bool] = {}
        #: The speed each page left played at (its header's at first).
        self._speeds: dict[int, float] = {}
        self._builds: dict[int, asyncio.Future] = {}
        self._build_lock = asyncio.Lock()
        self._prebuild_timer: Timer | None = None

    # Pages.
    @property
    def page(self) -> Page:
        return self.pages[self.index]

    @property
    def session(self) -> DriveSession | LearnSession | None:
        """The current page's engine object, made the first time the page is shown."""
        return self.session_of(self.index)

    def session_of(self, index: int) -> DriveSession | LearnSession | None:
        """Page ``index``'s engine object (made the first time; None while it waits, or for figures)."""
        if index not in self.sessions:
            page = self.pages[index]
            if not self.materials.ready_for(page.live):
                return None
            try:
                self.sessions[index] = page_session(page, self.materials.table)
            except TaxiTuiError as exc:
                self.notify(f"Page {index + 1}: {exc}", title="Lesson", severity="error")
                self.sessions[index] = None
        return self.sessions[index]

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="lesson-bar"):
            yield Static(id="lesson-title", markup=False)
            for button_id, label in (("lesson-prev", "◀ Prev"), ("lesson-next", "Next ▶")):
                button = Button(label, id=button_id, compact=True)
                button.can_focus = False  # the page's keys (space, arrows) stay the board's
                yield button
        # Each page's text and board are mounted the first time it is shown and kept: turning back
        # to a page shows it at once, as it was.
        with Horizontal(id="lesson-body"):
            yield ContentSwitcher(id="lesson-texts")
            yield ContentSwitcher(id="live")
        yield Footer(compact=True)

    async def on_mount(self) -> None:
        self.title = "taxi-tui: lesson"
        self._fit()
        if not all(self.materials.ready_for(kind) for kind in ("train", "compare", "hyper")):
            self._prepare()
        await self.show_page()

    def on_resize(self) -> None:
        if self._fit():
            for container in self.query(".live"):
                index = int(str(container.id).removeprefix("live-"))
                container.set_classes(self._page_classes(self.pages[index]))

    def _fit(self) -> bool:
        """Choose the small or large layout from the terminal's size; whether it changed."""
        small = self.app.size.width < 150 or self.app.size.height < 40
        changed = small != self.has_class("-small")
        self.set_class(small, "-small")
        return changed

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
        await self._built(index)
        self.query_one("#lesson-texts", ContentSwitcher).current = f"text-{index}"
        self.query_one("#live", ContentSwitcher).current = f"live-{index}"
        self._enter_board()
        # While the presenter talks, the next page is built, so turning to it is as quick as turning back.
        if self._prebuild_timer is not None:
            self._prebuild_timer.stop()
        self._prebuild_timer = self.set_timer(PREBUILD_AFTER, partial(self._prebuild, index + 1))

    async def _built(self, index: int) -> None:
        """Page ``index``'s text and board, built once (a build under way is waited for, not repeated)."""
        build = self._builds.get(index)
        if build is None:
            build = self._builds[index] = asyncio.ensure_future(self._build(index))
        await asyncio.shield(build)

    async def _prebuild(self, index: int) -> None:
        if index >= len(self.pages) or not self.materials.ready_for(self.pages[index].live):
            return
        try:
            await self._built(index)
        except (MountError, NoMatches):
            # The screen is closing (the app quits): the page will be built if it is ever shown.
            self._builds.pop(index, None)

    def on_unmount(self) -> None:
        if self._prebuild_timer is not None:
            self._prebuild_timer.stop()

    async def _build(self, index: int) -> None:
        page = self.pages[index]
        texts = self.query_one("#lesson-texts", ContentSwitcher)
        scroll = VerticalScroll(Markdown(page_text(page), open_links=False), id=f"text-{index}",
                                classes="lesson-text", can_focus=False)
        scroll.display = False
        await texts.mount(scroll)
        await self._build_live(index)

    def _page_classes(self, page: Page) -> str:
        """The classes of a page's board: its kind and the panels it shows at this size."""
        small, large = PANELS.get(page.live, ((), ()))
        shown = small if self.has_class("-small") else large
        return " ".join(["live", f"-live-{page.live}", *(f"-show-{panel}" for panel in shown)])

    def _live(self, index: int | None = None) -> Vertical | None:
        """Page ``index``'s board, the current page's by default (None before it is built)."""
        # Not is_mounted: that is False while on_mount runs, and on_mount shows the first page.
        switchers = self.query("#live")
        if not switchers:
            return None
        found = switchers.first().query_children(f"#live-{self.index if index is None else index}")
        return found.first() if found else None

    async def _build_live(self, index: int) -> None:
        """Build page ``index``'s board (again, when what it waited for is ready), one build at a time:
        a page built in the background and a page rebuilt when the table is ready may meet."""
        async with self._build_lock:
            await self._build_live_now(index)

    async def _build_live_now(self, index: int) -> None:
        old = self._live(index)
        if old is not None:
            await old.remove()
        page, session = self.pages[index], self.session_of(index)
        container = Vertical(id=f"live-{index}", classes=self._page_classes(page))
        container.display = False
        await self.query_one("#live", ContentSwitcher).mount(container)
        if not self.materials.ready_for(page.live) or (session is None and page.live in DRIVE_KINDS + LEARN_KINDS):
            note = WAITING.get(page.live, "This page's board could not be made (see the message).")
            await container.mount(Static(note, classes="lesson-note", markup=False))
            return
        await container.mount_all(self._live_widgets(page, session))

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

    def _live_widgets(self, page: Page, session):
        if isinstance(session, DriveSession):
            yield Dashboard(session.env, self._drive_frame(session), classes="lesson-board")
            if page.live == "train" and self.materials.table is not None:
                plot = CurvesPlot(optimum=self._optimum_of(session.config), measure="greedy", classes="lesson-curves")
                plot.curves = self.materials.table.curves
                yield plot
            if page.live == "optimum":
                yield Static(self._optimum_text(session.config), classes="lesson-figures", markup=False)
        elif isinstance(session, LearnSession):
            yield LearnView(session.env, LearnFrame.of(session), optimum=self._optimum_of(session.config.env),
                            updates_shown=1 if self.has_class("-small") else 4, classes="lesson-board")
        elif page.live == "compare":
            yield Static(self._comparison_table(), classes="lesson-figures")
            yield Static(comparison_bars(self.materials.comparison), classes="lesson-bars")
            yield Static("x plays both agents side by side, episode by episode.", classes="lesson-note")
        elif page.live == "hyper":
            plot = RunsPlot(optimum=self._optimum_of(EnvConfig()), classes="lesson-curves")
            plot.runs = tuple((label, run.curves) for label, run in self.materials.hyper)
            yield plot
            yield Static(self._hyper_table(), classes="lesson-figures")

    # Figures.
    def _optimum_of(self, config: EnvConfig) -> float:
        if config.id not in self._optimum:
            self._optimum[config.id] = optimum_table(config)[1].mean_return
        return self._optimum[config.id]

    def _optimum_text(self, config: EnvConfig) -> str:
        import gymnasium as gym

        _, optimum = optimum_table(config)
        threshold = gym.spec(config.id).reward_threshold
        steps = "" if optimum.mean_steps is None else f", {optimum.mean_steps:.2f} steps"
        return (f"Exact optimum of {config.id}: mean return {optimum.mean_return:.2f}{steps} over its start "
                f"states. gymnasium's reward threshold: {threshold}. The taxi drives the optimal policy.")

    def _comparison_table(self) -> Table:
        c = self.materials.comparison
        table = Table(title=f"{c['episodes']} episodes from seed {c['seed']}, the same for both agents",
                      title_justify="left", box=box.SIMPLE_HEAD, expand=True, pad_edge=False)
        for head in ("measure", "random", "Q-agent", "optimum"):
            table.add_column(head, justify="left" if head == "measure" else "right")
        for row in comparison_rows([c["random_unbounded"], c["q"]], c["optimum"], short=True):
            table.add_row(*row)
        return table

    def _hyper_table(self) -> Table:
        """The runs, each in its colour on the plot, and the greedy return each ended with."""
        table = Table(box=box.SIMPLE_HEAD, expand=True, pad_edge=False)
        table.add_column("run (its colour on the plot)")
        table.add_column("greedy return at the end", justify="right")
        colours = RunsPlot.colours_of(self.app.theme_variables, len(self.materials.hyper))
        for (label, run), colour in zip(self.materials.hyper, colours):
            returns = run.curves.greedy_returns
            table.add_row(Text(f"■ {label}", style=colour), f"{returns[-1]:.2f}" if len(returns) else "")
        return table

    # The materials, computed once in the background.
    @work(thread=True, exclusive=True, group="materials", exit_on_error=False)
    def _prepare(self) -> None:
        worker = get_current_worker()
        prepare(self.materials, on_ready=lambda name: self.app.call_from_thread(self._ready, name),
                should_stop=lambda: worker.is_cancelled)

    async def _ready(self, name: str) -> None:
        # A page that waited for this is built now (its session too: the train page needs the table).
        for index, page in enumerate(self.pages):
            live = self._live(index)
            if not self.materials.ready_for(page.live) or live is None or not live.query(".lesson-note"):
                continue
            self.sessions.pop(index, None)
            await self._build_live(index)
            if index == self.index:
                self.query_one("#live", ContentSwitcher).current = f"live-{index}"
                self._enter_board()

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        if event.worker.group == "materials" and event.state == WorkerState.ERROR:
            self.notify(f"The lesson could not prepare its figures: {event.worker.error}", severity="error")

    def closing(self) -> None:
        self.workers.cancel_group(self, "materials")

    # The board (for the map and the editor).
    def _has_board(self) -> bool:
        live = self._live()
        return live is not None and bool(live.query(TaxiGrid)) and self.sessions.get(self.index) is not None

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
        session, live = self.sessions.get(self.index), self._live()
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
        kind, session = self.page.live, self.sessions.get(self.index)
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
        session = self.sessions.get(self.index)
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
        kind, session = self.page.live, self.sessions.get(self.index)
        config = session.config.env if isinstance(session, LearnSession) else page_config(self.page)
        self.post_message(ScreenRequested(EXPLORE[kind], config, session=session if kind not in ("train", "hyper")
                                          else None, table=self.materials.table))

    # Playing.
    def can_play(self) -> bool:
        session, kind = self.sessions.get(self.index), self.page.live
        if session is None or self.editing or kind in HUMAN_KINDS:
            return False
        if isinstance(session, LearnSession):
            return not session.done
        return kind != "random" or not session.episode.done

    def play_steps(self, steps: int) -> int:
        session, kind = self.sessions.get(self.index), self.page.live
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
