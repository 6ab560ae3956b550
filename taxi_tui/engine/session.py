"""The drive model: a seeded sequence of episodes, the Q-table and who is driving.

No Textual here: the drive screen calls these methods from its actions and shows the result, so
the rules are tested without an app (``tests/unit/test_session.py``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from taxi_tui.engine.rl.agents import DRIVERS, QTABLE_DRIVERS, Agent, make_agent
from taxi_tui.engine.rl.env_facts import EnvFacts, known_facts
from taxi_tui.engine.rl.envs import EnvConfig, action_names, make_env
from taxi_tui.engine.rl.episode import Episode, StepRecord
from taxi_tui.engine.errors import TaxiTuiError

if TYPE_CHECKING:  # a session is driven without the file format: the drive screen starts sooner
    import gymnasium as gym

    from taxi_tui.engine.files.storage import QTable


@dataclass(frozen=True)
class Turn:
    """Who took one step, and the agent's generator state before it drew (so ``back`` undoes it)."""

    driver: str
    agent: Agent | None = None
    rng_state: dict | None = None


class DriveSession:
    """Episode ``k`` of the sequence resets with seed ``seed + k``; ``start_state`` applies to the first.

    Args:
        config: the environment.
        seed: the base seed of the episode sequence.
        start_state: the first episode's start state (the tutorial's 328), or None.
        max_steps: the time limit; None for the env's, 0 for none (the tutorial's unbounded run).
        driver: one of ``DRIVERS``.
        qtable: the Q-table the Q-agents follow and the Q-values panel shows.
        epsilon: the epsilon-greedy agent's exploration rate.
        defer: make the env (and the first episode) when first needed, not now, if its facts are
            known without it (:func:`~taxi_tui.engine.rl.env_facts.known_facts`): the drive screen
            draws its first frame from those, then calls :meth:`open`.
    """

    def __init__(
        self,
        config: EnvConfig,
        seed: int,
        *,
        start_state: int | None = None,
        max_steps: int | None = None,
        driver: str = "human",
        qtable: QTable | None = None,
        epsilon: float = 0.1,
        defer: bool = False,
    ) -> None:
        _check_driver(driver)
        self.config = config
        self._facts = known_facts(config) if defer else None
        self.seed = int(seed)
        self.start_state = start_state
        self.max_steps = max_steps
        self.driver = driver
        self.qtable = qtable
        self.epsilon = epsilon
        self.index = 0
        self._env = None
        self._episode: Episode | None = None
        self._agents: dict[str, Agent] = {}
        self._turns: list[Turn] = []
        if self._facts is None:
            self.open()

    @property
    def opened(self) -> bool:
        """Whether the env and the first episode have been made."""
        return self._env is not None

    def open(self) -> None:
        """Make the env and the first episode, if not done yet (this loads numpy and gymnasium).

        Raises:
            EnvError: when the env cannot be made or the start state is out of range.
        """
        if self._env is not None:
            return
        self._env = make_env(self.config)
        try:
            self._episode = self._make_episode(0)
        except BaseException:
            self._env = None
            raise

    @property
    def facts(self) -> EnvFacts:
        """What the screens show of the env apart from its states (known before it is made, if deferred)."""
        if self._facts is None:
            self._facts = EnvFacts.of(self.env)
        return self._facts

    @property
    def env(self) -> gym.Env:
        self.open()
        return self._env

    @property
    def names(self) -> tuple[str, ...]:
        return self._facts.names if self._facts is not None else action_names(self.env)

    @property
    def episode(self) -> Episode:
        self.open()
        return self._episode

    @episode.setter
    def episode(self, episode: Episode) -> None:
        self._episode = episode

    @property
    def n_actions(self) -> int:
        return self.episode.n_actions

    @property
    def episode_number(self) -> int:
        """The 1-based number of the current episode."""
        return self.index + 1

    @property
    def q(self):
        return None if self.qtable is None else self.qtable.q

    @property
    def agent_seed(self) -> int:
        """The seed of the current episode's agents (their own stream, apart from the env's)."""
        return self.seed + self.index

    @property
    def time_limit(self) -> int:
        """The current episode's limit (0: none)."""
        return self.episode.limit

    @property
    def drivers(self) -> tuple[str, ...]:
        """Who took each step of the current episode, in order."""
        return tuple(turn.driver for turn in self._turns)

    def _make_episode(self, k: int) -> Episode:
        start = self.start_state if k == 0 else None
        return Episode(self.config, self.seed + k, start_state=start, max_steps=self.max_steps, env=self.env)

    def next_episode(self) -> Episode:
        """Start the next episode of the sequence."""
        self.index += 1
        self.episode = self._make_episode(self.index)
        self._agents.clear()
        self._turns.clear()
        return self.episode

    def start_at(self, state: int) -> Episode:
        """Begin the current episode again from ``state`` (the state editor): the same seed, the start
        set by hand, so a replay of it still re-simulates.

        Raises:
            EnvError: for a state out of range.
        """
        self.episode = Episode(self.config, self.seed + self.index, start_state=state, max_steps=self.max_steps,
                               env=self.env)
        self._agents.clear()
        self._turns.clear()
        return self.episode

    def needs_qtable(self, driver: str | None = None) -> bool:
        """Whether ``driver`` (default: the current one) needs a Q-table that is not loaded."""
        return (driver or self.driver) in QTABLE_DRIVERS and self.qtable is None

    def set_driver(self, driver: str) -> None:
        """Hand the wheel to ``driver`` in the middle of the episode; the episode goes on."""
        _check_driver(driver)
        self.driver = driver

    def next_driver(self) -> str:
        """The driver after the current one in the ``m`` cycle."""
        return DRIVERS[(DRIVERS.index(self.driver) + 1) % len(DRIVERS)]

    def set_qtable(self, qtable: QTable) -> None:
        """Follow ``qtable`` from the next step on (the random agent keeps its stream)."""
        self.qtable = qtable
        self._agents = {k: v for k, v in self._agents.items() if k == "random"}

    def set_time_limit(self, on: bool) -> None:
        """Turn the time limit on (the env's) or off, for this episode and the next ones."""
        self.max_steps = None if on else 0
        self.episode.set_limit(self.config.time_limit() if on else 0)

    def _agent(self) -> Agent:
        if self.driver not in self._agents:
            self._agents[self.driver] = make_agent(
                self.driver, self.n_actions, self.q, self.agent_seed, epsilon=self.epsilon
            )
        return self._agents[self.driver]

    def step(self, action: int) -> StepRecord:
        """Take ``action`` for the human: exactly one ``env.step``."""
        record = self.episode.step(action)
        self._turns.append(Turn("human"))
        return record

    def agent_step(self) -> StepRecord:
        """Let the current agent choose and take one step."""
        if self.driver == "human":
            raise TaxiTuiError("you are driving: switch to an agent with m")
        if self.needs_qtable():
            raise TaxiTuiError("the Q-agent has no Q-table yet")
        agent = self._agent()
        rng = getattr(agent, "rng", None)
        # The generator gives a new dict of its state each time it is asked (a deep copy of it was a
        # quarter of a step: sixty tabs of a class on the random agent's page take 15,000 a second).
        turn = Turn(self.driver, agent, rng.bit_generator.state if rng is not None else None)
        record = self.episode.step(agent.act(self.episode.state))
        self._turns.append(turn)
        return record

    def back(self) -> bool:
        """Undo the last step exactly, the agent's random draw included."""
        if not self.episode.back():
            return False
        turn = self._turns.pop()
        if turn.agent is not None and turn.rng_state is not None:
            turn.agent.rng.bit_generator.state = turn.rng_state
        return True


def _check_driver(driver: str) -> None:
    if driver not in DRIVERS:
        raise TaxiTuiError(f"unknown driver {driver!r} (use {', '.join(DRIVERS)})")
