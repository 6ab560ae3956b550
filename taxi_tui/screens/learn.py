"""The Learn screen: Q-learning (or SARSA, Expected SARSA, Double Q) on the grid, one update per
``env.step``, every number shown.

The screen owns a :class:`~taxi_tui.engine.rl.learning.LearnSession`; the panels show each update with
its numbers, the Q-values of the state just updated (the changed cell highlighted), the schedules'
values now and the cells visited, and the curves grow as episodes finish. ``k`` runs N more whole
episodes with the compiled trainer from exactly where the step-wise learner stands.

The screen is a :class:`~taxi_tui.widgets.board.Board` over the learner (playback, ``n``, the map,
the editor) holding the learning view, with the curves and the skip row (which runs the skip) below.
"""

from __future__ import annotations

import time

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.widgets import Header, Input, Select

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.fields import rewards_field
from taxi_tui.engine.files.saves import describe_table
from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS, ALGORITHMS
from taxi_tui.engine.rl.envs import action_names, family_of, penalty_names
from taxi_tui.engine.rl.evaluate import optimum
from taxi_tui.engine.rl.learning import LearnSession, save_learned
from taxi_tui.engine.rl.rewards import RewardError, reward_text
from taxi_tui.engine.teaching.code_view import PROGRAMS, program_for
from taxi_tui.messages import ScreenRequested
from taxi_tui.screens.base import RACE_KEY, TaxiScreen
from taxi_tui.widgets.board import Board
from taxi_tui.widgets.board_sources import LearnSource
from taxi_tui.widgets.curves_plot import CurvesPlot
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.learn_panels import UpdatePanel
from taxi_tui.widgets.learn_view import LearnFrame, LearnView
from taxi_tui.widgets.optimum_finder import OptimumFinder
from taxi_tui.widgets.skip_row import SkipRow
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
    "table: watch the values spread back from the destination. a (or the Algorithm field) starts the run "
    "over with another algorithm: SARSA bootstraps on Q(s', a') for the next action, already drawn and then "
    "taken; Expected SARSA on the epsilon-greedy expectation, epsilon * mean Q(s') + (1 - epsilon) * max Q(s'); "
    "Double Q keeps two tables, a coin picks the one that learns, which chooses argmax at s' while the other "
    "evaluates it, and the agent acts on their mean. Dyna-Q and prioritized sweeping think between steps: after "
    "the real update they update pairs they have tried from a model of what those did (Dyna-Q pairs drawn at "
    "random, prioritized sweeping the largest change first, from a queue), and with optimism an untried pair "
    "looks worth trying until it is tried: the policy map fills in after a handful of episodes. c shows the "
    "loop itself, the code that runs: the line just run is highlighted with the values it made, and n then "
    "runs one line at a time. s opens SARSA and Q-learning side by side on this env (on CliffWalking, the "
    "book's cliff: which path does each learn?)."
)


