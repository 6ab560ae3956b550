"""``taxi-tui class``: a served lesson's class, from outside the app and after the class: who was
there, on which page, following or not, their quiz answers and their best trained table."""

from __future__ import annotations

import argparse
import csv
import io
from pathlib import Path

from taxi_tui.cli.common import add_saves_option, path_arg

#: The CSV's columns: a row per tab.
CSV_COLUMNS = ("id", "role", "name", "page", "following", "connected", "score", "answered", "best_return",
               "best_steps", "best_optimal_share", "best_episodes")


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    add_saves_option(parser)
    parser.add_argument("--json", action="store_true",
                        help='print {"sessions": [...], "questions": [...]} as JSON')
    parser.add_argument("--csv", type=path_arg, metavar="FILE", help="also write a row per tab to FILE (CSV)")
    parser.epilog = ("the class is kept in the saves folder of taxi-tui serve lesson (class.sqlite3). "
                     "example: taxi-tui class --saves saves --csv class.csv")


#: What a spreadsheet reads as the start of a formula, in a cell typed by a student (their name).
FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def spreadsheet_text(cell: object) -> object:
    """``cell`` as a spreadsheet shows it and does not run: a text that would start a formula gets a
    leading apostrophe (numbers stay numbers)."""
    if isinstance(cell, str) and cell.startswith(FORMULA_STARTS):
        return "'" + cell
    return cell


def csv_text(report: dict) -> str:
    """A row per tab (the best table's figures flattened), for a spreadsheet."""
    out = io.StringIO()
    writer = csv.writer(out)
    writer.writerow(CSV_COLUMNS)
    for s in report["sessions"]:
        best = s["best"] or {}
        writer.writerow([spreadsheet_text(cell) for cell in (
            s["id"], s["role"], s["name"], s["page"], s["following"], s["connected"], s["score"],
            len(s["answers"]), best.get("return", ""), best.get("steps", ""),
            best.get("optimal_share", ""), best.get("episodes", ""))])
    return out.getvalue()


def run(args: argparse.Namespace) -> int:
    from taxi_tui.cli.output import print_json, print_table
    from taxi_tui.engine.files.saves import saves_dir
    from taxi_tui.engine.teaching.class_db import read_report
    # Atomic, and a folder that is missing or cannot be written is one line (as for a picture).
    from taxi_tui.export.files import write_text_picture

    report = read_report(saves_dir(args.saves))
    if args.csv is not None:
        write_text_picture(Path(args.csv), csv_text(report))
    if args.json:
        print_json(report)
        return 0
    rows = []
    for s in report["sessions"]:
        best = s["best"]
        rows.append([s["name"] or f"#{s['id']}", s["role"], str(s["page"]), "yes" if s["following"] else "no",
                     "yes" if s["connected"] else "no", f"{s['score']}/{len(s['answers'])}",
                     "" if best is None else f"{best['return']:.2f} in {best['steps']:.1f} steps"])
    print_table("The class", ("Name", "Role", "Page", "Following", "Connected", "Quiz", "Best table"), rows,
                right=(2, 5))
    for q in report["questions"]:
        counts = ", ".join(f"{name} {n}" for name, n in q["counts"].items())
        print(f"question {q['id']} (page {q['page']}, state {q['state']}): {q['answered']} answered: {counts}; "
              f"right: {' or '.join(q['right'])}" + ("" if q["revealed"] else " (not revealed)"))
    return 0
