"""The Learn screen: Q-learning on the grid, one update per ``env.step``, every number shown.

The screen owns a :class:`~taxi_tui.engine.rl.learning.LearnSession`; the panels show each update with
its numbers, the Q-values of the state just updated (the changed cell highlighted), the schedules'
values now and the cells visited, and the curves grow as episodes finish. ``k`` runs N more whole
episodes with the compiled trainer from exactly where the step-wise learner stands.
"""

from __future__ import annotations

import time

from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import Footer, Header, Input, Label, Static
from textual.worker import Worker, WorkerState, get_current_worker

from taxi_tui.engine.rl.envs import PENALTY_NAMES, action_names, family_of
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.fields import rewards_field
from taxi_tui.engine.rl.rewards import RewardError, reward_text
from taxi_tui.engine.rl.evaluate import optimum
from taxi_tui.engine.rl.learning import LearnSession, save_learned
from taxi_tui.engine.files.saves import describe_table
from taxi_tui.screens.board import BoardScreen
from taxi_tui.widgets.curves_plot import CurvesPlot
from taxi_tui.widgets.learn_view import LearnFrame, LearnView
from taxi_tui.widgets.status_bar import StatusBar

#: The plot is drawn again at most this often while learning plays (a drawing costs milliseconds).
PLOT_EVERY = 0.5

HELP = (
    "Q-learning as it happens. Each update is one env.step of the epsilon-greedy agent: a uniform draw "
    "below epsilon explores (a random action), else it takes the best action (ties broken at random). "
    "Then Q(s, a) <- (1 - alpha) * Q(s, a) + alpha * (r + gamma * max Q(s')), with no bootstrap "
    "when the step terminated the episode. The update panel writes every update out with its numbers; "
    "the Q-values panel shows the state just updated, the changed value highlighted. k runs N more whole "
    "episodes with the compiled trainer, from exactly where this learner stands: the same table and the "
    "same random streams as watching them would give. v shows the policy and value map of the whole "
    "table: watch the values spread back from the destination."
)


