"""What a :class:`~taxi_tui.widgets.board.Board` plays and shows: one engine object behind a few
questions (the state now, the table, can it play, take steps, step back, go to a state).

Each source adapts one engine object: a drive session, a learning session, a replay cursor, a quiz,
one side of the side-by-side comparison. Sources hold no widget and import no Textual; what they
cannot do they say in words (:meth:`BoardSource.why_not`), and the Board shows it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from taxi_tui.engine.rl.agents import DRIVER_LABELS
from taxi_tui.engine.rl.envs import EnvConfig, action_names, family_of
from taxi_tui.engine.rl.episode import MAX_BACK

if TYPE_CHECKING:
    import gymnasium as gym
    import numpy as np

#: The env's own action keys (arrows, p, d, digits).
ENV_ACTIONS = frozenset({"move", "pickup", "dropoff", "take"})
#: Keys that play (space, n and the speeds).
AGENT_ACTIONS = frozenset({"toggle_play", "advance", "faster", "slower"})


@dataclass(frozen=True)
class Played:
    """What a source did: ``taken`` steps, and whether the last one ended the episode."""

    taken: int
    ended: bool = False


def table_of(qtable) -> tuple[np.ndarray | None, float | None]:
    """A Q-table's array and its start value (None: unknown), or (None, None) for no table."""
    if qtable is None:
        return None, None
    train = qtable.meta.train
    return qtable.q, None if train is None else train.q_init


class BoardSource:
    """The questions a Board asks; the defaults are a board that shows a state and does nothing else."""

    #: Whether the Board plays this source step by step (the quiz does not: its playback keys are hidden).
    PLAYS: ClassVar[bool] = True
    #: Whether the state editor (``e``, a click on a cell) may put the env in another state.
    EDITABLE: ClassVar[bool] = True
    #: Whether the policy and value map (``v``) is offered.
    MAPS: ClassVar[bool] = True
    #: The ``n`` and ``b`` keys' (description, tooltip); None: the source has no such key.
    STEP: ClassVar[tuple[str, str] | None] = None
    #: Whether ``W`` opens the map editor on a FrozenLake board (its screen is made again on the drawn map).
    DRAWS_MAP: ClassVar[bool] = False
    BACK: ClassVar[tuple[str, str] | None] = None

    def __init__(self, env: gym.Env, config: EnvConfig) -> None:
        self.env = env
        self.config = config
        self.names = action_names(env)
        self.family = family_of(env.spec.id if env.spec else "")

    def state(self) -> int:
        """The state the env is in now."""
        raise NotImplementedError

    def table(self) -> tuple[np.ndarray | None, float | None]:
        """The table the map draws and its start value, or (None, None)."""
        return None, None

    def optimum_q(self) -> np.ndarray:
        """The exact optimal Q (value iteration over the env's time limit)."""
        # Imported here: value iteration is not needed to draw the first frame.
        from taxi_tui.engine.rl.evaluate import optimum

        return optimum(self.config).q

    def can_play(self) -> bool:
        return False

    def play_refused(self) -> str | None:
        """Why space cannot start playing although it is offered (None: it can)."""
        return None

    def before_play(self) -> None:
        """Called when space starts playing (a replay at its end goes back to the start)."""

    def play(self, steps: int) -> Played:
        """Take up to ``steps`` steps now (raising TaxiTuiError when one cannot be taken)."""
        return Played(0)

    def back(self) -> bool:
        """Undo one step; False when there is nothing to undo."""
        return False

    def take(self, action: int) -> Played:
        """What an action key does (drive with it, answer with it)."""
        return Played(0)

    def put(self, state: int) -> str:
        """Go to ``state`` (the editor's enter); returns what to tell the user."""
        raise NotImplementedError

    def check(self, action: str) -> bool | None:
        """``check_action`` for the source's keys (:data:`ENV_ACTIONS`, :data:`AGENT_ACTIONS`, ``back``)."""
        if action in ENV_ACTIONS:
            return False
        if action in ("toggle_play", "advance"):
            return self.PLAYS and (True if self.can_play() else None)
        if action in ("faster", "slower"):
            return self.PLAYS
        return None if action == "back" else True

    def why_not(self, action: str) -> str | None:
        """Why ``action`` cannot run now (None: say nothing)."""
        return None

    def context(self, action: str) -> str:
        """When a key applies, for the help screen ("" when always)."""
        return ""


