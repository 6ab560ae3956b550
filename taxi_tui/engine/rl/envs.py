"""Environments by gymnasium id and keyword arguments, and what the UI needs to know of them.

We wrap gymnasium rather than re-implement it: the map, walls, transition table and start
distribution all come from ``env.unwrapped``.
"""

from __future__ import annotations

import inspect
import json
import math
import numbers
import random
import warnings
from dataclasses import dataclass, field, replace
from functools import cache, lru_cache
from typing import TYPE_CHECKING, Any, NamedTuple

from taxi_tui.engine.errors import EnvError
from taxi_tui.engine.rl.rewards import PENALTY_NAME, RewardError, apply_rewards, check_rewards, reward_of

# numpy and gymnasium are imported where they are used: configs are made and checked, and the drive
# screen draws its first frame, before either is loaded (together they cost about 0.2 s of CPU).
if TYPE_CHECKING:
    import gymnasium as gym
    import numpy as np

    from taxi_tui.engine.files.schema import Fields

DEFAULT_ENV_ID = "Taxi-v4"

#: Action names per environment family, in the env's own numbering.
ACTION_NAMES: dict[str, tuple[str, ...]] = {
    "taxi": ("south", "north", "east", "west", "pickup", "dropoff"),
    "frozenlake": ("left", "down", "right", "up"),
    "cliffwalking": ("up", "right", "down", "left"),
}

#: What the tutorial's penalty counter counts in each family: (one, many). CliffWalking's -100 is
#: a fall off the cliff, not an illegal action; FrozenLake has nothing to count (a hole ends the
#: episode), so it has no entry.
PENALTY_NAMES: dict[str, tuple[str, str]] = {
    "taxi": ("penalty", "penalties"),
    "cliffwalking": ("fall", "falls"),
}

#: The keyword that makes moves slip, per family (rain in Taxi, ice and a slippery cliff edge).
SLIP_FLAGS = {"taxi": "is_rainy", "frozenlake": "is_slippery", "cliffwalking": "is_slippery"}

#: Taxi's passenger/destination indices, as the tutorial names them.
TAXI_LOCATIONS = ("R", "G", "Y", "B")
TAXI_IN_TAXI = 4

#: The app's own time limit for an env that has none (CliffWalking): gymnasium sets none there.
FALLBACK_MAX_STEPS = 500
#: The longest time limit a file or an option may ask for.
MAX_TIME_LIMIT = 1_000_000
#: How far planning (value iteration, a greedy policy's exact return) looks ahead when episodes
#: have no time limit, and at most when they have one. Planning stops sooner, once the values stop
#: changing: on Taxi after about 20 sweeps, when every optimal episode has ended. Where they never
#: stop (a crafted table paying +1 a step with a limit of 1,000,000), the bound keeps the optimum to
#: about a second on Taxi instead of ten minutes.
NO_LIMIT_HORIZON = 10_000
#: Seeds that files and options may hold: what numpy and gymnasium take, with room for ``seed + k``.
MAX_SEED = 2**63 - 1
#: The largest map an env argument may give (FrozenLake's ``desc``): 64 x 64 cells.
MAX_MAP_CELLS = 64 * 64
#: Seeds a person may type (an option, a form): episode k of a run then uses seed + k, far within range.
MAX_USER_SEED = 2**32 - 1
#: Seeds drawn for a run that was given none: small enough to read and to type again.
FRESH_SEEDS = 2**31


def fresh_seed() -> int:
    """A new random seed (from the OS's entropy), for a run that was given none: the one place
    seeds are drawn, so a run's seed is always one a person could have typed."""
    # The OS's entropy, as numpy's SeedSequence() draws it, without loading numpy: ``play`` draws
    # its seed before the first frame. SystemRandom reads the same entropy as ``secrets`` does,
    # without the hashing modules ``secrets`` loads (7 ms of the first frame).
    return random.SystemRandom().randrange(FRESH_SEEDS)


class TaxiState(NamedTuple):
    """A decoded Taxi state: taxi position, passenger index (0-3 a pad, 4 aboard), destination."""

    row: int
    col: int
    passenger: int
    destination: int


class GridState(NamedTuple):
    """A decoded grid-world state (FrozenLake, CliffWalking)."""

    row: int
    col: int


