"""The Q-table a command should use: the one named, the best-evaluated saved one, or a new one.

Whatever the command picks by itself, it says on stderr (which table and why, and which broken
files it skipped), so the table a class watches is never a silent surprise.
"""

from __future__ import annotations

import sys
from pathlib import Path

from taxi_tui.engine.rl.envs import EnvConfig, space_sizes
from taxi_tui.engine.errors import SaveError, printable
from taxi_tui.engine.files.saves import Pick, describe_table, folder_problem, pick_qtable
from taxi_tui.engine.files.storage import QTable, load_qtable


def say(message: str) -> None:
    print(printable(message), file=sys.stderr)


def find_qtable(path: Path | None, config: EnvConfig, saves: Path, quiet: bool = False) -> QTable | None:
    """Load ``path``; else the best-evaluated table for ``config`` in ``saves``; else None.

    Raises:
        SaveError: when ``path`` is given but is not a usable Q-table for ``config``.
    """
    shape = space_sizes(config)
    if path is not None:
        return load_qtable(path, expect_env=config, shape=shape)
    problem = folder_problem(saves)
    if problem:
        raise SaveError(f"cannot read the saves folder {printable(saves)}: {problem}")
    pick = pick_qtable(saves, config, shape)
    if not quiet:
        report(pick, config)
    return pick.table


def report(pick: Pick, config: EnvConfig) -> None:
    """Say on stderr which table was picked, and which files were skipped and why."""
    for line in pick.skipped_lines():
        say(line)
    if pick.table is not None:
        say(pick.describe(config))


def find_or_train_qtable(path: Path | None, config: EnvConfig, saves: Path, seed: int | None = None,
                         quiet: bool = False) -> QTable:
    """As :func:`find_qtable`, but with nothing found, train one with the env's default preset and save it.

    That makes ``eval`` and ``record --agent q`` work on a fresh clone; stderr says what happened.
    """
    found = find_qtable(path, config, saves, quiet)
    if found is not None:
        return found
    from taxi_tui.engine.rl.qlearning import default_config
    from taxi_tui.engine.training import train_and_save

    train = default_config(config, seed=seed)
    if not quiet:
        say(f"no Q-table for {config.id} in {saves}: training one with the {train.preset!r} preset")
    trained = train_and_save(train, saves)
    if not quiet:
        say(f"trained {trained.result.episodes_done:,} episodes in {trained.result.seconds:.2f} s; "
            f"saved {describe_table(trained.table)}")
    return trained.table
