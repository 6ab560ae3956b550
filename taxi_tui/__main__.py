"""The ``taxi-tui`` command: ``python -m taxi_tui`` or the console script."""

from __future__ import annotations

import sys

from taxi_tui.cli.parser import build_parser, run, with_default_command


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` and run the chosen subcommand; returns the exit code."""
    argv = with_default_command(sys.argv[1:] if argv is None else list(argv))
    args = build_parser(argv[0] if argv else None).parse_args(argv)
    return run(args)


def entry() -> None:
    """The console script and ``python -m taxi_tui``: :func:`main`, then the process ends without
    the interpreter's teardown when nothing is left to wait for (see
    :func:`~taxi_tui.exit_guard.exit_without_teardown`). Tests call :func:`main`."""
    from taxi_tui.exit_guard import exit_without_teardown

    exit_without_teardown(main())


if __name__ == "__main__":
    entry()
