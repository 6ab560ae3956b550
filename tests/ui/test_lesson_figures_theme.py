"""The hyper-parameter page names each run in its line's colour, in the theme shown (a page built
in one theme and shown in another kept the old theme's colours: a snapshot caught it)."""

from __future__ import annotations

from textual.app import App
from textual.widgets import Static

from taxi_tui.theme import HIGH_CONTRAST
from taxi_tui.widgets.curves_plot import RunsPlot
from taxi_tui.widgets.lesson_figures import HyperFigures


def names_colours(app) -> list[str]:
    table = app.query_one(".lesson-figures", Static).content
    return [cell.style for cell in table.columns[0].cells]


async def test_the_runs_legend_follows_a_theme_change(lesson_materials):
    runs = lesson_materials.hyper

    class Figures(App):
        def compose(self):
            yield HyperFigures(runs, 7.93)

    app = Figures()
    app.register_theme(HIGH_CONTRAST)
    async with app.run_test(size=(100, 30)) as pilot:
        app.theme = "taxi-high-contrast"
        await pilot.pause()
        before = names_colours(app)
        app.theme = "textual-dark"
        await pilot.pause()
        dark = RunsPlot.colours_of(app.theme_variables, len(runs))
        assert before != dark
        assert names_colours(app) == dark