class LearnScreen(BoardScreen):
    """Learn on the grid from an empty table (or a given one), one update at a time."""

    #: Nothing has focus at first: the screen's keys (n, k, space) work at once, not the fields'.
    AUTO_FOCUS = ""

    DEFAULT_CSS = """
    LearnScreen {
        layout: vertical;
        background: $background;
        #learn-plot { height: 10; }
        #skip-row { height: 1; padding: 0 1; }
        #skip-row Label { width: auto; color: $text-muted; }
        #skip-row Input { width: 12; height: 1; border: none; padding: 0 1; }
        #skip-row #learn-rewards { width: 36; }
        #skip-note { width: 1fr; color: $text-muted; padding: 0 0 0 1; }
        &.-short #learn-plot { display: none; }
    }
    """

    BINDINGS = [
        Binding("n", "advance", "Update", tooltip="One epsilon-greedy step and its Q-update."),
        Binding("k", "skip", "Skip ahead", tooltip="Run the episodes in the skip field with the compiled trainer."),
        Binding("g", "plot_next", "Plot", tooltip="Plot the next measure: return, steps, penalties, greedy return."),
        Binding("ctrl+s", "save_table", "Save table", tooltip="Save the table learned so far (with its curves)."),
        Binding("p", "pickup", "Passenger", show=False, tooltip="State editor: the next passenger place."),
        Binding("d", "dropoff", "Destination", show=False, tooltip="State editor: the next destination."),
        *(Binding(key, f"move('{direction}')", direction.capitalize(), show=False,
                  tooltip="State editor: move the taxi.")
          for key, direction in (("up", "north"), ("down", "south"), ("left", "west"), ("right", "east"))),
    ]

    def __init__(self, session: LearnSession, *, speed: float = 5.0, autoplay: bool = False, clock=None) -> None:
        super().__init__(speed=speed, clock=clock)
        self.session = session
        self.autoplay = autoplay
        env = session.env
        self.family_name = family_of(env.spec.id if env.spec else "")
        self.names = action_names(env)
        self.optimum = optimum(session.config.env)
        self._plotted = 0.0
        self._skipping = False

    def compose(self) -> ComposeResult:
        penalty = PENALTY_NAMES.get(self.family_name, PENALTY_NAMES["taxi"])[1]
        yield Header()
        yield StatusBar(id="status")
        yield LearnView(self.session.env, LearnFrame.of(self.session), optimum=self.optimum.mean_return,
                        id="learn-body")
        yield CurvesPlot(optimum=self.optimum.mean_return, penalty_name=penalty, id="learn-plot")
        with Horizontal(id="skip-row"):
            yield Label("Skip ahead (k):")
            yield Input("1000", id="skip-episodes", type="integer")
            yield Label(" episodes   Rewards (enter applies):")
            yield Input(reward_text(self.family_name, self.session.config.env.rewards), id="learn-rewards")
            yield Static("", id="skip-note", markup=False)
        yield Footer(compact=True)

    def on_mount(self) -> None:
        self.title = "taxi-tui: learn"
        self.sub_title = self.session.config.env.id
        self._show(plot=True)
        if self.autoplay:
            self.playing = True

    def on_resize(self) -> None:
        self.set_class(self.size.height < 34, "-short")
        self.query_one(LearnView).set_class(self.size.height < 34, "-short")

    def help_text(self) -> str:
        return HELP

    # What the board shows.
    def board_env(self):
        return self.session.env

    def board_config(self):
        return self.session.config.env

    def board_table(self):
        return self.session.q, self.session.start_value

    def board_state(self) -> int:
        return self.session.shown_state

    def optimum_q(self):
        return self.optimum.q

    def board_changed(self) -> None:
        if self.is_mounted:
            self._show()

    def map_shown(self, view) -> None:
        self.query_one(LearnView).show_map(view)

    def apply_state(self, state: int) -> None:
        try:
            self.session.put(state)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        self.notify(f"Learning goes on from state {state}.", timeout=2)
        self._show()

    # Playing.
    def can_play(self) -> bool:
        return not self.session.done and not self._skipping and not self.editing

    def play_steps(self, steps: int) -> int:
        taken = self.session.advance(steps)
        if taken:
            self._show()
        return taken

    def action_advance(self) -> None:
        """One update (pausing playback)."""
        if self.can_play():
            self.playing = False
            self.play_steps(1)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        board = self.check_map(action)
        if board is not None:
            return board
        if action in ("move", "pickup", "dropoff"):
            return self.editing
        if action in ("advance", "toggle_play", "skip"):
            return None if not self.can_play() and not (action == "toggle_play" and self.playing) else True
        return True

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        if self.session.done:
            return f"All {self.session.config.episodes:,} episodes of this run are done: ctrl+s saves the table."
        if self._skipping:
            return "Skipping ahead: a moment."
        if self.editing:
            return "The state editor is open: enter puts the agent there, esc cancels."
        if action in ("move", "pickup", "dropoff"):
            return "The agent drives itself here: e opens the state editor."
        return None

    def playback_changed(self) -> None:
        if self.is_mounted:
            self._show_status()
            self.refresh_bindings()

    # Showing.
    def _show_status(self, note: str | None = None) -> None:
        bar = self.query_one(StatusBar)
        bar.driver = "epsilon-greedy agent, learning"
        bar.agent = True
        bar.playing = self.playing
        bar.speed = self.speed
        bar.limit = self.session.config.env.time_limit()
        bar.seed = self.session.config.seed or 0
        if note is not None:
            bar.note = note

    def _show(self, plot: bool = False) -> None:
        s = self.session
        last = s.recent[-1] if s.recent else None
        self.query_one(LearnView).frame = LearnFrame.of(s, self.edited_state() if self.editing and self.edit_parts
                                                          else None)
        self._show_status()
        if self.map_on:
            self.show_map()
        now = time.monotonic()
        ended = last is not None and (last.terminated or last.truncated) and s.learner.state is None
        if plot or (ended and (not self.playing or now - self._plotted >= PLOT_EVERY)):
            self._plotted = now
            self.query_one(CurvesPlot).curves = s.curves()

    def action_plot_next(self) -> None:
        self.query_one(CurvesPlot).next_measure()

    # Skipping ahead.
    def action_skip(self) -> None:
        """Run the skip field's number of episodes, compiled, from where the learner stands."""
        if not self.can_play():
            return
        try:
            count = int(self.query_one("#skip-episodes", Input).value)
        except ValueError:
            count = 0
        if count < 1:
            self.notify("Skip ahead: type how many episodes (a whole number from 1).", severity="warning")
            return
        self.playing = False
        self._skipping = True
        self._show_status(note=f"skipping {count:,} episodes…")
        self.refresh_bindings()
        self._skip(count)

    @on(Input.Submitted, "#skip-episodes")
    def _skip_submitted(self) -> None:
        self.set_focus(None)
        self.action_skip()

    @on(Input.Submitted, "#learn-rewards")
    def _rewards_submitted(self, event: Input.Submitted) -> None:
        """Learning goes on with the rewards typed in; the optimum is computed again for them."""
        self.set_focus(None)
        try:
            self.session.set_rewards(rewards_field(self.family_name, event.value))
        except (RewardError, TaxiTuiError) as exc:
            self.notify(str(exc), title="Rewards", severity="error")
            return
        self.optimum = optimum(self.session.config.env)
        self.query_one(LearnView).set_optimum(self.optimum.mean_return)
        self.query_one(CurvesPlot).optimum = self.optimum.mean_return
        self._optimum_q = None
        self.notify(f"Rewards now {reward_text(self.family_name, self.session.config.env.rewards)}; the optimum "
                    f"is {self.optimum.mean_return:.2f}.", title="Rewards", timeout=5)
        self._show(plot=True)

    @work(thread=True, exclusive=True, group="skip", exit_on_error=False)
    def _skip(self, count: int) -> None:
        worker = get_current_worker()
        run = self.session.skip(count, should_stop=lambda: worker.is_cancelled)
        self.app.call_from_thread(self._skipped, run)

    def _skipped(self, run) -> None:
        self._skipping = False
        self._show_status(note="")
        self.notify(f"Skipped {run.episodes:,} episodes ({run.env_steps:,} env steps) in {run.seconds:.2f} s "
                    f"with the {'compiled' if run.trainer == 'bulk' else 'step-wise'} trainer.", timeout=4)
        self._show(plot=True)
        self.refresh_bindings()

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        if event.worker.group == "skip" and event.state == WorkerState.ERROR:
            self._skipping = False
            self._show_status(note="")
            self.notify(f"Skip failed: {event.worker.error}", severity="error")
            self.refresh_bindings()

    def closing(self) -> None:
        self.workers.cancel_group(self, "skip")

    def action_save_table(self) -> None:
        """Save the table learned so far, with its curves and a summary."""
        try:
            table = save_learned(self.session, self.app.saves)
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Not saved", severity="error")
            return
        self.notify(f"Saved {describe_table(table)}", title="Q-table", timeout=5)