class DriveSource(BoardSource):
    """A :class:`~taxi_tui.engine.session.DriveSession`: you drive, or an agent does."""

    STEP = ("Step", "Let the agent take one step.")
    BACK = ("Back", "Step back through the episode's history, counters and all.")
    DRAWS_MAP = True

    def __init__(self, session) -> None:
        # Not the base's: a deferred session makes its env after the Board's first frame.
        self.session = session
        self.config = session.config
        self.names = session.names
        self.family = session.config.family

    @property
    def env(self) -> gym.Env:
        return self.session.env

    @property
    def human(self) -> bool:
        return self.session.driver == "human"

    def state(self) -> int:
        return self.session.episode.state

    def table(self):
        return table_of(self.session.qtable)

    def optimum_q(self) -> np.ndarray:
        """The exact optimal Q over the session's own time limit (``--max-steps``, ``l``), not the env's."""
        from taxi_tui.engine.rl.evaluate import optimum

        return optimum(self.session.config.with_time_limit(self.session.max_steps)).q

    def can_play(self) -> bool:
        s = self.session
        return not self.human and not s.needs_qtable() and not s.episode.done

    def play_refused(self) -> str | None:
        return "The Q-table is still being trained." if self.session.needs_qtable() else None

    def play(self, steps: int) -> Played:
        record, taken = None, 0
        for _ in range(steps):
            if self.session.episode.done:
                break
            record = self.session.agent_step()
            taken += 1
            if record.terminated or record.truncated:
                break
        return Played(taken, record is not None and (record.terminated or record.truncated))

    def back(self) -> bool:
        return self.session.back()

    def take(self, action: int) -> Played:
        if not self.human or self.session.episode.done:
            return Played(0)
        record = self.session.step(action)
        return Played(1, record.terminated or record.truncated)

    def put(self, state: int) -> str:
        self.session.start_at(state)
        return f"The episode starts again from state {state}."

    def check(self, action: str) -> bool | None:
        if action in ENV_ACTIONS and not self.human or action in AGENT_ACTIONS and self.human:
            return False
        # Before the session is opened its first episode has not started: nothing is done or undone.
        episode = self.session.episode if self.session.opened else None
        if action in ENV_ACTIONS | {"toggle_play", "advance"} and episode is not None and episode.done:
            return None
        if action == "back" and (episode is None or not episode.can_back):
            return None
        return True

    def why_not(self, action: str) -> str | None:
        s = self.session
        if action in AGENT_ACTIONS and self.human:
            return "You are driving: m hands the wheel to an agent, then space plays it."
        if action in ENV_ACTIONS and not self.human:
            return f"The {DRIVER_LABELS[s.driver]} is driving: m until it is you, or space to play it."
        if s.episode.done and action in ENV_ACTIONS | {"toggle_play", "advance"}:
            return "The episode is over: r starts the next one, b steps back."
        if action == "back" and s.episode.history:
            return (f"Step back reaches the last {MAX_BACK:,} steps (memory stays bounded); this episode "
                    f"has {len(s.episode.history):,}.")
        if action == "back":
            return "Nothing to undo: this is the episode's first state."
        return None

    def context(self, action: str) -> str:
        if action in ENV_ACTIONS:
            return "when you drive"
        if action in AGENT_ACTIONS:
            return "when an agent drives"
        return ""


class LearnSource(BoardSource):
    """A :class:`~taxi_tui.engine.rl.learning.LearnSession`: the agent learns, one update per step.

    ``busy`` is set while the learner runs elsewhere (skipping ahead): nothing plays meanwhile.
    """

    STEP = ("Update", "One epsilon-greedy step and its Q-update.")
    DRAWS_MAP = True

    def __init__(self, session, optimum_q: np.ndarray) -> None:
        super().__init__(session.env, session.config.env)
        self.session = session
        self.optimum = optimum_q
        self.busy = False
        #: While the code view is open, a step is one phase of the loop (the line it highlights).
        self.by_phase = False

    def state(self) -> int:
        return self.session.shown_state

    def table(self):
        return self.session.q, self.session.start_value

    def optimum_q(self) -> np.ndarray:
        return self.optimum

    def can_play(self) -> bool:
        return not self.session.done and not self.busy

    def play(self, steps: int) -> Played:
        if self.by_phase:
            taken = self.session.advance_phases(steps)
            return Played(taken, self.session.learner.phase == "end")
        taken = self.session.advance(steps)
        last = self.session.recent[-1] if self.session.recent else None
        return Played(taken, last is not None and (last.terminated or last.truncated))

    def put(self, state: int) -> str:
        self.session.put(state)
        return f"Learning goes on from state {state}."

    def why_not(self, action: str) -> str | None:
        if self.session.done:
            learner, config = self.session.learner, self.session.config
            if learner.out_of_steps:
                return (f"The run's {config.env_steps:,} env steps are taken ({learner.episode:,} episodes): "
                        "ctrl+s saves the table.")
            return f"All {config.episodes:,} episodes of this run are done: ctrl+s saves the table."
        if self.busy:
            return "Skipping ahead: a moment."
        if action in ENV_ACTIONS:
            return "The agent drives itself here: e opens the state editor."
        return None


