"""A lesson page's text drawn by one LessonText looks as Textual's Markdown draws it: cell for cell,
style for style, for every page the package has and for the lists a teacher may write."""

from __future__ import annotations

import html
import re

import pytest
from textual.app import App, ComposeResult
from textual.containers import Horizontal, VerticalScroll
from textual.widgets import Markdown

from taxi_tui.engine.teaching.lesson import LESSONS, load_pages
from taxi_tui.widgets.lesson_deck import page_text
from taxi_tui.widgets.lesson_text import LessonText, lesson_text

#: Lists a teacher may write beyond the package's: numbered (two digits), nested, loose, with a
#: second paragraph, a hard break and struck-through text.
LISTS = """Before the list, *em* and `code`.

1. one
2. two, long enough to wrap at the narrow width
   - inside, **bold**
   - again
3. three
4. four
5. five
6. six
7. seven
8. eight
9. nine
10. ten

- loose item

  its second paragraph, ~~struck~~

- last\\
  after a hard break
"""
TEXTS = [page_text(page) for lesson in LESSONS for page in load_pages(lesson=lesson)] + [LISTS]


class Side(App):
    """A Markdown and a LessonText of the same text, side by side, as the lesson's column has them."""

    CSS = "VerticalScroll { width: 1fr; } Markdown, LessonText { margin: 0; padding: 0 1; }"

    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text

    def compose(self) -> ComposeResult:
        with Horizontal():
            with VerticalScroll(id="markdown"):
                yield Markdown(self.text, open_links=False)
            with VerticalScroll(id="one"):
                yield lesson_text(self.text)


CELL = re.compile(r'<text class="([^"]*)" x="([\d.]+)" y="[\d.]+" textLength="[\d.]+" clip-path="url\(#[\w-]*line-(\d+)\)">([^<]*)</text>')
RECT = re.compile(r'<rect fill="([^"]*)" x="([\d.]+)" y="([\d.]+)" width="([\d.]+)" height="[\d.]+" shape-rendering')
#: An exported screenshot's cell, in pixels (what Textual's SVG export uses).
CELL_WIDTH, LINE_HEIGHT, TOP = 12.2, 24.65, 1.5


def screen_cells(svg: str, width: int, height: int) -> list[list[list]]:
    """An exported screenshot as rows of [character, its style's class, its background] cells (a blank's
    style left out: it shows its background only)."""
    grid = [[[" ", None, None] for _ in range(width)] for _ in range(height)]
    for fill, x, y, w in RECT.findall(svg):
        row, col = round((float(y) - TOP) / LINE_HEIGHT), round(float(x) / CELL_WIDTH)
        for c in range(col, min(width, col + round(float(w) / CELL_WIDTH))):
            if row < height:
                grid[row][c][2] = fill
    for style, x, row, text in CELL.findall(svg):
        col = round(float(x) / CELL_WIDTH)
        for i, char in enumerate(html.unescape(text).replace("\xa0", " ")):
            if int(row) < height and col + i < width and char != " ":  # a blank shows its background only
                grid[int(row)][col + i][:2] = [char, style]
    return grid


@pytest.mark.parametrize("theme", ["textual-dark", "textual-light"])
@pytest.mark.parametrize("width", [70, 140])
async def test_every_page_is_drawn_as_markdown_draws_it(theme, width):
    for text in TEXTS:
        app = Side(text)
        async with app.run_test(size=(width, 60)) as pilot:
            app.theme = theme
            await pilot.pause()
            one, markdown = app.query_one(LessonText), app.query_one(Markdown)
            assert one.outer_size == markdown.outer_size, text[:40]
            grid = screen_cells(app.export_screenshot(), width, 60)
            half = width // 2
            drawn = "".join(cell[0] for row in grid for cell in row[half:])
            assert len(drawn.replace(" ", "")) > 20  # the screenshot was read (a blank one would agree)
            for y, row in enumerate(grid):
                left, right = row[:half], row[half:half * 2]
                assert left == right, (text[:40], y, "".join(c[0] for c in left), "".join(c[0] for c in right))


def test_a_page_with_more_than_paragraphs_and_lists_is_drawn_by_markdown():
    for text in ("# A heading\n\ntext", "> a quote", "```\ncode\n```", "| a | b |\n|---|---|\n| 1 | 2 |",
                 "a [link](https://example.org)", "see https://example.org", "<b>html</b>", "---"):
        assert isinstance(lesson_text(text), Markdown), text
    assert isinstance(lesson_text(LISTS), LessonText)
