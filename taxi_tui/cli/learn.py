"""``taxi-tui learn``: the Learn screen, Q-learning one update per ``env.step``, every number shown."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import add_env_options, add_saves_option, add_seed_option, float_in, open_app, path_arg
from taxi_tui.cli.train import add_hyperparameter_options, config_from_args


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    add_hyperparameter_options(parser, default_help="tutorial on Taxi; elsewhere the env's own, as for train")
    add_seed_option(parser)
    parser.add_argument("--qtable", type=path_arg, metavar="PATH",
                        help="go on learning from this table (default: start from the initial Q)")
    parser.add_argument("--speed", type=float_in(0.1, 1000, "updates per second"), default=5.0, metavar="N",
                        help="updates per second when playing (default 5; + and - change it)")
    parser.add_argument("--play", action="store_true", help="start playing at once (default: paused)")
    add_saves_option(parser)
    parser.epilog = "example: taxi-tui learn --seed 0 --speed 10   (the tutorial's alpha 0.1, gamma 0.6, epsilon 0.1)"


def settings_from_args(args: argparse.Namespace):
    """Check the options and turn them into the app's settings (before the app is imported).

    Raises:
        TaxiTuiError: for a config or a Q-table that cannot be used.
    """
    from taxi_tui.engine.rl.envs import space_sizes
    from taxi_tui.engine.files.saves import saves_dir
    from taxi_tui.engine.files.storage import load_qtable
    from taxi_tui.engine.rl.qlearning import learning_preset
    from taxi_tui.settings import LearnSettings

    config = config_from_args(args, choose=learning_preset)
    qtable = None
    if args.qtable is not None:
        qtable = load_qtable(args.qtable, expect_env=config.env, shape=space_sizes(config.env))
    return LearnSettings(saves=saves_dir(args.saves), config=config, qtable=qtable, speed=args.speed,
                         autoplay=args.play)


def run(args: argparse.Namespace) -> int:
    return open_app(settings_from_args(args))
