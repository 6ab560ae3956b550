"""``taxi-tui serve``: the app in students' browsers, each tab its own session (textual-serve)."""

from __future__ import annotations

import argparse
import contextlib
import io
import re
import sys
from urllib.parse import urlsplit

from taxi_tui.cli.common import add_saves_option, bounded_int

#: The commands a classroom can be served (the interactive ones).
SERVED = ("play", "watch", "learn", "lesson", "compare", "quiz", "curves")
CODE = re.compile(r"[A-Za-z0-9_-]{4,64}")
#: serve's own options that take a value (the rest of the line belongs to the served command).
VALUED = ("--host", "--port", "--public-url", "--code", "--max-sessions", "--saves")


def with_defaults(args: list[str]) -> list[str]:
    """``serve --seed 3`` means ``serve play --seed 3``: play's options without the word, as for
    ``taxi-tui`` alone."""
    i = 0
    while i < len(args):
        name, has_value, _ = args[i].partition("=")
        if name in VALUED:
            i += 1 if has_value else 2
        elif name.startswith("-") and name not in ("-h", "--help"):
            return [*args[:i], "play", *args[i:]]
        else:
            break
    return args


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default 127.0.0.1, this machine only; 0.0.0.0 opens it to "
                             "the network and turns the join code on)")
    parser.add_argument("--port", type=bounded_int(1, 65535, "a port"), default=8000, help="port (default 8000)")
    parser.add_argument("--public-url", metavar="URL",
                        help="the address students open, if not http://HOST:PORT (e.g. behind a reverse proxy)")
    parser.add_argument("--code", metavar="CODE",
                        help="the join code (4-64 letters, digits, - or _; default: a random one off loopback, "
                             "none on loopback); a browser without it gets 403")
    parser.add_argument("--max-sessions", type=bounded_int(1, 500, "sessions"), default=60, metavar="N",
                        help="browser tabs at once (default 60)")
    add_saves_option(parser)
    parser.add_argument("served", nargs="?", default="play", choices=SERVED, metavar="COMMAND",
                        help=f"what each tab runs: {', '.join(SERVED)} (default play)")
    parser.add_argument("args", nargs=argparse.REMAINDER, metavar="...",
                        help="that command's options (taxi-tui COMMAND --help lists them)")
    parser.epilog = ("example: taxi-tui serve lesson (this machine only); "
                     "taxi-tui serve --host 0.0.0.0 watch --agent q (the classroom, with a join code)")


def child_argv(command: str, args: list[str], saves) -> list[str]:
    """The command each session runs: checked now, so a mistake shows here and not in every tab.

    Raises:
        TaxiTuiError: for options the command does not take, or a --saves of its own.
    """
    from taxi_tui.cli.parser import build_parser
    from taxi_tui.engine.errors import TaxiTuiError

    if any(a == "--saves" or a.startswith("--saves=") for a in args):
        raise TaxiTuiError("give --saves before the command: every session uses the server's saves folder")
    misplaced = [a.partition("=")[0] for a in args if a.partition("=")[0] in VALUED]
    if misplaced:
        raise TaxiTuiError(f"give serve's own {misplaced[0]} before the command ({command}): after it, "
                           "options are the command's")
    said = io.StringIO()
    try:
        with contextlib.redirect_stderr(said), contextlib.redirect_stdout(io.StringIO()):
            build_parser().parse_args([command, *args])
    except SystemExit:
        # argparse's own words, in the one line the command line allows.
        reason = (said.getvalue().strip().splitlines() or [""])[-1].partition("error: ")[2].removesuffix(" (see --help)")
        raise TaxiTuiError(f"taxi-tui {command} does not take {' '.join(args)!r}: {reason or 'see --help'} "
                           f"(see taxi-tui {command} --help)") from None
    return [sys.executable, "-m", "taxi_tui", command, *args, "--saves", str(saves)]


def join_code(args: argparse.Namespace, loopback: bool) -> str | None:
    from taxi_tui.classroom import new_code
    from taxi_tui.engine.errors import TaxiTuiError

    if args.code is not None:
        if not CODE.fullmatch(args.code):
            raise TaxiTuiError("--code: use 4 to 64 letters, digits, - or _")
        return args.code
    return None if loopback else new_code()


def run(args: argparse.Namespace) -> int:
    from taxi_tui.engine.errors import TaxiTuiError
    from taxi_tui.engine.files.saves import saves_dir

    try:
        from taxi_tui.classroom import ClassroomServer, describe
    except ImportError as exc:
        raise TaxiTuiError(f"serving needs textual-serve ({exc.name} is missing): pip install 'taxi-tui[serve]'") \
            from None
    saves = saves_dir(args.saves).resolve()
    argv = child_argv(args.served, args.args, saves)
    loopback = only_this_machine(args.host, args.public_url)
    server = ClassroomServer(argv, host=args.host, port=args.port, code=join_code(args, loopback),
                             public_url=args.public_url or default_url(args.host, args.port),
                             title=f"taxi-tui {args.served}", max_sessions=args.max_sessions)
    for line in describe(server):
        print(line, flush=True)
    try:
        server.serve()
    except OSError as exc:
        raise TaxiTuiError(f"cannot serve on {args.host}:{args.port}: {exc.strerror or exc}") from None
    return 0


def only_this_machine(host: str, public_url: str | None) -> bool:
    """Whether only this machine can reach the server. Behind a reverse proxy the host is loopback but
    the students are not: the address they open decides too."""
    from taxi_tui.classroom import is_loopback

    return is_loopback(host) and (public_url is None or is_loopback(urlsplit(public_url).hostname or ""))


def default_url(host: str, port: int) -> str:
    """``http://HOST:PORT``, with this machine's address on the network for a wildcard host."""
    if host in ("0.0.0.0", "::", ""):
        import socket

        try:
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as probe:
                probe.connect(("10.255.255.255", 1))  # no packet is sent: this picks the outgoing interface
                host = probe.getsockname()[0]
        except OSError:
            host = socket.gethostname()
    return f"http://{host}:{port}" if ":" not in host else f"http://[{host}]:{port}"
