"""A lesson page's text, drawn by one widget.

Textual's ``Markdown`` makes a widget of every block (a list item is four; the page of Q-learning
had nineteen), and styling, laying out and drawing them took about a quarter of what a student's
tab spent building a page and turning to it (half, on that page). The package's pages hold only
paragraphs, lists and inline styles; :class:`LessonText` draws those as one piece of text, wrapped
and indented as ``Markdown`` draws them (``tests/ui/test_lesson_text.py`` compares the two cell for
cell). A page with anything else (a heading, a quote, code, a table, a link) is drawn by
``Markdown`` itself (:func:`lesson_text` chooses).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from markdown_it import MarkdownIt
from markdown_it.token import Token
from textual.content import Content, Span
from textual.css.styles import RulesMap
from textual.selection import Selection
from textual.strip import Strip
from textual.style import Style
from textual.visual import RenderOptions, Visual
from textual.widget import Widget
from textual.widgets import Markdown

#: The blocks :class:`LessonText` draws, and what it draws inside them (any other token: ``Markdown``).
BLOCK_TOKENS = frozenset({"paragraph_open", "paragraph_close", "bullet_list_open", "bullet_list_close",
                          "ordered_list_open", "ordered_list_close", "list_item_open", "list_item_close",
                          "inline"})
INLINE_TOKENS = frozenset({"text", "softbreak", "hardbreak", "code_inline", "em_open", "em_close",
                           "strong_open", "strong_close", "s_open", "s_close"})
#: The inline styles, as the component classes that style them.
INLINE_STYLES = {"code_inline": ".lesson-text--code", "em_open": ".lesson-text--em",
                 "strong_open": ".lesson-text--strong", "s_open": ".lesson-text--s"}
BULLET_STYLE = ".lesson-text--bullet"


@dataclass(frozen=True)
class Block:
    """A paragraph, after the bullets of the list items it is in (``first``, on its first line; blanks
    as wide on the others); None stands for the blank line after a block."""

    first: Content
    content: Content


def parse(markdown: str) -> list[Block | None] | None:
    """The blocks of ``markdown`` as ``Markdown`` would draw them, or None if it holds a block or
    an inline token :class:`LessonText` does not draw."""
    tokens = MarkdownIt("gfm-like").parse(markdown)
    if any(t.type not in BLOCK_TOKENS or any(c.type not in INLINE_TOKENS for c in t.children or ())
           for t in tokens):
        return None
    blocks: list[Block | None] = []
    items: list[_Item] = []  # the list items the parser is in, outermost first
    lists: list[list[int]] = []  # per list open: [next number, widest number's width] (0: bullets)
    for index, token in enumerate(tokens):
        kind = token.type
        if kind in ("bullet_list_open", "ordered_list_open"):
            lists.append(_numbering(tokens, index) if kind == "ordered_list_open" else [0, 0])
        elif kind in ("bullet_list_close", "ordered_list_close"):
            lists.pop()
            if not lists:
                blocks.append(None)  # a list's margin under it (a list in a list has none)
        elif kind == "list_item_open":
            number, width = lists[-1]
            if width:
                bullet, lists[-1][0] = f"{number}. ".rjust(width + 1), number + 1
            else:
                depth = sum(1 for item in items if not item.ordered)
                bullet = Markdown.BULLETS[depth % len(Markdown.BULLETS)]
            items.append(_Item(Content.styled(bullet, BULLET_STYLE), ordered=bool(width)))
        elif kind == "list_item_close":
            items.pop()
        elif kind == "inline":
            first = Content("").join(_blank(item.bullet) if item.drawn else item.bullet for item in items)
            for item in items:
                item.drawn = True
            blocks.append(Block(first, inline_content(token)))
        elif kind == "paragraph_close" and not items:
            blocks.append(None)  # a paragraph's margin under it, outside a list
    return blocks


@dataclass
class _Item:
    bullet: Content
    ordered: bool
    #: Whether a line of the item was drawn (the paragraphs after its first are indented, unbulleted).
    drawn: bool = False


def _numbering(tokens: list[Token], index: int) -> list[int]:
    """An ordered list's first number (its first item's, as written) and the width of its widest
    number with its ". " (as ``Markdown`` numbers it)."""
    level = tokens[index].level + 1
    infos = []
    for token in tokens[index + 1:]:
        if token.level < level:
            break
        if token.type == "list_item_open" and token.level == level:
            infos.append(token.info)
    start = int(infos[0]) if infos and infos[0].isdigit() else 1
    return [start, max(len(f"{start + n}. ") for n in range(max(1, len(infos))))]


def inline_content(token: Token) -> Content:
    """An inline token's text with its styles, as ``Markdown``'s blocks make it."""
    parts: list[str] = []
    spans: list[Span] = []
    opened: list[tuple[str, int]] = []
    position = 0

    def add(text: str) -> None:
        nonlocal position
        parts.append(text)
        position += len(text)

    for child in token.children or ():
        kind = child.type
        if kind == "text":
            add(re.sub(r"\s+", " ", child.content))
        elif kind == "hardbreak":
            add("\n")
        elif kind == "softbreak":
            add(" ")
        elif kind == "code_inline":
            start = position
            add(child.content)
            spans.append(Span(start, position, INLINE_STYLES[kind]))
        elif kind in INLINE_STYLES:
            opened.append((INLINE_STYLES[kind], position))
        elif kind.endswith("_close") and opened:
            style, start = opened.pop()
            spans.append(Span(start, position, style))
    return Content("".join(parts), spans=spans)


class PageVisual(Visual):
    """The blocks, wrapped to a width (kept for the last width asked: a page's column keeps its width)."""

    def __init__(self, blocks: list[Block | None]) -> None:
        self.blocks = blocks
        self._wrapped: tuple[int, list[Content], Content] = (-1, [], Content(""))

    def _wrap(self, width: int) -> tuple[int, list[Content], Content]:
        if self._wrapped[0] != width:
            lines = wrap(self.blocks, width)
            self._wrapped = (width, lines, Content("\n").join(lines))
        return self._wrapped

    def text(self, width: int) -> Content:
        """The page's lines at ``width``, as one text."""
        return self._wrap(width)[2]

    def get_optimal_width(self, rules: RulesMap, container_width: int) -> int:
        return container_width

    def get_height(self, rules: RulesMap, width: int) -> int:
        return len(self._wrap(width)[1])

    def render_strips(self, width: int, height: int | None, style: Style, options: RenderOptions) -> list[Strip]:
        # Its lines fit the width: Content's own render (styles, selection) keeps them as they are.
        return self.text(width).render_strips(width, height, style, options)


def wrap(blocks: list[Block | None], width: int) -> list[Content]:
    """The blocks' lines at ``width``: each paragraph wrapped to what its bullets leave of it."""
    lines: list[Content] = []
    for block in blocks:
        if block is None:
            lines.append(Content(""))
            continue
        room, rest = max(1, width - block.first.cell_length), _blank(block.first)
        for n, line in enumerate(block.content.wrap(room)):
            lines.append((block.first if n == 0 else rest) + line)
    return lines


def _blank(content: Content) -> Content:
    """Blanks as wide as ``content``: a bullet's room under it."""
    return Content(" " * content.cell_length)


class LessonText(Widget):
    """A page's Markdown (paragraphs, lists and inline styles) as one widget; ``source`` is the text."""

    COMPONENT_CLASSES = {"lesson-text--code", "lesson-text--em", "lesson-text--strong", "lesson-text--s",
                         "lesson-text--bullet"}

    DEFAULT_CSS = """
    LessonText {
        width: 1fr;
        height: auto;
        color: $foreground;
        &:dark > .lesson-text--code { background: $warning 10%; color: $text-warning 95%; }
        &:light > .lesson-text--code { background: $error 5%; color: $text-error 95%; }
        &:ansi > .lesson-text--code { background: ansi_default; }
        & > .lesson-text--em { text-style: italic; }
        & > .lesson-text--strong { text-style: bold; }
        & > .lesson-text--s { text-style: strike; }
        & > .lesson-text--bullet { color: $text-primary; }
        &:light > .lesson-text--bullet { color: $text-secondary; }
    }
    """

    def __init__(self, source: str, blocks: list[Block | None], **kwargs) -> None:
        super().__init__(**kwargs)
        self.source = source
        self._visual = PageVisual(blocks)

    def render(self) -> Visual:
        return self._visual

    def get_selection(self, selection: Selection) -> tuple[str, str] | None:
        return selection.extract(self._visual.text(self.content_size.width).plain), "\n"


def lesson_text(markdown: str) -> Widget:
    """A page's text: a :class:`LessonText` where it can draw it, else Textual's ``Markdown``."""
    blocks = parse(markdown)
    if blocks is None:
        return Markdown(markdown, open_links=False)
    return LessonText(markdown, blocks)