def family_of(env_id: str) -> str:
    """Return the env family ("taxi", "frozenlake", "cliffwalking") for a gymnasium id."""
    name = env_id.split("/")[-1].split("-")[0].lower()
    for family in ACTION_NAMES:
        if name.startswith(family):
            return family
    return "generic"


def _coerce(text: str) -> Any:
    low = text.strip().lower()
    if low in ("true", "yes", "on"):
        return True
    if low in ("false", "no", "off"):
        return False
    if low in ("none", "null"):
        return None
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def parse_env_args(pairs: list[str] | None) -> dict[str, Any]:
    """Parse ``KEY=VALUE`` strings into typed keyword arguments (bools, numbers, strings); ``desc``
    (FrozenLake's map) names a text file of rows, or gives the rows inline (``desc=SFF,FHF,FFG``).

    Raises:
        EnvError: if a pair has no ``=`` or an empty key, or for a map that cannot be read or used.
    """
    from taxi_tui.engine.rl.lake_maps import map_arg

    kwargs: dict[str, Any] = {}
    for pair in pairs or []:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise EnvError(f"--env-arg expects KEY=VALUE, got {pair!r}")
        kwargs[key.strip()] = map_arg(value) if key.strip() == "desc" else _coerce(value)
    return kwargs


@dataclass(frozen=True)
class EnvConfig:
    """Which environment to make: a gymnasium id, its keyword arguments, a time limit, and the
    rewards a teacher changed (by name, see :mod:`taxi_tui.engine.rl.rewards`).

    ``max_steps`` None means the env's registered limit (or ``FALLBACK_MAX_STEPS``), 0 none (the
    tutorial's unbounded run). The config is the one owner of the time limit, as gymnasium's
    ``TimeLimit`` wrapper is (Taxi's own ``step`` never truncates): :meth:`time_limit` says where
    episodes are truncated, :meth:`horizon` how far planning looks ahead.

    Configs are hashable (by their fields), so results computed from one can be cached.

    Raises:
        EnvError: for a time limit that is not a whole number within 0..``MAX_TIME_LIMIT``.
    """

    id: str = DEFAULT_ENV_ID
    kwargs: dict[str, Any] = field(default_factory=dict)
    max_steps: int | None = None
    rewards: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        steps = self.max_steps
        if steps is not None and (isinstance(steps, bool) or not isinstance(steps, numbers.Integral)
                                  or not 0 <= steps <= MAX_TIME_LIMIT):
            raise EnvError(f"the time limit must be a whole number of steps within 0..{MAX_TIME_LIMIT:,} "
                           f"(0: none), got {_short(steps)}")

    def __hash__(self) -> int:
        # kwargs may hold lists (a FrozenLake map): hash their canonical JSON.
        return hash(json.dumps([self.id, self.kwargs, self.max_steps, self.rewards], sort_keys=True, default=repr))

    def with_time_limit(self, max_steps: int | None) -> EnvConfig:
        """This env with another time limit (None: the env's own, 0: none)."""
        return replace(self, max_steps=max_steps)

    def same_env(self, other: EnvConfig) -> bool:
        """Whether ``other`` is the same env: id, arguments and rewards (the time limit aside)."""
        return (self.id, dict(self.kwargs), dict(self.rewards)) == (other.id, dict(other.kwargs), dict(other.rewards))

    @property
    def family(self) -> str:
        return family_of(self.id)

    def time_limit(self) -> int:
        """The number of steps after which an episode is truncated."""
        if self.max_steps is not None:
            return self.max_steps
        import gymnasium as gym

        try:
            registered = gym.spec(self.id).max_episode_steps
        except gym.error.Error as exc:
            raise EnvError(f"unknown environment {self.id!r}: {exc}") from None
        return registered or FALLBACK_MAX_STEPS

    def horizon(self) -> int:
        """How many steps planning looks ahead: the time limit, or ``NO_LIMIT_HORIZON`` when there
        is none or it is longer (the optimum is then the best return within that many steps). Never
        0: value iteration needs at least one step."""
        return min(self.time_limit() or NO_LIMIT_HORIZON, NO_LIMIT_HORIZON)

    def has_registered_limit(self) -> bool:
        """Whether gymnasium registers a time limit for this env (CliffWalking has none)."""
        import gymnasium as gym

        try:
            return bool(gym.spec(self.id).max_episode_steps)
        except gym.error.Error:
            return False

    def to_json(self) -> dict[str, Any]:
        data = {"id": self.id, "kwargs": dict(self.kwargs), "max_steps": self.max_steps,
                "time_limit": self.time_limit()}
        if self.rewards:
            data["rewards"] = dict(self.rewards)
        return data

    @classmethod
    def from_json(cls, data: Any, where: str = "env") -> EnvConfig:
        """Read an env object from a file (id, kwargs, max_steps).

        Raises:
            SchemaError: naming the field that does not fit.
        """
        return env_spec().read(data, where)


