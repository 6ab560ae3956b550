"""``taxi-tui train``: train a Q-table, print a summary and save it."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from dataclasses import replace

from taxi_tui.cli.common import (
    MAX_EVAL_EPISODES,
    add_env_options,
    add_saves_option,
    add_seed_option,
    bounded_int,
    env_config,
    finite_float,
    float_in,
    path_arg,
    refuse_bad_folder,
    refuse_missing_folder,
    unit_float,
)
from taxi_tui.engine.rl.algorithms import ALGORITHMS, DEFAULT_ALGORITHM
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.qlearning import (
    MAX_ENV_STEPS,
    MAX_EPISODES,
    MAX_PLAN_STEPS,
    MAX_Q_INIT,
    PRESETS,
    TrainConfig,
    default_preset,
    preset,
)
from taxi_tui.engine.rl.schedules import Schedule

SCHEDULE_HELP = "constant, linear:END[:EPISODES] or exp:RATE[:FLOOR]"


def add_hyperparameter_options(parser: argparse.ArgumentParser, default_help: str = "the env's own: fast on "
                               "Taxi, taxi-rainy in the rain, frozenlake, frozenlake-8x8, cliffwalking-slippery") -> None:
    """Options that build a TrainConfig from a preset (shared with ``learn``)."""
    parser.add_argument("--preset", metavar="NAME",
                        help=f"starting point: {', '.join(PRESETS)} (default {default_help})")
    parser.add_argument("--episodes", type=bounded_int(1, MAX_EPISODES, "episodes"), metavar="N",
                        help=f"training episodes (1 to {MAX_EPISODES:,})")
    for name in ("alpha", "gamma", "epsilon"):
        parser.add_argument(f"--{name}", type=unit_float, metavar=name[0].upper(), help=f"start value of {name}")
        parser.add_argument(f"--{name}-decay", metavar="SPEC", help=f"{name} schedule per episode: {SCHEDULE_HELP}")
    parser.add_argument("--q-init", type=finite_float, metavar="V", help="initial Q value (optimistic start > 0)")
    add_algorithm_option(parser, None)
    add_planning_options(parser)


def add_planning_options(parser: argparse.ArgumentParser) -> None:
    """The planners' options (dyna-q, prioritized-sweeping) and ``--env-steps``, shared with ``search``."""
    parser.add_argument("--env-steps", type=bounded_int(1, MAX_ENV_STEPS, "env steps"), metavar="N",
                        help="stop after N real env steps (the episode under way ends there)")
    parser.add_argument("--plan-steps", type=bounded_int(0, MAX_PLAN_STEPS, "planning steps"), metavar="N",
                        help="planning updates per real step (prioritized sweeping: at most N)")
    parser.add_argument("--threshold", type=float_in(0.0, MAX_Q_INIT), metavar="X",
                        help="prioritized sweeping queues a pair whose value would change by more than X")
    parser.add_argument("--optimism", type=finite_float, metavar="V",
                        help="the planners value every pair not tried yet at V (R-max-like exploration)")


def planning_changes(args: argparse.Namespace) -> dict:
    """The config fields the planning options set."""
    names = ("env_steps", "plan_steps", "threshold", "optimism")
    return {name: getattr(args, name) for name in names if getattr(args, name, None) is not None}


def add_algorithm_option(parser: argparse.ArgumentParser, default: str | None = DEFAULT_ALGORITHM) -> None:
    """``--algorithm``, shared by ``train``, ``learn`` and ``search``; None: the preset's."""
    said = default or f"the preset's: {DEFAULT_ALGORITHM}, prioritized-sweeping for planning"
    parser.add_argument("--algorithm", choices=ALGORITHMS, default=default,
                        help=f"what learns: {', '.join(ALGORITHMS)} (default {said})")


def config_from_args(args: argparse.Namespace, choose: Callable[[EnvConfig], str] = default_preset) -> TrainConfig:
    """The preset named by ``--preset`` (none named: the one ``choose`` picks for the env) with
    the given options replacing its values."""
    env = env_config(args)
    base = preset(args.preset or choose(env), env=env)
    changes: dict = {}
    if args.episodes is not None:
        changes["episodes"] = args.episodes
    for name in ("alpha", "gamma", "epsilon"):
        sched: Schedule = getattr(base, name)
        start = getattr(args, name)
        spec = getattr(args, f"{name}_decay")
        if spec is not None:
            changes[name] = Schedule.parse(sched.start if start is None else start, spec)
        elif start is not None:
            changes[name] = replace(sched, start=start)
    if args.q_init is not None:
        changes["q_init"] = args.q_init
    changes.update(planning_changes(args))
    if args.seed is not None:
        changes["seed"] = args.seed
    if changes:
        changes.setdefault("preset", None if set(changes) - {"seed"} else base.preset)
    # A preset names hyperparameters, whatever learns with them: the algorithm keeps its name.
    return replace(base, algorithm=args.algorithm or base.algorithm, **changes)


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_env_options(parser)
    add_hyperparameter_options(parser)
    add_seed_option(parser)
    parser.add_argument("--trainer", choices=("auto", "bulk", "step"), default="auto",
                        help="bulk: compiled (numba); step: one env.step at a time; auto picks bulk when it can")
    parser.add_argument("--out", type=path_arg, metavar="PATH", help="where to save the .npz (default: saves folder)")
    parser.add_argument("--eval-episodes", type=bounded_int(0, MAX_EVAL_EPISODES, "episodes"), default=100, metavar="N",
                        help=f"greedy evaluation episodes after training (default 100, at most {MAX_EVAL_EPISODES:,})")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    add_saves_option(parser)
    parser.epilog = "example: taxi-tui train --preset tutorial --seed 0"


def refuse_bad_target(path) -> None:
    """A device or a FIFO as ``--out`` is refused before training, not after it."""
    from taxi_tui.engine.errors import SaveError, printable
    from taxi_tui.engine.files.atomic import NotAFileTarget, check_target

    try:
        check_target(path)
    except NotAFileTarget as exc:
        raise SaveError(f"cannot write {printable(path)}: {exc.strerror}") from None


def run(args: argparse.Namespace) -> int:
    from taxi_tui.cli.output import print_pairs, progress
    from taxi_tui.engine.errors import printable
    from taxi_tui.engine.files.saves import saves_dir
    from taxi_tui.engine.tables import summary_rows, summary_title
    from taxi_tui.engine.training import pick_trainer, train_and_save

    config = config_from_args(args)
    saves = saves_dir(args.saves)
    if args.out is not None:
        refuse_bad_target(args.out)
        refuse_missing_folder(args.out, "--out")
    else:
        refuse_bad_folder(saves, "Q-tables", "--saves")
    trainer = pick_trainer(config, args.trainer)
    # A limit on env steps is what ends such a run (its episodes are only a cap): the bar counts them.
    by_steps = config.env_steps is not None
    with progress(f"training ({trainer})", config.env_steps if by_steps else config.episodes, args.quiet) as update:
        trained = train_and_save(
            config, saves, trainer=trainer, eval_episodes=args.eval_episodes, path=args.out,
            on_progress=lambda p: update(p.env_steps if by_steps else p.episodes_done,
                                         f"{p.episodes_done:,} episodes" if by_steps else f"{p.env_steps:,} steps"),
        )
    print_pairs(summary_title(trained), summary_rows(trained))
    print(f"saved {printable(trained.path)}")
    return 0
