"""The App: its settings (the saves folder), the first screen, opening files, pushing screens,
the command palette, themes and notifications.

Screens never import each other: they reach the app through actions (``open``, ``help``) and
messages (:mod:`taxi_tui.messages`), and the app pushes the screen that answers.
"""

from __future__ import annotations

import asyncio
import threading
import time
from collections.abc import Iterable
from functools import partial
from pathlib import Path

from textual import events
from textual._time import get_time
from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.notifications import Notification, Notify
from textual.screen import Screen

from taxi_tui.engine.errors import TaxiTuiError, Terminated, ending_signals, printable
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.qlearning import DEFAULT_PRESET, preset
from taxi_tui.engine.session import DriveSession
from taxi_tui.messages import LearnRequested, QTableOpened, ScreenRequested, TableInfoRequested, TrainRequested
from taxi_tui.screens.base import help_bindings
from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.help import HelpScreen
from taxi_tui.screens.learn import LearnScreen
from taxi_tui.screens.open_dialog import OpenDialog
from taxi_tui.screens.replay_viewer import ReplayViewer
from taxi_tui.screens.table_info import TableInfo
from taxi_tui.screens.train import TrainScreen
from taxi_tui.settings import LearnSettings, PlaySettings, ReplaySettings, Settings, TeachSettings
from taxi_tui.theme import HIGH_CONTRAST, THEMES, variables
from taxi_tui.widgets.bindings import FRAMEWORK_ACTIONS

#: A toast shows for at least this long, however late it is mounted (never a negative timer).
MIN_TOAST_SECONDS = 0.5
#: A key that waited longer than this for its turn, with newer keys behind it, is dropped: after a
#: storm of keys the app answers the newest within a second instead of working off a backlog.
STALE_KEY_SECONDS = 0.5
#: Keys never dropped, however late: the ways out.
NEVER_DROPPED = frozenset({"q", "escape", "ctrl+c", "ctrl+q"})