@cache
def env_spec() -> Fields:
    """How a file holds an env (``ENV_SPEC``: the formats that embed one import it by that name)."""
    from taxi_tui.engine.files.schema import Fields, Free, Int, Mapping, Maybe, Num, Str

    return Fields(
        required={"id": Str(200)},
        optional={"kwargs": (Maybe(Mapping(Free())), None), "max_steps": (Maybe(Int(0, MAX_TIME_LIMIT)), None),
                  "rewards": (Maybe(Mapping(Num(), max_len=8)), None)},
        build=lambda f: EnvConfig(f["id"], dict(f["kwargs"] or {}), f["max_steps"], dict(f["rewards"] or {})),
    )


def __getattr__(name: str) -> Any:
    # ENV_SPEC is made when a file format first asks for it: the schema's classes are not needed to
    # draw the first frame, and loading them cost it some 8 ms.
    if name == "ENV_SPEC":
        return env_spec()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def describe_env(config: EnvConfig) -> str:
    """``Taxi-v4``, ``Taxi-v4 (is_rainy=True)`` or ``Taxi-v4 (rewards step=0)``: one short line."""
    parts = [f"{k}={arg_text(k, v)}" for k, v in config.kwargs.items()]
    if config.rewards:
        parts.append("rewards " + " ".join(f"{k}={v:g}" for k, v in config.rewards.items()))
    return f"{config.id} ({', '.join(parts)})" if parts else config.id


def arg_text(key: str, value: Any) -> str:
    """An env argument's value in a few words: a map (``desc``) by its size and a digest of its rows."""
    if key == "desc" and isinstance(value, (list, tuple)) and value:
        from taxi_tui.engine.rl.lake_maps import map_label

        return map_label(value)
    return _short(value)


