"""What a lesson page's board runs on, the env (with the rewards a teacher changed) and the seed, as
the presenter's tab writes it to the class file and a follower's tab reads it back to run the same."""

from __future__ import annotations

import json
from typing import Any

from taxi_tui.engine.errors import TaxiTuiError, printable
from taxi_tui.engine.rl.envs import MAX_SEED, EnvConfig
from taxi_tui.engine.rl.rewards import reward_text


class SettingsError(TaxiTuiError):
    """Settings from the class file that a page cannot run on (one line)."""


def board_settings(config: EnvConfig, seed: int) -> dict[str, Any]:
    """The settings of a board on ``config`` from ``seed``."""
    return {"env": config.to_json(), "seed": int(seed)}


def same_settings(one: dict[str, Any] | None, other: dict[str, Any] | None) -> bool:
    """Whether two settings are the same once written to the class file (JSON keeps no tuples)."""
    return settings_key(one) == settings_key(other)


def settings_key(settings: dict[str, Any] | None) -> str:
    """``settings`` as the class file holds them, comparable as text."""
    return json.dumps(settings, sort_keys=True, default=repr)


def read_settings(settings: Any, page_env: str) -> tuple[EnvConfig, int]:
    """The env and seed of ``settings`` for a page whose env is ``page_env`` (the presenter's page is
    the same page: a follower takes its env's arguments and rewards, never another env).

    Raises:
        SettingsError: for settings that do not fit (the schema's error says which field).
    """
    if not isinstance(settings, dict):
        raise SettingsError("the presenter's settings are not an object")
    try:
        config = EnvConfig.from_json(settings.get("env"), "settings.env")
    except TaxiTuiError as exc:
        raise SettingsError(str(exc)) from None
    if config.id != page_env:
        raise SettingsError(f"the presenter's env {printable(config.id)[:40]!r} is not this page's "
                            f"({printable(page_env)[:40]})")
    seed = settings.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise SettingsError(f"the presenter's seed must be a whole number within 0..{MAX_SEED}")
    return config, seed


def settings_note(config: EnvConfig, seed: int, own: EnvConfig) -> str:
    """What a follower's status line says of the presenter's settings beside the page's own ``own``
    and seed 0 ("" when they are the page's own)."""
    said = []
    if (dict(config.kwargs), config.max_steps) != (dict(own.kwargs), own.max_steps):
        said.append("env")
    if dict(config.rewards) != dict(own.rewards):
        said.append(f"rewards {reward_text(config.family, config.rewards)}")
    if seed:
        said.append(f"seed {seed}")
    return f"the teacher's {', '.join(said)}" if said else ""
