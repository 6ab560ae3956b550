"""The grid's moving parts, drawn over copies of the lines they touch: the taxi (or a grid world's
agent ``@``), Taxi's waiting passenger ``●`` and destination ``★``, and the thick block of a wall
just bumped into. The taxi's text changes when it is loaded, penalised or slipped, so colour is
never the only cue.
"""

from __future__ import annotations

from dataclasses import dataclass

from rich.style import Style

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, GridState, TaxiState
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.widgets.canvas import Canvas
from taxi_tui.widgets.grid_geometry import Layout, map_places
from taxi_tui.widgets.grid_tiles import DESTINATION, StyleOf, tile_class

PASSENGER = "●"
#: Drawn beside the taxi or the agent after a move that slipped (rain, ice).
SLIP = "~"
#: From this cell width on (and, with the map, from 4 lines on), the passenger and the destination are
#: badges, the glyph bold on a block of its own colour: a lone glyph is a speck on a projector.
BADGE_WIDTH, MAPPED_BADGE_HEIGHT = 7, 4
#: Thick blocks drawn over a wall the taxi just bumped into, by direction.
BUMP_GLYPHS = {"north": "▀", "south": "▄", "east": "▐", "west": "▌"}


@dataclass(frozen=True)
class Pieces:
    """One state's moving parts: where the taxi is, and what the last step did."""

    position: TaxiState | GridState
    bump: str | None = None
    penalty: bool = False
    done: bool = False
    slipped: bool = False


def draw_pieces(canvas: Canvas, grid: GridMap, lay: Layout, pieces: Pieces, style: StyleOf,
                mapped: bool = False) -> None:
    """Every moving part of ``pieces`` on ``canvas``; ``mapped``: beside the map's arrows and values."""
    pos = pieces.position
    marks = _marks(grid, pos)
    draw = _draw_beside_map if mapped else _draw_marks
    for (row, col), items in marks.items():
        draw(canvas, grid, lay, pieces, row, col, items, (row, col) == (pos.row, pos.col), style)
    if (pos.row, pos.col) not in marks:
        draw(canvas, grid, lay, pieces, pos.row, pos.col, [], True, style)
    _draw_bump(canvas, lay, pieces, style)


def _marks(grid: GridMap, pos: TaxiState | GridState) -> dict[tuple[int, int], list[str]]:
    """Taxi's moving marks by cell: the waiting passenger and the destination."""
    marks: dict[tuple[int, int], list[str]] = {}
    if isinstance(pos, TaxiState):
        locs = grid.locs
        if pos.passenger != TAXI_IN_TAXI:
            marks.setdefault(locs[pos.passenger], []).append(PASSENGER)
        marks.setdefault(locs[pos.destination], []).append(DESTINATION)
    return marks


