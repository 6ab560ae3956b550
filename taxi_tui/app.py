"""The App: its settings (the saves folder), the first screen, opening files, pushing screens,
the command palette, themes and notifications.

Screens never import each other: they reach the app through actions (``open``, ``help``) and one
message (:class:`~taxi_tui.messages.ScreenRequested`); the app has the screen made by the one
factory (:mod:`taxi_tui.screens.factory`) and pushes it. Only what the first screen needs is
imported here: the factory imports each screen when it is first made.
"""

from __future__ import annotations

# First: no collections while the modules below are imported (see start_up).
from taxi_tui import start_up

# isort: split
import asyncio
import gc
import os
import signal
import stat
import sys
import threading
import time
from collections.abc import Iterable
from functools import partial
from pathlib import Path

from textual import events
from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.notifications import Notification, Notify
from textual.screen import Screen

from taxi_tui.engine.errors import TaxiTuiError, Terminated, ending_signals, printable
from taxi_tui.engine.pacer import MAX_TICKS_PER_SECOND, SERVED_TICKS_PER_SECOND
from taxi_tui.exit_guard import (
    ENDING_SECONDS,
    LINGER_SECONDS,
    ExitGuard,
    lingering_threads,
)
from taxi_tui.key_filter import KeyStormFilter, noting_keys
from taxi_tui.messages import QTableOpened, ScreenRequested
from taxi_tui.screens.base import help_bindings
from taxi_tui.screens.factory import first_screen, make_screen
from taxi_tui.screens.help import HelpScreen
from taxi_tui.settings import PlaySettings, ReplaySettings, Settings
from taxi_tui.theme import HIGH_CONTRAST, THEMES, variables
from taxi_tui.widgets.bindings import FRAMEWORK_ACTIONS

# Everything imported by now (textual, the first screen's modules) lives as long as the process.
# Freezing it keeps the collector from walking it again: a full collection otherwise falls just
# before the first frame and costs it some 40 ms. Cycles made from here on are collected as usual
# (and, while an app starts, from its first frame on: see on_load).
gc.freeze()
start_up.resume()

#: A toast shows for at least this long, however late it is mounted (never a negative timer).
MIN_TOAST_SECONDS = 0.5


class _Toast(Notification):
    """A notification whose time left is never below :data:`MIN_TOAST_SECONDS`: Textual's toast
    sets a timer for the time left when it is mounted, and a negative timer spins a core."""

    @property
    def time_left(self) -> float:
        return max(MIN_TOAST_SECONDS, (self.raised_at + self.timeout) - time.time())


def served(app: App) -> bool:
    """Whether ``app`` runs for a browser tab (``taxi-tui serve``), not in a terminal."""
    web = sys.modules.get("textual.drivers.web_driver")  # imported if it is the driver
    return web is not None and issubclass(app.driver_class, web.WebDriver)


def _terminal_fd(served: bool) -> int | None:
    """The file whose hang-up means the app's terminal has gone: stdin's, when it is a terminal or,
    for an app ``served`` to a browser tab, the pipe its server writes the tab's keys into (Textual's
    web driver reads on to that pipe's end and the app stayed for ever once its server had gone);
    None when there is neither."""
    try:
        fd = sys.__stdin__.fileno()
        pipe = stat.S_ISFIFO(os.fstat(fd).st_mode)
    except (AttributeError, OSError, ValueError):
        return None
    return fd if os.isatty(fd) or (served and pipe) else None


def _close(loop: asyncio.AbstractEventLoop) -> None:
    """Close ``loop`` as ``asyncio.run`` does, but without waiting for the worker threads."""
    tasks = asyncio.all_tasks(loop)
    for task in tasks:
        task.cancel()
    if tasks:
        loop.run_until_complete(asyncio.gather(*tasks, return_exceptions=True))
    loop.run_until_complete(loop.shutdown_asyncgens())
    loop.close()


