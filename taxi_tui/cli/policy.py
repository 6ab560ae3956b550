"""``taxi-tui policy``: a Q-table's greedy policy and values laid out on the grid, for slides and handouts.

The same slice the app's map (``v``) draws: for Taxi one passenger place and destination, for the
grid worlds the only one. ``--json`` prints ``actions`` (rows x columns: the greedy action's name,
or a list of names on a tie) and ``values`` (rows x columns: max Q).
"""

from __future__ import annotations

import argparse
import sys

from taxi_tui.cli.common import (
    add_env_options,
    add_saves_option,
    add_theme_option,
    env_config,
    path_arg,
)
from taxi_tui.engine.rl.env_facts import pickup_words
from taxi_tui.engine.rl.policy import PASSENGER_PLACES

DESTINATIONS = PASSENGER_PLACES[:4]


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    parser.add_argument("--qtable", type=path_arg, metavar="PATH",
                        help="the table (default: the best-evaluated in the saves folder)")
    # No defaults here: an env without a passenger refuses these only when they were given.
    parser.add_argument("--passenger", choices=PASSENGER_PLACES,
                        help="Taxi: where the passenger waits, or 'taxi' when aboard (default Y)")
    parser.add_argument("--destination", choices=DESTINATIONS, help="Taxi: the destination (default R)")
    parser.add_argument("--optimal", action="store_true",
                        help="the exact optimum's map (value iteration) instead of a table's")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the grid")
    parser.add_argument("--svg", type=path_arg, metavar="OUT", help="also write the map as an SVG picture")
    parser.add_argument("--png", type=path_arg, metavar="OUT", help="also write the map as a PNG picture")
    add_theme_option(parser)
    add_saves_option(parser)
    parser.epilog = "example: taxi-tui policy --passenger Y --destination R   (the slice of state 328)"


def run(args: argparse.Namespace) -> int:
    from taxi_tui.cli.output import print_json
    from taxi_tui.cli.qtables import find_qtable
    from taxi_tui.engine.errors import TaxiTuiError, printable
    from taxi_tui.engine.files.saves import saves_dir
    from taxi_tui.engine.rl.envs import make_env
    from taxi_tui.engine.rl.evaluate import optimum
    from taxi_tui.engine.rl.policy import (
        END,
        FRESH,
        disagreements,
        policy_slice,
        slice_lines,
    )

    config = env_config(args)
    given = [flag for flag, value in (("--passenger", args.passenger), ("--destination", args.destination))
             if value is not None]
    if given and config.family != "taxi":
        verb = "is" if len(given) == 1 else "are"
        raise TaxiTuiError(f"{config.id} has no passenger or destination: {' and '.join(given)} {verb} for Taxi only")
    chosen_passenger, chosen_destination = args.passenger or "Y", args.destination or "R"
    if chosen_passenger == chosen_destination:
        raise TaxiTuiError("the passenger waits at the destination in no state an episode is in: choose another")
    env = make_env(config)
    passenger = PASSENGER_PLACES.index(chosen_passenger)
    destination = DESTINATIONS.index(chosen_destination)
    optimal = policy_slice(env, optimum(config).q, passenger, destination)
    table = None if args.optimal else find_qtable(args.qtable, config, saves_dir(args.saves), quiet=args.json)
    if not args.optimal and table is None:
        raise TaxiTuiError(f"no Q-table for {config.id} in the saves folder: train one, give --qtable, or use --optimal")
    if table is None:
        cut, differs, source = optimal, None, "the exact optimum (value iteration, undiscounted)"
    else:
        start = None if table.meta.train is None else table.meta.train.q_init
        cut = policy_slice(env, table.q, passenger, destination, start)
        differs, source = disagreements(cut, optimal), printable(table.name)
    for out, kind in ((args.svg, ".svg"), (args.png, ".png")):
        if out is not None:
            from taxi_tui.export.policy_export import export_policy

            written = export_policy(env, cut, differs, f"{config.id}: {source}", out, kind, args.theme)
            print(written, file=sys.stderr if args.json else sys.stdout)
    if args.json:
        data = cut.to_json()
        data["source"] = "optimal" if table is None else str(table.path)
        if differs is not None:
            data["differs_from_optimal"] = [[bool(x) for x in row] for row in differs]
        print_json(data)
        return 0
    print(f"{config.id}: greedy policy and value (max Q) of {source}")
    print("\n".join(slice_lines(cut, None if table is None else optimal)))
    marks = f"arrows: greedy moves (several on a tie); {pickup_words(cut.names)}{FRESH} never updated; {END} ends"
    print(marks + ("; * not an optimal move" if differs is not None else ""))
    return 0