def _draw_marks(canvas: Canvas, grid: GridMap, lay: Layout, pieces: Pieces, row: int, col: int,
                marks: list[str], here: bool, style: StyleOf) -> None:
    """The passenger (bottom centre), the destination (top right) and the taxi (middle) in a cell."""
    x0, y0 = lay.cell_origin(row, col)
    w, h = lay.cell_w, lay.cell_h
    base = style(tile_class(grid, grid.tile(row, col)))
    passenger = base + style("passenger", partial=True)
    destination = base + style("destination", partial=True)
    if h == 1:
        # One line: the letter, then the taxi with what it carries or did (T●, T!: a lone T, in its
        # colour only, said nothing on a projector), then the marks while there is room. A passenger
        # waiting in the taxi's cell comes before it (●T), so that T● means aboard here as in the legend.
        x = x0 + 1
        if here:
            if PASSENGER in marks and w >= 3:
                canvas.put(x, y0, PASSENGER, passenger)
                marks = [mark for mark in marks if mark != PASSENGER]
                x += 1
            text, body = _body(pieces, x0 + w - x, style)
            text = text.strip()
            canvas.text(x, y0, text, body)
            x += len(text)
        for mark in marks:
            if x < x0 + w:
                canvas.put(x, y0, mark, passenger if mark == PASSENGER else destination)
                x += 1
        return
    if w >= BADGE_WIDTH:
        if DESTINATION in marks:
            canvas.text(x0 + w - 3, y0, _badge(DESTINATION), style("destination-badge"))
        if PASSENGER in marks:
            canvas.text(x0 + w // 2 - 1, y0 + h - 1, _badge(PASSENGER), style("passenger-badge"))
    else:
        if DESTINATION in marks:
            canvas.put(x0 + w - 1, y0, DESTINATION, destination)
        if PASSENGER in marks:
            if h == 2 and here:  # no spare line: beside the letter
                canvas.put(x0 + 2, y0, PASSENGER, passenger)
            else:
                canvas.put(x0 + w // 2, y0 + h - 1, PASSENGER, passenger)
    if here:
        text, body = _body(pieces, w - 2 if w >= 5 else w, style)
        canvas.text(x0 + (w - len(text)) // 2, y0 + h // 2, text, body)


def _draw_beside_map(canvas: Canvas, grid: GridMap, lay: Layout, pieces: Pieces, row: int, col: int,
                     marks: list[str], here: bool, style: StyleOf) -> None:
    """The taxi and the marks where the map leaves room (:func:`~taxi_tui.widgets.grid_geometry.map_places`)."""
    x0, y0 = lay.cell_origin(row, col)
    w, h = lay.cell_w, lay.cell_h
    places = map_places(w, h)
    base = style(tile_class(grid, grid.tile(row, col)))
    # Right-aligned: the taxi in short just left of the marks where they share a line.
    end = x0 + w
    badges = h >= MAPPED_BADGE_HEIGHT
    for mark in reversed(marks):
        name = "passenger" if mark == PASSENGER else "destination"
        text = _badge(mark) if badges else mark
        end -= len(text)
        canvas.text(end, y0 + places.marks, text, style(f"{name}-badge") if badges else base + style(name, partial=True))
    if not here:
        return
    if places.short_taxi:
        text, body = _body(pieces, 1 if h == 1 else 3, style)
        text = text.strip()
        canvas.text(end - len(text), y0 + places.taxi, text, body)
    else:
        text, body = _body(pieces, w - 2, style)
        canvas.text(x0 + (w - len(text)) // 2, y0 + places.taxi, text, body)


def _badge(mark: str) -> str:
    return f" {mark} "


def _body(pieces: Pieces, width: int, style: StyleOf) -> tuple[str, Style]:
    """The taxi (or the agent of a grid world) as text of ``width`` characters, and its style."""
    pos = pieces.position
    if isinstance(pos, TaxiState):
        loaded = pos.passenger == TAXI_IN_TAXI
        body = style("penalty" if pieces.penalty else "taxi-loaded" if loaded else "taxi-empty")
        name = "taxi" if width >= 5 else "T"
        text = name + (PASSENGER if loaded else "") + ("!" if pieces.penalty else SLIP if pieces.slipped else "")
    else:
        body = style("penalty" if pieces.penalty else "agent")
        mark = "!" if pieces.penalty else DESTINATION if pieces.done else SLIP if pieces.slipped else ""
        text = "@" + mark
    return text[:width].center(width), body


def _draw_bump(canvas: Canvas, lay: Layout, pieces: Pieces, style: StyleOf) -> None:
    """Mark the wall the last move bumped into with a thick block."""
    bump = pieces.bump
    if bump not in BUMP_GLYPHS:
        return
    x0, y0 = lay.cell_origin(pieces.position.row, pieces.position.col)
    w, h, glyph, block = lay.cell_w, lay.cell_h, BUMP_GLYPHS[bump], style("bump")
    if bump in ("east", "west"):
        x = x0 + w if bump == "east" else x0 - 1
        for dy in range(h):
            canvas.put(x, y0 + dy, glyph, block)
    else:
        y = y0 - 1 if bump == "north" else y0 + h
        canvas.text(x0, y, glyph * w, block)
