"""``taxi-tui curves``: saved runs compared by their learning curves, hyperparameters and evaluation."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import add_env_options, add_saves_option, add_theme_option, env_config, open_app, path_arg


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    parser.add_argument("tables", nargs="*", type=path_arg, metavar="PATH",
                        help="Q-tables to start with (up to 4; the others of the env in the saves folder are listed)")
    add_env_options(parser)
    parser.add_argument("--svg", type=path_arg, metavar="OUT",
                        help="write the plot as an SVG picture instead of opening the app (the PATHs, else "
                             "the env's newest tables in the saves folder, up to 4)")
    add_theme_option(parser)
    add_saves_option(parser)
    parser.epilog = ("example: taxi-tui train --preset tutorial && taxi-tui train && taxi-tui curves   "
                     "(the tutorial's preset against the default)")


def settings_from_args(args: argparse.Namespace):
    """Check the options and the tables: the app's settings (before the app is imported).

    Raises:
        TaxiTuiError: for too many tables, or one that cannot be used.
    """
    from taxi_tui.engine.rl.envs import space_sizes
    from taxi_tui.engine.errors import TaxiTuiError
    from taxi_tui.engine.files.saves import saves_dir
    from taxi_tui.engine.files.storage import load_qtable
    from taxi_tui.screens.curves import MAX_RUNS
    from taxi_tui.settings import TeachSettings

    if len(args.tables) > MAX_RUNS:
        raise TaxiTuiError(f"at most {MAX_RUNS} tables on one plot, not {len(args.tables)}")
    config = env_config(args)
    if args.tables:
        config = load_qtable(args.tables[0]).env
        for path in args.tables:
            load_qtable(path, expect_env=config, shape=space_sizes(config))
    return TeachSettings(saves=saves_dir(args.saves), screen="curves", env=config, chosen=tuple(args.tables))


def run(args: argparse.Namespace) -> int:
    settings = settings_from_args(args)
    if args.svg is not None:
        from taxi_tui.export.curves_export import export_curves

        print(export_curves(plotted_tables(settings), args.svg, args.theme))
        return 0
    return open_app(settings)


def plotted_tables(settings) -> list:
    """The tables a plot shows: those named, else the env's newest in the saves folder (up to four)."""
    from taxi_tui.engine.errors import SaveError
    from taxi_tui.engine.files.saves import list_qtables
    from taxi_tui.engine.files.storage import load_qtable
    from taxi_tui.screens.curves import MAX_RUNS

    if settings.chosen:
        return [load_qtable(path) for path in settings.chosen]
    found = []
    for path in list_qtables(settings.saves):
        try:
            table = load_qtable(path)
        except SaveError:
            continue
        if table.env.same_env(settings.env) and table.curves is not None:
            found.append(table)
        if len(found) == MAX_RUNS:
            break
    return found
