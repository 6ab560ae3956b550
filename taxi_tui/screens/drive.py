"""The drive screen: a human or an agent at the wheel, every number live.

The screen is a :class:`~taxi_tui.widgets.board.Board` over the drive session
(:class:`~taxi_tui.engine.session.DriveSession`) and its panels: the Board plays, steps, steps back,
draws the map and edits the state; the screen shows its frames and adds the drive's own keys
(drivers, episodes, the time limit, replays, tables).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Callable

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.widgets import Header, Static

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.agents import DRIVER_LABELS, QTABLE_DRIVERS
from taxi_tui.engine.rl.envs import shape_of
from taxi_tui.engine.session import DriveSession
from taxi_tui.messages import QTableOpened, ScreenRequested
from taxi_tui.screens.base import RACE_KEY, TaxiScreen
from taxi_tui.screens.drive_training import SpotTraining
from taxi_tui.widgets.board import Board
from taxi_tui.widgets.board_sources import DriveSource
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.status_bar import StatusBar
from taxi_tui.widgets.taxi_grid import minimum_size

if TYPE_CHECKING:  # the file format is loaded when a table is first used, not to draw the first frame
    from taxi_tui.engine.files.storage import QTable

#: Smallest usable terminal (the grid may ask for more: CliffWalking is wide).
MIN_WIDTH, MIN_HEIGHT = 80, 24
#: The columns the panels take beside the grid in the narrow layout.
PANELS_WIDTH = 38

#: What the help screen says about driving in each env family.
HELP = {
    "taxi": "Each move or action key is one env.step. A move into a wall costs -1 and the taxi stays where it "
            "is; a pickup or dropoff that is not allowed costs -10 and counts as a penalty. Deliver the "
            "passenger (●) to the destination (★) for +20. States are numbered as the tutorial does: "
            "((row * 5 + col) * 5 + passenger) * 4 + destination, so state 328 is the taxi at row 3, column 1, "
            "the passenger at Y and the destination R. With is_rainy a move may slip sideways (~ on the taxi).",
    "frozenlake": "Each move key is one env.step. Reach the goal G for a reward of 1; a hole H ends the episode "
                  "with 0, and steps cost nothing. On slippery ice (the default) a move goes the intended way "
                  "one time in three and slides to either side otherwise: the Stats panel says what the last "
                  "slip did, and ~ marks it on the grid. States are numbered row * columns + column.",
    "cliffwalking": "Each move key is one env.step and costs -1. Stepping onto the cliff costs -100 and sends "
                    "you back to the start: a fall, counted under Falls. gymnasium sets no time limit for this "
                    "env, so the app stops an episode after 500 steps (its own limit; l turns it off). States "
                    "are numbered row * 12 + column.",
}

def q_description(s: DriveSession, training: bool) -> tuple[str, str | None]:
    """What the Q-values panel says its values are (and why there are none): ``describe_q``'s arguments."""
    if s.qtable is not None and s.opened and s.episode.terminated:
        # Learning never updates a state after the episode has ended: its values are the start values.
        return "final state: never learned", None
    if s.qtable is not None:
        return ("what the agent would do here" if s.driver == "human" else s.qtable.name), None
    return "", "Training a Q-table…" if training else (
        f"No Q-table for {s.config.id} yet: ctrl+t trains one, o opens a saved one, and "
        "handing the wheel to the Q-agent (m) trains one on the spot."
    )


def save_episode(s: DriveSession, saves: Path) -> Path:
    """Save the session's episode as it stands as a replay in ``saves``; returns its path.

    Raises:
        TaxiTuiError: when it cannot be written.
    """
    from taxi_tui.engine.files.replay import replay_from_episode, save_replay

    replay = replay_from_episode(s.episode, s.driver, s.qtable, drivers=s.drivers,
                                 epsilon=s.epsilon if "epsilon" in s.drivers else None, agent_seed=s.agent_seed)
    return save_replay(replay, saves)


def _hold_keys(app) -> Callable[[], None]:
    """The app's key filter keeping the keys made from now until the returned callable is called
    (nothing, in an app without one)."""
    key_filter = getattr(app, "key_filter", None)
    return key_filter.hold() if key_filter is not None else (lambda: None)


