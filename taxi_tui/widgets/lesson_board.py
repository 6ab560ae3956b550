"""A lesson page's Board: what its board plays (a drive session or a learner, as the page's kind
says) and the keys a presenter uses on it.

The kinds come from the page (:data:`~taxi_tui.engine.teaching.lesson.LIVE_KINDS`): on ``drive``,
``editor`` and ``reward`` you drive; on ``random``, ``train``, ``optimum`` and ``next`` an agent
drives trip after trip (a finished trip stays on the board a moment); on ``learn`` and ``map`` the
agent learns, one update (or, on ``map``, one whole episode) per step.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from textual.binding import Binding

from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.teaching.lesson import HUMAN_KINDS, LEARN_KINDS, optimum_table
from taxi_tui.widgets.board import Board
from taxi_tui.widgets.board_keys import MAP_KEYS
from taxi_tui.widgets.board_sources import AGENT_ACTIONS, ENV_ACTIONS, DriveSource, LearnSource, Played

#: Seconds an agent's finished trip stays on the board before the next one starts.
HOLD_SECONDS = 2.0
STEP_KEY = ("Step", "One step of the agent, or one Q-update.")


class LessonDriveSource(DriveSource):
    """A page's drive session: you drive it (``drive``, ``editor``, ``reward``) or an agent does."""

    STEP = STEP_KEY
    DRAWS_MAP = False  # the page's board keeps the page's map
    BACK = None

    def __init__(self, session: DriveSession, kind: str, clock: Callable[[], float]) -> None:
        super().__init__(session)
        self.kind = kind
        self.clock = clock
        self.EDITABLE = kind in HUMAN_KINDS
        #: When the finished trip on the board gives way to the next (None: no trip is held).
        self.hold: float | None = None

    @property
    def human(self) -> bool:
        return self.kind in HUMAN_KINDS

    def optimum_q(self) -> np.ndarray:
        return optimum_table(self.config)[0].q

    def table(self):
        # The optimum page's agent follows the optimum itself: its map is the optimum's, labelled so.
        return (None, None) if self.kind == "optimum" else super().table()

    def can_play(self) -> bool:
        return not self.human and (self.kind != "random" or not self.session.episode.done)

    def play(self, steps: int) -> Played:
        session = self.session
        if not session.episode.done:
            taken = 0
            while taken < steps and not session.episode.done:
                session.agent_step()
                taken += 1
            return Played(taken, self.kind == "random" and session.episode.done)
        if self.kind == "random":
            return Played(0, True)
        # The trip stays on the board a moment, then the next one starts; playing goes on meanwhile.
        if self.hold is None:
            self.hold = self.clock() + HOLD_SECONDS
        elif self.clock() >= self.hold:
            self.next_trip()
        return Played(steps)

    def next_trip(self) -> None:
        """The next episode of the page's seeded sequence."""
        self.hold = None
        self.session.next_episode()

    def put(self, state: int) -> str:
        self.session.start_at(state)
        return ""

    def check(self, action: str) -> bool | None:
        if action in ENV_ACTIONS:
            return self.human and not self.session.episode.done
        if action in AGENT_ACTIONS:
            return not self.human
        return True

    def why_not(self, action: str) -> str | None:
        if action in ENV_ACTIONS:
            if self.session.episode.done:
                return "The trip is over: r starts another."
            return "An agent drives on this page: x opens its board to drive yourself."
        return None


class LessonLearnSource(LearnSource):
    """A page's learner: it learns as long as it plays (``map``: one whole episode per step)."""

    STEP = STEP_KEY
    DRAWS_MAP = False  # the page's board keeps the page's map

    def __init__(self, session: LearnSession, kind: str) -> None:
        super().__init__(session, optimum_table(session.config.env)[0].q)
        self.kind = kind
        self.EDITABLE = kind in LEARN_KINDS

    def play(self, steps: int) -> Played:
        # An episode's end does not pause the page: the class watches the table fill in.
        return Played(self.session.advance(steps, whole_episodes=self.kind == "map"))

    def put(self, state: int) -> str:
        self.session.put(state)
        return ""

    def check(self, action: str) -> bool | None:
        return action not in ENV_ACTIONS


class LessonBoard(Board):
    """A page's board with the lesson's keys: step, drive (arrows, ``p`` and ``d``), play, the map
    and the editor. The speed keys work but stay out of the footer: a page's header sets its speed."""

    BINDINGS = [
        Binding("n", "advance", STEP_KEY[0], tooltip=STEP_KEY[1]),
        Binding("p", "pickup", "Pick", tooltip="Pick the passenger up (action 4); in the state editor, the next place."),
        Binding("d", "dropoff", "Drop", tooltip="Drop the passenger off (action 5); in the editor, the next destination."),
        *(Binding(key, f"move('{direction}')", direction.capitalize(), show=False, tooltip=f"Move {direction}.")
          for key, direction in (("up", "north"), ("down", "south"), ("left", "west"), ("right", "east"))),
        Binding("space", "toggle_play", "Play", tooltip="Start or pause playback."),
        Binding("plus,equals_sign", "faster", "Faster", show=False, tooltip="Play faster."),
        Binding("minus", "slower", "Slower", show=False, tooltip="Play slower."),
        *MAP_KEYS,
    ]

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        # The lesson's keys are Taxi's: on a page of the cliff or the lake, p and d are no action
        # of the env, and the footer listed them though they did nothing.
        if action in ("pickup", "dropoff") and action not in self.source.names:
            return False
        return super().check_action(action, parameters)
