"""Finding the Q-table a command should use: the one named, the newest saved, or a new one."""

from __future__ import annotations

import sys
from pathlib import Path

from taxi_tui.engine.envs import EnvConfig, make_env
from taxi_tui.engine.storage import QTable, load_qtable, newest_qtable, saves_dir


def resolve_qtable(path: Path | None, env: EnvConfig, saves: str | None, quiet: bool = False) -> QTable:
    """Load ``path``; else the newest table for ``env`` in the saves folder; else train and save one.

    Raises:
        SaveError: when ``path`` is given but is not a usable Q-table for ``env``.
    """
    probe = make_env(env)
    shape = (int(probe.observation_space.n), int(probe.action_space.n))
    probe.close()
    if path is not None:
        return load_qtable(path, expect_env=env, shape=shape)
    folder = saves_dir(saves)
    found = newest_qtable(folder, env)
    if found is not None and found.q.shape == shape:
        return found
    from taxi_tui.engine.qlearning import DEFAULT_PRESET, preset
    from taxi_tui.engine.summary import save_training
    from taxi_tui.engine.training import train

    if not quiet:
        print(f"no Q-table for {env.id} in {folder}: training one with the {DEFAULT_PRESET!r} preset",
              file=sys.stderr)
    result = train(preset(DEFAULT_PRESET, env=env, seed=0))
    saved = save_training(result, folder)
    if not quiet:
        print(f"saved {saved}", file=sys.stderr)
    return load_qtable(saved, expect_env=env, shape=shape)
