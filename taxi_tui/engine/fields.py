"""Text fields to configs: what the Train form and the grid-search form parse, by the same rules
as the command line (a preset with the given values replacing its own). No widgets here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable

from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS, ALGORITHMS, DEFAULT_ALGORITHM
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.qlearning import MAX_ENV_STEPS, MAX_EPISODES, PRESETS, TrainConfig, preset
from taxi_tui.engine.rl.rewards import REWARDS, RewardError, check_rewards, parse_reward_text
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.rl.search import SearchSpace

SCHEDULE_HELP = "constant, linear:END[:EPISODES] or exp:RATE[:FLOOR]"
CUSTOM = "custom"
#: Field id -> label, in the order the form shows them (and reports problems).
LABELS = {
    "episodes": "Episodes", "seed": "Seed", "alpha": "alpha", "alpha-decay": "schedule",
    "gamma": "gamma", "gamma-decay": "schedule", "epsilon": "epsilon", "epsilon-decay": "schedule",
    "q-init": "Initial Q", "rewards": "Rewards", "env-steps": "Env steps",
}
#: The algorithm field's choices, (label, value), as the Train form and the Learn screen offer them.
ALGORITHM_CHOICES = tuple((ALGORITHM_LABELS[name], name) for name in ALGORITHMS)


class FormError(TaxiTuiError):
    """The form cannot make a config: ``problems`` are (field id, message) pairs."""

    def __init__(self, problems: list[tuple[str, str]]) -> None:
        super().__init__("; ".join(message for _, message in problems))
        self.problems = problems


def schedule_spec(schedule: Schedule) -> str:
    """The spec that :meth:`Schedule.parse` turns back into ``schedule`` (its start aside)."""
    if schedule.kind == "linear":
        return f"linear:{schedule.end:g}" + (f":{schedule.over}" if schedule.over else "")
    if schedule.kind == "exp":
        return f"exp:{schedule.rate:g}:{schedule.end:g}"
    return "constant"


def rewards_field(family: str, text: str) -> dict[str, float]:
    """The rewards a field changes (``step=0 delivery=20 illegal=-10``): those that differ from the env's own.

    Raises:
        RewardError: for a pair that does not parse or a reward the env does not have.
    """
    given = parse_reward_text(text)
    changed = {name: value for name, value in given.items()
               if name not in REWARDS.get(family, {}) or value != REWARDS[family][name]}
    return check_rewards(family, changed)


def build_config(env: EnvConfig, preset_name: str, values: dict[str, str]) -> TrainConfig:
    """The config the fields describe; it keeps the preset's name while only the seed (or the
    algorithm: a preset names hyperparameters) differs. ``values["algorithm"]`` defaults to Q-learning.

    Raises:
        FormError: naming the field that does not parse, or the value the config refuses.
    """
    base = preset(preset_name if preset_name in PRESETS else "tutorial", env=env)
    problems: list[tuple[str, str]] = []

    def number(field: str, kind=float):
        try:
            return kind(values[field].strip())
        except ValueError:
            problems.append((field, f"{LABELS[field]}: expected a number, got {values[field]!r}"))
            return None

    episodes = number("episodes", int)
    if episodes is not None and not 1 <= episodes <= MAX_EPISODES:
        problems.append(("episodes", f"Episodes: must be within 1..{MAX_EPISODES:,}, got {episodes:,}"))
    env_steps = None if not values.get("env-steps", "").strip() else number("env-steps", int)
    if env_steps is not None and not 1 <= env_steps <= MAX_ENV_STEPS:
        problems.append(("env-steps", f"Env steps: must be within 1..{MAX_ENV_STEPS:,}, got {env_steps:,}"))
    try:
        env = replace(env, rewards=rewards_field(env.family, values.get("rewards", "")))
        base = replace(base, env=env)
    except RewardError as exc:
        problems.append(("rewards", f"Rewards: {exc}"))
    seed = None if not values["seed"].strip() else number("seed", int)
    q_init = number("q-init")
    algorithm = values.get("algorithm", DEFAULT_ALGORITHM)
    if algorithm not in ALGORITHMS:
        problems.append(("algorithm", f"Algorithm: {algorithm!r} is not one of {', '.join(ALGORITHMS)}"))
    schedules = {}
    for name in ("alpha", "gamma", "epsilon"):
        start = number(name)
        if start is None:
            continue
        try:
            schedules[name] = Schedule.parse(start, values[f"{name}-decay"].strip() or "constant")
        except TaxiTuiError as exc:
            problems.append((f"{name}-decay", f"{name} schedule: {exc}"))
    if problems:
        raise FormError(problems)
    try:
        config = replace(base, episodes=episodes, q_init=q_init, seed=seed, preset=None, algorithm=algorithm,
                         env_steps=env_steps, **schedules)
    except TaxiTuiError as exc:
        raise FormError([("", str(exc))]) from None
    if preset_name in PRESETS and replace(config, seed=None, algorithm=base.algorithm) == replace(base, preset=None):
        config = replace(config, preset=base.preset)
    return config


def float_list(label: str, text: str) -> tuple[float, ...]:
    """Comma-separated numbers (``0.1,0.5,1``).

    Raises:
        TaxiTuiError: naming ``label`` when the text is no such list.
    """
    try:
        values = tuple(float(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise TaxiTuiError(f"{label}: expected comma-separated numbers, got {text!r}") from None
    if not values:
        raise TaxiTuiError(f"{label}: expected at least one number")
    return values


def spec_list(label: str, text: str) -> tuple[str, ...]:
    """Comma-separated schedules (``constant,linear:0``), each checked when the grid is made.

    Raises:
        TaxiTuiError: naming ``label`` when the text holds none.
    """
    values = tuple(x.strip() for x in text.split(",") if x.strip())
    if not values:
        raise TaxiTuiError(f"{label}: expected at least one schedule")
    return values


def count(label: str, text: str) -> int:
    """A whole number of at least 1.

    Raises:
        TaxiTuiError: naming ``label`` when the text is no such number.
    """
    try:
        value = int(text.strip())
    except ValueError:
        raise TaxiTuiError(f"{label}: expected a whole number, got {text!r}") from None
    if value < 1:
        raise TaxiTuiError(f"{label}: must be at least 1, got {value}")
    return value


def episodes_count(label: str, text: str) -> int:
    """A number of training episodes: 1 to ``MAX_EPISODES``.

    Raises:
        TaxiTuiError: naming ``label`` when the text is no such number.
    """
    value = count(label, text)
    if value > MAX_EPISODES:
        raise TaxiTuiError(f"{label}: must be within 1..{MAX_EPISODES:,}, got {value:,}")
    return value


def count_or_none(label: str, text: str) -> int | None:
    """A whole number of at least 1, or nothing (None: the default, e.g. all cores)."""
    return count(label, text) if text.strip() else None


@dataclass(frozen=True)
class SearchField:
    """One setting of the grid search, as the form's input and as ``taxi-tui search``'s option:
    both show the same default and parse the text with the same function."""

    label: str
    #: As typed; drawn from :class:`SearchSpace`'s own defaults, the one copy of them.
    default: str
    parse: Callable[[str, str], Any]
    flag: str
    metavar: str
    help: str

    def read(self, text: str) -> Any:
        """The value of ``text``.

        Raises:
            TaxiTuiError: naming the field's label.
        """
        return self.parse(self.label, text)


def _numbers(values: tuple[float, ...]) -> str:
    return ",".join(f"{v:g}" for v in values)


_GRID = SearchSpace()

#: The grid search's settings by form field id, in the order the form shows them.
SEARCH_TABLE: dict[str, SearchField] = {
    "s-alpha": SearchField("alpha", _numbers(_GRID.alphas), float_list, "--alpha", "LIST",
                           "learning rates, comma-separated"),
    "s-gamma": SearchField("gamma", _numbers(_GRID.gammas), float_list, "--gamma", "LIST", "discount factors"),
    "s-epsilon": SearchField("epsilon", _numbers(_GRID.epsilons), float_list, "--epsilon", "LIST",
                             "exploration rates"),
    "s-epsilon-decay": SearchField("epsilon schedules", ",".join(_GRID.epsilon_decays), spec_list,
                                   "--epsilon-decay", "LIST", "epsilon schedules, e.g. constant,linear:0"),
    "s-q-init": SearchField("initial Q", _numbers(_GRID.q_inits), float_list, "--q-init", "LIST",
                            "initial Q values"),
    "s-episodes": SearchField("episodes", str(_GRID.episodes), episodes_count, "--episodes", "N",
                              "training episodes per run"),
    "s-seeds": SearchField("seeds", str(_GRID.seeds), count, "--seeds", "K", "seeds per configuration"),
    "s-workers": SearchField("workers", "", count_or_none, "--workers", "N", "processes"),
}

#: Settings that only ``taxi-tui search`` takes (the form keeps to constant alpha).
SEARCH_OPTION_ONLY: dict[str, SearchField] = {
    "alpha-decay": SearchField("alpha schedules", ",".join(_GRID.alpha_decays), spec_list, "--alpha-decay", "LIST",
                               "alpha schedules, e.g. constant,exp:0.999:0.1"),
}

#: Search field id -> (label, default): what the form shows.
SEARCH_FIELDS = {key: (field.label, field.default) for key, field in SEARCH_TABLE.items()}


def build_space(env: EnvConfig, values: dict[str, str]) -> tuple[SearchSpace, int | None]:
    """The grid and the number of worker processes (None: all cores) the fields describe;
    ``values["s-algorithm"]`` (Q-learning when absent) is what learns at every grid point.

    Raises:
        TaxiTuiError: for a field that does not parse, or a grid point the config refuses.
    """
    read = {key: field.read(values[key]) for key, field in SEARCH_TABLE.items()}
    space = SearchSpace(
        env=env, episodes=read["s-episodes"], alphas=read["s-alpha"], gammas=read["s-gamma"],
        epsilons=read["s-epsilon"], epsilon_decays=read["s-epsilon-decay"], q_inits=read["s-q-init"],
        seeds=read["s-seeds"], algorithm=values.get("s-algorithm", DEFAULT_ALGORITHM),
    )
    space.configs()  # every grid point is checked before any process starts
    return space, read["s-workers"]
