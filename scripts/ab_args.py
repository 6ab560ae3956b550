"""The command line shared by the A/B scripts here: checkouts to compare, and rounds."""

from __future__ import annotations

import argparse
from pathlib import Path


def trees_and_rounds(description: str, argv: list[str] | None = None) -> tuple[list[Path], int]:
    """The checkouts to run ``taxi_tui`` from (each by PYTHONPATH, in turn) and how many rounds."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("trees", nargs="+", type=Path, help="checkouts to run taxi_tui from (PYTHONPATH)")
    parser.add_argument("--rounds", type=int, default=5)
    args = parser.parse_args(argv)
    return [tree.resolve() for tree in args.trees], args.rounds
