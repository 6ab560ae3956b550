"""``taxi-tui eval``: the tutorial's comparison table, random agent against a Q-table."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import (
    add_env_options, add_saves_option, add_seed_option, env_config, path_arg, positive_int, print_json,
)

ROWS = (
    ("average rewards per move", "reward_per_move", "{:.4f}"),
    ("average number of penalties per episode", "mean_penalties", "{:.2f}"),
    ("average number of timesteps per trip", "mean_timesteps", "{:.2f}"),
    ("mean return +- std", None, None),
    ("success rate (terminated in time)", "success_rate", "{:.0%}"),
)


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    parser.add_argument("--qtable", type=path_arg, metavar="PATH",
                        help="Q-table to evaluate (default: newest in the saves folder, trained if none)")
    parser.add_argument("--episodes", type=positive_int, default=100, metavar="N", help="episodes per agent (default 100)")
    add_seed_option(parser, default=0)
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    add_saves_option(parser)
    parser.epilog = "example: taxi-tui eval --episodes 100 --seed 0"


def comparison(args: argparse.Namespace) -> dict:
    """Evaluate the random agent (unbounded and time-limited) and the greedy Q-agent."""
    from taxi_tui.cli.qtables import find_or_train_qtable
    from taxi_tui.engine.agents import GreedyAgent, RandomAgent, agent_rng
    from taxi_tui.engine.envs import penalty_reward
    from taxi_tui.engine.evaluate import evaluate, optimality, value_iteration
    from taxi_tui.engine.storage import saves_dir
    from taxi_tui.engine.summary import env_model

    config = env_config(args)
    table = find_or_train_qtable(args.qtable, config, saves_dir(args.saves), seed=0, quiet=args.json)
    model = env_model(config)
    n_actions = model.n_actions

    def random_agent(seed: int) -> RandomAgent:
        return RandomAgent(n_actions, agent_rng(seed))

    runs = {
        "random_unbounded": evaluate(config, random_agent, args.episodes, args.seed, unbounded=True, name="random"),
        "random": evaluate(config, random_agent, args.episodes, args.seed, name="random"),
        "q": evaluate(config, lambda _s: GreedyAgent(table.q), args.episodes, args.seed, name="q"),
    }
    optimum = value_iteration(model, config.time_limit())
    opt = optimality(model, table.q, optimum, penalty_reward(config.id))
    return {
        "env": config.to_json(),
        "episodes": args.episodes,
        "seed": args.seed,
        "qtable": str(table.path),
        **{key: run.to_json() for key, run in runs.items()},
        "optimum": optimum.to_json(),
        "optimality": None if opt is None else opt.to_json(),
    }


def table_lines(data: dict) -> list[str]:
    cols = [("random, no limit", data["random_unbounded"]),
            (f"random, {data['env']['time_limit']} steps", data["random"]),
            ("Q-agent", data["q"])]
    width = max(len(label) for label, _, _ in ROWS) + 2
    head = "measure".ljust(width) + "".join(f"{c[0]:>20}" for c in cols) + f"{'optimum':>12}"
    lines = [f"{data['env']['id']}, {data['episodes']} episodes per agent, seed {data['seed']}", head, "-" * len(head)]
    best = data["optimum"]
    best_cells = {
        "reward_per_move": (f"{best['mean_return'] / best['mean_timesteps']:.4f}" if best["mean_timesteps"] else "-"),
        "mean_penalties": "0.00",
        "mean_timesteps": f"{best['mean_timesteps']:.2f}" if best["mean_timesteps"] else "-",
        None: f"{best['mean_return']:.2f}",
        "success_rate": "-",
    }
    for label, key, fmt in ROWS:
        if key is None:
            cells = [f"{r['mean_return']:.2f} +- {r['std_return']:.2f}" for _, r in cols]
        else:
            cells = [fmt.format(r[key]) for _, r in cols]
        lines.append(label.ljust(width) + "".join(f"{c:>20}" for c in cells) + f"{best_cells[key]:>12}")
    opt = data.get("optimality")
    if opt:
        lines.append(f"Q-agent optimal from {opt['optimal_starts']}/{opt['total_starts']} start states "
                     f"(greedy mean return {opt['mean_return']:.2f}, optimum {opt['optimum_return']:.2f})")
    lines.append(f"Q-table: {data['qtable']}")
    return lines


def run(args: argparse.Namespace) -> int:
    data = comparison(args)
    if args.json:
        print_json(data)
    else:
        print("\n".join(table_lines(data)))
    return 0
