"""The replay viewer: a recorded episode on the same grid and panels, scrubbed both ways.

The screen owns the replay, its re-simulation check, the env (for the map, masks and ``P``) and
the Q-table when it is still there. It is a :class:`~taxi_tui.widgets.board.Board` over a replay
cursor (:class:`~taxi_tui.engine.files.replay_cursor.ReplayCursor`: playback, ``n``/``b``, the map)
with the dashboard and the timeline in it; the screen adds the jumps (home, end, the difference).
"""

from __future__ import annotations

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import Header, Static

from taxi_tui.engine.errors import SaveError, printable
from taxi_tui.engine.files.replay import Replay, ReplayCheck
from taxi_tui.engine.files.replay_cursor import ReplayCursor
from taxi_tui.engine.files.storage import QTable, load_qtable
from taxi_tui.engine.rl.agents import DRIVER_LABELS
from taxi_tui.engine.rl.envs import make_env, shape_of
from taxi_tui.engine.rl.episode import Tally
from taxi_tui.screens.base import TaxiScreen
from taxi_tui.widgets.banner import EpisodeBanner
from taxi_tui.widgets.board import Board
from taxi_tui.widgets.board_sources import ReplaySource
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.status_bar import StatusBar
from taxi_tui.widgets.timeline import Timeline

HELP = (
    "A replay is a recorded episode: n and b step through it, space plays it, the timeline (or "
    "left/right, page up/down) jumps anywhere. Nothing is re-run as you scrub: the viewer shows what "
    "the file recorded, after checking once, on opening, that the env gives exactly those steps again "
    "from the file's seed. Timeline marks: ● where you are, ━ steps played, ─ steps ahead, ╳ a "
    "penalty, ✖ the first step that does not re-simulate (x jumps there)."
)