class ReplaySource(BoardSource):
    """A :class:`~taxi_tui.engine.files.replay_cursor.ReplayCursor`: what was recorded, both ways."""

    EDITABLE = False
    STEP = ("Step", "One step forward.")
    BACK = ("Back", "One step back.")

    def __init__(self, cursor, env: gym.Env, qtable=None) -> None:
        super().__init__(env, cursor.replay.env)
        self.cursor = cursor
        self.qtable = qtable

    def state(self) -> int:
        return self.cursor.state

    def table(self):
        return table_of(self.qtable)

    def can_play(self) -> bool:
        return not self.cursor.at_end

    def before_play(self) -> None:
        if self.cursor.at_end:
            self.cursor.seek(0)

    def check(self, action: str) -> bool | None:
        if action == "toggle_play":
            return True  # at the end, space plays it again from the start
        if action == "back":
            return None if self.cursor.position <= 0 else True
        return super().check(action)

    def play(self, steps: int) -> Played:
        taken = self.cursor.advance(steps)
        return Played(taken, taken > 0 and self.cursor.at_end)

    def back(self) -> bool:
        before = self.cursor.position
        return self.cursor.seek(before - 1) != before

    def why_not(self, action: str) -> str | None:
        if action == "advance":
            return "That is the end of the replay: home goes back to the start."
        if action == "back":
            return "That is the start of the replay."
        return None


class QuizSource(BoardSource):
    """A :class:`~taxi_tui.engine.teaching.quiz.Quiz`: an action key is the student's guess."""

    PLAYS = False

    def __init__(self, quiz, env: gym.Env, table, optimum_q: np.ndarray) -> None:
        super().__init__(env, table.env)
        self.quiz = quiz
        self.q = table.q
        self.optimum = optimum_q
        self.last = None

    def state(self) -> int:
        return self.quiz.state

    def table(self):
        return self.q, None

    def optimum_q(self) -> np.ndarray:
        return self.optimum

    def take(self, action: int) -> Played:
        if self.last is not None:
            return Played(0)
        self.last = self.quiz.answer(action)
        return Played(1, True)

    def put(self, state: int) -> str:
        self.quiz.ask(state)
        self.last = None
        return ""

    def next_question(self) -> None:
        self.quiz.draw()
        self.last = None

    def check(self, action: str) -> bool | None:
        if action in ENV_ACTIONS:
            return None if self.last is not None else True
        return super().check(action)

    def why_not(self, action: str) -> str | None:
        return "Answered: n asks another state." if action in ENV_ACTIONS and self.last is not None else None


class SideSource(BoardSource):
    """One agent of a :class:`~taxi_tui.engine.teaching.comparison.SideBySide`. The random side's
    Board plays both sides (one timer for the pair); the Q-agent's only shows its side.

    A random episode still going after ``shown_steps`` shown steps, once the Q-agent has finished,
    is fast-forwarded; ``note`` says so.
    """

    EDITABLE = False
    MAPS = False

    def __init__(self, side, which: str, shown_steps: int = 300) -> None:
        super().__init__(side.env, side.config)
        self.side = side
        self.which = which
        self.shown_steps = shown_steps
        self.note = ""

    @property
    def episode(self):
        return self.side.random_episode if self.which == "random" else self.side.q_episode

    def state(self) -> int:
        return self.episode.state

    def check(self, action: str) -> bool | None:
        if self.which != "random" and action in AGENT_ACTIONS:
            return False
        if action == "advance":
            return False  # n is the comparison's own: the next episode
        return super().check(action)

    def can_play(self) -> bool:
        return self.which == "random" and not self.side.done

    def play(self, steps: int) -> Played:
        side = self.side
        side.step(steps)
        if side.q_episode.done and not side.random_episode.done and side.random_episode.tally.timesteps >= \
                self.shown_steps:
            skipped = side.fast_forward()
            self.note = (f"Episode {side.index + 1}: the random agent's last {skipped:,} steps were fast-forwarded "
                         f"(it needed {side.random_episode.tally.timesteps:,} in all); {side.fast_forwarded:,} "
                         "fast-forwarded so far.")
        ended = side.episode_done
        if ended:
            side.next_episode()
        return Played(steps, ended)
