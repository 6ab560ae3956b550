"""``taxi-tui eval``: the tutorial's comparison table, random agent against a Q-table."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import (
    MAX_EVAL_EPISODES,
    add_env_options,
    add_saves_option,
    add_table_options,
    env_config,
)


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    add_table_options(parser, "Q-table to evaluate", MAX_EVAL_EPISODES)
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    add_saves_option(parser)
    parser.epilog = "example: taxi-tui eval --episodes 100 --seed 0"


def comparison(args: argparse.Namespace) -> dict:
    """Evaluate the random agent (unbounded and time-limited) and the greedy Q-agent."""
    from taxi_tui.cli.qtables import find_or_train_qtable
    from taxi_tui.engine.teaching.comparison import compare
    from taxi_tui.engine.files.saves import saves_dir

    config = env_config(args)
    table = find_or_train_qtable(args.qtable, config, saves_dir(args.saves), seed=0, quiet=args.json)
    return compare(config, table, args.episodes, args.seed).to_json()


def table_lines(data: dict) -> tuple[str, list[str], list[list[str]], str | None]:
    """The comparison as (title, headers, rows, optimality line), for the table printer."""
    from taxi_tui.engine.tables import comparison_rows

    columns = [data["random_unbounded"], data["random"], data["q"]]
    headers = ["measure", "random, no limit", f"random, {data['env']['time_limit']} steps", "Q-agent", "optimum"]
    title = f"{data['env']['id']}, {data['episodes']} episodes per agent, seed {data['seed']}"
    opt = data.get("optimality")
    note = None
    if opt:
        note = (f"Q-agent optimal from {opt['optimal_starts']}/{opt['total_starts']} start states "
                f"(greedy mean return {opt['mean_return']:.2f}, optimum {opt['optimum_return']:.2f})")
    elif data.get("greedy_return") is not None:
        from taxi_tui.engine.rl.evaluate import attainment

        value, best = data["greedy_return"], data["optimum"]["mean_return"]
        note = (f"Q-agent's greedy policy: exact expected return {value:.3f}, optimum {best:.3f} "
                f"({attainment(value, best):.0%}, within {data['optimum']['horizon']} steps)")
    from taxi_tui.engine.rl.envs import family_of

    return title, headers, comparison_rows(columns, data["optimum"], family=family_of(data["env"]["id"])), note


def run(args: argparse.Namespace) -> int:
    from taxi_tui.cli.output import print_json, print_table
    from taxi_tui.engine.errors import printable

    data = comparison(args)
    if args.json:
        print_json(data)
        return 0
    title, headers, rows, note = table_lines(data)
    print_table(title, headers, rows, right=range(1, len(headers)), widths=[41, 20, 20, 20, 12])
    if note:
        print(note)
    print(f"Q-table: {printable(data['qtable'])}")
    return 0