class ReplayViewer(TaxiScreen):
    """Plays a replay forward and back; says on open whether it re-simulates.

    Args:
        replay: the loaded replay.
        check: its re-simulation (see :func:`taxi_tui.engine.files.replay.resimulate`).
        speed: playback speed in steps per second.
    """

    # Focused from the start, so left/right and page up/down move along it at once (the Board's
    # keys work too: the timeline is inside the Board).
    AUTO_FOCUS = "Timeline"

    DEFAULT_CSS = """
    ReplayViewer {
        layout: vertical;
        background: $background;
        #scrubber { height: 1; padding: 0 1; background: $panel; }
        #position { width: auto; min-width: 18; color: $text; text-style: bold; }
        #verdict { height: auto; padding: 0 1; }
        #verdict.-matches { color: $text-success; }
        #verdict.-differs { color: $text-error; text-style: bold; }
        #about { height: 1; padding: 0 1; color: $text-muted; }
    }
    """

    BINDINGS = [
        Binding("home", "seek(0)", "Start", tooltip="Go to the start state."),
        Binding("end", "seek_end", "End", tooltip="Go to the last step."),
        Binding("x", "seek_divergence", "Difference", tooltip="Go to the first step that does not re-simulate."),
        Binding("escape", "close", "Close", tooltip="Close this screen and go back."),
    ]

    def __init__(self, replay: Replay, check: ReplayCheck, *, speed: float = 5.0, clock=None) -> None:
        super().__init__()
        self.replay = replay
        self.check = check
        self.env = make_env(replay.env)
        self.cursor = ReplayCursor(replay, check)
        self.records = self.cursor.records
        self.qtable, self.qtable_problem = self._load_qtable()
        self._speed, self._clock = speed, clock

    @property
    def board(self) -> Board:
        return self.query_one(Board)

    @property
    def position(self) -> int:
        """Where the viewer is: 0 is the start state, k is after k steps."""
        return self.cursor.position

    @property
    def length(self) -> int:
        """The number of steps; positions run from 0 (the start state) to ``length``."""
        return self.cursor.length

    @property
    def divergence(self) -> int | None:
        """The position right after the first step that does not re-simulate."""
        return self.cursor.divergence

    def help_text(self) -> str:
        return HELP

    def _load_qtable(self) -> tuple[QTable | None, str]:
        r = self.replay
        driver = r.qtable_driver
        if driver is None:
            who = " and ".join(DRIVER_LABELS.get(d.kind, d.kind) for d in r.drivers)
            return None, f"Driven by {who}: no Q-table in this replay."
        if r.qtable_path is None:
            return None, f"The Q-table {printable(driver.qtable)} is not beside the replay or in the saves folder."
        try:
            return load_qtable(r.qtable_path, expect_env=r.env, shape=shape_of(self.env)), ""
        except SaveError as exc:
            return None, str(exc)

    def compose(self) -> ComposeResult:
        yield Header()
        yield StatusBar(id="status")
        with Board(ReplaySource(self.cursor, self.env, self.qtable), speed=self._speed, clock=self._clock):
            yield Dashboard(self.env, self.frame(0), id="dashboard")
            with Horizontal(id="scrubber"):
                yield Static(id="position", markup=False)
                yield Timeline(self.length, id="timeline")
        yield Static(id="verdict", markup=False)
        yield Static(id="about", markup=False)
        yield KeyBar()

    def on_mount(self) -> None:
        r = self.replay
        self.title = "taxi-tui replay"
        self.sub_title = printable(r.path.name) if r.path else r.env.id
        timeline = self.query_one(Timeline)
        timeline.penalties = tuple(i + 1 for i, rec in enumerate(self.records) if rec.penalty)
        timeline.divergence = self.divergence
        verdict = self.query_one("#verdict", Static)
        if self.check.matches:
            verdict.update(f"✔ Re-simulated from seed {r.seed}: all {self.length} steps match the file.")
        else:
            verdict.update(f"✖ Does not re-simulate: {printable(self.check.reason)}. Press x to go there.")
        verdict.set_class(self.check.matches, "-matches")
        verdict.set_class(not self.check.matches, "-differs")
        created = r.created[:10] + " " + r.created[11:16] if r.created[10:11] == "T" else r.created[:16]
        kwargs = " ".join(f"{k}={v}" for k, v in r.env.kwargs.items())
        self.query_one("#about", Static).update(Text(printable(
            f"{r.env.id} {kwargs}  ·  start state {r.start_state}  ·  recorded {created}  ·  taxi-tui {r.taxi_tui_version}"
        )))
        leave = ("esc to close", "esc to close") if self.stacked else ("q to quit", "q quits")
        self.query_one(EpisodeBanner).hint = (f"End of the replay: home to watch it again, {leave[0]}.",
                                             f"End: home to replay, {leave[1]}.")
        dashboard = self.query_one(Dashboard)
        if self.qtable is None:
            dashboard.describe_q("", missing=self.qtable_problem)
        else:
            dashboard.describe_q(self.qtable.name)
        self._show()

    def frame(self, position: int) -> BoardFrame:
        """What the dashboard shows after ``position`` steps of the file."""
        last = self.records[position - 1] if position else None
        return BoardFrame.of(
            self.env, self.cursor.states[position], last.tally if last else Tally(), last, 1,
            None if self.qtable is None else self.qtable.q,
        )

    def _driver_at(self, position: int) -> str:
        """Who drove the step that led to ``position`` (the first step's driver at the start)."""
        steps = self.replay.steps
        if not steps:
            return DRIVER_LABELS.get(self.replay.driver.kind, "")
        return DRIVER_LABELS.get(steps[max(position - 1, 0)].driver, "")

    def _show(self) -> None:
        p, n = self.position, self.length
        self.query_one(Dashboard).frame = self.frame(p)
        self.query_one(Timeline).position = p
        self.query_one("#position", Static).update(f"Step {p} / {n} ")
        bar = self.query_one(StatusBar)
        bar.driver = self._driver_at(p)
        bar.agent = True
        board = self.board
        bar.playing = board.playing
        bar.speed = board.speed
        bar.limit = self.replay.env.time_limit()
        bar.seed = self.replay.seed
        bar.note = self._note(p)
        self.refresh_bindings()

    @on(Board.Stepped)
    @on(Board.SteppedBack)
    @on(Board.PlaybackChanged)
    def _board_changed(self) -> None:
        self._show()

    @on(Board.MapChanged)
    def _map_changed(self, event: Board.MapChanged) -> None:
        self.query_one(Dashboard).show_map_legend(event.view)

    def _note(self, p: int) -> str:
        d = self.divergence
        if d is None:
            return "✔ matches"
        if p == d:
            return f"✖ step {p} differs here"
        return f"✖ differs from step {d}" if p > d else f"✖ differs at step {d}"

    def seek(self, position: int) -> None:
        """Show ``position`` (clamped to 0..length), pausing playback."""
        self.board.playing = False
        self.cursor.seek(position)
        self.board.show_map()
        self._show()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "seek_divergence" and self.divergence is None:
            return False
        return super().check_action(action, parameters)

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        if action == "seek_divergence":
            return "Every step re-simulates: there is no difference to go to."
        return None

    def action_seek(self, position: int) -> None:
        self.seek(position)

    def action_seek_end(self) -> None:
        self.seek(self.length)

    def action_seek_divergence(self) -> None:
        if self.divergence is not None:
            self.seek(self.divergence)

    def action_close(self) -> None:
        """Close the viewer: back to the screen below, or quit when it is the only one."""
        self.board.playing = False
        self.leave()

    @on(Timeline.Scrubbed)
    def scrubbed(self, event: Timeline.Scrubbed) -> None:
        self.seek(event.position)
