"""The drive screen: a human or an agent at the wheel, every number live.

The screen owns the engine objects (through :class:`~taxi_tui.engine.session.DriveSession`); the
widgets only show the frames it builds. Playback comes from :class:`PlaybackScreen`.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING

from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding, BindingsMap
from textual.widgets import Footer, Header, Static
from textual.worker import Worker, WorkerState, get_current_worker

from taxi_tui.engine.rl.agents import DRIVER_LABELS, QTABLE_DRIVERS
from taxi_tui.engine.rl.envs import shape_of
from taxi_tui.engine.rl.episode import MAX_BACK, StepRecord, Tally
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.session import DriveSession
from taxi_tui.messages import QTableOpened, ScreenRequested
from taxi_tui.screens.action_keys import action_bindings
from taxi_tui.screens.board import BoardScreen
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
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

HUMAN_ONLY = {"move", "pickup", "dropoff", "take"}
AGENT_ONLY = {"toggle_play", "advance", "faster", "slower"}


class DriveScreen(BoardScreen):
    """Drive the taxi, or watch an agent drive it, one ``env.step`` at a time."""

    CLOSE_QUITS = False

    BINDINGS = [
        Binding("n", "advance", "Step", tooltip="Let the agent take one step."),
        Binding("b", "back", "Back", tooltip="Step back through the episode's history, counters and all."),
        Binding("m", "switch_driver", "Driver", tooltip="Switch who drives: you, random, Q-agent, epsilon-greedy."),
        Binding("r", "next_episode", "Next", tooltip="Start the next episode of the seeded sequence."),
        Binding("l", "toggle_limit", "Limit", tooltip="Turn the time limit off (run to the end, as the tutorial) or on."),
        Binding("ctrl+s", "save_replay", "Save", tooltip="Save the current episode as a replay file."),
        Binding("ctrl+t", "train", "Train", tooltip="Train a Q-table or grid-search hyperparameters for this env."),
        Binding("ctrl+l", "learn", "Learn", tooltip="Watch Q-learning learn on this env, one update at a time."),
        Binding("i", "table_info", "Table", tooltip="What the Q-table is and how it was learned (its curves)."),
        # Teaching: in the help and the palette, not the footer.
        Binding("h", "open_screen('lesson')", "Lesson", show=False,
                tooltip="The guided lesson: the tutorial's story, page by page, beside a live board."),
        Binding("c", "open_screen('compare')", "Compare", show=False,
                tooltip="The random agent and the Q-agent side by side; the tutorial's table fills in."),
        Binding("g", "open_screen('curves')", "Curves", show=False,
                tooltip="Saved runs of this env compared by their learning curves."),
        Binding("z", "open_screen('quiz')", "Quiz", show=False,
                tooltip="What would the agent do? Guess the trained agent's action, then see its Q-values."),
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
        super().__init__(speed=speed, clock=clock)
        self.session = session
        self.qtable_note = qtable_note
        self.record = record
        self.autoplay = autoplay
        self.train_if_missing = train_if_missing
        self._recorded: set[int] = set()
        self._training = False
        self._keys_shown: tuple | None = None
        # The env's own actions come first, so the footer starts with the moves.
        self._bindings = BindingsMap.merge(
            [BindingsMap(action_bindings(session.names, session.config.family)), self._bindings])
        grid = minimum_size(GridMap.from_env(session.env))
        self.min_size = (max(MIN_WIDTH, grid.width + PANELS_WIDTH + 2), max(MIN_HEIGHT, grid.height + 9))

    @property
    def saves(self) -> Path:
        """The app's saves folder (where replays and tables trained on the spot go)."""
        return self.app.saves

    def compose(self) -> ComposeResult:
        yield Header()
        yield StatusBar(id="status")
        yield Dashboard(self.session.env, self._frame(), id="dashboard")
        yield Static(id="too-small", markup=False)
        yield Footer(compact=True, show_command_palette=False)

    def on_mount(self) -> None:
        self.title = "taxi-tui"
        self.sub_title = self.session.config.id
        self._show()
        if self.qtable_note:
            self.notify(self.qtable_note[0].upper() + self.qtable_note[1:], title="Q-table", timeout=6)
        if self.session.needs_qtable():
            self.start_training()
        elif self.autoplay and self.session.driver != "human":
            self.playing = True

    def _frame(self) -> BoardFrame:
        s, ep = self.session, self.session.episode
        if self.editing and self.edit_parts is not None:
            frame = BoardFrame.of(s.env, self.edited_state(), Tally(), None, s.episode_number, s.q)
            return replace(frame, editing=True)
        return BoardFrame.of(s.env, ep.state, ep.tally, ep.last, s.episode_number, s.q)

    def board_env(self):
        return self.session.env

    def board_config(self):
        return self.session.config

    def board_table(self):
        table = self.session.qtable
        if table is None:
            return None, None
        train = table.meta.train
        return table.q, None if train is None else train.q_init

    def board_state(self) -> int:
        return self.session.episode.state

    def board_changed(self) -> None:
        if self.is_mounted:
            self._show()

    def map_shown(self, view) -> None:
        self.query_one(Dashboard).show_map_legend(view)

    def apply_state(self, state: int) -> None:
        """Start the episode again from ``state`` (the editor), the same seed, the start set by hand."""
        try:
            self.session.start_at(state)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        self.notify(f"The episode starts again from state {state}.", timeout=2)
        self._show()

    def _show(self) -> None:
        """Show the current frame everywhere, and the keys that make sense now."""
        self.query_one(Dashboard).frame = self._frame()
        self._show_status()
        self._refresh_keys()
        if self.map_on:
            self.show_map()

    def _refresh_keys(self) -> None:
        """Refresh the footer only when what ``check_action`` answers may have changed.

        Refreshing rebuilds the footer's widgets: doing it on every step would cost more than the step.
        """
        s = self.session
        key = (s.driver, s.episode.done, s.episode.can_back, s.index, self.playing, self.editing, self.map_on)
        if key != self._keys_shown:
            self._keys_shown = key
            self.refresh_bindings()

    def playback_changed(self) -> None:
        if self.is_mounted:
            self._show_status()
            self._refresh_keys()

    def _show_status(self, note: str | None = None) -> None:
        s = self.session
        bar = self.query_one(StatusBar)
        bar.driver = DRIVER_LABELS[s.driver] + (f", epsilon {s.epsilon:g}" if s.driver == "epsilon" else "")
        bar.agent = s.driver != "human"
        bar.playing = self.playing
        bar.speed = self.speed
        bar.limit = s.time_limit
        bar.limit_note = "the app's own" if s.time_limit and not s.config.has_registered_limit() else ""
        bar.seed = s.seed + s.index
        if note is not None:
            bar.note = note
        dashboard = self.query_one(Dashboard)
        if s.qtable is not None and s.episode.terminated:
            # Learning never updates a state after the episode has ended: its values are the start values.
            dashboard.describe_q("final state: never learned")
        elif s.qtable is not None:
            dashboard.describe_q("what the agent would do here" if s.driver == "human" else s.qtable.name)
        else:
            dashboard.describe_q("", missing="Training a Q-table…" if self._training else (
                f"No Q-table for {s.config.id} yet: ctrl+t trains one, o opens a saved one, and "
                "handing the wheel to the Q-agent (m) trains one on the spot."
            ))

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

    def binding_context(self, action: str) -> str:
        name = action.split("(")[0]
        if name in HUMAN_ONLY:
            return "when you drive"
        if name in AGENT_ONLY:
            return "when an agent drives"
        return ""

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        s = self.session
        board = self.check_map(action)
        if board is not None:
            return board
        if self.editing:
            return action in {"move", "pickup", "dropoff"} or action not in HUMAN_ONLY | AGENT_ONLY
        human = s.driver == "human"
        if action in HUMAN_ONLY and not human or action in AGENT_ONLY and human:
            return False
        if action in HUMAN_ONLY | {"toggle_play", "advance"} and s.episode.done:
            return None
        if action == "back" and not s.episode.can_back:
            return None
        if action == "table_info" and s.qtable is None:
            return None
        return True

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        s = self.session
        if action in AGENT_ONLY and s.driver == "human":
            return "You are driving: m hands the wheel to an agent, then space plays it."
        if action in HUMAN_ONLY and s.driver != "human":
            return f"The {DRIVER_LABELS[s.driver]} is driving: m until it is you, or space to play it."
        if s.episode.done and action in HUMAN_ONLY | {"toggle_play", "advance"}:
            return "The episode is over: r starts the next one, b steps back."
        if action == "back" and s.episode.history:
            return (f"Step back reaches the last {MAX_BACK:,} steps (memory stays bounded); this episode "
                    f"has {len(s.episode.history):,}.")
        if action == "back":
            return "Nothing to undo: this is the episode's first state."
        if action == "table_info":
            return "No Q-table yet: ctrl+t trains one, o opens a saved one."
        return None

    def take_action(self, action: int) -> None:
        """You drive: exactly one ``env.step``."""
        if self.session.driver != "human" or self.session.episode.done:
            return
        try:
            record = self.session.step(action)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        self._after_steps(record)

    def _after_steps(self, record: StepRecord | None) -> None:
        if record is not None and (record.terminated or record.truncated):
            self.playing = False
            if self.record:
                self._save_replay(auto=True)
        self._show()

    def can_play(self) -> bool:
        s = self.session
        return s.driver != "human" and not s.needs_qtable() and not s.episode.done

    def play_steps(self, steps: int) -> int:
        record, taken = None, 0
        try:
            for _ in range(steps):
                if self.session.episode.done:
                    break
                record = self.session.agent_step()
                taken += 1
                if record.terminated or record.truncated:
                    break
        except TaxiTuiError as exc:
            self.playing = False
            self.notify(str(exc), severity="error")
        if taken:
            self._after_steps(record)
        return taken

    def action_toggle_play(self) -> None:
        """Play or pause the agent."""
        if self.session.needs_qtable():
            self.notify("The Q-table is still being trained.")
            return
        super().action_toggle_play()

    def action_advance(self) -> None:
        """The agent takes one step (pausing playback)."""
        if not self.can_play():
            return
        self.playing = False
        self.play_steps(1)

    def action_back(self) -> None:
        """Undo the last step, whoever took it."""
        self.playing = False
        if self.session.back():
            self._show()

    def action_switch_driver(self) -> None:
        """Hand the wheel to the next driver; the episode goes on."""
        self._set_driver(self.session.next_driver())

    def _set_driver(self, driver: str) -> None:
        s = self.session
        self.playing = False
        s.set_driver(driver)
        self.notify(f"Now driving: {DRIVER_LABELS[driver]}", timeout=2)
        if s.needs_qtable():
            self.start_training()
        self._show()

    def action_next_episode(self) -> None:
        """Start the next episode of the seeded sequence (saving this one first with --record)."""
        self.playing = False
        if self.record and self.session.episode.history:
            self._save_replay(auto=True)
        self.session.next_episode()
        self._show()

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
        from taxi_tui.engine.files.replay import replay_from_episode, save_replay

        s = self.session
        if auto and s.index in self._recorded:
            return
        try:
            replay = replay_from_episode(
                s.episode, s.driver, s.qtable, drivers=s.drivers,
                epsilon=s.epsilon if "epsilon" in s.drivers else None, agent_seed=s.agent_seed,
            )
            path = save_replay(replay, self.saves)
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
        self._show()

    def action_train(self) -> None:
        """Open the Train screen for this env; its table comes back as :class:`QTableOpened`."""
        self.playing = False
        self.post_message(ScreenRequested("train", self.session.config))

    def action_table_info(self) -> None:
        """Show the Q-table's header, summary and learning curves."""
        if self.session.qtable is not None:
            self.post_message(ScreenRequested("table", self.session.config, table=self.session.qtable))

    def action_open_screen(self, name: str) -> None:
        """Ask the app for a teaching screen for this env (with this screen's table, if any)."""
        self.playing = False
        self.post_message(ScreenRequested(name, self.session.config, table=self.session.qtable))

    def action_learn(self) -> None:
        """Open the Learn screen for this env (from an empty table)."""
        self.playing = False
        self.post_message(ScreenRequested("learn", self.session.config))

    def start_training(self) -> None:
        """Train a table with the default preset on the spot, for a Q-agent asked to drive."""
        if self._training:
            return
        if not self.train_if_missing:
            self.notify("No Q-table for this env: run taxi-tui train first.", severity="warning")
            return
        self._training = True
        self.notify(f"No Q-table for {self.session.config.id} in {self.saves}: training one now (default preset).",
                    title="Q-agent", timeout=4)
        self._show_status(note="training 0%")
        self._train_on_the_spot()

    @work(thread=True, exclusive=True, group="train", exit_on_error=False)
    def _train_on_the_spot(self) -> None:
        from taxi_tui.engine.rl.qlearning import DEFAULT_PRESET, preset
        from taxi_tui.engine.training import NotSaved, train_and_save

        worker = get_current_worker()
        s = self.session
        note = ""
        try:
            trained = train_and_save(
                preset(DEFAULT_PRESET, env=s.config, seed=s.seed), self.saves,
                on_progress=lambda p: self.app.call_from_thread(self._show_status, f"training {p.fraction:.0%}"),
                should_stop=lambda: worker.is_cancelled,
            )
        except NotSaved as exc:
            trained, note = exc.trained, f" (not saved: {exc})"
        except TaxiTuiError as exc:
            self.app.call_from_thread(self._training_failed, str(exc))
            return
        if not worker.is_cancelled:
            self.app.call_from_thread(self._trained, trained.table, note)

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        # A worker that died of something unexpected must say so, not leave "training 0%" forever.
        if event.state == WorkerState.ERROR and event.worker.group == "train":
            error = event.worker.error
            self._training_failed(f"{type(error).__name__}: {error}")

    def _training_failed(self, message: str) -> None:
        self._training = False
        self._show_status(note="")
        self.notify(f"Training failed: {message}", severity="error")

    def _trained(self, qtable: QTable, note: str) -> None:
        from taxi_tui.engine.files.saves import describe_table

        self._training = False
        self.session.set_qtable(qtable)
        self.notify(f"Trained {describe_table(qtable)}{note}", title="Q-agent", timeout=6,
                    severity="warning" if note else "information")
        self._show_status(note="")
        self._show()
        if self.autoplay and self.session.driver != "human":
            self.playing = True

