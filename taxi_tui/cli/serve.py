"""``taxi-tui serve``: the app in students' browsers, each tab its own session (textual-serve)."""

from __future__ import annotations

import argparse
import contextlib
import io
import os
import sys
from urllib.parse import urlsplit

from taxi_tui.cli.common import add_saves_option, bounded_int, path_arg

#: The commands a classroom can be served (the interactive ones).
SERVED = ("play", "watch", "learn", "lesson", "compare", "quiz", "curves")
#: serve's own options that take a value (the rest of the line belongs to the served command).
VALUED = ("--host", "--port", "--public-url", "--code", "--code-file", "--teacher-code", "--teacher-code-file",
          "--max-sessions", "--session-files", "--session-mb", "--saves")
#: The longest code file read (a code is at most 64 characters; a line or two of slack).
CODE_FILE_BYTES = 1024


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
    codes = parser.add_mutually_exclusive_group()
    codes.add_argument("--code", metavar="CODE",
                       help="the join code (4-64 letters, digits, - or _; default: $TAXI_TUI_CODE, or a random "
                            "one off loopback, none on loopback); a browser without it gets 403")
    codes.add_argument("--code-file", type=path_arg, metavar="PATH",
                       help="read the join code from this file (its first line), so it does not show in ps")
    teacher = parser.add_mutually_exclusive_group()
    teacher.add_argument("--teacher-code", metavar="CODE",
                         help="the presenter's code, separate from the join code (default: $TAXI_TUI_TEACHER_CODE, "
                              "else a random one, printed at start); URL/?teacher=CODE opens the presenter's lesson")
    teacher.add_argument("--teacher-code-file", type=path_arg, metavar="PATH",
                         help="read the teacher code from this file (its first line)")
    parser.add_argument("--max-sessions", type=bounded_int(1, 500, "sessions"), default=60, metavar="N",
                        help="browser tabs at once (default 60)")
    parser.add_argument("--session-files", type=bounded_int(0, 100_000, "files"), default=100, metavar="N",
                        help="files each tab may save into the shared saves folder (default 100)")
    parser.add_argument("--session-mb", type=bounded_int(0, 100_000, "MB"), default=20, metavar="MB",
                        help="megabytes each tab may save into the shared saves folder (default 20)")
    add_saves_option(parser)
    parser.add_argument("served", nargs="?", default="play", choices=SERVED, metavar="COMMAND",
                        help=f"what each tab runs: {', '.join(SERVED)} (default play)")
    parser.add_argument("args", nargs=argparse.REMAINDER, metavar="...",
                        help="that command's options (taxi-tui COMMAND --help lists them)")
    parser.epilog = ("example: taxi-tui serve lesson (this machine only); "
                     "taxi-tui serve --host 0.0.0.0 watch --agent q (the classroom, with a join code)")


def child_argv(command: str, args: list[str], saves) -> list[str]:
    """The command each session runs: checked now, as the command checks itself before its app
    starts, so a mistake shows here once and not as a blank page in every tab.

    Raises:
        TaxiTuiError: for options the command does not take or values it refuses, or a --saves of its own.
    """
    from taxi_tui.cli.parser import settings_for
    from taxi_tui.engine.errors import TaxiTuiError

    if any(a == "--saves" or a.startswith("--saves=") for a in args):
        raise TaxiTuiError("give --saves before the command: every session uses the server's saves folder")
    misplaced = [a.partition("=")[0] for a in args if a.partition("=")[0] in VALUED]
    if misplaced:
        raise TaxiTuiError(f"give serve's own {misplaced[0]} before the command ({command}): after it, "
                           "options are the command's")
    argv = [command, *args, "--saves", str(saves)]
    said = io.StringIO()
    try:
        # What the command says on the way (the table it picked) goes with serve's notes, on stderr:
        # stdout is the banner.
        with contextlib.redirect_stderr(said), contextlib.redirect_stdout(said):
            settings_for(argv)
    except SystemExit:
        # argparse's own words, in the one line the command line allows.
        reason = (said.getvalue().strip().splitlines() or [""])[-1].partition("error: ")[2].removesuffix(" (see --help)")
        raise TaxiTuiError(f"taxi-tui {command} does not take {' '.join(args)!r}: {reason or 'see --help'} "
                           f"(see taxi-tui {command} --help)") from None
    except TaxiTuiError as exc:
        raise TaxiTuiError(f"every tab's taxi-tui {command} would stop at start: {exc}") from None
    except Exception as exc:  # noqa: BLE001 - whatever would end every tab's app is said here, in one line
        raise TaxiTuiError(f"every tab's taxi-tui {command} would stop at start: {type(exc).__name__}: {exc}") \
            from None
    sys.stderr.write(said.getvalue())
    return [sys.executable, "-m", "taxi_tui", *argv]


