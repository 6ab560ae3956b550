"""Two algorithms learning side by side on the same env from the same seed (``taxi-tui compare
--algorithms sarsa,q-learning --env CliffWalking-v1``): chapter 6's cliff, Example 6.6.

Each side is a :class:`~taxi_tui.widgets.board.Board` over its own learner, with its policy map on
(the greedy path shows on the grid as it forms), its last update line, and its greedy path's steps
and exact return. Space on either plays both: a Board's playback changes are mirrored on the other.
Below, the online return per episode of both, averaged over several runs of the book's settings
(as the book's figure): a :class:`~taxi_tui.widgets.race_figures.RaceFigures`.
"""

from __future__ import annotations

from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import Header, Static

from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS
from taxi_tui.engine.rl.envs import EnvConfig, action_names, decode_state
from taxi_tui.engine.rl.evaluate import greedy_return, optimum
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.model import compile_model
from taxi_tui.engine.teaching.race import (
    BOOK_ALPHA,
    BOOK_EPSILON,
    RUNS,
    greedy_path,
    race_config,
)
from taxi_tui.engine.teaching.update_lines import formula
from taxi_tui.screens.base import TaxiScreen
from taxi_tui.widgets.board import Board
from taxi_tui.widgets.board_sources import LearnSource
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.race_figures import RaceFigures
from taxi_tui.widgets.taxi_grid import TaxiGrid


class RaceScreen(TaxiScreen):
    """``algorithms`` (two) learning ``env`` from ``seed``, each on its own Board."""

    AUTO_FOCUS = "#race-0"

    DEFAULT_CSS = """
    RaceScreen {
        layout: vertical;
        background: $background;
        #race-boards { height: 3fr; }
        .side { width: 1fr; height: 1fr; }
        .side-title { height: 1; text-style: bold; color: $text-accent; padding: 0 1; }
        .side-stats, .side-update { height: auto; color: $text; padding: 0 1; }
        .side-update { color: $text-muted; }
        #race-figures { height: 2fr; }
    }
    """

    BINDINGS = [
        Binding("escape", "close", "Close", tooltip="Close the side-by-side run and go back."),
    ]

    def __init__(self, env: EnvConfig, algorithms: tuple[str, str], seed: int = 0, *, speed: float = 30.0,
                 clock=None, runs: int = RUNS) -> None:
        super().__init__()
        self.env_config, self.algorithms, self.seed, self.runs = env, algorithms, seed, runs
        self.sessions = [LearnSession(race_config(env, a, seed)) for a in algorithms]
        best = optimum(env)
        self.horizon = best.horizon
        self.sources = [LearnSource(s, best.q) for s in self.sessions]
        self.model = compile_model(self.sessions[0].env)
        self.grid_map = GridMap.from_env(self.sessions[0].env)
        self.names = action_names(self.sessions[0].env)
        self._speed, self._clock = speed, clock

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="race-boards"):
            for i, algorithm in enumerate(self.algorithms):
                with Board(self.sources[i], speed=self._speed, clock=self._clock, id=f"race-{i}", classes="side"):
                    yield Static(Text(ALGORITHM_LABELS[algorithm]), classes="side-title")
                    yield TaxiGrid(self.grid_map, id=f"race-grid-{i}")
                    yield Static(id=f"race-stats-{i}", classes="side-stats", markup=False)
                    yield Static(id=f"race-update-{i}", classes="side-update", markup=False)
        yield RaceFigures(self.env_config, self.algorithms, self.runs, id="race-figures")
        yield KeyBar()

    def on_mount(self) -> None:
        self.title = "taxi-tui: " + " against ".join(ALGORITHM_LABELS[a] for a in self.algorithms)
        self.sub_title = (f"{self.env_config.id}, seed {self.seed}: epsilon {BOOK_EPSILON:g}, alpha {BOOK_ALPHA:g}, "
                          "space plays both")
        for i, board in enumerate(self.boards):
            board.map_on = True
            self._show(i)

    @property
    def boards(self) -> list[Board]:
        return [self.query_one(f"#race-{i}", Board) for i in range(len(self.algorithms))]

    @on(Board.Stepped)
    @on(Board.StatePut)
    def _stepped(self, event: Board.Stepped) -> None:
        self._show(self.boards.index(event.board))

    @on(Board.PlaybackChanged)
    def _playback_changed(self, event: Board.PlaybackChanged) -> None:
        # One key plays both sides: the same seed, the same speed, learning in step.
        for board in self.boards:
            if board is not event.board and (board.playing, board.speed) != (event.playing, event.speed):
                board.speed = event.speed
                board.playing = event.playing and board.can_play()

    def _show(self, i: int) -> None:
        session = self.sessions[i]
        self.query_one(f"#race-grid-{i}", TaxiGrid).position = decode_state(session.env, session.shown_state)
        path = greedy_path(self.model, session.q, self.horizon)
        value = greedy_return(self.model, session.q, self.horizon)
        last = session.learner.returns[-1] if session.learner.returns else None
        self.query_one(f"#race-stats-{i}", Static).update(
            f"episode {min(session.episode + 1, session.config.episodes)}: "
            + ("" if last is None else f"last return {last:,.0f}; ")
            + f"{path.describe()}, expected return {value:,.1f}")
        recent = session.recent[-1] if session.recent else None
        self.query_one(f"#race-update-{i}", Static).update("" if recent is None else formula(recent, self.names))

    def action_close(self) -> None:
        for board in self.boards:
            board.playing = False
        self.leave()