def _short(value: Any, limit: int = 30) -> str:
    text = repr(value) if not isinstance(value, (bool, int, float)) else str(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _check_kwargs(env_id: str, kwargs: dict[str, Any]) -> None:
    import gymnasium as gym

    try:
        entry = gym.spec(env_id).entry_point
    except gym.error.Error as exc:
        raise EnvError(f"unknown environment {env_id!r}: {exc}") from None
    if not callable(entry):
        try:
            entry = gym.envs.registration.load_env_creator(entry)
        except Exception as exc:  # noqa: BLE001 - a missing optional dependency raises at import
            raise EnvError(f"cannot make {env_id}: {type(exc).__name__} {_short(str(exc), 120)}") from None
    params = inspect.signature(entry).parameters
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return
    allowed = sorted(k for k in params if k not in ("self", "render_mode"))
    _check_reproducible(env_id, kwargs)
    for key, value in kwargs.items():
        if key not in allowed:
            raise EnvError(
                f"{env_id} takes no argument {key!r} (it takes: {', '.join(allowed) or 'none'})"
            )
        # A flag given as "maybe" would silently count as true.
        if isinstance(params[key].default, bool) and not (isinstance(value, bool) or value in (0, 1)):
            raise EnvError(f"{env_id}'s {key} must be true or false (or 1 or 0), got {_short(value)}")


def make_env(config: EnvConfig, *, unbounded: bool = False, render_mode: str | None = None) -> gym.Env:
    """Make the gymnasium env described by ``config``.

    Args:
        config: id, kwargs and time limit.
        unbounded: return ``env.unwrapped`` (no time limit), as the tutorial's ``.env`` did; so
            does a config whose ``max_steps`` is 0.
        render_mode: passed to gymnasium (e.g. "ansi").

    Raises:
        EnvError: for an unknown id, an unknown argument, or an env that is not tabular.
    """
    import gymnasium as gym

    _check_kwargs(config.id, config.kwargs)
    try:
        check_rewards(config.family, config.rewards)
    except RewardError as exc:
        raise EnvError(f"{config.id}: {exc}") from None
    limit = config.time_limit()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            env = gym.make(
                config.id,
                # gymnasium refuses a limit of 0; this project's 0 means none (the core env is returned).
                max_episode_steps=limit or None,
                render_mode=render_mode,
                **config.kwargs,
            )
    except gym.error.Error as exc:
        raise EnvError(f"cannot make {describe_env(config)}: {_short(str(exc), 160)}") from None
    except Exception as exc:  # noqa: BLE001 - an env's own constructor may raise anything on bad kwargs
        raise EnvError(f"cannot make {describe_env(config)}: {type(exc).__name__} {_short(str(exc), 120)}") from None
    base = env.unwrapped
    if not (
        isinstance(env.observation_space, gym.spaces.Discrete)
        and isinstance(env.action_space, gym.spaces.Discrete)
        and hasattr(base, "P")
    ):
        env.close()
        raise EnvError(f"{config.id} is not a tabular env (needs discrete spaces and a table P)")
    _check_table_once(config, base.P)
    apply_rewards(base, config.family, config.rewards)
    return base if unbounded or not limit else env


def _check_reproducible(env_id: str, kwargs: dict[str, Any]) -> None:
    """Refuse arguments that make runs meaningless or impossible to repeat: a number that is not
    finite (a NaN probability), or a FrozenLake without a map (a new random one each time it is made,
    so no replay of it would re-simulate and no table would fit the next)."""
    for key, value in kwargs.items():
        if isinstance(value, float) and not math.isfinite(value):
            raise EnvError(f"{env_id}'s {key} must be a finite number, got {value}")
        # Some probabilities only act inside step() (Taxi's fickle passenger), where no table check sees them.
        if key.endswith(("probability", "_rate")) and (isinstance(value, bool) or not isinstance(value, (int, float))
                                                       or not 0 <= value <= 1):
            raise EnvError(f"{env_id}'s {key} is a probability: between 0 and 1, got {_short(value)}")
    desc = kwargs.get("desc")
    if isinstance(desc, (list, tuple, str)):
        rows = [desc] if isinstance(desc, str) else desc
        cells = len(rows) * max((len(r) for r in rows if hasattr(r, "__len__")), default=0)
        if cells > MAX_MAP_CELLS:
            # gymnasium builds the whole transition table before anything else can be checked.
            raise EnvError(f"{env_id}'s map has {cells:,} cells; at most {MAX_MAP_CELLS:,} (64 x 64)")
    if family_of(env_id) == "frozenlake" and "map_name" in kwargs and kwargs["map_name"] is None \
            and kwargs.get("desc") is None:
        raise EnvError(f"{env_id} with map_name=none draws a new random map each time it is made: "
                       "runs could not be repeated (use map_name=4x4 or 8x8)")


#: The (id, arguments) whose tables have passed :func:`_check_table` in this process: gymnasium
#: builds the same table from them each time (a random map is refused before), and checking its
#: every outcome took a third of making a Taxi (3 ms), every screen, page and run making one.
_TABLES_CHECKED: set[str] = set()


def _check_table_once(config: EnvConfig, table: dict) -> None:
    try:
        key = json.dumps([config.id, config.kwargs], sort_keys=True)
    except (TypeError, ValueError):  # arguments that are not plain data are checked every time
        key = None
    if key is None or key not in _TABLES_CHECKED:
        _check_table(config, table)
        if key is not None and len(_TABLES_CHECKED) < 1024:
            _TABLES_CHECKED.add(key)


def _check_table(config: EnvConfig, table: dict) -> None:
    """Refuse a table whose outcomes are no probability distribution (e.g. rainy_probability=5), or
    whose rewards are not finite numbers."""
    for s, actions in table.items():
        for a, outcomes in actions.items():
            try:
                probs = [float(p) for p, *_ in outcomes]
                rewards = [float(r) for _, _, r, _ in outcomes]
            except (TypeError, ValueError):
                raise EnvError(f"{describe_env(config)} gives P[{s}][{a}] outcomes that are not numbers "
                               f"{_short(outcomes, 60)} (check the env arguments)") from None
            if (not outcomes or not all(map(math.isfinite, probs + rewards)) or min(probs) < 0
                    or abs(sum(probs) - 1.0) > 1e-9):
                raise EnvError(
                    f"{describe_env(config)} gives P[{s}][{a}] probabilities {_short(probs, 60)} and rewards "
                    f"{_short(rewards, 40)}: not a distribution of finite rewards (check the env arguments)"
                )


def shape_of(env: gym.Env) -> tuple[int, int]:
    """(states, actions) of a made env: the shape of its Q-table."""
    return int(env.observation_space.n), int(env.action_space.n)


def space_sizes(config: EnvConfig) -> tuple[int, int]:
    """(states, actions) of ``config``'s env; cached, so listing many files makes each env once.

    Raises:
        EnvError: for an env that cannot be made.
    """
    return _space_sizes(json.dumps(config.to_json(), sort_keys=True))


@lru_cache(maxsize=64)
def _space_sizes(config_json: str) -> tuple[int, int]:
    env = make_env(EnvConfig.from_json(json.loads(config_json)))
    try:
        return shape_of(env)
    finally:
        env.close()


def action_names(env: gym.Env) -> tuple[str, ...]:
    """Names of the env's actions, by index."""
    n = int(env.action_space.n)
    names = ACTION_NAMES.get(family_of(env.spec.id if env.spec else ""), ())
    return names if len(names) == n else tuple(f"action {i}" for i in range(n))


def penalty_names(family: str) -> tuple[str, str] | None:
    """What the penalty counter counts in ``family``, (one, many); None where it counts nothing
    (FrozenLake), so that no screen shows "0 penalties" for an env that has none."""
    if family not in PENALTY_NAME:
        return None
    return PENALTY_NAMES.get(family, PENALTY_NAMES["taxi"])


def penalty_reward(config: EnvConfig) -> float | None:
    """The reward that counts as a penalty in the tutorial's metric (with the changed rewards), if
    the env has one: Taxi's illegal pickup or dropoff, CliffWalking's fall."""
    name = PENALTY_NAME.get(config.family)
    return None if name is None else reward_of(config.family, config.rewards, name)


def start_states(env: gym.Env) -> np.ndarray:
    """The states an episode can start in (non-zero mass in ``initial_state_distrib``)."""
    import numpy as np

    return np.flatnonzero(np.asarray(env.unwrapped.initial_state_distrib) > 0)


def grid_shape(env: gym.Env) -> tuple[int, int]:
    """Rows and columns of the env's grid."""
    base = env.unwrapped
    if family_of(env.spec.id if env.spec else "") == "taxi":
        return 5, 5
    if hasattr(base, "shape"):
        return tuple(int(x) for x in base.shape)  # CliffWalking
    return int(base.nrow), int(base.ncol)


def decode_state(env: gym.Env, state: int) -> TaxiState | GridState:
    """Decode a state number: Taxi to (row, col, passenger, destination), grids to (row, col)."""
    base = env.unwrapped
    if not 0 <= state < int(env.observation_space.n):
        raise EnvError(f"state {state} is out of range 0..{int(env.observation_space.n) - 1}")
    if hasattr(base, "decode") and family_of(env.spec.id if env.spec else "") == "taxi":
        return TaxiState(*(int(x) for x in base.decode(state)))
    _, cols = grid_shape(env)
    return GridState(state // cols, state % cols)


def encode_state(env: gym.Env, parts: TaxiState | GridState | tuple[int, ...]) -> int:
    """Inverse of :func:`decode_state`."""
    base = env.unwrapped
    if len(parts) == 4:
        return int(base.encode(*parts))
    _, cols = grid_shape(env)
    row, col = parts
    return int(row * cols + col)


def encoding(env: gym.Env, state: int) -> str:
    """How ``state`` is numbered, with its parts put in: ``((3*5 + 1)*5 + 2)*4 + 0`` (Taxi, as the
    tutorial encodes it) or ``3*8 + 1`` (the grid worlds)."""
    parts = decode_state(env, state)
    if isinstance(parts, TaxiState):
        return f"(({parts.row}*5 + {parts.col})*5 + {parts.passenger})*4 + {parts.destination}"
    return f"{parts.row}*{grid_shape(env)[1]} + {parts.col}"


def describe_state(env: gym.Env, state: int) -> str:
    """A one-line reading of a state, e.g. ``taxi at row 3, col 1; passenger at Y; destination R``."""
    parts = decode_state(env, state)
    if isinstance(parts, TaxiState):
        where = "in the taxi" if parts.passenger == TAXI_IN_TAXI else f"at {TAXI_LOCATIONS[parts.passenger]}"
        return (
            f"taxi at row {parts.row}, col {parts.col}; passenger {where}; "
            f"destination {TAXI_LOCATIONS[parts.destination]}"
        )
    return f"row {parts.row}, col {parts.col}"


def action_mask(env: gym.Env, state: int) -> np.ndarray:
    """Which actions have an effect (1) and which do not (0), from the env's table ``P``.

    An action has an effect when it changes the state or ends the episode, as Taxi's own
    ``action_mask`` says; on CliffWalking a fall (-100, back to the start) has one too, even
    when it starts from the start.
    """
    import numpy as np

    transitions = env.unwrapped.P[state]
    falls = _cliff_falls(env, state) if family_of(env.spec.id if env.spec else "") == "cliffwalking" else set()

    def effect(action: int) -> bool:
        return action in falls or any(int(s2) != state or done for _, s2, _, done in transitions[action])

    return np.array([int(effect(a)) for a in sorted(transitions)], dtype=np.int8)


#: CliffWalking's moves (up, right, down, left) as (row, column) steps.
CLIFF_MOVES = ((-1, 0), (0, 1), (1, 0), (0, -1))


def _cliff_falls(env: gym.Env, state: int) -> set[int]:
    """The actions that step onto the cliff from ``state`` (whatever reward a fall has)."""
    base = env.unwrapped
    rows, cols = (int(x) for x in base.shape)
    row, col = divmod(int(state), cols)
    return {a for a, (dr, dc) in enumerate(CLIFF_MOVES)
            if base._cliff[min(max(row + dr, 0), rows - 1), min(max(col + dc, 0), cols - 1)]}


def set_state(env: gym.Env, state: int) -> None:
    """Put a reset env into ``state`` (the tutorial's ``env.s = 328``)."""
    decode_state(env, state)  # validates the range
    env.unwrapped.s = int(state)


def is_exact_table(config: EnvConfig) -> bool:
    """Whether ``P`` holds all of the env's dynamics (Taxi's fickle passenger lives in ``step``)."""
    return not (config.family == "taxi" and bool(config.kwargs.get("fickle_passenger", False)))


def intended_moves(config: EnvConfig, env: gym.Env | None = None) -> np.ndarray | None:
    """Where each (state, action) goes when nothing slips, for an env whose moves can slip.

    The same env with its slip flag off (no rain, no ice) gives the intended next state of every
    action; None when ``config``'s env never slips (or has no such flag). ``env``: one already
    made of ``config``, whose table answers "never slips" without making another.
    """
    flag = SLIP_FLAGS.get(config.family)
    if flag is None or (env is not None and _never_slips(env.unwrapped.P)):
        return None
    return _intended(json.dumps(config.to_json(), sort_keys=True), flag)


@lru_cache(maxsize=16)
def _intended(config_json: str, flag: str) -> np.ndarray | None:
    import numpy as np

    config = EnvConfig.from_json(json.loads(config_json))
    env = make_env(config)
    table = env.unwrapped.P
    env.close()
    if _never_slips(table):
        return None
    steady = make_env(EnvConfig(config.id, {**config.kwargs, flag: False}, config.max_steps, dict(config.rewards)))
    twin = steady.unwrapped.P
    steady.close()
    out = np.array([[int(twin[s][a][0][1]) for a in sorted(twin[s])] for s in sorted(twin)], dtype=np.int64)
    out.setflags(write=False)
    return out


def _never_slips(table: dict) -> bool:
    return all(len(outcomes) == 1 for actions in table.values() for outcomes in actions.values())
