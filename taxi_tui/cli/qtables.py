"""Finding the Q-table a command should use: the one named, the newest saved, or a new one."""

from __future__ import annotations

import sys
from pathlib import Path

from taxi_tui.engine.envs import EnvConfig, make_env
from taxi_tui.engine.storage import QTable, load_qtable, newest_qtable


def env_shape(config: EnvConfig) -> tuple[int, int]:
    """(states, actions) of ``config``'s env."""
    env = make_env(config)
    try:
        return int(env.observation_space.n), int(env.action_space.n)
    finally:
        env.close()


def find_qtable(path: Path | None, config: EnvConfig, saves: Path) -> QTable | None:
    """Load ``path``; else the newest table for ``config`` in ``saves``; else None.

    Raises:
        SaveError: when ``path`` is given but is not a usable Q-table for ``config``.
    """
    shape = env_shape(config)
    if path is not None:
        return load_qtable(path, expect_env=config, shape=shape)
    return newest_qtable(saves, env=config, shape=shape)


def find_or_train_qtable(path: Path | None, config: EnvConfig, saves: Path, seed: int | None = None,
                         quiet: bool = False) -> QTable:
    """As :func:`find_qtable`, but with nothing found, train one with the default preset and save it.

    That makes ``eval`` and ``record --agent q`` work on a fresh clone; stderr says what happened.
    """
    found = find_qtable(path, config, saves)
    if found is not None:
        return found
    from taxi_tui.engine.qlearning import DEFAULT_PRESET, preset
    from taxi_tui.engine.summary import save_training, summarise
    from taxi_tui.engine.training import train

    if not quiet:
        print(f"no Q-table for {config.id} in {saves}: training one with the {DEFAULT_PRESET!r} preset",
              file=sys.stderr)
    result = train(preset(DEFAULT_PRESET, env=config, seed=seed).with_seed())
    saved = save_training(result, saves, summarise(result))
    if not quiet:
        print(f"trained {result.episodes_done:,} episodes in {result.seconds:.2f} s; saved {saved}", file=sys.stderr)
    return load_qtable(saved, expect_env=config)
