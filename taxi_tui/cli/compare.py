"""``taxi-tui compare``: the tutorial's comparison played side by side, random agent against Q-agent."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import add_env_options, add_saves_option, add_table_options, env_config, float_in, open_app

#: The side-by-side comparison plays every episode on screen: a class's patience, not eval's 100,000.
MAX_COMPARE_EPISODES = 1000


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    add_table_options(parser, "the Q-agent's table", MAX_COMPARE_EPISODES, unit="for both agents, the same ones")
    parser.add_argument("--speed", type=float_in(1, 1000, "steps per second"), default=30.0, metavar="N",
                        help="steps per second of each agent (default 30; + and - change it)")
    add_saves_option(parser)
    parser.epilog = ("at the end the table equals taxi-tui eval --json for the same --qtable, --episodes and --seed. "
                     "example: taxi-tui compare --episodes 20 --speed 60")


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
    return TeachSettings(saves=saves, screen="compare", env=config, qtable=table, episodes=args.episodes,
                         seed=args.seed, speed=args.speed)


def run(args: argparse.Namespace) -> int:
    return open_app(settings_from_args(args))
