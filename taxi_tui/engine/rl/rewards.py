"""Rewards a teacher can change: named per env family, applied to the env's own table ``P``.

``env.step`` reads its rewards from ``P`` in all three families, so rewriting ``P`` changes what
the env gives, the compiled model, the optimum and every evaluation alike. Each outcome keeps its
kind: Taxi's and CliffWalking's by their original reward, FrozenLake's by the tile it lands on.
"""

from __future__ import annotations

import math
from typing import Any

#: The rewards of each family by name, with gymnasium's values, in the order ``--help`` lists them.
REWARDS: dict[str, dict[str, float]] = {
    "taxi": {"step": -1.0, "delivery": 20.0, "illegal": -10.0},
    "cliffwalking": {"step": -1.0, "fall": -100.0},
    "frozenlake": {"goal": 1.0, "hole": 0.0, "step": 0.0},
}
#: The reward the tutorial's penalty counter counts, by family (FrozenLake has none).
PENALTY_NAME = {"taxi": "illegal", "cliffwalking": "fall"}
#: Rewards beyond this are no teaching values and would swamp every figure on screen.
MAX_REWARD = 10_000.0


class RewardError(ValueError):
    """A reward name or value that cannot be used (one line)."""


def reward_help() -> str:
    """``Taxi: step, delivery, illegal; CliffWalking: step, fall; FrozenLake: goal, hole, step``."""
    names = {"taxi": "Taxi", "cliffwalking": "CliffWalking", "frozenlake": "FrozenLake"}
    return "; ".join(f"{names[f]}: {', '.join(r)}" for f, r in REWARDS.items())


def check_rewards(family: str, rewards: dict[str, Any]) -> dict[str, float]:
    """The rewards, checked: known names for ``family``, finite values within +-MAX_REWARD, and a
    penalty that differs from the step cost (the counters tell them apart by value).

    Raises:
        RewardError: naming the reward and what is wrong.
    """
    if not rewards:
        return {}
    known = REWARDS.get(family)
    if known is None:
        raise RewardError(f"this env has no rewards to change (only {reward_help()})")
    out: dict[str, float] = {}
    for name, value in rewards.items():
        if name not in known:
            raise RewardError(f"unknown reward {name!r} for this env (it has: {', '.join(known)})")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise RewardError(f"reward {name} must be a finite number, got {value!r}")
        if abs(value) > MAX_REWARD:
            raise RewardError(f"reward {name} = {value:g} is beyond +-{MAX_REWARD:g}")
        out[name] = float(value)
    full = {**known, **out}
    penalty = PENALTY_NAME.get(family)
    if penalty and full[penalty] == full["step"]:
        raise RewardError(f"the {penalty} reward must differ from the step reward ({full['step']:g}), "
                          f"or penalties could not be counted")
    return out


def parse_reward_text(text: str) -> dict[str, float]:
    """``step=0 delivery=20`` (spaces or commas between) to a dict, as the app's rewards field reads it.

    Raises:
        RewardError: for a pair that is not NAME=NUMBER, in the field's words.
    """
    return parse_reward_args([p for p in text.replace(",", " ").split() if p], flag=None)


def reward_text(family: str, rewards: dict[str, float]) -> str:
    """``step=-1 delivery=20 illegal=-10``: every reward of the family, the changed ones included."""
    return " ".join(f"{name}={reward_of(family, rewards, name):g}" for name in REWARDS.get(family, {}))


def parse_reward_args(pairs: list[str] | None, flag: str | None = "--reward") -> dict[str, float]:
    """``NAME=VALUE`` strings (``--reward step=0``) to a dict; the names are checked against the env later.

    Args:
        pairs: the strings.
        flag: the option that gave them, named in the errors (None: a field of the form gave them).

    Raises:
        RewardError: for a pair that is not NAME=NUMBER, a number no float holds (``1e400``), or a
            name given twice (which one would count is no guess to leave to the reader).
    """
    out: dict[str, float] = {}
    for pair in pairs or []:
        name, sep, text = pair.partition("=")
        name = name.strip()
        try:
            value = float(text)
        except ValueError:
            value = None
        if not sep or not name or value is None:
            expects = f"{flag} expects" if flag else "expected"
            raise RewardError(f"{expects} NAME=NUMBER (e.g. step=0), got {pair!r}")
        if name in out:
            given = f"{flag} {name}=" if flag else f"{name}="
            raise RewardError(f"{given} is given twice ({out[name]:g} and {text.strip()}): give each reward once")
        if math.isinf(value) and text.strip().lower().lstrip("+-") not in ("inf", "infinity"):
            # float() rounds 1e400 to inf: say what was typed, not what it became.
            raise RewardError(f"reward {name} = {text.strip()} is out of range (beyond +-{MAX_REWARD:g})")
        out[name] = value
    return out


def reward_of(family: str, rewards: dict[str, float], kind: str) -> float:
    """The value of reward ``kind`` with the changes in ``rewards``."""
    return float(rewards.get(kind, REWARDS[family][kind]))


def apply_rewards(core: Any, family: str, rewards: dict[str, float]) -> None:
    """Rewrite ``core.P`` (the unwrapped env's table) with the changed ``rewards``, in place."""
    if not rewards:
        return
    kinds = {value: kind for kind, value in REWARDS[family].items()}
    tiles = _tiles(core) if family == "frozenlake" else None
    for state, actions in core.P.items():
        if tiles is not None and tiles[int(state)] in "GH":
            continue  # an end state's own row (stay, reward 0) is no step: the end is worth 0
        for action, outcomes in actions.items():
            actions[action] = [(p, s2, _new_reward(family, rewards, kinds, tiles, s2, r), done)
                               for p, s2, r, done in outcomes]


def _new_reward(family: str, rewards: dict[str, float], kinds: dict[float, str], tiles, s2: int, r: float) -> float:
    if tiles is not None:
        tile = tiles[int(s2)]
        kind = "goal" if tile == "G" else "hole" if tile == "H" else "step"
    else:
        kind = kinds.get(float(r), "step")
    return reward_of(family, rewards, kind)


def _tiles(core: Any) -> list[str]:
    """FrozenLake's tile letter of every state, from its map."""
    return [ch for row in core.desc for ch in b"".join(row).decode()]
