"""``taxi-tui play`` (you drive) and ``taxi-tui watch`` (an agent drives): open the app.

Textual is imported only in :func:`run`, so ``taxi-tui --help`` stays fast; numba is imported only
if a Q-table has to be trained on the spot. On the default Taxi with no table to pick, numpy and
gymnasium are not imported here either: the app draws its first frame first, then makes the env.
"""

from __future__ import annotations

import argparse


from taxi_tui.cli.common import (
    add_env_options, add_saves_option, add_seed_option, bounded_int, env_config, float_in, non_negative_int,
    path_arg, unit_float,
)
from taxi_tui.engine.errors import EnvError
from taxi_tui.engine.rl.agents import AGENTS
from taxi_tui.engine.rl.env_facts import known_facts
from taxi_tui.engine.rl.envs import MAX_TIME_LIMIT, fresh_seed


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    """Options of ``play`` and ``watch`` (``watch`` adds the agent and its speed)."""
    if name == "watch":
        parser.add_argument("--agent", choices=AGENTS, default="q",
                            help="who drives: random, q (greedy Q-agent) or epsilon (epsilon-greedy); default q")
        parser.add_argument("--speed", type=float_in(0.1, 1000, "steps per second"), default=5.0, metavar="STEPS_PER_S",
                            help="playback speed in steps per second (default 5; + and - change it)")
        parser.add_argument("--epsilon", type=unit_float, default=0.1, metavar="E",
                            help="exploration rate of the epsilon agent (default 0.1)")
    parser.add_argument("--qtable", type=path_arg, metavar="PATH",
                        help="Q-table for the Q-agent and the Q-values panel "
                             "(default: the best-evaluated in the saves folder; watch --agent q trains one if none)")
    add_env_options(parser)
    add_seed_option(parser)
    parser.add_argument("--state", type=non_negative_int, metavar="N",
                        help="start the first episode from this encoded state (328: the tutorial's illustration)")
    parser.add_argument("--max-steps", type=bounded_int(0, MAX_TIME_LIMIT, "steps"), metavar="N",
                        help="truncate after N steps (default: the env's limit, or the app's own 500 where "
                             "gymnasium sets none, as for CliffWalking; 0: none, as the tutorial's run)")
    parser.add_argument("--record", action="store_true", help="save every episode as a replay file")
    add_saves_option(parser)
    parser.epilog = (
        "example: taxi-tui watch --agent random --state 328 --max-steps 0 --speed 60"
        if name == "watch" else "example: taxi-tui play --state 328 --seed 0"
    )


def settings_from_args(args: argparse.Namespace):
    """Check the options and turn them into the app's settings.

    Raises:
        TaxiTuiError: for an unknown env, a bad state or an unusable Q-table.
    """
    from taxi_tui.engine.files.saves import list_qtables, saves_dir
    from taxi_tui.settings import PlaySettings

    config = env_config(args)
    saves = saves_dir(args.saves)
    facts = known_facts(config)
    if facts is not None and args.qtable is None and not list_qtables(saves):
        # The default Taxi with no table to pick: checked without numpy and gymnasium, which load
        # after the app's first frame.
        if args.state is not None and not 0 <= args.state < facts.states:
            raise EnvError(f"state {args.state} is out of range 0..{facts.states - 1}")
        pick = qtable = None
    else:
        pick, qtable = _pick_qtable(args, config, saves)
    watching = args.command == "watch"
    seed = fresh_seed() if args.seed is None else args.seed
    return PlaySettings(
        env=config,
        seed=seed,
        start_state=args.state,
        driver=args.agent if watching else "human",
        qtable=qtable,
        saves=saves,
        speed=args.speed if watching else 5.0,
        autoplay=watching,
        record=args.record,
        max_steps=args.max_steps,
        epsilon=getattr(args, "epsilon", 0.1),
        qtable_note=pick.describe(config) if pick is not None and pick.table is not None else "",
    )


def _pick_qtable(args: argparse.Namespace, config, saves):
    """Check the env and the start state on the env itself; the table asked for, else the best in
    ``saves`` (said on stderr): (the pick, or None when asked for; the table)."""
    from taxi_tui.cli.qtables import find_qtable, report
    from taxi_tui.engine.files.saves import pick_qtable
    from taxi_tui.engine.rl.envs import decode_state, make_env, space_sizes

    env = make_env(config)
    if args.state is not None:
        decode_state(env, args.state)
    env.close()
    if args.qtable is not None:
        return None, find_qtable(args.qtable, config, saves)
    pick = pick_qtable(saves, config, space_sizes(config))
    report(pick, config)
    return pick, pick.table


def run(args: argparse.Namespace) -> int:
    """Open the app; returns its exit code."""
    settings = settings_from_args(args)
    from taxi_tui.app import TaxiApp

    app = TaxiApp(settings)
    app.run()
    return app.return_code or 0
