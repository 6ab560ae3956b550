"""The ``taxi-tui`` command: ``python -m taxi_tui`` or the console script."""

from __future__ import annotations

import sys

from taxi_tui.cli.parser import build_parser, run, with_default_command


def main(argv: list[str] | None = None) -> int:
    """Parse ``argv`` and run the chosen subcommand; returns the exit code."""
    argv = with_default_command(sys.argv[1:] if argv is None else list(argv))
    args = build_parser(argv[0] if argv else None).parse_args(argv)
    return run(args)


if __name__ == "__main__":
    sys.exit(main())
