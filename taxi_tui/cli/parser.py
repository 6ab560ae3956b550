"""Builds the argument parser from the subcommand modules and runs the chosen one."""

from __future__ import annotations

import argparse
import importlib
import sys
from typing import NoReturn

from taxi_tui import __version__
from taxi_tui.engine.errors import TaxiTuiError

#: Subcommand name -> (module under taxi_tui.cli, one-line help). Modules import lazily, so
#: ``taxi-tui --help`` and the app's start stay fast.
COMMANDS: dict[str, tuple[str, str]] = {
    "play": ("play", "drive the taxi yourself (the default)"),
    "watch": ("play", "watch a random or Q-learning agent drive"),
    "replay": ("replay", "open a recorded episode in the replay viewer"),
    "train": ("train", "train a Q-table and save it"),
    "eval": ("evaluate", "compare a random agent with a Q-table (the tutorial's table)"),
    "search": ("search", "grid search over alpha, gamma and epsilon"),
    "record": ("record", "record episodes of an agent to replay files"),
    "bench": ("bench", "benchmark the compiled trainer against the tutorial's loop"),
}


class OneLineParser(argparse.ArgumentParser):
    """Reports bad arguments in one line on stderr, exit code 2, no usage dump."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="taxi-tui",
        description="Tabular Q-learning on gymnasium's Taxi: play, watch, train, evaluate, replay.",
        epilog="Run 'taxi-tui COMMAND --help' for a command's options. With no command, 'play' starts.",
    )
    parser.add_argument("--version", action="version", version=f"taxi-tui {__version__}")
    subs = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for name, (module, help_text) in COMMANDS.items():
        sub = subs.add_parser(name, help=help_text, description=help_text[0].upper() + help_text[1:] + ".")
        _module(module).add_arguments(sub, name)
    return parser


def _module(name: str):
    return importlib.import_module(f"taxi_tui.cli.{name}")


def run(args: argparse.Namespace) -> int:
    """Run the subcommand in ``args``; project errors become one line on stderr and exit 2."""
    if args.command is None:
        args = build_parser().parse_args(["play"])
    module, _ = COMMANDS[args.command]
    try:
        return int(_module(module).run(args) or 0)
    except TaxiTuiError as exc:
        print(f"taxi-tui {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"taxi-tui {args.command}: interrupted", file=sys.stderr)
        return 130
