"""``taxi-tui compare``: the tutorial's comparison played side by side, random agent against Q-agent."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import (
    add_env_options,
    add_saves_option,
    add_table_options,
    env_config,
    float_in,
    open_app,
)
from taxi_tui.engine.rl.algorithms import ALGORITHMS

#: The side-by-side comparison plays every episode on screen: a class's patience, not eval's 100,000.
MAX_COMPARE_EPISODES = 1000


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    add_table_options(parser, "the Q-agent's table", MAX_COMPARE_EPISODES, unit="for both agents, the same ones")
    parser.add_argument("--speed", type=float_in(1, 1000, "steps per second"), default=30.0, metavar="N",
                        help="steps per second of each agent (default 30; + and - change it)")
    parser.add_argument("--algorithms", type=algorithm_pair, metavar="A,B",
                        help=f"instead: two algorithms learning side by side from the same seed, each on its own "
                             f"grid ({', '.join(ALGORITHMS)}), with the book's epsilon 0.1 and alpha 0.5")
    parser.add_argument("--figures", action="store_true",
                        help="with --algorithms: print the online and greedy returns over 10 runs of each, no app")
    add_saves_option(parser)
    parser.epilog = ("at the end the table equals taxi-tui eval --json for the same --qtable, --episodes and --seed. "
                     "example: taxi-tui compare --episodes 20 --speed 60; "
                     "taxi-tui compare --algorithms sarsa,q-learning --env CliffWalking-v1")


def algorithm_pair(text: str) -> tuple[str, str]:
    """``sarsa,q-learning``: two known algorithms."""
    names = tuple(part.strip() for part in text.split(","))
    if len(names) != 2 or not all(n in ALGORITHMS for n in names):
        raise argparse.ArgumentTypeError(f"expected two of {', '.join(ALGORITHMS)} separated by a comma, got {text!r}")
    if names[0] == names[1]:  # the same seed and settings: two identical runs, nothing to compare
        raise argparse.ArgumentTypeError(f"expected two different algorithms, got {names[0]} twice")
    return names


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
    if args.algorithms is not None:
        return TeachSettings(saves=saves, screen="race", env=config, seed=args.seed, speed=args.speed,
                             algorithms=args.algorithms)
    table = find_or_train_qtable(args.qtable, config, saves, seed=0)
    return TeachSettings(saves=saves, screen="compare", env=config, qtable=table, episodes=args.episodes,
                         seed=args.seed, speed=args.speed)


def run(args: argparse.Namespace) -> int:
    if args.figures:
        return print_figures(args)
    return open_app(settings_from_args(args))


def print_figures(args: argparse.Namespace) -> int:
    """The side-by-side run's figures over several runs, as text."""
    from taxi_tui.engine.errors import TaxiTuiError
    from taxi_tui.engine.teaching.race import race, race_lines

    if args.algorithms is None:
        raise TaxiTuiError("--figures needs --algorithms A,B")
    for line in race_lines(race(env_config(args), args.algorithms, first_seed=args.seed)):
        print(line)
    return 0
