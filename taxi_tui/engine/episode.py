"""One episode played step by step, with a history that can be stepped back exactly.

The app, the recorder and the replay checker all drive episodes through this class, so a human,
an agent and a replay see the same rules. Episode ``k`` of a sequence with base seed ``S`` resets
the env with seed ``S + k``: any single episode can be re-simulated from its own seed.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import gymnasium as gym

from taxi_tui.engine.envs import EnvConfig, action_mask, make_env, penalty_reward, set_state, shape_of
from taxi_tui.engine.errors import TaxiTuiError

#: Actions that move (a move that leaves the state unchanged is a bump into a wall), per family.
MOVE_ACTIONS = {"taxi": (0, 1, 2, 3), "frozenlake": (0, 1, 2, 3), "cliffwalking": (0, 1, 2, 3)}


@dataclass(frozen=True)
class Tally:
    """Running counts of an episode up to some step."""

    timesteps: int = 0
    penalties: int = 0
    total_reward: float = 0.0
    bumps: int = 0

    @property
    def reward_per_move(self) -> float:
        return self.total_reward / self.timesteps if self.timesteps else 0.0


@dataclass(frozen=True)
class StepRecord:
    """One step of an episode, with the tally after it."""

    t: int
    state: int
    action: int
    reward: float
    next_state: int
    terminated: bool
    truncated: bool
    bump: bool
    penalty: bool
    tally: Tally


def next_record(
    before: Tally,
    state: int,
    action: int,
    reward: float,
    next_state: int,
    terminated: bool,
    truncated: bool,
    penalty_value: float | None,
    moves: tuple[int, ...],
) -> StepRecord:
    """The record of one step taken after ``before``, counting its penalty and wall bump.

    Shared by :class:`Episode` and the replay reader, so a replay's counters are the game's.
    """
    penalty = reward == penalty_value
    bump = action in moves and next_state == state
    tally = Tally(
        timesteps=before.timesteps + 1,
        penalties=before.penalties + int(penalty),
        total_reward=before.total_reward + reward,
        bumps=before.bumps + int(bump),
    )
    return StepRecord(tally.timesteps, state, action, reward, next_state, terminated, truncated, bump, penalty, tally)


class Episode:
    """An episode of ``config``'s env, started from ``seed`` (and ``start_state`` when given).

    Args:
        config: the environment.
        seed: the seed passed to ``reset``.
        start_state: put the env in this state after reset (the tutorial's ``env.s = 328``).
        max_steps: truncate after this many steps; None for the env's limit, 0 for no limit.
        env: an already made env of ``config`` to reuse (its unwrapped core is used).
    """

    def __init__(
        self,
        config: EnvConfig,
        seed: int,
        start_state: int | None = None,
        max_steps: int | None = None,
        env: gym.Env | None = None,
    ) -> None:
        self.config = config
        self.seed = int(seed)
        self.env = (env or make_env(config)).unwrapped
        self.limit = config.time_limit() if max_steps is None else max_steps
        self.penalty_value = penalty_reward(config.id)
        self.moves = MOVE_ACTIONS.get(config.family, ())
        state, _ = self.env.reset(seed=self.seed)
        #: Whether the start was put there by hand (``--state``) rather than drawn by ``reset``.
        self.start_forced = start_state is not None and int(start_state) != int(state)
        if start_state is not None:
            set_state(self.env, start_state)
            state = start_state
        self.start_state = int(state)
        self.state = int(state)
        self.history: list[StepRecord] = []
        self._snapshots: list[dict[str, Any]] = []

    @property
    def n_actions(self) -> int:
        return shape_of(self.env)[1]

    @property
    def tally(self) -> Tally:
        return self.history[-1].tally if self.history else Tally()

    @property
    def last(self) -> StepRecord | None:
        return self.history[-1] if self.history else None

    @property
    def terminated(self) -> bool:
        return bool(self.history and self.history[-1].terminated)

    @property
    def truncated(self) -> bool:
        return bool(self.history and self.history[-1].truncated)

    @property
    def done(self) -> bool:
        return self.terminated or self.truncated

    def mask(self) -> Any:
        """The action mask of the current state (1: the action changes the state)."""
        return action_mask(self.env, self.state)

    def _snapshot(self) -> dict[str, Any]:
        return {
            "s": self.env.s,
            "rng": copy.deepcopy(self.env.np_random.bit_generator.state),
            "lastaction": getattr(self.env, "lastaction", None),
            "fickle_step": getattr(self.env, "fickle_step", None),
        }

    def _restore(self, snap: dict[str, Any]) -> None:
        self.env.s = snap["s"]
        self.env.np_random.bit_generator.state = snap["rng"]
        if hasattr(self.env, "lastaction"):
            self.env.lastaction = snap["lastaction"]
        if snap["fickle_step"] is not None:
            self.env.fickle_step = snap["fickle_step"]

    def step(self, action: int) -> StepRecord:
        """Take ``action`` (one ``env.step``); raises once the episode is over or for a bad action."""
        if self.done:
            raise TaxiTuiError("the episode is over: start the next one")
        if not 0 <= int(action) < self.n_actions:
            raise TaxiTuiError(f"action {action} is out of range 0..{self.n_actions - 1}")
        self._snapshots.append(self._snapshot())
        s = self.state
        s2, reward, terminated, _, _ = self.env.step(int(action))
        s2, reward = int(s2), float(reward)
        t = self.tally.timesteps + 1
        truncated = bool(self.limit) and t >= self.limit and not terminated
        record = next_record(
            self.tally, s, int(action), reward, s2, bool(terminated), truncated, self.penalty_value, self.moves
        )
        self.history.append(record)
        self.state = s2
        return record

    def back(self) -> bool:
        """Undo the last step exactly (state, counters and the env's random state)."""
        if not self.history:
            return False
        self._restore(self._snapshots.pop())
        self.state = self.history.pop().state
        return True

    def set_limit(self, max_steps: int) -> None:
        """Change the time limit (0: none) for the rest of the episode."""
        self.limit = max_steps
