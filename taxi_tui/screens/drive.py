"""The drive screen: a human or an agent at the wheel, every number live.

The screen owns the engine objects (through :class:`DriveSession`); the widgets only show the
frames it builds. Playback is a ``set_interval`` timer started and stopped by the ``playing``
reactive, like Textual's own demo game.
"""

from __future__ import annotations

import time
from pathlib import Path

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.reactive import reactive
from textual.screen import Screen
from textual.timer import Timer
from textual.widgets import Footer, Header, Static

from taxi_tui.engine.episode import StepRecord
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.storage import QTable, qtable_mismatch
from taxi_tui.screens.pacer import MAX_TICKS_PER_SECOND, Pacer, PlaysBack
from taxi_tui.screens.session import DRIVER_LABELS, DriveSession
from taxi_tui.screens.training import TrainsQTable
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
from taxi_tui.widgets.grid_map import DIRECTIONS, GridMap
from taxi_tui.widgets.status_bar import StatusBar
from taxi_tui.widgets.taxi_grid import TaxiGrid, minimum_size

#: Smallest usable terminal (the grid may ask for more: CliffWalking is wide).
MIN_WIDTH, MIN_HEIGHT = 80, 24
#: The columns the panels take beside the grid in the narrow layout.
PANELS_WIDTH = 38

MOVE = Binding.Group("Move")
ACTION = Binding.Group("Action", compact=True)
SPEED = Binding.Group("Speed", compact=True)
HUMAN_ONLY = {"move", "pickup", "dropoff", "take"}
AGENT_ONLY = {"toggle_play", "advance", "faster", "slower"}