class LearnScreen(TaxiScreen):
    """Learn on the grid from an empty table (or a given one), one update at a time."""

    #: The Board has focus at first: its keys (n, space) and the screen's (k) work at once, not the fields'.
    AUTO_FOCUS = "Board"

    DEFAULT_CSS = """
    LearnScreen {
        layout: vertical;
        background: $background;
        #learn-plot { height: 10; }
        #skip-row { height: 1; padding: 0 1; }
        #skip-row Label { width: auto; color: $text-muted; }
        #skip-row Input { width: 12; height: 1; border: none; padding: 0 1; }
        #skip-row #learn-rewards { width: 34; }
        #skip-row Select { width: 22; }
        #skip-note { width: 1fr; color: $text-muted; padding: 0 0 0 1; }
        &.-short #learn-plot { display: none; }
    }
    """

    BINDINGS = [
        Binding("k", "skip", "Skip ahead", tooltip="Run the episodes in the skip field with the compiled trainer."),
        Binding("g", "plot_next", "Plot", tooltip="Plot the next measure: return, steps, penalties, greedy return."),
        # Off the footer, which is full at 80 columns (the help and the palette list it).
        Binding("c", "code_view", "Code", show=False, tooltip="Show the loop that runs, the line just run highlighted with its "
                "values (n then runs one line: choose, env.step, update, episode end); again to hide it."),
        Binding("x", "exact_digits", "Exact", tooltip="The update line's numbers with every digit (again: just "
                "enough digits for the arithmetic to give the result)."),
        Binding("ctrl+s", "save_table", "Save table", tooltip="Save the table learned so far (with its curves)."),
        RACE_KEY,
        Binding("escape", "close", "Close", tooltip="Close this screen and go back."),
        Binding("a", "next_algorithm", "Algorithm", show=False,
                tooltip="Start the run over with the next algorithm: Q-learning, SARSA, Expected SARSA, Double Q, "
                        "Dyna-Q, prioritized sweeping."),
    ]

    def __init__(self, session: LearnSession, *, speed: float = 5.0, autoplay: bool = False, clock=None) -> None:
        super().__init__()
        self.session = session
        self.autoplay = autoplay
        env = session.env
        self.family_name = family_of(env.spec.id if env.spec else "")
        self.names = action_names(env)
        self.optimum = optimum(session.config.env)
        self.source = LearnSource(session, self.optimum.q)
        self._speed, self._clock = speed, clock
        self._plotted = 0.0

    @property
    def board(self) -> Board:
        return self.query_one(Board)

    def compose(self) -> ComposeResult:
        penalty = (penalty_names(self.family_name) or ("", "penalties"))[1]
        yield Header()
        yield StatusBar(id="status")
        with Board(self.source, speed=self._speed, clock=self._clock):
            yield LearnView(self.session.env, LearnFrame.of(self.session), optimum=self.optimum.mean_return,
                            algorithm=self.session.config.algorithm, id="learn-body")
        yield CurvesPlot(optimum=self.optimum.mean_return, penalty_name=penalty, id="learn-plot")
        yield SkipRow(self.session, self.family_name, id="skip-row")
        yield OptimumFinder()
        yield KeyBar()

    def on_mount(self) -> None:
        self.title = "taxi-tui: learn"
        self.sub_title = self.session.config.env.id
        self._show(plot=True)
        if self.autoplay:
            self.board.playing = True

    def on_resize(self) -> None:
        self.set_class(self.size.height < 34, "-short")
        self.query_one(LearnView).set_class(self.size.height < 34, "-short")

    def help_text(self) -> str:
        return HELP

    @on(Board.Stepped)
    @on(Board.StateEdited)
    @on(Board.StatePut)
    def _board_moved(self) -> None:
        self._show()

    @on(Board.PlaybackChanged)
    def _playback_changed(self) -> None:
        self._show_status()
        self.refresh_bindings()

    @on(Board.MapChanged)
    def _map_changed(self, event: Board.MapChanged) -> None:
        self.query_one(LearnView).show_map(event.view)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "skip":
            return True if self.source.can_play() and not self.board.editing else None
        if action == "next_algorithm":
            return True if not self.source.busy and not self.board.editing else None
        if action == "code_view":
            return True if program_for(self.session.config.algorithm) is not None else None
        return super().check_action(action, parameters)

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        if self.board.editing:
            return "The state editor is open: enter puts the agent there, esc cancels."
        if action == "code_view":
            return (f"The loop is written out for {', '.join(ALGORITHM_LABELS[a] for a in PROGRAMS)}: "
                    f"{ALGORITHM_LABELS[self.session.config.algorithm]} plans between steps, and its update "
                    "line shows the planning.")
        return self.source.why_not(action)

    def action_close(self) -> None:
        """Close the screen (its skip stops with it): back to the one below (none: it stays)."""
        self.board.playing = False
        self.leave()

    # Showing.
    def _show_status(self, note: str | None = None) -> None:
        bar = self.query_one(StatusBar)
        board = self.board
        bar.driver = "epsilon-greedy agent, learning"
        bar.agent = True
        bar.playing = board.playing
        bar.speed = board.speed
        bar.limit = self.session.config.env.time_limit()
        bar.seed = self.session.config.seed or 0
        if note is not None:
            bar.note = note

    def _show(self, plot: bool = False) -> None:
        s = self.session
        last = s.recent[-1] if s.recent else None
        self.query_one(LearnView).frame = LearnFrame.of(s, self.board.edited_state)
        self._show_status()
        now = time.monotonic()
        ended = last is not None and (last.terminated or last.truncated) and s.learner.state is None
        if plot or (ended and (not self.board.playing or now - self._plotted >= PLOT_EVERY)):
            self._plotted = now
            self.query_one(CurvesPlot).curves = s.curves()

    def action_open_screen(self, name: str) -> None:
        """Ask the app for another screen on this env (the side by side run); the learner waits meanwhile."""
        self.board.playing = False
        self.post_message(ScreenRequested(name, self.session.config.env))

    def action_plot_next(self) -> None:
        self.query_one(CurvesPlot).next_measure()

    def action_code_view(self) -> None:
        """Show or hide the loop that runs; while it shows, a step is one phase of the loop."""
        view = self.query_one(LearnView)
        shown = not view.showing_code
        self.source.by_phase = shown
        view.show_code(shown)
        self._show()
        self.notify("The loop that runs: n runs its next line (choose, env.step, update, end); c hides it."
                    if shown else "Back to the panels: n takes a whole update again.", title="Code", timeout=4)

    def action_exact_digits(self) -> None:
        """Every digit of the update line's numbers, or just enough for its arithmetic."""
        panel = self.query_one(UpdatePanel)
        panel.exact = not panel.exact

    # Skipping ahead.
    def action_skip(self) -> None:
        """Run the skip field's number of episodes, compiled, from where the learner stands."""
        if not self.source.can_play() or self.board.editing:
            return
        row = self.query_one(SkipRow)
        count = row.count
        if count < 1:
            self.notify("Skip ahead: type how many episodes (a whole number from 1).", severity="warning")
            return
        self.board.playing = False
        self.source.busy = True
        self._show_status(note=f"skipping {count:,} episodes…")
        self.refresh_bindings()
        row.skip(count)

    @on(Input.Submitted, "#skip-episodes")
    def _skip_submitted(self) -> None:
        self.set_focus(self.board)
        self.action_skip()

    @on(Input.Submitted, "#learn-rewards")
    def _rewards_submitted(self, event: Input.Submitted) -> None:
        """Learning goes on with the rewards typed in; their optimum is computed in the background."""
        self.set_focus(self.board)
        try:
            self.session.set_rewards(rewards_field(self.family_name, event.value))
        except (RewardError, TaxiTuiError) as exc:
            self.notify(str(exc), title="Rewards", severity="error")
            return
        self.query_one(OptimumFinder).find(self.session.config.env)
        self._show_status(note=self._background_note())
        self.board.show_map()
        self._show(plot=True)

    def _background_note(self) -> str:
        """What the status bar says is going on behind the board, once a skip is not."""
        return "" if self.query_one(OptimumFinder).finding is None else "computing the optimum for these rewards…"

    @on(OptimumFinder.Found)
    def _optimum_found(self, event: OptimumFinder.Found) -> None:
        if event.config != self.session.config.env:
            return  # the rewards changed again since: their own optimum is on its way
        self._show_status(note=None if self.source.busy else "")
        if event.optimum is None:
            self.notify(f"No optimum for these rewards: {event.problem}", title="Rewards", severity="error")
            return
        self.optimum = event.optimum
        self.source.optimum = self.optimum.q
        self.query_one(LearnView).set_optimum(self.optimum.mean_return)
        self.query_one(CurvesPlot).optimum = self.optimum.mean_return
        self.notify(f"Rewards now {reward_text(self.family_name, self.session.config.env.rewards)}; the optimum "
                    f"is {self.optimum.mean_return:.2f}.", title="Rewards", timeout=5)
        self.board.show_map()
        self._show(plot=True)

    @on(SkipRow.Skipped)
    def _skipped(self, event: SkipRow.Skipped) -> None:
        run = event.run
        self.source.busy = False
        self._show_status(note=self._background_note())
        self.notify(f"Skipped {run.episodes:,} episodes ({run.env_steps:,} env steps) in {run.seconds:.2f} s "
                    f"with the {'compiled' if run.trainer == 'bulk' else 'step-wise'} trainer.", timeout=4)
        self.board.show_map()
        self._show(plot=True)
        self.refresh_bindings()

    @on(SkipRow.Failed)
    def _skip_failed(self, event: SkipRow.Failed) -> None:
        self.source.busy = False
        self._show_status(note=self._background_note())
        self.notify(f"Skip failed: {event.message}", severity="error")
        self.refresh_bindings()

    # Another algorithm.
    def action_next_algorithm(self) -> None:
        """Start the run over with the algorithm after this one."""
        now = ALGORITHMS.index(self.session.config.algorithm)
        self._start_over(ALGORITHMS[(now + 1) % len(ALGORITHMS)])

    @on(Select.Changed, "#learn-algorithm")
    def _algorithm_chosen(self, event: Select.Changed) -> None:
        self.set_focus(self.board)
        if event.value != self.session.config.algorithm:
            self._start_over(str(event.value))

    def _start_over(self, algorithm: str) -> None:
        """The same run (config, seed, rewards, first table) from episode 1, learned by ``algorithm``."""
        if self.source.busy or self.board.editing:
            self.query_one(SkipRow).show_algorithm(self.session.config.algorithm)
            self.notify(self.why_not("next_algorithm", ()) or "", title="Algorithm", severity="warning")
            return
        self.board.playing = False
        if self.query_one(LearnView).showing_code and program_for(algorithm) is None:
            self.action_code_view()  # no loop to show for a planner: back to the panels
        self.session.restart(algorithm)
        self.query_one(SkipRow).show_algorithm(algorithm)
        self.query_one(LearnView).show_algorithm(algorithm)
        self.notify(f"Learning starts over with {ALGORITHM_LABELS[algorithm]}: the same seed, rewards and "
                    "schedules.", title="Algorithm", timeout=4)
        self.board.show_map()
        self._show(plot=True)
        self.refresh_bindings()

    def action_save_table(self) -> None:
        """Save the table learned so far, with its curves and a summary."""
        try:
            table = save_learned(self.session, self.app.saves)
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Not saved", severity="error")
            return
        self.notify(f"Saved {describe_table(table)}", title="Q-table", timeout=5)
