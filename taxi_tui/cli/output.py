"""What the commands print: rich progress bars and tables on a terminal, plain stable text when
the output is piped (so scripts, ``grep`` and the tests read the same lines every time).
"""

from __future__ import annotations

import contextlib
import json
import sys
from typing import Any, Callable, Iterator, Sequence

from taxi_tui.engine.errors import printable

ProgressFn = Callable[[float, str], None]


def print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, sort_keys=True)
    sys.stdout.write("\n")


@contextlib.contextmanager
def progress(label: str, total: float, quiet: bool = False) -> Iterator[ProgressFn]:
    """A progress bar on stderr (rate, elapsed, remaining) while the block runs; nothing when
    stderr is not a terminal or ``quiet``. Yields ``update(completed, detail)``."""
    if quiet or not sys.stderr.isatty():
        yield lambda completed, detail="": None
        return
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TaskProgressColumn, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)

    columns = (TextColumn("{task.description}"), BarColumn(), TaskProgressColumn(), MofNCompleteColumn(),
               TextColumn("{task.fields[detail]}"), TimeElapsedColumn(), TextColumn("left"), TimeRemainingColumn())
    # The console keeps the stderr of the start: an app run meanwhile (a cast recording the replay
    # viewer) replaces sys.stderr with its own capture, and the bar must not write into it.
    with Progress(*columns, console=Console(file=sys.stderr), transient=False) as bar:
        task = bar.add_task(printable(label), total=total, detail="")
        yield lambda completed, detail="": bar.update(task, completed=completed, detail=printable(detail))


def print_table(title: str, headers: Sequence[str], rows: Sequence[Sequence[str]],
                right: Sequence[int] = (), widths: Sequence[int] | None = None) -> None:
    """A table on stdout: rich on a terminal; else padded plain text, ``widths`` per column."""
    headers = [printable(h) for h in headers]
    rows = [[printable(c) for c in row] for row in rows]
    if sys.stdout.isatty():
        from rich.console import Console
        from rich.table import Table
        from rich.text import Text

        # Cells are data (a student's name, a file's): Text, never read as markup.
        table = Table(title=Text(printable(title)), title_justify="left", header_style="bold")
        for i, head in enumerate(headers):
            table.add_column(Text(head), justify="right" if i in right else "left")
        for row in rows:
            table.add_row(*(Text(c) for c in row))
        Console().print(table)
        return
    widths = widths or [max(len(r[i]) for r in [headers, *rows]) for i in range(len(headers))]

    def line(cells: Sequence[str]) -> str:
        return "  ".join(f"{c:>{w}}" if i in right else f"{c:<{w}}" for i, (c, w) in enumerate(zip(cells, widths)))

    head = line(headers).rstrip()
    print(printable(title))
    print(head)
    print("-" * len(head))
    for row in rows:
        print(line(row).rstrip())


def print_pairs(title: str, pairs: Sequence[tuple[str, str]]) -> None:
    """A title and ``label   value`` lines (the training summary): a rich grid on a terminal."""
    if sys.stdout.isatty():
        from rich.console import Console
        from rich.table import Table
        from rich.text import Text

        table = Table.grid(padding=(0, 2))
        table.add_column(style="bold", no_wrap=True)
        table.add_column()
        for label, value in pairs:
            table.add_row(Text(printable(label)), Text(printable(value)))
        console = Console()
        console.print(printable(title), style="bold", markup=False, highlight=False)
        console.print(table)
        return
    print(printable(title))
    width = max((len(label) for label, _ in pairs), default=0) + 2
    for label, value in pairs:
        print(f"  {printable(label).ljust(width)} {printable(value)}")