class TaxiApp(App[int]):
    """taxi-tui: drive the taxi, watch an agent drive it, replay episodes, train tables."""

    # Absolute, so subclasses defined elsewhere (tests, benchmarks) still find it; ships in the wheel.
    CSS_PATH = Path(__file__).with_name("app.tcss")
    TITLE = "taxi-tui"
    BINDINGS = [
        Binding("q", "quit", "Quit", tooltip="Quit taxi-tui."),
        Binding("question_mark", "help", "Help", key_display="?", tooltip="Show every key and the grid's legend."),
        Binding("t", "toggle_theme", "Theme", tooltip="Switch theme: dark, light, high contrast."),
        Binding("o", "open", "Open", tooltip="Open a replay or a Q-table from the saves folder."),
        Binding("w", "save_screenshot", "Screenshot", show=False,
                tooltip="Save the screen as an SVG picture into the saves folder (for slides)."),
    ]

    def __init__(self, settings: Settings | None = None) -> None:
        super().__init__()
        self.settings = settings or PlaySettings()
        self.register_theme(HIGH_CONTRAST)
        self.key_filter = KeyStormFilter()
        self.max_ticks_per_second = SERVED_TICKS_PER_SECOND if served(self) else MAX_TICKS_PER_SECOND
        self._lesson_materials = None
        #: Until when each notification shown (message, title, severity) stays on screen.
        self._showing: dict[tuple[str, str, str], float] = {}

    def lesson_materials(self):
        """What the lesson computes (its table, the comparison, the runs), once per app: the
        lesson opened again shows its pages at once instead of computing them again."""
        if self._lesson_materials is None:
            from taxi_tui.engine.teaching.lesson import Materials  # not for the first frame

            self._lesson_materials = Materials()
        return self._lesson_materials

    def run(self, *args, headless: bool = False, **kwargs):
        """Run the app in a terminal; ends within a bounded time however it ends (see
        :mod:`taxi_tui.exit_guard`). Raises :class:`Terminated` after SIGTERM or SIGHUP, once the
        terminal is restored, for the command line to report. Headless (a snapshot test), or off
        the main thread, it runs as Textual's apps do: the process is not the app's to end."""
        self._terminated = 0
        if headless or threading.current_thread() is not threading.main_thread():
            return super().run(*args, headless=headless, **kwargs)
        self._run_loop = loop = asyncio.new_event_loop()
        self._exit_guard = guard = ExitGuard()
        previous = {signum: signal.signal(signum, self._signalled) for signum in ending_signals()}
        guard.start(_terminal_fd(served(self)))
        try:
            # Our own loop, not asyncio.run's: that waits at its end for every worker thread, and one
            # busy with a lesson's figures or a training would hold the exit for seconds.
            result = super().run(*args, loop=loop, **kwargs)
        finally:
            for signum, handler in previous.items():
                signal.signal(signum, handler)
            _close(loop)
        guard.disarm()
        code = 128 + self._terminated if self._terminated else self.return_code or 0
        if lingering_threads():
            guard.arm(LINGER_SECONDS, code)
        if self._terminated:
            raise Terminated(self._terminated)
        return result

    def _signalled(self, signum: int, frame) -> None:
        # On the main thread, between any two bytecodes, even while it is blocked on a write to a
        # terminal that has gone: so it only arms the guard and hands the rest to the event loop,
        # or, the terminal gone, ends the process there (a shutdown would block writing to it).
        if signum == signal.SIGHUP:
            self._exit_guard.end_now(128 + signum, flush=False)
        self._exit_guard.arm(ENDING_SECONDS, 128 + signum)
        try:
            self._run_loop.call_soon_threadsafe(self._on_ending_signal, signum)
        except RuntimeError:
            pass  # the loop is closed: the app has ended already

    def _on_ending_signal(self, signum: int) -> None:
        self._terminated = signum
        self.exit(return_code=128 + signum)

    def exit(self, result=None, return_code: int = 0, message=None) -> None:
        guard = getattr(self, "_exit_guard", None)
        if guard is not None:
            guard.arm(ENDING_SECONDS, return_code)
        super().exit(result, return_code, message)

    def get_driver_class(self):
        # Called by App.__init__, before the filter is made: the driver looks it up at each key.
        return noting_keys(super().get_driver_class(), lambda key: self.key_filter.posted(key))

    @property
    def dropped_keys(self) -> int:
        """How many stale keys the storm filter dropped."""
        return self.key_filter.dropped

    def post_message(self, message) -> bool:
        if isinstance(message, events.Key):
            self.key_filter.posted(message)
        return super().post_message(message)

    async def on_event(self, event: events.Event) -> None:
        if isinstance(event, events.Key) and not self._typing() and self.key_filter.drops(event):
            return
        await super().on_event(event)

    def _typing(self) -> bool:
        """Whether keys go to a form's field: typed text is never a storm, every key of it counts."""
        from textual.widgets import Input

        return isinstance(self.focused, Input)

    @property
    def saves(self) -> Path:
        """The saves folder: every screen reads it from here."""
        return Path(self.settings.saves)

    def get_theme_variable_defaults(self) -> dict[str, str]:
        return variables(self.current_theme.dark)

    def on_load(self) -> None:
        self._first_frame = start_up.FirstFrame(self.key_filter)  # before the driver reads a key

    def on_unmount(self) -> None:
        self._first_frame.drawn()  # an app that ends before its first frame collects again

    def get_default_screen(self) -> Screen:
        return self._first_frame.of(first_screen(self.settings))

    def notify(self, message: str, *, title: str = "", severity: str = "information",
               timeout: float | None = None, markup: bool = False) -> None:
        """Notifications are always plain text, control characters escaped: messages quote file names
        and fields. (``markup`` is ignored: a widget's ``notify`` passes True by default.)

        One already showing is not raised again: a storm of keys can raise it many times.
        """
        if timeout is None:
            timeout = self.NOTIFICATION_TIMEOUT
        toast = _Toast(printable(message), printable(title), severity, timeout, markup=False)
        now, key = time.time(), (toast.message, toast.title, toast.severity)
        if self._showing.get(key, 0.0) > now:
            return
        if len(self._showing) > 64:  # forget the toasts that are gone
            self._showing = {k: until for k, until in self._showing.items() if until > now}
        self._showing[key] = now + max(MIN_TOAST_SECONDS, timeout)
        self.post_message(Notify(toast))

    def clear_notifications(self) -> None:
        self._showing.clear()
        super().clear_notifications()

    def action_help(self) -> None:
        """Show the help screen for the current screen (once)."""
        screen = self.screen
        if isinstance(screen, HelpScreen):
            return
        bindings = help_bindings(screen)
        session = getattr(screen, "session", None)
        config = getattr(session, "config", None)
        # A learner's config is the run's (TrainConfig), whose env is the EnvConfig that has a family.
        env = getattr(config, "env", config) if config is not None else getattr(screen, "env", None)
        family = getattr(env, "family", "")
        text = getattr(screen, "help_text", lambda: "")()
        # The Train screen has no grid: a legend there would explain marks that are nowhere.
        has_grid = bool(screen.query("TaxiGrid"))
        self.push_screen(HelpScreen(bindings, (family or "taxi") if has_grid else None, text))

    def action_save_screenshot(self) -> None:
        """Save the screen as SVG into the saves folder and say where (Textual's own screenshot
        command writes into the working folder, not atomically and past a served session's quota)."""
        # After the next refresh: the keys just before this one may not have reached the screen yet.
        self.call_after_refresh(self._save_screenshot)

    def _save_screenshot(self) -> None:
        from taxi_tui.export.screenshot import save_screenshot_svg

        try:
            path = save_screenshot_svg(self.export_screenshot(), self.saves,
                                       type(self.screen).__name__.removesuffix("Screen"))
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Screenshot", severity="error")
            return
        self.notify(f"Saved the screen to {path}", title="Screenshot")

    def action_open(self) -> None:
        """List the replays and Q-tables in the saves folder and open the chosen one."""
        from taxi_tui.screens.open_dialog import OpenDialog

        if not isinstance(self.screen, (OpenDialog, HelpScreen)):
            self.push_screen(make_screen("open", self.settings), self.open_path)

    def open_path(self, path: Path | None) -> None:
        """Open ``path``: a replay in the viewer, a Q-table for the current screen.

        A file that cannot be used becomes an error notification; the app keeps running.
        """
        if path is None:
            return
        from taxi_tui.engine.files.replay import load_replay, resimulate
        from taxi_tui.engine.files.storage import load_qtable

        try:
            if path.suffix == ".npz":
                self.screen.post_message(QTableOpened(load_qtable(path)))
                return
            replay = load_replay(path, saves=self.saves)
            check = resimulate(replay)
            viewer = make_screen("replay", ReplaySettings(saves=self.saves, replay=replay, check=check))
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Cannot open", severity="error", timeout=8)
            return
        self.push_screen(viewer)

    def on_qtable_opened(self, event: QTableOpened) -> None:
        """A table reached the app: the screen it was opened on cannot drive with it.

        A table handed back (``drive``) to a screen that does not drive is already saved: no word.
        """
        if not event.drive:
            self.notify(f"{event.table.name} is a Q-table: open it from the drive screen to drive with it.")

    def on_screen_requested(self, event: ScreenRequested) -> None:
        """Push the screen a screen asked for; one it cannot have becomes a notification.

        A table the pushed screen is dismissed with (the Train screen's) goes back to the screen
        that asked, as :class:`QTableOpened` with ``drive`` set. A screen asked for with ``replace``
        takes the asking one's place (the map editor's screen on the drawn map; over the first
        screen, it opens over it).
        """
        try:
            # Keys pressed since the request (the screen asked for, then n n n) wait while it is made.
            with self.key_filter.keeping(since=event.time):
                screen = make_screen(event.name, Settings(saves=self.saves), env=event.env, session=event.session,
                                     table=event.table)
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Cannot open", severity="error", timeout=6)
            return
        from taxi_tui.engine.files.storage import QTable

        if event.replace and len(self.screen_stack) > 1:
            # The first screen cannot be switched away (it has no result callback): the new one
            # opens over it instead, and escape goes back to it.
            self.switch_screen(screen)
            return
        requester = self.screen

        def handed_back(result: object) -> None:
            if isinstance(result, QTable):
                requester.post_message(QTableOpened(result, drive=True))

        self.push_screen(screen, handed_back)

    def push_screen(self, screen, callback=None, wait_for_dismiss: bool = False, *, mode: str | None = None):
        """Push ``screen``, keeping the keys pressed until it has drawn its first frame (see
        :meth:`_keep_keys_until_drawn`)."""
        release = self.key_filter.hold()
        pushed = super().push_screen(screen, callback, wait_for_dismiss=wait_for_dismiss, mode=mode)
        self._keep_keys_until_drawn(release)
        return pushed

    def switch_screen(self, screen):
        """Switch to ``screen``, keeping the keys pressed until it has drawn its first frame."""
        release = self.key_filter.hold()
        switched = super().switch_screen(screen)
        self._keep_keys_until_drawn(release)
        return switched

    def _keep_keys_until_drawn(self, release) -> None:
        """Call ``release`` once the screen on top has drawn its first frame.

        A screen that opens slowly (the Learn screen's optimum, the Train screen's form, the lesson)
        holds the app's queue meanwhile: the keys pressed then waited over the filter's limit with
        newer ones behind, and all but the last were dropped as a storm's. Kept, they reach the new
        screen in order; a storm after its first frame is dropped again.
        """
        if not self.screen.call_after_refresh(release):
            release()

    def action_toggle_theme(self) -> None:
        """The next theme: dark, light, high contrast."""
        index = THEMES.index(self.theme) if self.theme in THEMES else -1
        self.theme = THEMES[(index + 1) % len(THEMES)]

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        """Textual's own commands (without the ones the keys below repeat), then one per key that
        can act now (the screen's ``active_bindings``: the focused Board's, the screen's, the app's)."""
        active = [a for a in screen.active_bindings.values()
                  if a.enabled and not a.binding.system and a.binding.action not in FRAMEWORK_ACTIONS]
        ours = {a.binding.description for a in active if a.node is self}
        for command in super().get_system_commands(screen):
            if command.title not in ours:
                yield command
        # One command per action and node: where a subclass binds an action its base binds too (the
        # app's q for Textual's ctrl+q quit), the subclass's binding is listed, in the base's place.
        chosen = {}
        for a in active:
            chosen[id(a.node), a.binding.action] = a
        for a in chosen.values():
            key = a.binding.key_display or self.get_key_display(a.binding)
            yield SystemCommand(
                f"{a.binding.description} ({key})", a.binding.tooltip or a.binding.description,
                partial(a.node.run_action, a.binding.action),
            )
