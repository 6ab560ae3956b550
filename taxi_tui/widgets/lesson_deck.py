"""The lesson's body: a deck of page texts beside a switcher of their live sides.

Each page's text and live side are mounted the first time it is shown (or, in the background, just
before) and kept, so turning back to a page shows it at once, as it was; the page built beforehand
waits laid out and drawn, unseen (:meth:`LessonDeck._stage`), so turning to it costs little. The
deck owns what the lesson computes once for its pages
(:class:`~taxi_tui.engine.teaching.lesson.Materials`): its worker prepares them, and a page that
waited for them shows them as soon as they are there.
"""

from __future__ import annotations

import asyncio
import gc
from dataclasses import dataclass
from functools import partial
from typing import Callable

from textual import work
from textual.app import ComposeResult
from textual.containers import Horizontal, VerticalScroll
from textual.css.query import NoMatches
from textual.css.scalar import Scalar, ScalarOffset, Unit
from textual.message import Message
from textual.reactive import Reactive
from textual.timer import Timer
from textual.widget import MountError, Widget
from textual.widgets import ContentSwitcher
from textual.worker import Worker, WorkerState, get_current_worker

from taxi_tui.engine.teaching.class_db import class_seat
from taxi_tui.engine.teaching.lesson import Materials, Page, prepare
from taxi_tui.engine.teaching.materials_cache import MaterialsCache
from taxi_tui.widgets.lesson_page import AGENT_KINDS, LivePage
from taxi_tui.widgets.lesson_text import lesson_text

#: Seconds after a page is shown that the next one is built (in the background of the talk).
PREBUILD_AFTER = 0.6
#: The same for a student's tab in a class, and how far the tabs' builds are spread after it: the
#: whole class turns at once, and sixty tabs building the next page 0.6 s after showing this one
#: took the machine from the tabs still drawing it; a turn reaches sixty within a second now, and a
#: build begun later than this left the tabs of a page whose agent plays still building it at the
#: presenter's next turn (8 s later). A presenter talks longer than this on a page.
PREBUILD_IN_CLASS = 1.5
PREBUILD_SPREAD = 2.0
#: The layer a page built beforehand waits in, off the screen (see :meth:`LessonDeck._stage`), and
#: the seconds after which its lines are drawn ahead (once it is laid out: a few frames).
STAGED_LAYER = "staged"
STAGED_OFFSET = ScalarOffset(Scalar(0, Unit.CELLS, Unit.WIDTH), Scalar.parse("100%", Unit.HEIGHT))
DRAW_STAGED_AFTER = 1.0
#: What the materials hold, and the pages that wait for each.
MATERIAL_KINDS = ("train", "compare", "hyper")


def page_text(page: Page) -> str:
    """A page's Markdown, control characters taken out (it is a teacher's file: text, not code)."""
    return "".join(c for c in page.text if c in "\n\t" or c.isprintable())


def class_materials() -> MaterialsCache | None:
    """Where a served class keeps the lesson's materials (beside its class file), or None: not in one."""
    seat = class_seat()
    return None if seat is None else MaterialsCache(seat.db.path.parent)


class PageSwitcher(ContentSwitcher):
    """A ``ContentSwitcher`` that does not draw itself again when it turns: the page it shows and the
    one it hides are laid out and drawn as they change, and its own lines (blank, behind them) stay
    as they were. Drawing them again, with the staged page's (see :func:`move`), took a follower's
    turn from 23 ms of CPU to 30."""

    current: Reactive[str | None] = Reactive(None, init=False, repaint=False)


def move(widget: Widget, layer: str | None, offset: ScalarOffset | None) -> None:
    """Put ``widget`` in ``layer`` at ``offset`` (None: as its styles say), laid out again but not
    drawn again: where a widget is does not change its lines (Textual's style properties mark a
    widget to be drawn again whatever changed, and a staged page's lines were drawn ahead)."""
    changed = False
    for rule, value in (("layer", layer), ("offset", offset)):
        changed |= widget.styles.clear_rule(rule) if value is None else widget.styles.set_rule(rule, value)
    if changed:
        widget.refresh(layout=True, repaint=False)


