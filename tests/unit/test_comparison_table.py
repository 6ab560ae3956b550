"""The evaluation page's table at the width an 80x24 terminal leaves it: every column whole."""

from __future__ import annotations

from rich.console import Console

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.teaching.comparison import compare
from taxi_tui.widgets.lesson_figures import comparison_table

#: The live side of a lesson page at 80x24 (80 columns less the page's text), less its padding.
NARROW = 44


def drawn(table, width: int) -> str:
    console = Console(width=width, record=True, color_system=None)
    console.print(table)
    return console.export_text()


def test_the_comparison_table_keeps_its_optimum_whole_on_an_80_column_page(optimal_qtable):
    figures = compare(EnvConfig(), optimal_qtable, 3, 0).to_json()
    narrow = drawn(comparison_table(figures), NARROW)
    assert "optimum" in narrow and "7.93" in narrow and "13.07" in narrow, narrow
    assert max(map(len, narrow.splitlines())) <= NARROW
    # Where it fits, the table keeps its edge and padding (every wider picture is as recorded).
    assert any(line.startswith(" measure ") for line in drawn(comparison_table(figures), 90).splitlines())
