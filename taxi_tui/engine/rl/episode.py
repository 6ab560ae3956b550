"""One episode played step by step, with a history that can be stepped back exactly.

The app, the recorder and the replay checker all drive episodes through this class, so a human,
an agent and a replay see the same rules. Episode ``k`` of a sequence with base seed ``S`` resets
the env with seed ``S + k``: any single episode can be re-simulated from its own seed.

Memory stays bounded whatever runs: an episode without a time limit stops at ``MAX_STEPS`` (the
longest a replay holds), and step-back reaches at most ``MAX_BACK`` steps.
"""

from __future__ import annotations

import json
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from taxi_tui.engine.rl.envs import (
    EnvConfig, action_mask, intended_moves, make_env, penalty_reward, set_state, shape_of,
)
from taxi_tui.engine.errors import TaxiTuiError

if TYPE_CHECKING:  # only named in annotations: the stats panel reads a Tally before numpy is loaded
    import gymnasium as gym
    import numpy as np

#: Actions that move (a move that leaves the state unchanged is a bump into a wall), per family.
MOVE_ACTIONS = {"taxi": (0, 1, 2, 3), "frozenlake": (0, 1, 2, 3), "cliffwalking": (0, 1, 2, 3)}
#: An episode without a time limit ends here (truncated): a replay holds no more.
MAX_STEPS = 100_000
#: How many steps ``back`` can undo (each keeps the env's state and its generator's).
MAX_BACK = 10_000


@dataclass(frozen=True, slots=True)
class Tally:
    """Running counts of an episode up to some step."""

    timesteps: int = 0
    penalties: int = 0
    total_reward: float = 0.0
    bumps: int = 0
    slips: int = 0

    @property
    def reward_per_move(self) -> float:
        return self.total_reward / self.timesteps if self.timesteps else 0.0


@dataclass(frozen=True, slots=True)
class StepRecord:
    """One step of an episode, with the tally after it.

    ``bump``: a move that left the agent where it was (a wall or the grid's edge). ``penalty``: the
    reward the tutorial counts (Taxi's -10, CliffWalking's -100 fall). ``slipped``: the move went
    elsewhere than intended (rain, ice); ``intended`` is where it would have gone (None: no slip).
    """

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
    slipped: bool = False
    intended: int | None = None


@dataclass(frozen=True)
class Rules:
    """How an env's steps are counted: the penalty reward, the move actions, the intended moves."""

    penalty: float | None
    moves: tuple[int, ...]
    intended: np.ndarray | None = None

    @classmethod
    def of(cls, config: EnvConfig, env: gym.Env | None = None) -> Rules:
        """The rules of ``config``'s env (made once per env and kept); ``env``: one already made of it."""
        key = json.dumps(config.to_json(), sort_keys=True)
        if key not in _RULES:
            _RULES[key] = cls(penalty_reward(config), MOVE_ACTIONS.get(config.family, ()),
                              intended_moves(config, env))
        return _RULES[key]


_RULES: dict[str, Rules] = {}


def next_record(before: Tally, state: int, action: int, reward: float, next_state: int, terminated: bool,
                truncated: bool, rules: Rules) -> StepRecord:
    """The record of one step taken after ``before``, counting its penalty, bump and slip.

    Shared by :class:`Episode` and the replay reader, so a replay's counters are the game's. A
    fall (CliffWalking's -100, back to the start) is a penalty, never a bump; a slip into a wall
    is a slip.
    """
    penalty = reward == rules.penalty
    move = action in rules.moves
    intended = None if rules.intended is None or not move else int(rules.intended[state, action])
    slipped = intended is not None and next_state != intended
    bump = move and next_state == state and not penalty and not slipped
    tally = Tally(
        timesteps=before.timesteps + 1,
        penalties=before.penalties + int(penalty),
        total_reward=before.total_reward + reward,
        bumps=before.bumps + int(bump),
        slips=before.slips + int(slipped),
    )
    return StepRecord(tally.timesteps, state, action, reward, next_state, terminated, truncated, bump, penalty,
                      tally, slipped, intended if slipped else None)


class Episode:
    """An episode of ``config``'s env, started from ``seed`` (and ``start_state`` when given).

    Args:
        config: the environment.
        seed: the seed passed to ``reset``.
        start_state: put the env in this state after reset (the tutorial's ``env.s = 328``).
        max_steps: truncate after this many steps; None for the env's limit, 0 for no limit (then
            ``MAX_STEPS`` still ends it).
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
        self.rules = Rules.of(config, self.env)
        state, _ = self.env.reset(seed=self.seed)
        #: Whether the start was put there by hand (``--state``) rather than drawn by ``reset``.
        self.start_forced = start_state is not None and int(start_state) != int(state)
        if start_state is not None:
            set_state(self.env, start_state)
            state = start_state
        self.start_state = int(state)
        self.state = int(state)
        self.history: list[StepRecord] = []
        self._snapshots: deque[tuple[Any, ...]] = deque(maxlen=MAX_BACK)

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

    @property
    def can_back(self) -> bool:
        """Whether ``back`` can undo a step (at most the last ``MAX_BACK`` steps)."""
        return bool(self._snapshots)

    def mask(self) -> Any:
        """The action mask of the current state (1: the action has an effect)."""
        return action_mask(self.env, self.state)

    def _snapshot(self) -> tuple[Any, ...]:
        rng = self.env.np_random.bit_generator.state
        inner = rng["state"]
        # A small tuple, not a copy of the state dict: step-back keeps up to MAX_BACK of them.
        return (self.env.s, inner["state"], inner["inc"], rng.get("has_uint32"), rng.get("uinteger"),
                getattr(self.env, "lastaction", None), getattr(self.env, "fickle_step", None))

    def _restore(self, snap: tuple[Any, ...]) -> None:
        s, state, inc, has_uint32, uinteger, lastaction, fickle_step = snap
        generator = self.env.np_random.bit_generator
        generator.state = {"bit_generator": generator.state["bit_generator"], "state": {"state": state, "inc": inc},
                           "has_uint32": has_uint32, "uinteger": uinteger}
        self.env.s = s
        if hasattr(self.env, "lastaction"):
            self.env.lastaction = lastaction
        if fickle_step is not None:
            self.env.fickle_step = fickle_step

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
        limit = self.limit or MAX_STEPS
        truncated = t >= limit and not terminated
        record = next_record(self.tally, s, int(action), reward, s2, bool(terminated), truncated, self.rules)
        self.history.append(record)
        self.state = s2
        return record

    def back(self) -> bool:
        """Undo the last step exactly (state, counters and the env's random state).

        False at the start, and beyond the last ``MAX_BACK`` steps.
        """
        if not self.history or not self._snapshots:
            return False
        self._restore(self._snapshots.pop())
        self.state = self.history.pop().state
        return True

    def set_limit(self, max_steps: int) -> None:
        """Change the time limit (0: none) for the rest of the episode."""
        self.limit = max_steps
