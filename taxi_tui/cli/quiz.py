"""``taxi-tui quiz``: what would the agent do? A state, the student's guess, the table's answer."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import (
    PICKED_OR_TRAINED, add_env_options, add_saves_option, add_seed_option, env_config, open_app, path_arg,
)


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    parser.add_argument("--qtable", type=path_arg, metavar="PATH",
                        help=f"the table the quiz asks about ({PICKED_OR_TRAINED}); an under-trained one shows "
                             "where it disagrees with the optimum")
    add_seed_option(parser, default=0)
    add_saves_option(parser)
    parser.epilog = "example: taxi-tui quiz --qtable saves/taxi-v4-tutorial.npz"


def settings_from_args(args: argparse.Namespace):
    """Check the options and find (or train) the table: the app's settings (before the app is imported).

    Raises:
        TaxiTuiError: for an env or a Q-table that cannot be used.
    """
    from taxi_tui.cli.qtables import find_or_train_qtable
    from taxi_tui.engine.files.saves import saves_dir
    from taxi_tui.settings import TeachSettings

    config = env_config(args)
    saves = saves_dir(args.saves)
    table = find_or_train_qtable(args.qtable, config, saves, seed=0)
    return TeachSettings(saves=saves, screen="quiz", env=config, qtable=table, seed=args.seed)


def run(args: argparse.Namespace) -> int:
    return open_app(settings_from_args(args))