class DriveScreen(SpotTraining, TaxiScreen):
    """Drive the taxi, or watch an agent drive it, one ``env.step`` at a time."""

    AUTO_FOCUS = "Board"

    BINDINGS = [
        Binding("m", "switch_driver", "Driver", tooltip="Switch who drives: you, random, Q-agent, epsilon-greedy."),
        Binding("r", "next_episode", "Next", tooltip="Start the next episode of the seeded sequence."),
        Binding("l", "toggle_limit", "Limit", tooltip="Turn the time limit off (run to the end, as the tutorial) or on."),
        Binding("ctrl+s", "save_replay", "Save", tooltip="Save the current episode as a replay file."),
        Binding("ctrl+t", "open_screen('train')", "Train", tooltip="Train a Q-table or grid-search hyperparameters for this env."),
        Binding("ctrl+l", "open_screen('learn')", "Learn", tooltip="Watch Q-learning learn on this env, one update at a time."),
        Binding("i", "table_info", "Table", tooltip="What the Q-table is and how it was learned (its curves)."),
        RACE_KEY,
        # Teaching: in the help and the palette, not the footer.
        Binding("h", "open_screen('lesson')", "Lesson", show=False,
                tooltip="The guided lesson: the tutorial's story, page by page, beside a live board."),
        Binding("c", "open_screen('compare')", "Compare", show=False,
                tooltip="The random agent and the Q-agent side by side; the tutorial's table fills in."),
        Binding("g", "open_screen('curves')", "Curves", show=False,
                tooltip="Saved runs of this env compared by their learning curves."),
        Binding("z", "open_screen('quiz')", "Quiz", show=False,
                tooltip="What would the agent do? Guess the trained agent's action, then see its Q-values."),
        Binding("escape", "close", "Close", tooltip="Close this screen and go back."),
    ]

    def __init__(
        self,
        session: DriveSession,
        *,
        speed: float = 5.0,
        autoplay: bool = False,
        record: bool = False,
        train_if_missing: bool = True,
        qtable_note: str = "",
        clock=None,
    ) -> None:
        super().__init__()
        self.session = session
        self.qtable_note = qtable_note
        self.record = record
        self.autoplay = autoplay
        self.train_if_missing = train_if_missing
        self._speed, self._clock = speed, clock
        self._recorded: set[int] = set()
        self._training = False
        self._keys_shown: tuple | None = None
        grid = minimum_size(session.facts.grid)
        self.min_size = (max(MIN_WIDTH, grid.width + PANELS_WIDTH + 2), max(MIN_HEIGHT, grid.height + 9))

    @property
    def saves(self) -> Path:
        """The app's saves folder (where replays and tables trained on the spot go)."""
        return self.app.saves

    @property
    def board(self) -> Board:
        return self.query_one(Board)

    def compose(self) -> ComposeResult:
        yield Header()
        yield StatusBar(id="status")
        s = self.session
        with Board(DriveSource(s), speed=self._speed, clock=self._clock):
            yield Dashboard(s.facts, BoardFrame.of_drive(s) if s.opened else None, id="dashboard")
        yield Static(id="too-small", markup=False)
        yield KeyBar(show_command_palette=False)

    def on_mount(self) -> None:
        self.title = "taxi-tui"
        self.sub_title = self.session.config.id
        self._show_status()
        # Keys pressed from now until the env is made wait in the queue: the student's, not a storm's.
        # From the mount, not from _start: a key pressed as the first frame appeared, just before
        # _start, waited through the env's making with the next key behind and was dropped.
        self._release_keys = _hold_keys(self.app)
        self.call_after_refresh(self._start)

    def _start(self) -> None:
        """After the first frame, open the deferred session, show it, start what starts with it."""
        try:
            self.session.open()
        finally:
            self._release_keys()
        self._show()
        if self.qtable_note:
            self.notify(self.qtable_note[0].upper() + self.qtable_note[1:], title="Q-table", timeout=6)
        if self.session.needs_qtable():
            self.start_training()
        elif self.autoplay and self.session.driver != "human":
            self.board.playing = True

    def _show(self) -> None:
        """Show the current frame everywhere, and the keys that make sense now."""
        board = self.board
        self.query_one(Dashboard).frame = BoardFrame.of_drive(self.session, board.edited_state)
        self._show_status()
        self._refresh_keys()

    def _changed(self) -> None:
        """The session changed here, not through the Board: its map follows, then the panels."""
        self.board.show_map()
        self._show()

    def _refresh_keys(self) -> None:
        """Refresh the footer only when what ``check_action`` answers may have changed.

        A refresh asks every binding's ``check_action`` and draws the footer again: on every step it
        would cost more than the step.
        """
        s, board = self.session, self.board
        key = (s.driver, s.episode.done, s.episode.can_back, s.index, board.playing, board.editing, board.map_on,
               s.qtable is None)
        if key != self._keys_shown:
            self._keys_shown = key
            self.refresh_bindings()

    @on(Board.Stepped)
    def _stepped(self, event: Board.Stepped) -> None:
        if event.ended and self.record:
            self._save_replay(auto=True)
        self._show()

    @on(Board.SteppedBack)
    @on(Board.StateEdited)
    @on(Board.StatePut)
    def _board_moved(self) -> None:
        self._show()

    @on(Board.PlaybackChanged)
    def _playback_changed(self) -> None:
        self._show_status()
        self._refresh_keys()

    @on(Board.MapChanged)
    def _map_changed(self, event: Board.MapChanged) -> None:
        self.query_one(Dashboard).show_map_legend(event.view)

    def _show_status(self, note: str | None = None) -> None:
        s, board = self.session, self.board
        bar = self.query_one(StatusBar)
        bar.driver = DRIVER_LABELS[s.driver] + (f", epsilon {s.epsilon:g}" if s.driver == "epsilon" else "")
        bar.agent = s.driver != "human"
        bar.playing = board.playing
        bar.speed = board.speed
        bar.limit = s.time_limit if s.opened else None
        bar.limit_note = "the app's own" if bar.limit and not s.config.has_registered_limit() else ""
        bar.seed = s.seed + s.index
        if note is not None:
            bar.note = note
        self.query_one(Dashboard).describe_q(*q_description(s, self._training))

    def on_resize(self) -> None:
        width, height = self.size
        min_w, min_h = self.min_size
        small = width < min_w or height < min_h
        self.set_class(small, "-too-small")
        if small:
            self.query_one("#too-small", Static).update(
                f"This terminal is {width}x{height}.\n"
                f"taxi-tui needs at least {min_w}x{min_h} for {self.session.config.id}:\n"
                "enlarge the window or make the font smaller.\n\nq quits."
            )

    def help_text(self) -> str:
        return HELP.get(self.session.config.family, "")

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "table_info" and self.session.qtable is None:
            return None
        return super().check_action(action, parameters)

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        if action == "table_info":
            return "No Q-table yet: ctrl+t trains one, o opens a saved one."
        return None

    def action_close(self) -> None:
        """Close this screen, back to the one below."""
        self.board.playing = False
        if self.stacked:
            self.dismiss()

    def action_switch_driver(self) -> None:
        """Hand the wheel to the next driver; the episode goes on."""
        self._set_driver(self.session.next_driver())

    def _set_driver(self, driver: str) -> None:
        s = self.session
        self.board.playing = False
        s.set_driver(driver)
        self.notify(f"Now driving: {DRIVER_LABELS[driver]}", timeout=2)
        if s.needs_qtable():
            self.start_training()
        self._changed()

    def action_next_episode(self) -> None:
        """Start the next episode of the seeded sequence (saving this one first with --record)."""
        self.board.playing = False
        if self.record and self.session.episode.history:
            self._save_replay(auto=True)
        self.session.next_episode()
        self._changed()

    def action_toggle_limit(self) -> None:
        s = self.session
        s.set_time_limit(not s.time_limit)
        limit = f"{s.time_limit} steps" if s.time_limit else "none: the episode runs until it ends"
        self.notify(f"Time limit: {limit}", timeout=3)
        self._show()

    def action_save_replay(self) -> None:
        """Save the current episode, finished or not."""
        self._save_replay(auto=False)

    def _save_replay(self, auto: bool) -> None:
        s = self.session
        if auto and s.index in self._recorded:
            return
        try:
            path = save_episode(s, self.saves)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        self._recorded.add(s.index)
        self.notify(f"Saved {path}", title="Replay", timeout=3)

    @on(QTableOpened)
    def use_opened_table(self, event: QTableOpened) -> None:
        """Drive with the table the app opened (or the Train screen trained)."""
        event.stop()
        try:
            self.use_qtable(event.table)
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Cannot use this Q-table", severity="error")
            return
        if event.drive and self.session.driver not in QTABLE_DRIVERS:
            self._set_driver("q")

    def use_qtable(self, qtable: QTable) -> None:
        """Drive with ``qtable`` from now on.

        Raises:
            TaxiTuiError: when the table was trained on another env or has the wrong shape.
        """
        from taxi_tui.engine.files.storage import qtable_mismatch

        s = self.session
        problem = qtable_mismatch(qtable, s.config, shape_of(s.env))
        if problem:
            raise TaxiTuiError(f"{qtable.name}: {problem}")
        s.set_qtable(qtable)
        self.notify(f"Using {qtable.name}", title="Q-table", timeout=3)
        self._changed()

    def action_table_info(self) -> None:
        """Show the Q-table's header, summary and learning curves."""
        if self.session.qtable is not None:
            self.post_message(ScreenRequested("table", self.session.config, table=self.session.qtable))

    def action_open_screen(self, name: str) -> None:
        """Ask the app for another screen for this env (with this screen's table, if any); the Train
        screen's table comes back as :class:`QTableOpened`."""
        self.board.playing = False
        self.post_message(ScreenRequested(name, self.session.config, table=self.session.qtable))
