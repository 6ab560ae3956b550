"""Options shared by several subcommands, and helpers to turn them into engine objects."""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import Callable

from taxi_tui.engine.rl.envs import DEFAULT_ENV_ID, MAX_USER_SEED, EnvConfig, make_env, parse_env_args
from taxi_tui.engine.errors import EnvError
from taxi_tui.engine.rl.rewards import RewardError, check_rewards, parse_reward_args, reward_help


def non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {value}")
    return value


def positive_int(text: str) -> int:
    value = non_negative_int(text)
    if value == 0:
        raise argparse.ArgumentTypeError("expected a number >= 1, got 0")
    return value


def float_in(low: float, high: float, unit: str = "") -> Callable[[str], float]:
    """An argparse type: a number within [low, high] (``unit`` names it in the error)."""
    suffix = f" {unit}" if unit else ""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a number{suffix}, got {text!r}") from None
        if not low <= value <= high:  # also refuses nan
            raise argparse.ArgumentTypeError(f"expected a number within [{low:g}, {high:g}]{suffix}, got {value:g}")
        return value

    return parse


unit_float = float_in(0.0, 1.0)


def finite_float(text: str) -> float:
    """An argparse type: any finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def add_env_options(parser: argparse.ArgumentParser) -> None:
    """``--env ID``, repeatable ``--env-arg KEY=VALUE`` and repeatable ``--reward NAME=VALUE``."""
    parser.add_argument("--env", default=DEFAULT_ENV_ID, metavar="ID",
                        help=f"gymnasium id (default {DEFAULT_ENV_ID}; also FrozenLake-v1, CliffWalking-v1)")
    parser.add_argument("--env-arg", action="append", default=[], metavar="KEY=VALUE",
                        help="env keyword argument, repeatable (e.g. is_rainy=true, map_name=8x8; desc=FILE: "
                             "a FrozenLake map, a text file of rows of S F H G, or the rows inline: desc=SFF,FHF,FFG)")
    parser.add_argument("--reward", action="append", default=[], metavar="NAME=VALUE",
                        help=f"change a reward, repeatable (e.g. step=0); the names are {reward_help()}")


def bounded_int(low: int, high: int, what: str = "") -> Callable[[str], int]:
    """An argparse type: a whole number within [low, high], refused before anything is allocated."""

    def parse(text: str) -> int:
        value = non_negative_int(text) if low >= 0 else int(text)
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"expected {what or 'a number'} within {low:,}..{high:,}, got {value:,}")
        return value

    return parse


def seed_arg(text: str) -> int:
    return bounded_int(0, MAX_USER_SEED, "a seed")(text)


def add_seed_option(parser: argparse.ArgumentParser, default: int | None = None) -> None:
    parser.add_argument("--seed", type=seed_arg, default=default, metavar="S",
                        help="seed for a reproducible run" + (f" (default {default})" if default is not None else ""))


#: What a command that needs a table takes when it is given none.
#: Evaluation episodes per agent: the random agent without a limit is slow (about 3 s per 100).
MAX_EVAL_EPISODES = 100_000
PICKED_OR_TRAINED = "default: the best-evaluated in the saves folder, trained if none"


def add_table_options(parser: argparse.ArgumentParser, what: str, max_episodes: int, unit: str = "per agent") -> None:
    """``--qtable`` (``what`` it is for), ``--episodes`` (1 to ``max_episodes``, 100 by default) and
    ``--seed`` (0 by default): the options of the commands that evaluate a table."""
    parser.add_argument("--qtable", type=path_arg, metavar="PATH", help=f"{what} ({PICKED_OR_TRAINED})")
    parser.add_argument("--episodes", type=bounded_int(1, max_episodes, "episodes"), default=100, metavar="N",
                        help=f"episodes {unit} (default 100)")
    add_seed_option(parser, default=0)


def add_saves_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--saves", metavar="DIR", default=None,
                        help="saves folder (default $TAXI_TUI_SAVES or ./saves)")


def refuse_bad_folder(folder: Path, what: str, option: str) -> None:
    """A folder for ``what`` (``--out`` or ``--saves``) that exists and is no folder (``/dev/null``,
    a file) is refused before the work, naming what it is: not after it, with the "File exists" a
    write into it gives. A missing one is made by the first save."""
    import os
    import stat

    from taxi_tui.engine.errors import SaveError, printable
    from taxi_tui.engine.files.reading import file_kind

    try:
        mode = os.stat(folder).st_mode
    except OSError:
        return  # missing: made by the first save (which says what else is wrong)
    if stat.S_ISDIR(mode):
        return
    kind = "a regular file" if stat.S_ISREG(mode) else file_kind(mode)
    raise SaveError(f"cannot write {what} into {printable(folder)}: it is {kind}, not a folder "
                    f"({option} names the folder for the {what})")


def refuse_missing_folder(path: Path, option: str) -> None:
    """A file ``path`` (``--out``) whose folder does not exist is refused: a typo in it had made the
    folders it named."""
    from taxi_tui.engine.errors import SaveError, printable

    parent = Path(path).expanduser().parent
    if not parent.is_dir():
        raise SaveError(f"cannot write {printable(path)}: its folder {printable(parent)} does not exist "
                        f"({option} names a file in a folder that exists)")


def env_config(args: argparse.Namespace) -> EnvConfig:
    """The EnvConfig named by ``--env``, ``--env-arg`` and ``--reward``, checked whole: every
    command that takes them refuses a bad one here, before any table is read or app started.

    Raises:
        EnvError: for a pair that does not parse, an env that cannot be made (unknown, not
            tabular, an argument it does not take or cannot use) or rewards it does not have.
    """
    try:
        rewards = parse_reward_args(getattr(args, "reward", []))
    except RewardError as exc:
        raise EnvError(str(exc)) from None
    config = EnvConfig(id=args.env, kwargs=parse_env_args(args.env_arg), rewards=rewards)
    try:
        check_rewards(config.family, config.rewards)
    except RewardError as exc:
        raise EnvError(f"{config.id}: {exc}") from None
    from taxi_tui.engine.rl.env_facts import known_facts

    if known_facts(config) is None:  # the default Taxi is known to be made; play draws it before gymnasium loads
        make_env(config).close()  # what making it refuses, refused now
    return config


def path_arg(text: str) -> Path:
    from taxi_tui.engine.files.saves import expand_home
    from taxi_tui.engine.errors import TaxiTuiError

    try:
        return expand_home(text)
    except TaxiTuiError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def open_app(settings) -> int:
    """Run the app with ``settings`` (made and checked by the command first); its exit code."""
    from taxi_tui.app import TaxiApp

    app = TaxiApp(settings)
    app.run()
    return app.return_code or 0


def add_theme_option(parser: argparse.ArgumentParser) -> None:
    """``--theme``: the colours of an exported picture (checked by :mod:`taxi_tui.export.palette`,
    so that parsing does not load Textual's themes)."""
    parser.add_argument("--theme", default="textual-dark", metavar="NAME",
                        help="the colours of an exported picture: textual-dark (default), textual-light, "
                             "taxi-high-contrast (for projectors) or another of Textual's themes (nord ...)")