class DriveScreen(TrainsQTable, PlaysBack, Screen):
    """Drive the taxi, or watch an agent drive it, one ``env.step`` at a time."""

    BINDINGS = [
        Binding("down", "move('south')", "South", group=MOVE, tooltip="Move south (action 0 in Taxi)."),
        Binding("up", "move('north')", "North", group=MOVE, tooltip="Move north (action 1 in Taxi)."),
        Binding("right", "move('east')", "East", group=MOVE, tooltip="Move east (action 2 in Taxi)."),
        Binding("left", "move('west')", "West", group=MOVE, tooltip="Move west (action 3 in Taxi)."),
        Binding("p", "pickup", "Pick", tooltip="Pick the passenger up (action 4); -10 if not possible."),
        Binding("d", "dropoff", "Drop", tooltip="Drop the passenger off (action 5); -10 if not possible."),
        *(
            Binding(str(n), f"take({n})", f"Action {n}", group=ACTION,
                    tooltip=f"Take action {n} by the tutorial's numbering.")
            for n in range(6)
        ),
        Binding("space", "toggle_play", "Play", tooltip="Start or pause the agent's playback."),
        Binding("n", "advance", "Step", tooltip="Let the agent take one step."),
        Binding("plus,equals_sign", "faster", "Faster", group=SPEED, key_display="+",
                tooltip="Play faster (up to 1000 steps per second)."),
        Binding("minus", "slower", "Slower", group=SPEED, key_display="-", tooltip="Play slower (down to 1 step per second)."),
        Binding("b", "back", "Back", tooltip="Step back through the episode's history, counters and all."),
        Binding("m", "switch_driver", "Driver", tooltip="Switch who drives: you, random, Q-agent, epsilon-greedy."),
        Binding("r", "next_episode", "Next", tooltip="Start the next episode of the seeded sequence."),
        Binding("l", "toggle_limit", "Limit", tooltip="Turn the time limit off (run to the end, as the tutorial) or on."),
        Binding("ctrl+s", "save_replay", "Save", tooltip="Save the current episode as a replay file."),
        Binding("ctrl+t", "train", "Train", tooltip="Train a Q-table or grid-search hyperparameters for this env."),
    ]

    playing: reactive[bool] = reactive(False, init=False)
    speed: reactive[float] = reactive(5.0, init=False)

    def __init__(
        self,
        session: DriveSession,
        *,
        saves: Path,
        speed: float = 5.0,
        autoplay: bool = False,
        record: bool = False,
        train_if_missing: bool = True,
    ) -> None:
        super().__init__()
        self.session = session
        self.saves = Path(saves)
        self.record = record
        self.autoplay = autoplay
        self.train_if_missing = train_if_missing
        self.set_reactive(DriveScreen.speed, float(speed))
        self._timer: Timer | None = None
        self._pacer: Pacer | None = None
        self._recorded: set[int] = set()
        self._training = False
        self._keys_shown: tuple | None = None
        grid = minimum_size(GridMap.from_env(session.env))
        self.min_size = (max(MIN_WIDTH, grid.width + PANELS_WIDTH + 2), max(MIN_HEIGHT, grid.height + 9))

    def compose(self) -> ComposeResult:
        yield Header()
        yield StatusBar(id="status")
        yield Dashboard(self.session.env, self._frame(), id="dashboard")
        yield Static(id="too-small")
        yield Footer(compact=True, show_command_palette=False)

    def on_mount(self) -> None:
        self.title = "taxi-tui"
        self.sub_title = self.session.config.id
        self._show()
        if self.session.needs_qtable():
            self.start_training()
        elif self.autoplay and self.session.driver != "human":
            self.playing = True

    def _frame(self) -> BoardFrame:
        s, ep = self.session, self.session.episode
        return BoardFrame.of(s.env, ep.state, ep.tally, ep.last, s.episode_number, s.q)

    def _show(self) -> None:
        """Show the current frame everywhere, and the keys that make sense now."""
        self.query_one(Dashboard).frame = self._frame()
        self._show_status()
        self._refresh_keys()

    def _refresh_keys(self) -> None:
        """Refresh the footer only when what ``check_action`` answers may have changed.

        Refreshing rebuilds the footer's widgets: doing it on every step would cost more than the step.
        """
        s = self.session
        key = (s.driver, s.episode.done, bool(s.episode.history), s.index, self.playing)
        if key != self._keys_shown:
            self._keys_shown = key
            self.refresh_bindings()

    def _show_status(self, note: str | None = None) -> None:
        s = self.session
        bar = self.query_one(StatusBar)
        bar.driver = DRIVER_LABELS[s.driver]
        bar.agent = s.driver != "human"
        bar.playing = self.playing
        bar.speed = self.speed
        bar.limit = s.time_limit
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


    def binding_context(self, action: str) -> str:
        """When a binding applies, for the help screen."""
        name = action.split("(")[0]
        if name in HUMAN_ONLY:
            return "when you drive"
        if name in AGENT_ONLY:
            return "when an agent drives"
        return ""

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        s = self.session
        human = s.driver == "human"
        if action in HUMAN_ONLY and not human or action in AGENT_ONLY and human:
            return False
        if action in ("pickup", "dropoff") and s.config.family != "taxi":
            return False
        if action == "take" and parameters and int(parameters[0]) >= s.n_actions:
            return False
        if action in HUMAN_ONLY | {"toggle_play", "advance"} and s.episode.done:
            return None
        if action == "back" and not s.episode.history:
            return None
        return True


    def _direction_action(self, direction: str) -> int | None:
        for index, name in enumerate(self.session.names):
            if DIRECTIONS.get(name) == direction:
                return index
        return None

    def action_move(self, direction: str) -> None:
        """Move one cell (a bump into a wall still costs the step)."""
        action = self._direction_action(direction)
        if action is not None:
            self._human_step(action)

    def action_pickup(self) -> None:
        self._human_step(4)

    def action_dropoff(self) -> None:
        self._human_step(5)

    def action_take(self, action: int) -> None:
        """Take the action with this number."""
        self._human_step(int(action))

    def _human_step(self, action: int) -> None:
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


    def watch_playing(self, playing: bool) -> None:
        self.restart_timer(playing)
        self._show_status()
        self._refresh_keys()

    def watch_speed(self, speed: float) -> None:
        if self.playing:
            self.watch_playing(True)
        else:
            self._show_status()

    def steps_per_tick(self) -> int:
        """Steps each timer tick takes at the current speed (above 60 steps/s, more than one)."""
        return Pacer(self.speed, 0.0, min(self.speed, MAX_TICKS_PER_SECOND)).nominal

    def _tick(self) -> None:
        """One timer tick: the steps due by the clock (see :class:`Pacer`), then one frame."""
        if not self.playing or self._pacer is None:
            return
        record = None
        try:
            for _ in range(self._pacer.due(time.monotonic())):
                if self.session.episode.done:
                    break
                record = self.session.agent_step()
                self._pacer.took(1)
                if record.terminated or record.truncated:
                    break
        except TaxiTuiError as exc:
            self.playing = False
            self.notify(str(exc), severity="error")
        if self.session.episode.done and record is None:
            self.playing = False
        if record is not None or not self.playing:
            self._after_steps(record)

    def action_toggle_play(self) -> None:
        """Play or pause the agent."""
        if self.session.driver == "human":
            return
        if self.session.needs_qtable():
            self.notify("The Q-table is still being trained.")
            return
        self.playing = not self.playing and not self.session.episode.done

    def action_advance(self) -> None:
        """The agent takes one step (pausing playback)."""
        if self.session.driver == "human" or self.session.episode.done:
            return
        self.playing = False
        try:
            record = self.session.agent_step()
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        self._after_steps(record)


    def action_back(self) -> None:
        """Undo the last step, whoever took it."""
        self.playing = False
        if self.session.back():
            self._show()

    def action_switch_driver(self) -> None:
        """Hand the wheel to the next driver; the episode goes on."""
        s = self.session
        driver = s.next_driver()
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
        s = self.session
        key = s.index
        if auto and key in self._recorded:
            return
        try:
            from taxi_tui.engine.replay import replay_from_episode, save_replay
        except ImportError:
            self.notify("Replays are not available in this version.", severity="warning")
            return
        try:
            epsilon = s.epsilon if s.driver == "epsilon" else None
            replay = replay_from_episode(
                s.episode, s.driver, s.qtable if s.driver in ("q", "epsilon") else None,
                epsilon=epsilon, agent_seed=s.agent_seed,
            )
            path = save_replay(replay, self.saves)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        self._recorded.add(key)
        self.notify(f"Saved {path}", title="Replay", timeout=3)

    def use_qtable(self, qtable: QTable) -> None:
        """Drive with ``qtable`` from now on (the open dialog hands it over).

        Raises:
            TaxiTuiError: when the table was trained on another env or has the wrong shape.
        """
        s = self.session
        problem = qtable_mismatch(qtable, s.config, (int(s.env.observation_space.n), int(s.env.action_space.n)))
        if problem:
            raise TaxiTuiError(f"{qtable.name}: {problem}")
        s.set_qtable(qtable)
        self.notify(f"Using {qtable.name}", title="Q-table", timeout=3)
        self._show()

    def action_train(self) -> None:
        """Open the Train screen; drive with the table it hands back."""
        from taxi_tui.screens.train_screen import TrainScreen

        self.playing = False
        self.app.push_screen(TrainScreen(self.session.config, self.saves), self._trained_elsewhere)

    def _trained_elsewhere(self, qtable: QTable | None) -> None:
        if qtable is None:
            return
        try:
            self.use_qtable(qtable)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")

    @on(TaxiGrid.CellClicked)
    def cell_clicked(self, event: TaxiGrid.CellClicked) -> None:
        # Reserved for the teaching issue's state editor.
        event.stop()