class _Toast(Notification):
    """A notification whose time left is never below :data:`MIN_TOAST_SECONDS`: Textual's toast
    sets a timer for the time left when it is mounted, and a negative timer spins a core."""

    @property
    def time_left(self) -> float:
        return max(MIN_TOAST_SECONDS, (self.raised_at + self.timeout) - time.time())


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
    ]

    def __init__(self, settings: Settings | None = None) -> None:
        super().__init__()
        self.settings = settings or PlaySettings()
        self.register_theme(HIGH_CONTRAST)
        #: When the newest key was posted (by the driver's thread), and how many stale keys were dropped.
        self._newest_key = 0.0
        self.dropped_keys = 0

    def on_mount(self) -> None:
        # SIGTERM raised inside the event loop would kill whichever task it lands in (and asyncio
        # prints that task's traceback at exit): here it asks the app to exit, the terminal is
        # restored as on q, and run() then raises Terminated for the command line to report.
        self._terminated = False
        if not self.is_headless and threading.current_thread() is threading.main_thread():
            try:
                loop = asyncio.get_running_loop()
                for signum in ending_signals():
                    loop.add_signal_handler(signum, self._on_ending_signal, signum)
            except (NotImplementedError, RuntimeError, ValueError):
                pass  # no signal handlers on this platform's loop: the command line's handler stays

    def _on_ending_signal(self, signum: int) -> None:
        self._terminated = signum
        self.exit(return_code=128 + signum)

    def run(self, *args, **kwargs):
        result = super().run(*args, **kwargs)
        if getattr(self, "_terminated", False):
            raise Terminated(self._terminated)
        return result

    def post_message(self, message) -> bool:
        if isinstance(message, events.Key):
            self._newest_key = max(self._newest_key, message.time)
        return super().post_message(message)

    async def on_event(self, event: events.Event) -> None:
        if (isinstance(event, events.Key) and not event.is_forwarded and event.key not in NEVER_DROPPED
                and self._newest_key > event.time and get_time() - event.time > STALE_KEY_SECONDS):
            self.dropped_keys += 1
            return
        await super().on_event(event)

    @property
    def saves(self) -> Path:
        """The saves folder: every screen reads it from here."""
        return Path(self.settings.saves)

    def get_theme_variable_defaults(self) -> dict[str, str]:
        return variables(self.current_theme.dark)

    def get_default_screen(self) -> Screen:
        s = self.settings
        if isinstance(s, ReplaySettings) and s.replay is not None and s.check is not None:
            return ReplayViewer(s.replay, s.check, speed=s.speed)
        if isinstance(s, LearnSettings):
            return self.learn_screen(s.config or preset(DEFAULT_PRESET), s.qtable, s.speed, s.autoplay)
        if isinstance(s, TeachSettings):
            return self.teaching_screen(s)
        if not isinstance(s, PlaySettings):
            s = PlaySettings(saves=s.saves)
        session = DriveSession(s.env, s.seed, start_state=s.start_state, max_steps=s.max_steps,
                               driver=s.driver, qtable=s.qtable, epsilon=s.epsilon)
        return DriveScreen(session, speed=s.speed, autoplay=s.autoplay, record=s.record,
                           train_if_missing=s.train_if_missing, qtable_note=s.qtable_note)

    def notify(self, message: str, *, title: str = "", severity: str = "information",
               timeout: float | None = None, markup: bool = False) -> None:
        """Notifications are always plain text, control characters escaped: messages quote file names
        and fields. (``markup`` is ignored: a widget's ``notify`` passes True by default.)"""
        if timeout is None:
            timeout = self.NOTIFICATION_TIMEOUT
        self.post_message(Notify(_Toast(printable(message), printable(title), severity, timeout, markup=False)))

    def _on_notify(self, event: Notify) -> None:
        # A storm of keys can raise one notification many times: show it once.
        new = event.notification
        for shown in self._notifications:
            if (shown.message, shown.title, shown.severity) == (new.message, new.title, new.severity):
                return
        super()._on_notify(event)

    def action_help(self) -> None:
        """Show the help screen for the current screen (once)."""
        screen = self.screen
        if isinstance(screen, HelpScreen):
            return
        bindings = help_bindings(screen)
        session = getattr(screen, "session", None)
        family = session.config.family if session is not None else getattr(getattr(screen, "env", None), "family", "")
        text = getattr(screen, "help_text", lambda: "")()
        self.push_screen(HelpScreen(bindings, family or "taxi", text))

    def action_open(self) -> None:
        """List the replays and Q-tables in the saves folder and open the chosen one."""
        if not isinstance(self.screen, (OpenDialog, HelpScreen)):
            self.push_screen(OpenDialog(self.saves), self.open_path)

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
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Cannot open", severity="error", timeout=8)
            return
        self.push_screen(ReplayViewer(replay, check))

    def on_qtable_opened(self, event: QTableOpened) -> None:
        """A table reached the app: the screen it was opened on cannot drive with it."""
        self.notify(f"{event.table.name} is a Q-table: open it from the drive screen to drive with it.")

    def on_train_requested(self, event: TrainRequested) -> None:
        """Push the Train screen; the table it trains goes back to the screen that asked."""
        requester = self.screen

        def trained(table) -> None:
            if table is not None:
                requester.post_message(QTableOpened(table, drive=True))

        self.push_screen(TrainScreen(event.env), trained)

    def learn_screen(self, config, qtable=None, speed: float = 5.0, autoplay: bool = False) -> LearnScreen:
        """The Learn screen for ``config`` (from ``qtable`` when given, else from the config's start value)."""
        return LearnScreen(LearnSession(config, None if qtable is None else qtable.q), speed=speed, autoplay=autoplay)

    def on_learn_requested(self, event: LearnRequested) -> None:
        """Push the Learn screen for the asking screen's env, with the tutorial's settings."""
        try:
            screen = self.learn_screen(preset("tutorial", env=event.env))
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Cannot learn", severity="error")
            return
        self.push_screen(screen)

    def teaching_screen(self, s: TeachSettings) -> Screen:
        """The first screen of ``taxi-tui lesson``, ``compare``, ``curves`` or ``quiz``."""
        from taxi_tui import openers

        if s.screen == "lesson":
            return openers.lesson(list(s.pages) or None, s.start)
        if s.screen == "compare":
            return openers.comparison(s.env, s.qtable, s.episodes, s.seed, s.speed)
        if s.screen == "curves":
            return openers.curves(s.env, self.saves, s.chosen)
        return openers.quiz(s.qtable, s.seed)

    def on_screen_requested(self, event: ScreenRequested) -> None:
        """Push the screen a screen asked for by name; one it cannot have becomes a notification."""
        from taxi_tui import openers

        try:
            screen = openers.requested(event, self.saves)
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Cannot open", severity="error", timeout=6)
            return
        self.push_screen(screen)

    def on_table_info_requested(self, event: TableInfoRequested) -> None:
        self.push_screen(TableInfo(event.table))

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
