"""``taxi-tui search``: grid search over hyperparameters, ranked by reward per timestep."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import add_env_options, bounded_int, env_config, positive_int, seed_arg
from taxi_tui.engine import fields
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.qlearning import MAX_EPISODES


def float_list(text: str) -> tuple[float, ...]:
    """Comma-separated numbers, as the app's search form reads them."""
    try:
        return fields.float_list("list", text)
    except TaxiTuiError as exc:
        raise argparse.ArgumentTypeError(str(exc).removeprefix("list: ")) from None


def spec_list(text: str) -> tuple[str, ...]:
    values = tuple(x.strip() for x in text.split(",") if x.strip())
    if not values:
        raise argparse.ArgumentTypeError("expected at least one schedule")
    return values


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    parser.add_argument("--episodes", type=bounded_int(1, MAX_EPISODES, "episodes"), default=3_000, metavar="N",
                        help="training episodes per run (default 3000)")
    parser.add_argument("--alpha", type=float_list, default=(0.1, 0.5, 1.0), metavar="LIST",
                        help="learning rates, comma-separated (default 0.1,0.5,1)")
    parser.add_argument("--gamma", type=float_list, default=(0.6, 0.9, 0.99), metavar="LIST",
                        help="discount factors (default 0.6,0.9,0.99)")
    parser.add_argument("--epsilon", type=float_list, default=(0.1,), metavar="LIST",
                        help="exploration rates (default 0.1)")
    parser.add_argument("--alpha-decay", type=spec_list, default=("constant",), metavar="LIST",
                        help="alpha schedules, e.g. constant,exp:0.999:0.1")
    parser.add_argument("--epsilon-decay", type=spec_list, default=("constant",), metavar="LIST",
                        help="epsilon schedules, e.g. constant,linear:0")
    parser.add_argument("--q-init", type=float_list, default=(0.0,), metavar="LIST", help="initial Q values")
    parser.add_argument("--seeds", type=bounded_int(1, 100_000, "seeds"), default=3, metavar="K",
                        help="seeds per configuration (default 3)")
    parser.add_argument("--first-seed", type=seed_arg, default=0, metavar="S",
                        help="train each configuration with seeds S .. S+K-1 (default 0): a held-out range")
    parser.add_argument("--workers", type=bounded_int(1, 256, "workers"), default=None, metavar="N",
                        help="processes (default: all cores)")
    parser.add_argument("--top", type=positive_int, default=20, metavar="N", help="rows to print (default 20)")
    parser.add_argument("--json", action="store_true", help="print the ranked rows as JSON")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    parser.epilog = "example: taxi-tui search --alpha 0.1,1 --gamma 0.6,0.9 --epsilon 0.1,1 --epsilon-decay constant,linear:0"


def run(args: argparse.Namespace) -> int:
    from taxi_tui.cli.output import print_json, print_table, progress
    from taxi_tui.engine.rl.search import SearchSpace, run_search
    from taxi_tui.engine.tables import SEARCH_COLUMNS, search_row_cells

    space = SearchSpace(
        env=env_config(args), episodes=args.episodes, alphas=args.alpha, gammas=args.gamma,
        epsilons=args.epsilon, alpha_decays=args.alpha_decay, epsilon_decays=args.epsilon_decay,
        q_inits=args.q_init, seeds=args.seeds, first_seed=args.first_seed,
    )
    configs = space.configs()  # validates every grid point before any process starts
    total = len(configs) * args.seeds
    with progress(f"searching {len(configs)} configurations x {args.seeds} seeds", total,
                  args.quiet or args.json) as update:
        rows = run_search(space, args.workers, on_progress=lambda done, _total: update(done, "runs"))
    if args.json:
        print_json([row.to_json() for row in rows])
        return 0
    title = (f"{space.env.id}: {len(configs)} configurations x {args.seeds} seeds, {args.episodes:,} episodes "
             "each; ranked by reward per timestep (the tutorial's criterion)")
    print_table(title, [t for t, _, _ in SEARCH_COLUMNS],
                [search_row_cells(i, row) for i, row in enumerate(rows[:args.top], 1)],
                right=[i for i, (_, _, r) in enumerate(SEARCH_COLUMNS) if r],
                widths=[w for _, w, _ in SEARCH_COLUMNS])
    return 0
