"""Watching an algorithm learn: the step-wise learner, what it has learned so far, and skipping ahead.

:class:`LearnSession` is the Learn screen's model (no Textual): one update per ``env.step``
through :class:`~taxi_tui.engine.rl.qlearning.StepLearner`, the curves of the episodes done, which
Q-cells have been updated, and :meth:`LearnSession.skip`, which runs whole episodes with the
compiled trainer *from where the step-wise learner stands* (the same table and the same two random
streams), so skipping ahead and watching give the same table, bit for bit.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from taxi_tui import __version__
from taxi_tui.engine.rl.envs import decode_state, encode_state, is_exact_table, make_env, penalty_reward, shape_of
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.evaluate import summarise
from taxi_tui.engine.rl.qlearning import Curves, ProgressFn, StepLearner, StopFn, TrainConfig, Update
from taxi_tui.engine.files.saves import qtable_path
from taxi_tui.engine.files.storage import QTable, TableMeta, save_qtable

#: How many of the last updates the Learn screen keeps for its update panel.
RECENT = 8


@dataclass(frozen=True)
class Skipped:
    """What a skip did: whole episodes run and env steps taken, by which trainer, in how long."""

    episodes: int
    env_steps: int
    trainer: str
    seconds: float
    cancelled: bool = False


class LearnSession:
    """An epsilon-greedy agent learning on the grid, one update at a time.

    Args:
        config: the run (its algorithm, episodes, schedules, initial Q and seed).
        q: a table to go on learning from (its shape must fit the env); None for the config's start value.
        tables: Double Q's two tables to go on from (a saved Double Q table's); else both start as ``q``.
    """

    def __init__(self, config: TrainConfig, q: np.ndarray | None = None, tables: np.ndarray | None = None) -> None:
        self._begin(config, q, tables)

    def _begin(self, config: TrainConfig, q: np.ndarray | None, tables: np.ndarray | None, env=None) -> None:
        self.learner = StepLearner(config, None if q is None else np.array(q, dtype=np.float64),
                                   tables=None if q is None else tables, env=env)
        self.config = self.learner.config
        shape = shape_of(self.learner.env)
        if self.learner.q.shape != shape:
            raise TaxiTuiError(f"a table of shape {self.learner.q.shape} cannot learn on an env of {shape}")
        #: Q-cells (state, action) that have been updated at least once in this session.
        self.touched = np.zeros(shape, dtype=bool)
        self.recent: deque[Update] = deque(maxlen=RECENT)
        self.start_value = None if q is not None else self.config.start_value
        #: The table (and Double Q's two) the run started from, for :meth:`restart`.
        self.first_table = None if q is None else np.array(q, dtype=np.float64)
        self.first_tables = None if tables is None else np.array(tables, dtype=np.float64)
        # The first episode starts now, so the grid has a state to show (the draws are the same).
        self.learner.state = self.learner._reset()

    def restart(self, algorithm: str) -> None:
        """Start the run over with ``algorithm``: the same config, seed and rewards, the table as it
        started, episode 1 (what ``taxi-tui learn --algorithm`` with them would show).

        Raises:
            TaxiTuiError: for an unknown algorithm.
        """
        # The same env goes on (the screens draw from it); the first reset seeds it as a new one.
        self._begin(replace(self.config, algorithm=algorithm), self.first_table, self.first_tables, self.env)

    @property
    def shown_state(self) -> int:
        """The state the grid shows: the agent's (where ``env.step`` took it, before the update), or
        where the last episode ended."""
        if self.learner.phase == "step":
            return self.learner.outcome[0]
        if self.learner.state is not None:
            return self.learner.state
        return self.recent[-1].next_state if self.recent else 0

    @property
    def env(self):
        return self.learner.env

    @property
    def q(self) -> np.ndarray:
        return self.learner.q

    @property
    def episode(self) -> int:
        """Episodes finished so far."""
        return self.learner.episode

    @property
    def done(self) -> bool:
        return self.learner.done

    @property
    def state(self) -> int | None:
        """The state the next update starts from (None between episodes: the next reset draws it)."""
        return self.learner.state

    @property
    def t(self) -> int:
        """Steps taken in the current episode."""
        return self.learner.t if self.learner.state is not None else 0

    @property
    def visited(self) -> int:
        """How many Q-cells have been updated in this session."""
        return int(self.touched.sum())

    def schedule_now(self) -> tuple[float, float, float]:
        """(alpha, gamma, epsilon) of the current episode, from their schedules."""
        ep = min(self.learner.episode, self.config.episodes - 1)
        return float(self.learner.alphas[ep]), float(self.learner.gammas[ep]), float(self.learner.epsilons[ep])

    def curves(self) -> Curves:
        learner = self.learner
        greedy = bool(learner.greedy_episodes)
        return Curves(np.array(learner.returns, dtype=np.float64), np.array(learner.steps, dtype=np.int64),
                      np.array(learner.penalties, dtype=np.int64), 1,
                      np.array(learner.greedy_episodes, dtype=np.int64) if greedy else None,
                      np.array(learner.greedy_returns, dtype=np.float64) if greedy else None)

    def step(self) -> Update:
        """One epsilon-greedy step and its update; at an episode's end, the greedy policy is measured.

        Raises:
            TaxiTuiError: once every episode of the run is done.
        """
        return self._record(self.learner.step())

    def step_phase(self) -> str:
        """One phase of the loop (see :data:`~taxi_tui.engine.rl.qlearning.PHASES`), for the code
        view; an update is kept and measured as :meth:`step` keeps it. Returns the phase run.

        Raises:
            TaxiTuiError: once every episode of the run is done.
        """
        phase = self.learner.step_phase()
        if phase == "update":
            self._record(self.learner.last_update)
        return phase

    def advance_phases(self, phases: int) -> int:
        """Up to ``phases`` phases, stopping when the run is done; how many were run."""
        taken = 0
        while taken < phases and not (self.done and self.learner.next_phase() != "end"):
            self.step_phase()
            taken += 1
        return taken

    @property
    def mid_update(self) -> bool:
        """Whether an update is under way: its action chosen (and maybe taken), not yet learned from."""
        return self.learner.phase in ("choose", "step")

    def _record(self, update: Update) -> Update:
        self.touched[update.state, update.action] = True
        self.recent.append(update)
        if self.learner.state is None:  # the episode ended (or the run's env steps ran out)
            self.learner.measure_greedy()
        return update

    def advance(self, steps: int, whole_episodes: bool = False) -> int:
        """Up to ``steps`` updates (with ``whole_episodes``, episodes played to their end), stopping
        when the run is done; how many were taken."""
        taken = 0
        while taken < steps and not self.done:
            self.step()
            if whole_episodes:
                self.finish_episode()
            taken += 1
        return taken

    def finish_episode(self) -> int:
        """Step until the current episode ends (nothing when between episodes); the steps taken."""
        taken = 0
        while self.learner.state is not None and not self.done:
            self.step()
            taken += 1
        return taken

    def skip(self, episodes: int, on_progress: ProgressFn | None = None,
             should_stop: StopFn | None = None) -> Skipped:
        """Finish the current episode step by step, then run up to ``episodes`` more whole episodes,
        compiled where the env's table holds its dynamics (else step by step)."""
        start = time.perf_counter()
        finished = int(self.learner.state is not None and not self.done)
        steps = self.finish_episode()
        left = self.config.episodes - self.learner.episode
        count = max(0, min(int(episodes) - finished, left))
        if count == 0 or self.done:
            return Skipped(finished, steps, "step", time.perf_counter() - start)
        # The run's last episode is played step by step after the others (the same draws), so the grid
        # and the updates panel end where the learner last stood, not in a state it never was in.
        last = int(count == left)
        run = Skipped(0, 0, "step", 0.0)
        if count > last:
            if is_exact_table(self.config.env):
                run = self._skip_compiled(count - last, on_progress, should_stop)
            else:
                run = self._skip_stepwise(count - last, should_stop)
        self.recent.clear()  # the updates shown were episodes ago: the panel starts again
        tail = Skipped(0, 0, "step", 0.0)
        if last and not run.cancelled and not self.done:
            tail = self._skip_stepwise(1, should_stop)
        self.learner.measure_greedy()
        if not self.done:
            # The next episode starts now (the draws are the ones its first step would make), so the
            # grid shows where the learner stands, not a state it never was in.
            self.learner.state = self.learner._reset()
        return Skipped(finished + run.episodes + tail.episodes, steps + run.env_steps + tail.env_steps,
                       run.trainer if count > last else tail.trainer, time.perf_counter() - start,
                       run.cancelled or tail.cancelled)

    def _skip_compiled(self, count: int, on_progress, should_stop) -> Skipped:
        from taxi_tui.engine.rl.bulk import run_compiled  # numba: only when a skip starts
        from taxi_tui.engine.rl.model import compile_model

        learner = self.learner
        if learner._model is None:
            learner._model = compile_model(learner.env)
        first = learner.episode
        before = learner.q.copy()
        run = run_compiled(learner._model, learner.q, self.config, learner.env.unwrapped.np_random, learner.rng,
                           first, first + count, on_progress, should_stop, tables=learner.tables,
                           learned=learner.learned, steps_before=learner.env_steps)
        learner.episode += run.episodes_done
        learner.env_steps += run.env_steps
        learner.planning_updates += run.planning_updates
        learner.steps.extend(int(x) for x in run.steps)
        learner.returns.extend(float(x) for x in run.returns)
        learner.penalties.extend(int(x) for x in run.penalties)
        self.touched |= learner.q != before
        return Skipped(run.episodes_done, run.env_steps, "bulk", run.seconds, run.cancelled)

    def _skip_stepwise(self, count: int, should_stop) -> Skipped:
        first, steps = self.learner.episode, 0
        while self.learner.episode < first + count and not self.done:
            if should_stop is not None and should_stop():
                return Skipped(self.learner.episode - first, steps, "step", 0.0, True)
            self.step()
            steps += 1 + self.finish_episode()
        return Skipped(self.learner.episode - first, steps, "step", 0.0)

    def put(self, state: int) -> None:
        """Put the agent in ``state`` (the state editor): learning goes on from there. Between
        episodes, the next episode starts (its reset draws as usual) and then moves there.

        Raises:
            EnvError: for a state out of range.
        """
        decode_state(self.env, state)
        if self.mid_update:
            self.step()  # the action under way is taken and learned from first: its draws are spent
        learner = self.learner
        if learner.state is None:
            learner.state = learner._reset()
        learner.env.unwrapped.s = int(state)
        learner.state = int(state)
        learner.pending = None  # SARSA's next action was drawn for the old state: the new one draws its own

    def set_rewards(self, rewards: dict[str, float]) -> None:
        """Change the env's rewards from the next step on (the table keeps what it learned so far).

        Raises:
            EnvError: for a reward the env does not have.
        """
        env = replace(self.config.env, rewards=dict(rewards))
        fresh = make_env(env)  # checks the rewards, and has the env's own table with them applied
        core = self.learner.env.unwrapped
        core.P = fresh.unwrapped.P
        fresh.close()
        self.config = replace(self.config, env=env)
        self.learner.config = self.config
        self.learner.penalty = penalty_reward(env)
        self.learner._model = None  # compiled again, with the new rewards, when next needed

    def encode(self, *parts: int) -> int:
        return encode_state(self.env, parts)


def save_learned(session: LearnSession, folder: Path, path: Path | None = None) -> QTable:
    """Save what ``session`` has learned so far, with its curves and a summary, like a trained table.

    Returns the saved :class:`~taxi_tui.engine.files.storage.QTable`.

    Raises:
        SaveError: when the file cannot be written.
    """
    learner = session.learner
    config = session.config if session.done else replace(session.config, preset=None)
    meta = TableMeta(env=config.env, train=config, episodes=session.episode, trainer="step",
                     env_steps=learner.env_steps, cancelled=not session.done,
                     planning_updates=None if learner.learned is None else learner.planning_updates,
                     taxi_tui_version=__version__, summary=summarise(config.env, session.q))
    curves = session.curves()
    target = path or qtable_path(folder, config.env, "learned", config.seed)
    tables = None if learner.tables is None else learner.tables.copy()
    saved = save_qtable(target, session.q, meta, overwrite=path is not None, curves=curves, tables=tables)
    return QTable(session.q.copy(), meta, saved, curves, tables)
