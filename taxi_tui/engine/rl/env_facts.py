"""What a screen shows of an env apart from its states: its family, action names, map, whether moves
slip and the size of its rewards.

Read from a made env (:meth:`EnvFacts.of`), or, for the default Taxi only, known without making
it (:func:`known_facts`): the drive screen draws its first frame from those while numpy and
gymnasium are still loading (together about 0.2 s of CPU). ``tests/unit/test_env_facts.py`` holds
them equal to what gymnasium's env gives.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from taxi_tui.engine.rl.envs import ACTION_NAMES, EnvConfig, action_names, family_of
from taxi_tui.engine.rl.grid_map import GridMap

if TYPE_CHECKING:
    import gymnasium as gym


@dataclass(frozen=True)
class EnvFacts:
    """The env's family, action names, number of states and map; ``slippery``: whether some move
    has more than one outcome; ``reward_scale``: its largest reward in size (1 for none)."""

    family: str
    names: tuple[str, ...]
    states: int
    grid: GridMap
    slippery: bool
    reward_scale: float

    @classmethod
    def of(cls, env: gym.Env) -> EnvFacts:
        """The facts of a made env, read from its table ``P`` and map."""
        table = env.unwrapped.P
        outcomes = [o for actions in table.values() for o in actions.values()]
        return cls(
            family=family_of(env.spec.id if env.spec else ""),
            names=action_names(env),
            states=int(env.observation_space.n),
            grid=GridMap.from_env(env),
            slippery=any(len(o) > 1 for o in outcomes),
            reward_scale=max(abs(float(r)) for o in outcomes for _, _, r, _ in o) or 1.0,
        )


#: gymnasium's Taxi map and pads (``gymnasium/envs/toy_text/taxi.py``: ``MAP``, ``self.locs``).
TAXI_MAP = (
    "+---------+",
    "|R: | : :G|",
    "| : | : : |",
    "| : : : : |",
    "| | : | : |",
    "|Y| : |B: |",
    "+---------+",
)
TAXI_LOCS = ((0, 0), (0, 4), (4, 0), (4, 3))
#: The ids whose facts are known without gymnasium (with no arguments and the env's own rewards).
KNOWN_IDS = ("Taxi-v4",)

_TAXI = EnvFacts("taxi", ACTION_NAMES["taxi"], 500, GridMap.of_taxi(TAXI_MAP, TAXI_LOCS), slippery=False,
                 reward_scale=20.0)


def known_facts(config: EnvConfig) -> EnvFacts | None:
    """The facts of ``config``'s env without making it: the default Taxi's, else None (make it)."""
    if config.id in KNOWN_IDS and not config.kwargs and not config.rewards:
        return _TAXI
    return None


def pickup_words(names: tuple[str, ...]) -> str:
    """A map legend's words for the pickup and dropoff marks, where the env has those actions (Taxi)."""
    return "p pick up, d drop off; " if "pickup" in names else ""
