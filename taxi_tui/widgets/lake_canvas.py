"""The map editor's lake: a cell per tile (its letter, and the marks the grid uses), the cursor, clicks."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from rich.segment import Segment
from textual import events
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget

from taxi_tui.engine.rl.lake_maps import MAX_SIDE, MapDraft

#: Columns per cell: the letter with a mark beside it (``S``, ``F``, ``H○``, ``G★``).
CELL = 4
MARKS = {"S": "S ", "F": "F ", "H": "H○", "G": "G★"}
CLASSES = {"S": "lake-canvas--start", "F": "lake-canvas--ice", "H": "lake-canvas--hole", "G": "lake-canvas--goal"}


class LakeCanvas(Widget):
    """Draws a :class:`~taxi_tui.engine.rl.lake_maps.MapDraft`; refresh it after changing the draft."""

    COMPONENT_CLASSES: ClassVar[set[str]] = {*CLASSES.values(), "lake-canvas--cursor"}

    DEFAULT_CSS = f"""
    LakeCanvas {{
        width: {CELL * MAX_SIDE};
        height: {MAX_SIDE};
        & > .lake-canvas--start {{ background: $primary 40%; color: $foreground; text-style: bold; }}
        & > .lake-canvas--ice {{ background: $boost; color: $foreground 70%; }}
        & > .lake-canvas--hole {{ background: $error 35%; color: $foreground; text-style: bold; }}
        & > .lake-canvas--goal {{ background: $success 40%; color: $foreground; text-style: bold; }}
        & > .lake-canvas--cursor {{ text-style: reverse bold; }}
    }}
    """

    @dataclass
    class CellClicked(Message):
        """A cell was clicked (row, column of the map)."""

        row: int
        col: int

    def __init__(self, draft: MapDraft, **kwargs) -> None:
        super().__init__(**kwargs)
        self.draft = draft

    def render_line(self, y: int) -> Strip:
        height, width = self.draft.size
        if y >= height:
            return Strip.blank(self.size.width, self.rich_style)
        segments = []
        for col, tile in enumerate(self.draft.tiles[y]):
            style = self.get_component_rich_style(CLASSES[tile])
            if (y, col) == (self.draft.row, self.draft.col):
                style += self.get_component_rich_style("lake-canvas--cursor")
            segments.append(Segment(f" {MARKS[tile]} ", style))
        return Strip(segments, width * CELL).extend_cell_length(self.size.width, self.rich_style)

    def on_click(self, event: events.Click) -> None:
        height, width = self.draft.size
        row, col = event.y, event.x // CELL
        if 0 <= row < height and 0 <= col < width:
            self.post_message(self.CellClicked(row, col))
