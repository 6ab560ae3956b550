"""A character grid with one style per character: what the grid widget draws on, line by line."""

from __future__ import annotations

from rich.segment import Segment
from rich.style import Style
from textual.geometry import Size
from textual.strip import Strip


class Canvas:
    """A character grid with one style per character, turned into strips with runs merged."""

    def __init__(self, size: Size, background: Style) -> None:
        self.width = size.width
        self.chars = [[" "] * size.width for _ in range(size.height)]
        self.styles = [[background] * size.width for _ in range(size.height)]
        self.touched: set[int] = set()

    @property
    def height(self) -> int:
        return len(self.chars)

    def copy(self) -> Canvas:
        """A copy sharing the rows until they are written to (copy on write)."""
        other = Canvas.__new__(Canvas)
        other.width = self.width
        other.chars = list(self.chars)
        other.styles = list(self.styles)
        other.touched = set()
        return other

    def put(self, x: int, y: int, char: str, style: Style) -> None:
        if 0 <= y < len(self.chars) and 0 <= x < self.width:
            if y not in self.touched:
                self.chars[y] = list(self.chars[y])
                self.styles[y] = list(self.styles[y])
                self.touched.add(y)
            self.chars[y][x] = char
            self.styles[y][x] = style

    def text(self, x: int, y: int, text: str, style: Style) -> None:
        for i, char in enumerate(text):
            self.put(x + i, y, char, style)

    def strip(self, y: int) -> Strip:
        chars, styles = self.chars[y], self.styles[y]
        segments: list[Segment] = []
        start = 0
        for x in range(1, self.width + 1):
            if x == self.width or styles[x] != styles[start]:
                segments.append(Segment("".join(chars[start:x]), styles[start]))
                start = x
        return Strip(segments, self.width)

    def strips(self) -> list[Strip]:
        return [self.strip(y) for y in range(len(self.chars))]
