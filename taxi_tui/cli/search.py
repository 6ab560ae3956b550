"""``taxi-tui search``: grid search over hyperparameters, ranked by reward per timestep."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import add_env_options, env_config, positive_int, seed_arg
from taxi_tui.cli.train import (
    add_algorithm_option,
    add_planning_options,
    planning_changes,
)
from taxi_tui.engine import fields
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.search import SearchSpace


def option_type(field: fields.SearchField):
    """An argparse type that reads an option as the search form reads its field."""
    def parse(text: str):
        try:
            return field.read(text)
        except TaxiTuiError as exc:
            raise argparse.ArgumentTypeError(str(exc).removeprefix(f"{field.label}: ")) from None

    return parse


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    for field in (*fields.SEARCH_TABLE.values(), *fields.SEARCH_OPTION_ONLY.values()):
        parser.add_argument(field.flag, type=option_type(field), default=field.read(field.default),
                            metavar=field.metavar, help=f"{field.help} (default {field.default or 'all cores'})")
    add_algorithm_option(parser)
    add_planning_options(parser)
    parser.add_argument("--first-seed", type=seed_arg, default=SearchSpace().first_seed, metavar="S",
                        help="train each configuration with seeds S .. S+K-1 (default 0): a held-out range")
    parser.add_argument("--top", type=positive_int, default=20, metavar="N", help="rows to print (default 20)")
    parser.add_argument("--json", action="store_true", help="print the ranked rows as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.epilog = "example: taxi-tui search --alpha 0.1,1 --gamma 0.6,0.9 --epsilon 0.1,1 --epsilon-decay constant,linear:0"


def run(args: argparse.Namespace) -> int:
    from taxi_tui.cli.output import print_json, print_table, progress
    from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS
    from taxi_tui.engine.rl.search import run_search
    from taxi_tui.engine.tables import SEARCH_COLUMNS, search_row_cells

    space = SearchSpace(
        env=env_config(args), episodes=args.episodes, alphas=args.alpha, gammas=args.gamma,
        epsilons=args.epsilon, alpha_decays=args.alpha_decay, epsilon_decays=args.epsilon_decay,
        q_inits=args.q_init, seeds=args.seeds, first_seed=args.first_seed, algorithm=args.algorithm,
        env_steps=args.env_steps,
        planning=tuple((k, v) for k, v in planning_changes(args).items() if k != "env_steps"),
    )
    configs = space.configs()  # validates every grid point before any process starts
    total = len(configs) * args.seeds
    with progress(f"searching {len(configs)} configurations x {args.seeds} seeds", total,
                  args.quiet or args.json) as update:
        rows = run_search(space, args.workers, on_progress=lambda done, _total: update(done, "runs"))
    if args.json:
        print_json([row.to_json() for row in rows])
        return 0
    budget = "" if space.env_steps is None else f" (at most {space.env_steps:,} env steps)"
    title = (f"{space.env.id}, {ALGORITHM_LABELS[space.algorithm]}: {len(configs)} configurations x {args.seeds} seeds, {args.episodes:,} episodes "
             f"each{budget}; ranked by reward per timestep (the tutorial's criterion)")
    print_table(title, [t for t, _, _ in SEARCH_COLUMNS],
                [search_row_cells(i, row) for i, row in enumerate(rows[:args.top], 1)],
                right=[i for i, (_, _, r) in enumerate(SEARCH_COLUMNS) if r],
                widths=[w for _, w, _ in SEARCH_COLUMNS])
    return 0
