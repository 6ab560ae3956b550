"""Builds the argument parser from the subcommand modules and runs the chosen one."""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
from typing import NoReturn

from taxi_tui import __version__
from taxi_tui.engine.errors import TaxiTuiError, Terminated, ending_signals, printable

#: Subcommand name -> (module under taxi_tui.cli, one-line help). Modules import lazily, so
#: ``taxi-tui --help`` and the app's start stay fast.
COMMANDS: dict[str, tuple[str, str]] = {
    "play": ("play", "drive the taxi yourself (the default)"),
    "watch": ("play", "watch a random or Q-learning agent drive"),
    "replay": ("replay", "open a recorded episode in the replay viewer"),
    "learn": ("learn", "watch Q-learning learn, one update at a time, every number shown"),
    "lesson": ("lesson", "a guided lesson to click through, each page beside a live board"),
    "compare": ("compare", "the random agent and the Q-agent side by side, the tutorial's table filling in"),
    "curves": ("curves", "saved runs compared by their learning curves"),
    "quiz": ("quiz", "what would the agent do? guess the trained agent's action, see its Q-values"),
    "serve": ("serve", "serve the app to browsers, a session per tab: the classroom (taxi-tui[serve])"),
    "class": ("class_report", "a served lesson's class: pages, following, quiz answers, best tables (text, JSON, CSV)"),
    "train": ("train", "train a Q-table and save it"),
    "policy": ("policy", "print a Q-table's greedy policy and values on the grid (text or JSON)"),
    "eval": ("evaluate", "compare a random agent with a Q-table (the tutorial's table)"),
    "search": ("search", "grid search over alpha, gamma and epsilon"),
    "record": ("record", "record episodes of an agent to replay files"),
    "bench": ("bench", "benchmark the compiled trainer against the tutorial's loop"),
}


#: Options of the top level itself; any other option before a command belongs to ``play``.
TOP_LEVEL_OPTIONS = ("-h", "--help", "--version")


class OneLineParser(argparse.ArgumentParser):
    """Reports bad arguments in one line on stderr, exit code 2, no usage dump."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {printable(message)} (see --help)\n")


def with_default_command(argv: list[str]) -> list[str]:
    """``taxi-tui --state 328`` means ``taxi-tui play --state 328``: play is the default command."""
    if argv and argv[0].startswith("-") and argv[0].split("=")[0] not in TOP_LEVEL_OPTIONS:
        return ["play", *argv]
    if argv and argv[0] in COMMANDS:
        # A command may fill in its own default (serve: the command each tab runs).
        fill = getattr(_module(COMMANDS[argv[0]][0]), "with_defaults", None)
        if fill is not None:
            return [argv[0], *fill(argv[1:])]
    return argv


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The ``taxi-tui`` parser; ``command``: fill in only that command's options.

    Every command is listed either way, but only the one being run imports its module (and what
    that needs): ``taxi-tui play`` does not load the trainer, the search or the replay format
    before its first frame. None (or an unknown name) fills in every command's, as ``--help`` shows.
    """
    parser = OneLineParser(
        prog="taxi-tui",
        description="Tabular Q-learning on gymnasium's Taxi: play, watch, train, evaluate, replay.",
        epilog="Run 'taxi-tui COMMAND --help' for a command's options. With no command, 'play' starts.",
    )
    parser.add_argument("--version", action="version", version=f"taxi-tui {__version__}")
    subs = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for name, (module, help_text) in COMMANDS.items():
        sub = subs.add_parser(name, help=help_text, description=help_text[0].upper() + help_text[1:] + ".")
        if command not in COMMANDS or name == command:
            _module(module).add_arguments(sub, name)
    return parser


def settings_for(argv: list[str]):
    """What ``taxi-tui ARGV`` would start, parsed and checked as the command itself does before its
    app starts (and without starting it): the app's settings. ``taxi-tui serve`` checks each tab's
    command with it once, so a mistake shows at start and not in every tab.

    Raises:
        SystemExit: for arguments the command does not take (argparse, one line on stderr).
        TaxiTuiError: for values its checks refuse.
    """
    args = build_parser(argv[0]).parse_args(argv)
    return _module(COMMANDS[args.command][0]).settings_from_args(args)


def _module(name: str):
    return importlib.import_module(f"taxi_tui.cli.{name}")


def run(args: argparse.Namespace) -> int:
    """Run the subcommand in ``args``; project errors become one line on stderr and exit 2.

    Output piped into a program that stops reading (``| head``) ends the command quietly, and
    SIGTERM cleans up as Ctrl-C does (worker processes stopped, the terminal restored).
    """
    if args.command is None:
        args = build_parser("play").parse_args(["play"])
    module, _ = COMMANDS[args.command]
    previous = {signum: signal.signal(signum, _terminate) for signum in ending_signals()}
    try:
        return int(_module(module).run(args) or 0)
    except TaxiTuiError as exc:
        print(f"taxi-tui {args.command}: error: {printable(exc)}", file=sys.stderr)
        return 2
    except Terminated as exc:
        print(f"taxi-tui {args.command}: terminated", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print(f"taxi-tui {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        _quiet_stdout()
        return 0
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)


def _terminate(signum, frame) -> NoReturn:
    raise Terminated(signum)


def _quiet_stdout() -> None:
    """The reader of stdout has gone: send what is left to /dev/null, so the exit flush cannot fail."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