def join_code(args: argparse.Namespace, loopback: bool, environ=os.environ) -> str | None:
    """The code given (``--code``, ``--code-file``, ``$TAXI_TUI_CODE``, in that order); else a new
    one off loopback, none on it.

    Raises:
        TaxiTuiError: for a code that is no join code, or a code file that cannot be read.
    """
    from taxi_tui.classroom.codes import CODE_ENV_VAR, new_code

    given = given_code(args.code, getattr(args, "code_file", None), environ, CODE_ENV_VAR, "--code")
    if given is None:
        return None if loopback else new_code()
    return given


def teacher_code(args: argparse.Namespace, join: str | None, environ=os.environ) -> str:
    """The teacher code given (see :func:`given_teacher_code`), else a new one: always one."""
    from taxi_tui.classroom.codes import new_code

    return given_teacher_code(args, join, environ) or new_code()


def given_teacher_code(args: argparse.Namespace, join: str | None, environ=os.environ) -> str | None:
    """The teacher code given (``--teacher-code``, its file, ``$TAXI_TUI_TEACHER_CODE``), or None;
    never the join code (a student must not become the presenter).

    Raises:
        TaxiTuiError: for a code that is no code, or one equal to the join code.
    """
    from taxi_tui.classroom.codes import TEACHER_ENV_VAR
    from taxi_tui.engine.errors import TaxiTuiError

    given = given_code(getattr(args, "teacher_code", None), getattr(args, "teacher_code_file", None), environ,
                       TEACHER_ENV_VAR, "--teacher-code")
    if given is not None and given == join:
        raise TaxiTuiError("--teacher-code: use a code other than the join code (every student has that one)")
    return given


def given_code(flag: str | None, code_file, environ, variable: str, where: str) -> str | None:
    """A code from the option ``where``, its ``-file`` or ``$variable``, checked; None when none is given."""
    from taxi_tui.classroom.codes import is_code
    from taxi_tui.engine.errors import TaxiTuiError

    given = flag
    if code_file is not None:
        given, where = read_code_file(code_file, where + "-file"), where + "-file"
    elif given is None and environ.get(variable):
        given, where = environ[variable].strip(), f"${variable}"
    if given is not None and not is_code(given):
        raise TaxiTuiError(f"{where}: use 4 to 64 letters, digits, - or _")
    return given


def read_code_file(path, option: str = "--code-file") -> str:
    """The first line of ``path``, stripped (read bounded: a code file is a line)."""
    from taxi_tui.engine.errors import TaxiTuiError, printable
    from taxi_tui.engine.files.reading import FileProblem, read_bounded

    try:
        raw = read_bounded(path, CODE_FILE_BYTES)
    except FileProblem as exc:
        raise TaxiTuiError(f"{option} {printable(path)}: cannot read: {exc}") from None
    lines = raw.decode("utf-8", "replace").splitlines()
    return lines[0].strip() if lines else ""


def run(args: argparse.Namespace) -> int:
    from taxi_tui.engine.errors import TaxiTuiError
    from taxi_tui.engine.files.quota import Quota
    from taxi_tui.engine.files.saves import saves_dir
    from taxi_tui.classroom.codes import new_code

    try:
        from taxi_tui.classroom.server import ClassroomServer, describe
    except ImportError as exc:
        raise TaxiTuiError(f"serving needs textual-serve ({exc.name} is missing): pip install 'taxi-tui[serve]'") \
            from None
    saves = saves_dir(args.saves).resolve()
    argv = child_argv(args.served, args.args, saves)
    loopback = only_this_machine(args.host, args.public_url)
    code = join_code(args, loopback)
    # The class (a presenter, followers, a quiz) is the lesson's; the other commands serve tabs alone.
    if args.served != "lesson" and (args.teacher_code or args.teacher_code_file):
        raise TaxiTuiError(f"--teacher-code: a class has a presenter in the lesson (serve lesson), not in {args.served}")
    given = given_teacher_code(args, code) if args.served == "lesson" else None
    teacher = (given or new_code()) if args.served == "lesson" else None
    server = ClassroomServer(argv, host=args.host, port=args.port, code=code, teacher_code=teacher, saves=saves,
                             public_url=args.public_url or default_url(args.host, args.port),
                             title=f"taxi-tui {args.served}", max_sessions=args.max_sessions,
                             quota=Quota(files=args.session_files, bytes=args.session_mb * 1_000_000))
    for line in describe(server, teacher_code_given=given is not None):
        print(line, flush=True)
    try:
        server.serve()
    except OSError as exc:
        raise TaxiTuiError(f"cannot serve on {args.host}:{args.port}: {exc.strerror or exc}") from None
    return 0


def only_this_machine(host: str, public_url: str | None) -> bool:
    """Whether only this machine can reach the server. Behind a reverse proxy the host is loopback but
    the students are not: the address they open decides too."""
    from taxi_tui.classroom.hosts import is_loopback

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