class LessonDeck(Horizontal):
    """The pages' texts beside their live sides; :meth:`show` turns to a page."""

    DEFAULT_CSS = """
    LessonDeck {
        height: 1fr;
        #lesson-texts { width: 40%; min-width: 34; max-width: 76; height: 1fr; }
        /* The scrollbar's column kept whether or not it shows: a text that just fits would otherwise
           wrap one way, need the bar, wrap the other way, and draw either one. */
        .lesson-text { height: 1fr; padding: 0 1 0 0; scrollbar-size-vertical: 1; scrollbar-gutter: stable; }
        .lesson-text Markdown, .lesson-text LessonText { margin: 0; padding: 0 1; }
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

    @dataclass
    class Prepared(Message):
        """The materials gained ``name`` (``table``, ``comparison`` or ``hyper``); posted by the worker."""

        name: str

    @dataclass
    class PageFilled(Message):
        """Page ``index`` (0-based) now shows what it waited for."""

        deck: LessonDeck
        index: int

    def __init__(self, pages: list[Page], materials: Materials, *, clock: Callable[[], float] | None = None,
                 **kwargs) -> None:
        super().__init__(**kwargs)
        self.pages = pages
        self.materials = materials
        self.clock = clock
        self._builds: dict[int, asyncio.Future] = {}
        #: The live side of each page built, by index (kept: a query would walk every page's widgets).
        self._lives: dict[int, LivePage] = {}
        self._fill_lock = asyncio.Lock()
        self._prebuild_timer: Timer | None = None
        #: The page built beforehand and laid out unseen, if any (see :meth:`_stage`).
        self._staged: int | None = None
        self.prebuild_after = PREBUILD_AFTER
        #: Whether the objects alive once a page is built are kept out of the garbage collector's
        #: rounds (a student's tab, see :meth:`_build`).
        self.freeze_built = False
        #: Whether the page after an agent's page is built with it, before either is shown (a
        #: student's tab, see :meth:`_prebuild`).
        self.ahead_of_agents = False

    def compose(self) -> ComposeResult:
        yield PageSwitcher(id="lesson-texts")
        yield PageSwitcher(id="live")

    def on_mount(self) -> None:
        self._fit()
        if not all(self.materials.ready_for(kind) for kind in MATERIAL_KINDS):
            self.prepare_materials()

    def on_unmount(self) -> None:
        if self._prebuild_timer is not None:
            self._prebuild_timer.stop()

    @property
    def small(self) -> bool:
        return self.has_class("-small")

    def on_resize(self) -> None:
        if self._fit():
            for live in self.query_one("#live", ContentSwitcher).query_children(LivePage):
                live.fit(self.small)

    def _fit(self) -> bool:
        """Choose the small or large layout from the terminal's size; whether it changed."""
        small = self.app.size.width < 150 or self.app.size.height < 40
        changed = small != self.small
        self.set_class(small, "-small")
        return changed

    def live(self, index: int) -> LivePage | None:
        """Page ``index``'s live side (None before it is built)."""
        return self._lives.get(index)

    async def show(self, index: int) -> LivePage | None:
        """Turn to page ``index`` (built the first time; the page left stops where it is); the next one
        is built while it is read."""
        self._fit()
        try:
            await self._built(index)
        except (MountError, NoMatches):
            if self.app.is_running:
                raise
            # The app quits while the page is built (a follower turned, then q): not an error.
            self._builds.pop(index, None)
            return None
        lives = self.query_one("#live", ContentSwitcher)
        left = lives.visible_content
        if isinstance(left, LivePage) and left.id != f"live-{index}":
            left.leave()
        staged = self._staged
        if staged is not None and staged != index:
            self._stage(staged, False)
            self._displayed(staged, False)  # not shown: out of the layout, as any page left
        self._stage(index, False)
        self.query_one("#lesson-texts", ContentSwitcher).current = f"text-{index}"
        lives.current = f"live-{index}"
        if self._prebuild_timer is not None:
            self._prebuild_timer.stop()
        self._prebuild_timer = self.set_timer(self.prebuild_after, partial(self._prebuild, index + 1))
        return self.live(index)

    async def _built(self, index: int) -> None:
        """Page ``index``'s text and live side, built once (a build under way is waited for, not repeated)."""
        build = self._builds.get(index)
        if build is None:
            build = self._builds[index] = asyncio.ensure_future(self._build(index))
        await asyncio.shield(build)

    def _text(self) -> VerticalScroll | None:
        shown = self.query_one("#lesson-texts", ContentSwitcher).visible_content
        return shown if isinstance(shown, VerticalScroll) else None

    def scroll_text(self, lines: int) -> None:
        """Scroll the page's text ``lines`` down (up when negative), at once: a presenter's key."""
        text = self._text()
        if text is not None:
            text.scroll_relative(y=lines, animate=False)

    async def _prebuild(self, index: int) -> None:
        if not self._can_build(index):
            return
        if self.is_attached and self.app.screen is not self.screen:
            # Something is over the lesson (a student's name asked as they join, a question): a
            # class of sixty joining at once draws its first screens first, and builds ahead after.
            self._prebuild_timer = self.set_timer(self.prebuild_after, partial(self._prebuild, index))
            return
        if not await self._build_ahead(index):
            return
        if self.is_attached and self._staged is None and self.live(index) is not self._shown():
            self._stage(index, True)
            self._displayed(index, True)
            self.set_timer(DRAW_STAGED_AFTER, partial(self._draw_staged, index))
        if self.ahead_of_agents and self.pages[index].live in AGENT_KINDS:
            # The page after an agent's page is built now, on the quiet page before it (it is staged
            # once the agent's page is shown): built while the agent played, sixty tabs' builds
            # and the agent's frames wanted more of the two cores than the presenter's 8 s held.
            await self._build_ahead(index + 1)

    def _can_build(self, index: int) -> bool:
        return index < len(self.pages) and self.materials.ready_for(self.pages[index].live)

    async def _build_ahead(self, index: int) -> bool:
        """Build page ``index`` before it is shown, if it can be; whether it is built."""
        if not self._can_build(index):
            return False
        try:
            await self._built(index)
        except (MountError, NoMatches):
            # The screen is closing (the app quits): the page will be built if it is ever shown.
            self._builds.pop(index, None)
            return False
        return True

    def _shown(self) -> LivePage | None:
        shown = self.query_one("#live", ContentSwitcher).visible_content
        return shown if isinstance(shown, LivePage) else None

    def _displayed(self, index: int, displayed: bool) -> None:
        self.query_one(f"#text-{index}").display = displayed
        self.live(index).display = displayed

    def _stage(self, index: int, staged: bool) -> None:
        """Put page ``index`` (its text and live side) where a page built beforehand waits, or take it out.

        A page shown for the first time is laid out, then each of its widgets, sized for the first
        time, asks Textual for a second layout and a repaint, and every line of it is drawn for the
        first time: a follower's turn spent most of its time there, sixty tabs at once. A staged
        page goes through it while the page before is read: it is in the layout at the size it will
        have, in a layer of its own (so it takes the whole side, not half of it), moved off by its
        own height (so nothing of it reaches the screen or the mouse), and its lines are drawn
        ahead (:meth:`_draw_staged`). The turn only moves it into place. Its keys are out of reach
        meanwhile (:meth:`LivePage.allow_focus`).
        """
        if staged == (self._staged == index):
            return
        self._staged = index if staged else None
        text, live = self.query_one(f"#text-{index}"), self.live(index)
        for widget in (text, live):
            move(widget, STAGED_LAYER if staged else None, STAGED_OFFSET if staged else None)
        text.can_focus_children = not staged
        live.staged = staged

    def _draw_staged(self, index: int) -> None:
        # Each widget keeps the lines it drew while its size and content stay: drawn here, once the
        # staged page is laid out (its widgets sized twice), they are what the turn's frame shows,
        # not drawn again then. Off the screen, nothing else would draw them before the turn.
        if self._staged != index:
            return
        for page in (self.query_one(f"#text-{index}"), self.live(index)):
            for widget in (page, *page.query("*")):
                if widget.display and widget.size:
                    widget.render_lines(widget.size.region)

    async def _build(self, index: int) -> None:
        page = self.pages[index]
        scroll = VerticalScroll(lesson_text(page_text(page)), id=f"text-{index}",
                                classes="lesson-text", can_focus=False)
        scroll.display = False
        await self.query_one("#lesson-texts", ContentSwitcher).mount(scroll)
        live = LivePage(page, index + 1, small=self.small, clock=self.clock, id=f"live-{index}")
        live.display = False
        await self.query_one("#live", ContentSwitcher).mount(live)
        self._lives[index] = live
        await self._fill(live)
        if self.freeze_built:
            # A full collection walks every object the tab holds (its pages, Textual, numpy,
            # gymnasium): 60 to 300 ms, falling on a turn in one of four, and on sixty tabs of a class
            # turning at once. Objects alive once a page is built live as long as the tab: frozen,
            # the collector's rounds walk only what came after.
            gc.freeze()

    async def _fill(self, live: LivePage) -> None:
        # A page built in the background and the same page filled when its materials arrive may meet.
        async with self._fill_lock:
            await live.fill(self.materials)

    @work(thread=True, exclusive=True, group="materials", exit_on_error=False)
    def prepare_materials(self) -> None:
        """Compute what the materials lack, in the background, page by page."""
        worker = get_current_worker()
        prepare(self.materials, on_ready=lambda name: self.post_message(self.Prepared(name)),
                should_stop=lambda: worker.is_cancelled, cache=class_materials())

    async def on_lesson_deck_prepared(self, event: Prepared) -> None:
        for index, page in enumerate(self.pages):
            live = self.live(index)
            if live is not None and live.waiting and self.materials.ready_for(page.live):
                await self._fill(live)
                self.post_message(self.PageFilled(self, index))

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        if event.worker.group == "materials" and event.state == WorkerState.ERROR:
            self.notify(f"The lesson could not prepare its figures: {event.worker.error}", severity="error")

    def stop_preparing(self) -> None:
        """Stop the materials' worker (its comparison process with it)."""
        self.workers.cancel_group(self, "materials")
