"""The quiz: "what would the agent do here?". A state on the grid; the student presses the action
they think the trained agent takes; the real table answers, beside the exact optimum, and a score
is kept. ``n`` asks another state; ``e`` (or a click) chooses one.

The screen is a :class:`~taxi_tui.widgets.board.Board` without playback over the quiz (the action
keys are the guesses, the map and the editor are the Board's) beside the answer panels.
"""

from __future__ import annotations

import numpy as np
from rich.text import Text
from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.widgets import Header, Static

from taxi_tui.engine.files.storage import QTable
from taxi_tui.engine.rl.env_facts import EnvFacts
from taxi_tui.engine.rl.envs import action_mask, action_names, decode_state, encoding
from taxi_tui.engine.rl.evaluate import optimum
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.teaching.quiz import Answer, Quiz
from taxi_tui.screens.base import TaxiScreen
from taxi_tui.widgets.board import Board
from taxi_tui.widgets.board_sources import QuizSource
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.q_values import QValues
from taxi_tui.widgets.state_panel import StatePanel
from taxi_tui.widgets.taxi_grid import TaxiGrid

ASK = "Which action does the trained agent take here? Press its key (the arrows, p, d, or its number)."


class QuizScreen(TaxiScreen):
    """Questions on ``table`` over its env's states."""

    AUTO_FOCUS = "Board"

    DEFAULT_CSS = """
    QuizScreen {
        layout: vertical;
        background: $background;
        #quiz-body { height: 1fr; }
        #quiz-grid-column { width: 1fr; }
        #quiz-side { width: 46; }
        #quiz-verdict { height: auto; padding: 0 1; }
        #quiz-verdict.-right { color: $text-success; text-style: bold; }
        #quiz-verdict.-wrong { color: $text-error; text-style: bold; }
        #quiz-score { height: auto; padding: 0 1; color: $text-muted; }
    }
    """

    BINDINGS = [
        Binding("n", "next_question", "Next", tooltip="Another state, drawn at random."),
        Binding("escape", "close", "Close", tooltip="Close this screen and go back."),
    ]

    def __init__(self, env, table: QTable, *, seed: int = 0) -> None:
        super().__init__()
        self.env, self.table = env, table
        self.names = action_names(env)
        self.optimum_q_values = optimum(table.env).q
        self.quiz = Quiz(env, table.q, self.optimum_q_values, np.random.default_rng(seed))
        self.source = QuizSource(self.quiz, env, table, self.optimum_q_values)

    @property
    def board(self) -> Board:
        return self.query_one(Board)

    @property
    def last(self) -> Answer | None:
        """The answer to the question shown (None: not answered yet)."""
        return self.source.last

    def compose(self) -> ComposeResult:
        yield Header()
        with Board(self.source):
            with Horizontal(id="quiz-body"):
                with Vertical(id="quiz-grid-column"):
                    yield TaxiGrid(GridMap.from_env(self.env), decode_state(self.env, self.quiz.state), id="grid")
                with Vertical(id="quiz-side"):
                    yield StatePanel(self.names, id="state")
                    # Scaled as the drive screen's: the same state's bars the same length on both.
                    yield QValues(self.names, EnvFacts.of(self.env).reward_scale, id="q-values")
                    yield Static(id="quiz-verdict", markup=False)
                    yield Static(id="quiz-score", markup=False)
        yield KeyBar()

    def on_mount(self) -> None:
        self.title = "taxi-tui: what would the agent do?"
        self.sub_title = self.table.name
        self._show()

    @on(Board.Stepped)
    @on(Board.StateEdited)
    @on(Board.StatePut)
    def _board_changed(self) -> None:
        self._show()

    def action_next_question(self) -> None:
        self.source.next_question()
        self.board.show_map()
        self._show()

    def action_close(self) -> None:
        """Close the quiz: back to the screen below, or quit when it is the only one."""
        self.leave()

    def _show(self) -> None:
        env = self.env
        board = self.board
        state = board.edited_state if board.edited_state is not None else self.quiz.state
        self.query_one(TaxiGrid).position = decode_state(env, state)
        panel = self.query_one(StatePanel)
        panel.state, panel.decoded = state, decode_state(env, state)
        panel.mask, panel.encoding = tuple(int(b) for b in action_mask(env, state)), encoding(env, state)
        panel.editing = board.editing
        q = self.query_one(QValues)
        verdict = self.query_one("#quiz-verdict", Static)
        answer = self.last
        if answer is None:
            q.values, q.missing = None, "The values show once you have answered."
            verdict.update(Text(ASK))
        else:
            q.values, q.state, q.mask = tuple(float(v) for v in self.table.q[answer.state]), answer.state, panel.mask
            verdict.update(Text(self._verdict(answer)))
        verdict.set_class(answer is not None and answer.right, "-right")
        verdict.set_class(answer is not None and not answer.right, "-wrong")
        right, asked = self.quiz.score
        wrong_table = self.quiz.table_mistakes
        self.query_one("#quiz-score", Static).update(
            f"Score: {right} of {asked}." + (f" The table's own choice was not optimal in {wrong_table} of them."
                                             if asked else "") + "  n: another state  e: choose one  v: the map")

    def _verdict(self, a: Answer) -> str:
        names = self.names
        greedy = " or ".join(names[x] for x in a.greedy)
        optimal = " or ".join(names[x] for x in a.optimal)
        head = (f"Right: the agent takes {greedy}." if a.right else
                f"Not this time: you said {names[a.guess]}, the agent takes {greedy}.")
        tail = ("" if a.table_optimal else " The table is not optimal here: ") + f" The optimum: {optimal}."
        return head + tail
