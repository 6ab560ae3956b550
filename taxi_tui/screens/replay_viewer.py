"""The replay viewer: a recorded episode on the same grid and panels, scrubbed both ways.

The screen owns the replay, its re-simulation check, the env (for the map, masks and ``P``) and
the Q-table when it is still there; the dashboard and the timeline only show what it computes for
the current position. Playback is a ``set_interval`` timer started and stopped by ``playing``.
"""

from __future__ import annotations

import inspect
import time
from pathlib import Path

from textual import on
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.reactive import reactive
from textual.screen import Screen
from textual.timer import Timer
from textual.widgets import Footer, Header, Static

from taxi_tui.engine.envs import make_env
from taxi_tui.engine.episode import Tally
from taxi_tui.engine.errors import SaveError
from taxi_tui.engine.replay import Replay, ReplayCheck
from taxi_tui.engine.storage import QTable, load_qtable, saves_dir
from taxi_tui.screens.open_dialog import show_open_dialog
from taxi_tui.screens.pacer import Pacer, PlaysBack
from taxi_tui.screens.session import DRIVER_LABELS
from taxi_tui.widgets.banner import EpisodeBanner
from taxi_tui.widgets.dashboard import BoardFrame, Dashboard
from taxi_tui.widgets.status_bar import StatusBar
from taxi_tui.widgets.taxi_grid import TaxiGrid
from taxi_tui.widgets.timeline import Timeline

SPEED = Binding.Group("Speed", compact=True)


