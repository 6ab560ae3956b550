"""Text fields to configs: what the Train form and the grid-search form parse, by the same rules
as the command line (a preset with the given values replacing its own). No widgets here.
"""

from __future__ import annotations

from dataclasses import replace

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.qlearning import MAX_EPISODES, PRESETS, TrainConfig, preset
from taxi_tui.engine.rl.rewards import REWARDS, RewardError, check_rewards, parse_reward_text
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.rl.search import SearchSpace

SCHEDULE_HELP = "constant, linear:END[:EPISODES] or exp:RATE[:FLOOR]"
CUSTOM = "custom"
#: Field id -> label, in the order the form shows them (and reports problems).
LABELS = {
    "episodes": "Episodes", "seed": "Seed", "alpha": "alpha", "alpha-decay": "schedule",
    "gamma": "gamma", "gamma-decay": "schedule", "epsilon": "epsilon", "epsilon-decay": "schedule",
    "q-init": "Initial Q", "rewards": "Rewards",
}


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
    """The config the fields describe; it keeps the preset's name while only the seed differs.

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
    try:
        env = replace(env, rewards=rewards_field(env.family, values.get("rewards", "")))
        base = replace(base, env=env)
    except RewardError as exc:
        problems.append(("rewards", f"Rewards: {exc}"))
    seed = None if not values["seed"].strip() else number("seed", int)
    q_init = number("q-init")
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
        config = replace(base, episodes=episodes, q_init=q_init, seed=seed, preset=None, **schedules)
    except TaxiTuiError as exc:
        raise FormError([("", str(exc))]) from None
    if preset_name in PRESETS and replace(config, seed=None) == replace(base, preset=None):
        config = replace(config, preset=base.preset)
    return config


#: Search field id -> (label, default), as ``taxi-tui search`` defaults them.
SEARCH_FIELDS = {
    "s-alpha": ("alpha", "0.1,0.5,1"),
    "s-gamma": ("gamma", "0.6,0.9,0.99"),
    "s-epsilon": ("epsilon", "0.1"),
    "s-epsilon-decay": ("epsilon schedules", "constant"),
    "s-q-init": ("initial Q", "0"),
    "s-episodes": ("episodes", "3000"),
    "s-seeds": ("seeds", "3"),
    "s-workers": ("workers", ""),
}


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


def build_space(env: EnvConfig, values: dict[str, str]) -> tuple[SearchSpace, int | None]:
    """The grid and the number of worker processes (None: all cores) the fields describe.

    Raises:
        TaxiTuiError: for a field that does not parse, or a grid point the config refuses.
    """
    specs = tuple(x.strip() for x in values["s-epsilon-decay"].split(",") if x.strip()) or ("constant",)
    space = SearchSpace(
        env=env, episodes=count("episodes", values["s-episodes"]),
        alphas=float_list("alpha", values["s-alpha"]), gammas=float_list("gamma", values["s-gamma"]),
        epsilons=float_list("epsilon", values["s-epsilon"]), epsilon_decays=specs,
        q_inits=float_list("initial Q", values["s-q-init"]), seeds=count("seeds", values["s-seeds"]),
    )
    space.configs()  # every grid point is checked before any process starts
    workers = count("workers", values["s-workers"]) if values["s-workers"].strip() else None
    return space, workers
