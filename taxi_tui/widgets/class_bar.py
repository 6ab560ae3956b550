"""The lesson's line about the class, for a tab served in one: the presenter's counts, or a
student's name and whether they follow.

It owns the tab's seat in the class (:class:`~taxi_tui.engine.teaching.class_db.Seat`) and reads
the class file when it changes (:class:`~taxi_tui.widgets.class_watch.ClassWatch`: a follower when
the presenter's tab rings it, the presenter at a small poll): a follower's bar posts
:class:`ClassBar.PageLed` when the presenter's page is another or its board's settings changed, and
:class:`ClassBar.QuestionPosed` when a question is posed. The presenter's bar writes the page's
settings whenever they change (a reward edited on the board explored full screen reaches the class
while the teacher is there). A poll asks the file whether another tab has changed it since (``PRAGMA
data_version``, a few microseconds) and reads its rows only then; nothing is a channel to set up,
keep alive or lose when the server restarts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from rich.text import Text
from textual.message import Message
from textual.widgets import Static

from taxi_tui.engine.pacer import class_ticks_per_second
from taxi_tui.engine.teaching.class_db import Lead, Seat
from taxi_tui.engine.teaching.page_settings import same_settings, settings_key
from taxi_tui.messages import ScreenRequested
from taxi_tui.widgets.class_watch import ClassWatch, class_file
from taxi_tui.widgets.wording import fitting


class ClassBar(Static):
    """``seat``'s line; the screen says which page it shows with :meth:`showing`, ``settings``
    gives the settings of the presenter's page as they are now, and ``pages`` how many the lesson has."""

    DEFAULT_CSS = """
    ClassBar {
        height: 1;
        padding: 0 1;
        background: $accent 30%;
        color: $text;
        text-style: bold;
    }
    """

    @dataclass
    class PageLed(Message):
        """The presenter is on page ``page`` (0-based), its board on ``settings``, and this tab follows."""

        page: int
        settings: dict[str, Any] | None = None

    @dataclass
    class QuestionPosed(Message):
        """The presenter posed a question, and this tab follows."""

        question: int

    def __init__(self, seat: Seat, settings: Callable[[], dict[str, Any]] | None = None, *,
                 pages: int | None = None, **kwargs) -> None:
        super().__init__(markup=False, **kwargs)
        self.seat = seat
        self.pages = pages
        self.db = seat.db
        self.page: int | None = None
        #: The settings of the page shown, and what the follower's line says of them.
        self.settings: dict[str, Any] | None = None
        self.note = ""
        self.following = True
        self._settings_now = settings
        #: The presenter's page and settings this follower last turned to (so a change is taken once).
        self._followed: tuple[int, str] | None = None
        #: This tab's page and following as its row has them (a turn tells the bar twice: one write).
        self._written: tuple[int, bool] | None = None
        #: The question this tab has been shown (a question is shown once, not at every poll).
        self.question: int | None = None
        self._said = ""
        self._wordings: tuple[str, ...] = ()
        # The presenter's own board may have changed its settings, which is no change to the file.
        self._watch = ClassWatch(self.db, self.poll, rung=not seat.teacher,
                                 due=lambda: self.teacher and self._changed_settings() is not None)
        #: The page this tab is on its way to (the class's, when it opened): the presenter's tab
        #: leads only once there, so opening it again does not take the class back to page 1.
        self._landing: int | None = None

    @property
    def teacher(self) -> bool:
        return self.seat.teacher

    def on_mount(self) -> None:
        with class_file(self):
            self._seat_in_class()
        self._watch.start(self)
        self._read()

    def _seat_in_class(self) -> None:
        lead = self.db.lead()
        if lead is not None:
            # A late joiner (or the presenter's tab opened again) lands where the class is; a
            # student's poll then shows the question open, once they have a name to answer with.
            # (Not to a page this lesson lacks: the class file kept another lesson's, a longer one.)
            self._landing = lead.page if self.teacher and self._has_page(lead.page) else None
            self._follow(lead)
        if self.teacher:
            if not self.db.name(self.seat.session):
                self.db.set_name(self.seat.session, "Teacher")
        elif not self.db.name(self.seat.session):
            self.post_message(ScreenRequested("class-name"))

    def on_unmount(self) -> None:
        self._watch.stop()

    def _read(self) -> None:
        with class_file(self):
            self.poll()

    def _has_page(self, page: int) -> bool:
        return 0 <= page and (self.pages is None or page < self.pages)

    def showing(self, page: int, settings: dict[str, Any], note: str = "") -> None:
        """The screen shows ``page`` with ``settings`` (the class's, when this is the presenter);
        ``note``: what the follower's line says of them."""
        self.page, self.settings, self.note = page, settings, note
        if self._landing is not None:
            if page != self._landing:
                return
            self._landing = None
        if self.teacher:
            with class_file(self):
                lead = self.db.lead()
                if lead is None or lead.page != page:
                    self.db.set_lead(page, settings)
                elif not same_settings(lead.settings, settings):
                    self.db.set_settings(settings)
        # After the frame: sixty followers write their rows in the same moment of a turn, one
        # write at a time, and a tab waiting its turn to write would hold its new page back.
        self.call_after_refresh(self._write_page)
        self._read()

    def toggle_following(self) -> bool:
        """Leave the presenter (explore alone) or follow again; whether the tab follows now."""
        self.following = not self.following
        self._write_page()
        self._followed = None  # back: the presenter's page and settings, whatever they were when it left
        self._read()
        return self.following

    def _write_page(self) -> None:
        # Sixty tabs write their rows in the same moment of a turn, one write at a time.
        row = (self.page or 0, self.following)
        if row != self._written:
            with class_file(self):
                self.db.set_page(self.seat.session, *row)
                self._written = row

    def _follow(self, lead: Lead) -> None:
        self._followed = (lead.page, settings_key(lead.settings))
        self.post_message(self.PageLed(lead.page, lead.settings))

    def _changed_settings(self) -> dict[str, Any] | None:
        """The presenter's board's settings on the page shown, if they are no longer those the class has."""
        now = None if self._settings_now is None or self.page is None else self._settings_now()
        return None if now is None or same_settings(now, self.settings) else now

    def poll(self) -> None:
        """Read the class file: follow the presenter, or count the class for them."""
        lead = self.db.lead()
        if self.teacher:
            changed = self._changed_settings()
            if changed is not None:
                self.showing(self.page, changed)  # the board's settings changed on the page shown
                return
            connected, following, answered = self.db.counts(lead.question if lead else None)
            asked = f" · {answered} of {connected} answered" if lead is not None and lead.question else ""
            students = f"{connected} student{'s' * (connected != 1)}"
            self._say(f"Presenter · {students} connected · {following} following{asked} · a: ask the class  c: class board",
                      f"Presenter · {students} · {following} following{asked} · a: ask  c: class",
                      f"Presenter · {students} · {following} following{asked}")
            return
        named = self.db.name(self.seat.session)
        # Every student's tab shares the machine: an agent's page plays at the class's share of it.
        self.app.max_ticks_per_second = class_ticks_per_second(self.db.students())
        if self.following and lead is not None:
            if lead.page != self.page or self._followed != (lead.page, settings_key(lead.settings)):
                self._follow(lead)
            if lead.question is None:
                self.question = None
            elif lead.question != self.question and named:  # the name dialog first, then the question
                self.question = lead.question
                self.post_message(self.QuestionPosed(lead.question))
        name = named or "you"
        if self.following:
            note = f" · {self.note}" if self.note else ""
            self._say(f"{name} · following the teacher{note} · f: explore on your own",
                      f"{name} · following{note} · f: on your own")
        else:
            where = f" (the teacher is on page {lead.page + 1})" if lead is not None else ""
            short = f" (teacher: page {lead.page + 1})" if lead is not None else ""
            self._say(f"{name} · on your own{where} · f: follow the teacher again",
                      f"{name} · on your own{short} · f: follow again")

    def on_resize(self) -> None:
        # A poll finds nothing new in the file to say it again: the line fits itself to its width.
        if self._wordings:
            self._say(*self._wordings)

    def _say(self, *wordings: str) -> None:
        """Say the longest of ``wordings`` that fits the line (the last, the shortest, if none does):
        at 80 columns the presenter's line was cut off in the middle of its keys."""
        self._wordings = wordings
        text = fitting(self.content_size.width, *wordings)
        if text != self._said:
            self._said = text
            self.update(Text(text))
