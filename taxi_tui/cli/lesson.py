"""``taxi-tui lesson``: the guided lesson, page by page beside a live board."""

from __future__ import annotations

import argparse

from taxi_tui.cli.common import add_saves_option, bounded_int, open_app, path_arg


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    parser.add_argument("--pages", type=path_arg, metavar="DIR",
                        help="a folder of your own pages (NN-name.md files; default: the lesson in the package)")
    parser.add_argument("--lesson", choices=("tutorial", "cliff"), default="tutorial",
                        help="which of the package's lessons: the tutorial's Taxi, or chapter 6's cliff (SARSA "
                             "against Q-learning); default tutorial")
    parser.add_argument("--page", type=bounded_int(1, 100, "a page"), default=1, metavar="N",
                        help="start at page N (default 1)")
    add_saves_option(parser)
    parser.epilog = ("PageDown and PageUp (what a presentation clicker sends) turn pages; x opens a page's board "
                     "full screen. example: taxi-tui lesson --pages my-lesson/")


def settings_from_args(args: argparse.Namespace):
    """Check the options and load the pages: the app's settings (before the app is imported).

    Raises:
        LessonError: for pages that cannot be read, or a page the lesson does not have.
    """
    from taxi_tui.engine.teaching.lesson import LessonError, load_pages
    from taxi_tui.engine.files.saves import saves_dir
    from taxi_tui.settings import TeachSettings

    pages = load_pages(args.pages, args.lesson)
    if not 1 <= args.page <= len(pages):
        raise LessonError(f"--page {args.page}: the lesson has pages 1 to {len(pages)}")
    return TeachSettings(saves=saves_dir(args.saves), screen="lesson", pages=tuple(pages), start=args.page - 1)


def run(args: argparse.Namespace) -> int:
    return open_app(settings_from_args(args))
