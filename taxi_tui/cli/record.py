"""``taxi-tui record``: play episodes with an agent and write one replay file per episode."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


from taxi_tui.cli.common import (
    PICKED_OR_TRAINED,
    add_env_options,
    add_saves_option,
    add_seed_option,
    bounded_int,
    env_config,
    non_negative_int,
    path_arg,
    refuse_bad_folder,
    unit_float,
)
from taxi_tui.engine.rl.agents import AGENTS
from taxi_tui.engine.rl.envs import MAX_TIME_LIMIT
from taxi_tui.engine.files.replay import MAX_STEPS

#: With ``--max-steps 0`` a greedy agent may circle forever; stop where a replay ends (a random
#: Taxi run averages about 2,800 steps), so a file stays a few megabytes at most.
UNLIMITED_CAP = MAX_STEPS


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    parser.add_argument("--agent", choices=AGENTS, default="q",
                        help="who drives: random, q (greedy Q-agent) or epsilon (epsilon-greedy); default q")
    parser.add_argument("--qtable", type=path_arg, metavar="PATH",
                        help=f"Q-table for q/epsilon ({PICKED_OR_TRAINED})")
    parser.add_argument("--epsilon", type=unit_float, default=0.1, metavar="E",
                        help="exploration rate of the epsilon agent (default 0.1)")
    parser.add_argument("--episodes", type=bounded_int(1, 100_000, "episodes"), default=1, metavar="N",
                        help="episodes to record (default 1)")
    add_seed_option(parser)
    parser.add_argument("--state", type=non_negative_int, metavar="N",
                        help="start every episode from this encoded state (e.g. 328)")
    parser.add_argument("--max-steps", type=bounded_int(0, MAX_TIME_LIMIT, "steps"), metavar="N",
                        help="truncate after N steps (default: the env's limit, or 500 where gymnasium sets none; "
                             "0: none, as the tutorial's run)")
    add_env_options(parser)
    parser.add_argument("--out", type=path_arg, metavar="DIR", help="folder for the replays (default: saves folder)")
    add_saves_option(parser)
    parser.epilog = "example: taxi-tui record --agent random --episodes 3 --seed 0"


def run(args: argparse.Namespace) -> int:
    from taxi_tui.cli.qtables import find_or_train_qtable
    from taxi_tui.engine.rl.agents import make_agent
    from taxi_tui.engine.rl.episode import Episode
    from taxi_tui.engine.rl.envs import fresh_seed, make_env
    from taxi_tui.engine.errors import printable
    from taxi_tui.engine.files.replay import replay_from_episode, save_replay
    from taxi_tui.engine.files.saves import saves_dir

    config = env_config(args)
    saves = saves_dir(args.saves)
    out = Path(args.out) if args.out else saves
    refuse_bad_folder(out, "replays", "--out" if args.out else "--saves")
    env = make_env(config)
    qtable = None if args.agent == "random" else find_or_train_qtable(args.qtable, config, saves, args.seed)
    # Episode k of the run uses seed S + k, so every file re-simulates from its own seed.
    base = fresh_seed() if args.seed is None else args.seed
    for k in range(args.episodes):
        seed = base + k
        episode = Episode(config, seed, args.state, args.max_steps, env=env)
        agent = make_agent(args.agent, episode.n_actions, None if qtable is None else qtable.q, seed, args.epsilon)
        while not episode.done and len(episode.history) < UNLIMITED_CAP:
            episode.step(agent.act(episode.state))
        if not episode.done:
            print(f"episode {k + 1} (seed {seed}) stopped after {UNLIMITED_CAP:,} steps without an end",
                  file=sys.stderr)
        replay = replay_from_episode(
            episode, args.agent, qtable,
            epsilon=args.epsilon if args.agent == "epsilon" else None, agent_seed=seed,
        )
        print(printable(save_replay(replay, out)))
    env.close()
    return 0