class ReplayViewer(PlaysBack, Screen):
    """Plays a replay forward and back; says on open whether it re-simulates.

    Args:
        replay: the loaded replay.
        check: its re-simulation (see :func:`taxi_tui.engine.replay.resimulate`).
        saves: the saves folder the open dialog lists (default: ``$TAXI_TUI_SAVES`` or ./saves).
        speed: playback speed in steps per second.
    """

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
        Binding("space", "toggle_play", "Play/Pause", tooltip="Play the replay from here, or pause it."),
        Binding("n", "step(1)", "Step", tooltip="One step forward."),
        Binding("b", "step(-1)", "Back", tooltip="One step back."),
        Binding("home", "seek(0)", "Start", tooltip="Go to the start state."),
        Binding("end", "seek_end", "End", tooltip="Go to the last step."),
        Binding("x", "seek_divergence", "Difference", tooltip="Go to the first step that does not re-simulate."),
        Binding("plus,equals_sign", "faster", "Faster", group=SPEED, key_display="+", tooltip="Play faster."),
        Binding("minus", "slower", "Slower", group=SPEED, key_display="-", tooltip="Play slower."),
        Binding("o", "open", "Open", tooltip="Open another replay or a Q-table from the saves folder."),
        Binding("escape", "close", "Close", tooltip="Close the replay."),
    ]

    position: reactive[int] = reactive(0, init=False)
    playing: reactive[bool] = reactive(False, init=False)
    speed: reactive[float] = reactive(5.0, init=False)

    def __init__(
        self, replay: Replay, check: ReplayCheck, *, saves: Path | str | None = None, speed: float = 5.0
    ) -> None:
        super().__init__()
        self.replay = replay
        self.saves = saves_dir(saves)
        self.check = check
        self.env = make_env(replay.env)
        self.records = replay.records()
        self.states = replay.states
        self.qtable, self.qtable_problem = self._load_qtable()
        self.set_reactive(ReplayViewer.speed, float(speed))
        self._timer: Timer | None = None
        self._pacer: Pacer | None = None

    @property
    def length(self) -> int:
        """The number of steps; positions run from 0 (the start state) to ``length``."""
        return len(self.records)

    @property
    def divergence(self) -> int | None:
        """The position right after the first step that does not re-simulate."""
        first = self.check.first_divergence
        return None if first is None else first + 1

    def _load_qtable(self) -> tuple[QTable | None, str]:
        r = self.replay
        if r.driver.qtable is None:
            return None, f"Driven by {DRIVER_LABELS.get(r.driver.kind, r.driver.kind)}: no Q-table in this replay."
        if r.qtable_path is None:
            return None, f"The Q-table {r.driver.qtable} is not beside the replay or in the saves folder."
        shape = (int(self.env.observation_space.n), int(self.env.action_space.n))
        try:
            return load_qtable(r.qtable_path, expect_env=r.env, shape=shape), ""
        except SaveError as exc:
            return None, str(exc)

    def compose(self) -> ComposeResult:
        yield Header()
        yield StatusBar(id="status")
        yield Dashboard(self.env, self.frame(0), id="dashboard")
        with Horizontal(id="scrubber"):
            yield Static(id="position")
            yield Timeline(self.length, id="timeline")
        yield Static(id="verdict")
        yield Static(id="about")
        yield Footer(compact=True)

    def on_mount(self) -> None:
        r = self.replay
        self.title = "taxi-tui replay"
        self.sub_title = r.path.name if r.path else r.env.id
        timeline = self.query_one(Timeline)
        timeline.penalties = tuple(i + 1 for i, rec in enumerate(self.records) if rec.penalty)
        timeline.divergence = self.divergence
        verdict = self.query_one("#verdict", Static)
        if self.check.matches:
            verdict.update(f"✔ Re-simulated from seed {r.seed}: all {self.length} steps match the file.")
        else:
            verdict.update(f"✖ Does not re-simulate: {self.check.reason}. Press x to go there.")
        verdict.set_class(self.check.matches, "-matches")
        verdict.set_class(not self.check.matches, "-differs")
        created = r.created.replace("T", " ")[:16]
        kwargs = " ".join(f"{k}={v}" for k, v in r.env.kwargs.items())
        self.query_one("#about", Static).update(
            f"{r.env.id} {kwargs}  ·  start state {r.start_state}  ·  recorded {created}  ·  taxi-tui {r.taxi_tui_version}"
        )
        self.query_one(EpisodeBanner).hint = "End of the replay: home to watch it again, esc to close."
        q = self.query_one("#q-values")
        if self.qtable is None:
            q.missing = self.qtable_problem
        else:
            q.border_subtitle = self.qtable.name
        # Focused from the start, so left/right and page up/down move along it at once.
        timeline.focus()
        self._show()

    def frame(self, position: int) -> BoardFrame:
        """What the dashboard shows after ``position`` steps of the file."""
        last = self.records[position - 1] if position else None
        return BoardFrame.of(
            self.env, self.states[position], last.tally if last else Tally(), last, 1,
            None if self.qtable is None else self.qtable.q,
        )

    def _show(self) -> None:
        p, n = self.position, self.length
        self.query_one(Dashboard).frame = self.frame(p)
        self.query_one(Timeline).position = p
        self.query_one("#position", Static).update(f"Step {p} / {n} ")
        bar = self.query_one(StatusBar)
        bar.driver = DRIVER_LABELS.get(self.replay.driver.kind, self.replay.driver.kind)
        bar.agent = True
        bar.playing = self.playing
        bar.speed = self.speed
        bar.limit = self.replay.env.time_limit()
        bar.seed = self.replay.seed
        bar.note = self._note(p)
        self.refresh_bindings()

    def _note(self, p: int) -> str:
        d = self.divergence
        if d is None:
            return "✔ matches"
        if p == d:
            return f"✖ step {p} differs here"
        return f"✖ differs from step {d}" if p > d else f"✖ differs at step {d}"

    def watch_position(self) -> None:
        self._show()

    def seek(self, position: int) -> None:
        """Show ``position`` (clamped to 0..length)."""
        self.position = max(0, min(self.length, int(position)))

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if action == "seek_divergence" and self.divergence is None:
            return False
        if action == "step" and parameters:
            step = int(parameters[0])
            if (step > 0 and self.position >= self.length) or (step < 0 and self.position <= 0):
                return None
        return True

    def action_step(self, steps: int) -> None:
        """Move ``steps`` steps (negative: back), pausing playback."""
        self.playing = False
        self.seek(self.position + int(steps))

    def action_seek(self, position: int) -> None:
        self.playing = False
        self.seek(position)

    def action_seek_end(self) -> None:
        self.playing = False
        self.seek(self.length)

    def action_seek_divergence(self) -> None:
        if self.divergence is not None:
            self.playing = False
            self.seek(self.divergence)

    @on(Timeline.Scrubbed)
    def scrubbed(self, event: Timeline.Scrubbed) -> None:
        self.playing = False
        self.seek(event.position)

    @on(TaxiGrid.CellClicked)
    def cell_clicked(self, event: TaxiGrid.CellClicked) -> None:
        event.stop()  # a replay cannot be edited

    def action_toggle_play(self) -> None:
        """Play or pause; playing at the end starts again from the start."""
        if not self.playing and self.position >= self.length:
            self.seek(0)
        self.playing = not self.playing and self.length > 0

    def watch_playing(self, playing: bool) -> None:
        self.restart_timer(playing)
        self._show()

    def _tick(self) -> None:
        """One timer tick: the steps due by the clock (as the drive screen paces its agents)."""
        if not self.playing or self._pacer is None:
            return
        steps = min(self._pacer.due(time.monotonic()), self.length - self.position)
        self._pacer.took(steps)
        if steps:
            self.seek(self.position + steps)
        if self.position >= self.length:
            self.playing = False

    def watch_speed(self) -> None:
        if self.playing:
            self.watch_playing(True)
        else:
            self._show()

    def action_open(self) -> None:
        """Choose another replay or a Q-table in the saves folder."""
        self.playing = False
        show_open_dialog(self.app, self.saves)

    def action_close(self) -> None:
        """Back to the screen below, or quit when the viewer is the app's only screen."""
        self.playing = False
        if len(self.app.screen_stack) > 1:
            self.dismiss()
        else:
            self.app.exit(0)


def viewer_app(replay: Replay, check: ReplayCheck, saves: Path | str | None = None, speed: float = 5.0) -> App:
    """The taxi-tui app with the viewer as its first screen (``taxi-tui replay PATH``)."""
    from taxi_tui.app import PlaySettings, TaxiApp

    class ReplayApp(TaxiApp):
        # The stylesheet sits beside app.py; a relative CSS_PATH would resolve next to this module.
        CSS_PATH = str(Path(inspect.getfile(TaxiApp)).parent / TaxiApp.CSS_PATH)

        def get_default_screen(self) -> Screen:
            return ReplayViewer(replay, check, saves=saves, speed=speed)

    return ReplayApp(PlaySettings(env=replay.env, saves=saves_dir(saves)))


def run_viewer(replay: Replay, check: ReplayCheck, saves: Path | str | None = None) -> int:
    """Run the viewer app until the user quits; returns the exit code."""
    return int(viewer_app(replay, check, saves).run() or 0)
