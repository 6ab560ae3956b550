"""The grid: Taxi, FrozenLake or CliffWalking, drawn from the env's own map, scaled to fit.

Drawn line by line with ``render_line`` and styled through ``COMPONENT_CLASSES`` (like Textual's
checkerboard example), so themes restyle it. Colour is never the only cue: pads carry their letter,
the taxi's glyph changes when loaded, the passenger is ``●``, the destination ``★``, a bumped wall a
thick block, a hole ``○``, the cliff ``▒``.
"""

from __future__ import annotations

from typing import NamedTuple

from rich.style import Style
from textual import events
from textual.geometry import Region, Size
from textual.message import Message
from textual.reactive import reactive
from textual.strip import Strip
from textual.widget import Widget

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, GridState, TaxiState
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.widgets.canvas import Canvas
from taxi_tui.widgets.map_layer import HEAT_CLASSES, MapView, cell_signature, draw_cell

#: Cell sizes (width, height) tried from the largest down; terminal cells are about twice as tall as wide.
CELL_SIZES = ((13, 6), (11, 5), (9, 4), (7, 3), (5, 2), (3, 1))

PAD_CLASSES = {"R": "pad-r", "G": "pad-g", "Y": "pad-y", "B": "pad-b"}
LAKE_CLASSES = {"S": "start", "F": "ice", "H": "hole", "G": "goal"}
CLIFF_CLASSES = {"S": "start", "G": "goal", "C": "cliff", ".": "floor"}

PASSENGER = "●"
#: Drawn beside the taxi or the agent after a move that slipped (rain, ice).
SLIP = "~"
DESTINATION = "★"
HOLE = "○"
CLIFF = "▒"
#: Thick blocks drawn over a wall the taxi just bumped into, by direction.
BUMP_GLYPHS = {"north": "▀", "south": "▄", "east": "▐", "west": "▌"}

#: Heavy box-drawing characters by which arms they have: (up, down, left, right).
JUNCTIONS = {
    (True, True, True, True): "╋", (True, True, True, False): "┫", (True, True, False, True): "┣",
    (True, False, True, True): "┻", (False, True, True, True): "┳", (True, True, False, False): "┃",
    (False, False, True, True): "━", (True, False, True, False): "┛", (True, False, False, True): "┗",
    (False, True, True, False): "┓", (False, True, False, True): "┏", (True, False, False, False): "╹",
    (False, True, False, False): "╻", (False, False, True, False): "╸", (False, False, False, True): "╺",
}


class Layout(NamedTuple):
    """Where the grid sits in the widget: cell size and the top-left offset."""

    cell_w: int
    cell_h: int
    left: int
    top: int


def grid_size(grid: GridMap, cell_w: int, cell_h: int) -> Size:
    """The characters a grid takes with cells of ``cell_w`` x ``cell_h`` (one-character walls between)."""
    return Size(grid.cols * (cell_w + 1) + 1, grid.rows * (cell_h + 1) + 1)


def minimum_size(grid: GridMap) -> Size:
    """The smallest room the grid can be drawn in."""
    return grid_size(grid, *CELL_SIZES[-1])


def fit(grid: GridMap, room: Size) -> Layout | None:
    """The largest cell size whose grid fits in ``room``, centred; None when none fits."""
    for cell_w, cell_h in CELL_SIZES:
        need = grid_size(grid, cell_w, cell_h)
        if need.width <= room.width and need.height <= room.height:
            return Layout(cell_w, cell_h, (room.width - need.width) // 2, (room.height - need.height) // 2)
    return None


class TaxiGrid(Widget):
    """A view of one state of a grid env (its colours are the ``$taxi-...`` theme variables of
    :mod:`taxi_tui.theme`, which the app defines).

    Feed it with the reactives: ``position`` (the decoded state), ``bump`` (the direction of a wall
    just bumped into, or None), ``penalty`` (the last step was penalised) and ``done``.
    """

    COMPONENT_CLASSES = {
        "taxi-grid--wall", "taxi-grid--gap", "taxi-grid--floor", "taxi-grid--bump", "taxi-grid--note",
        "taxi-grid--pad-r", "taxi-grid--pad-g", "taxi-grid--pad-y", "taxi-grid--pad-b",
        "taxi-grid--taxi-empty", "taxi-grid--taxi-loaded", "taxi-grid--penalty",
        "taxi-grid--passenger", "taxi-grid--destination",
        "taxi-grid--start", "taxi-grid--ice", "taxi-grid--hole", "taxi-grid--goal", "taxi-grid--cliff",
        "taxi-grid--agent",
        *(f"taxi-grid--{name}" for name in HEAT_CLASSES),
        "taxi-grid--map-fresh", "taxi-grid--map-end", "taxi-grid--map-glyph", "taxi-grid--map-value",
        "taxi-grid--map-differs",
    }

    DEFAULT_CSS = """
    TaxiGrid {
        width: 1fr;
        height: 1fr;
        min-width: 21;
        min-height: 11;
        & > .taxi-grid--wall { color: $foreground; text-style: bold; }
        & > .taxi-grid--gap { color: $foreground 25%; }
        & > .taxi-grid--floor { background: $panel; }
        & > .taxi-grid--note { color: $text-warning; text-style: bold; }
        & > .taxi-grid--bump { color: $text-error; text-style: bold; }
        & > .taxi-grid--pad-r { background: $taxi-pad-r-tile; color: $taxi-pad-r; text-style: bold; }
        & > .taxi-grid--pad-g { background: $taxi-pad-g-tile; color: $taxi-pad-g; text-style: bold; }
        & > .taxi-grid--pad-y { background: $taxi-pad-y-tile; color: $taxi-pad-y; text-style: bold; }
        & > .taxi-grid--pad-b { background: $taxi-pad-b-tile; color: $taxi-pad-b; text-style: bold; }
        & > .taxi-grid--taxi-empty { background: $taxi-empty; color: $taxi-ink; text-style: bold; }
        & > .taxi-grid--taxi-loaded { background: $taxi-loaded; color: $taxi-ink; text-style: bold; }
        & > .taxi-grid--penalty { background: $error; color: $text; text-style: bold; }
        & > .taxi-grid--passenger { color: $taxi-passenger; text-style: bold; }
        & > .taxi-grid--destination { color: $taxi-destination; text-style: bold; }
        & > .taxi-grid--start { background: $panel; color: $text-muted; text-style: bold; }
        & > .taxi-grid--ice { background: $taxi-ice-tile; color: $taxi-ice; }
        & > .taxi-grid--hole { background: $taxi-hole-tile; color: $taxi-hole; text-style: bold; }
        & > .taxi-grid--goal { background: $taxi-goal-tile; color: $taxi-goal; text-style: bold; }
        & > .taxi-grid--cliff { background: $taxi-cliff-tile; color: $taxi-cliff; text-style: bold; }
        & > .taxi-grid--agent { background: $accent; color: $taxi-ink; text-style: bold; }
        & > .taxi-grid--heat-0 { background: $taxi-heat-0; color: $foreground; }
        & > .taxi-grid--heat-1 { background: $taxi-heat-1; color: $foreground; }
        & > .taxi-grid--heat-2 { background: $taxi-heat-2; color: $foreground; }
        & > .taxi-grid--heat-3 { background: $taxi-heat-3; color: $foreground; }
        & > .taxi-grid--heat-4 { background: $taxi-heat-4; color: $foreground; }
        & > .taxi-grid--map-fresh { background: $taxi-map-fresh; color: $foreground 50%; }
        & > .taxi-grid--map-end { background: $taxi-map-end; color: $foreground 50%; }
        & > .taxi-grid--map-glyph { text-style: bold; }
        & > .taxi-grid--map-value { color: $foreground 80%; }
        & > .taxi-grid--map-differs { color: $text-error; text-style: bold; }
    }
    """

    # The grid repaints only the lines that change (see ``_changed``), not the whole widget.
    position: reactive[TaxiState | GridState | None] = reactive(None, repaint=False)
    bump: reactive[str | None] = reactive(None, repaint=False)
    penalty: reactive[bool] = reactive(False, repaint=False)
    done: reactive[bool] = reactive(False, repaint=False)
    slipped: reactive[bool] = reactive(False, repaint=False)
    #: The policy and value map drawn over the cells (None: the plain map).
    policy: reactive[MapView | None] = reactive(None, repaint=False, always_update=True)

    class CellClicked(Message):
        """A cell of the grid was clicked (reserved for the state editor)."""

        def __init__(self, grid: TaxiGrid, row: int, col: int) -> None:
            super().__init__()
            self.grid = grid
            self.row = row
            self.col = col

        @property
        def control(self) -> TaxiGrid:
            return self.grid

    def __init__(
        self,
        grid: GridMap,
        position: TaxiState | GridState | None = None,
        *,
        name: str | None = None,
        id: str | None = None,
        classes: str | None = None,
    ) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.grid = grid
        self.set_reactive(TaxiGrid.position, position)
        # Three layers. The static one (frame, walls, tiles, letters) is drawn once per size and
        # theme; the map's cells are painted over a copy of it, each again only when it changed; the
        # taxi, the passenger, the destination and a bump are drawn over copies of the lines they touch.
        self._base_canvas: Canvas | None = None
        self._base_key: Size | None = None
        self._layer: Canvas | None = None
        self._layer_strips: dict[int, Strip] = {}
        self._cells: dict[tuple[int, int], tuple] = {}
        self._overlay: dict[int, Strip] | None = None
        self._pending = False

    @property
    def lines(self) -> list[Strip]:
        """Every line as drawn now (for tests and screenshots of the grid alone)."""
        return [self.render_line(y) for y in range(self.size.height)]

    def notify_style_update(self) -> None:
        super().notify_style_update()
        self._base_key = None  # a theme change restyles every cell
        self._layer = None

    def watch_position(self) -> None:
        self._schedule()

    def watch_bump(self) -> None:
        self._schedule()

    def watch_penalty(self) -> None:
        self._schedule()

    def watch_done(self) -> None:
        self._schedule()

    def watch_slipped(self) -> None:
        self._schedule()

    def watch_policy(self) -> None:
        if self._base_key != self.size or self._layer is None:
            self.refresh()
            return
        changed = self._sync_layer()
        if changed:
            self._overlay = self._draw_overlay()
            width = self.size.width
            for y in changed:
                self.refresh(Region(0, y, width, 1))

    def _schedule(self) -> None:
        # A step sets several reactives; redraw the moving parts once, after all of them.
        if not self._pending:
            self._pending = True
            self.call_next(self._apply)

    def _apply(self) -> None:
        """Redraw the moving parts and repaint only the lines that differ from what is shown."""
        self._pending = False
        if self._base_key != self.size or self._layer is None or self._overlay is None:
            self._overlay = None
            self.refresh()
            return
        old, new = self._overlay, self._draw_overlay()
        self._overlay = new
        width = self.size.width
        for y in old.keys() | new.keys():
            if old.get(y) != new.get(y):
                self.refresh(Region(0, y, width, 1))

    def render_line(self, y: int) -> Strip:
        if self._base_key != self.size or self._base_canvas is None:
            self._draw_base(self.size)
            self._base_key = self.size
            self._layer = None
        if self._layer is None:
            self._sync_layer()
            self._overlay = None
        if self._overlay is None:
            self._overlay = self._draw_overlay()
        strip = self._overlay.get(y)
        if strip is None:
            layer = self._layer
            if layer is None or y >= layer.height:
                return Strip.blank(self.size.width, self.rich_style)
            strip = self._layer_strips.get(y)
            if strip is None:
                strip = self._layer_strips[y] = layer.strip(y)
        return strip

    def _sync_layer(self) -> set[int]:
        """Bring the map layer up to date with ``policy``; the lines that changed."""
        base, lay = self._base_canvas, self.layout()
        if base is None or lay is None:
            self._layer, self._cells, self._layer_strips = base, {}, {}
            return set()
        view = self.policy
        if view is None:
            everything = self._layer is not base
            self._layer, self._cells, self._layer_strips = base, {}, ({} if everything else self._layer_strips)
            return set(range(base.height)) if everything else set()
        if self._layer is None or self._layer is base:
            self._layer, self._cells, self._layer_strips = base.copy(), {}, {}
        changed: set[int] = set()
        for row in range(view.cut.rows):
            for col in range(view.cut.cols):
                sig = cell_signature(view, row, col)
                if self._cells.get((row, col)) != sig:
                    self._cells[(row, col)] = sig
                    x0, y0 = self._cell_origin(lay, row, col)
                    draw_cell(self._layer, view, row, col, x0, y0, lay.cell_w, lay.cell_h, self._style)
                    self._draw_letter(self._layer, lay, row, col)
                    changed.update(range(y0, y0 + lay.cell_h))
        for y in changed:
            self._layer_strips.pop(y, None)
        return changed

    def layout(self) -> Layout | None:
        """Where the grid is drawn at the widget's current size."""
        return fit(self.grid, self.size)

    def _style(self, name: str, partial: bool = False) -> Style:
        return self.get_component_rich_style(f"taxi-grid--{name}", partial=partial)

    def _draw_base(self, room: Size) -> None:
        layout = fit(self.grid, room)
        if layout is None:
            need = minimum_size(self.grid)
            self._base_canvas = self._note(room, [f"grid needs {need.width}x{need.height}",
                                                  f"has {room.width}x{room.height}"])
            return
        canvas = Canvas(room, self.rich_style)
        self._draw_lines(canvas, layout)
        for row in range(self.grid.rows):
            for col in range(self.grid.cols):
                self._draw_tile(canvas, layout, row, col)
        self._base_canvas = canvas

    def _draw_overlay(self) -> dict[int, Strip]:
        """The lines that differ from the layer below, drawn over copies of it."""
        lay, base = self.layout(), self._layer
        if lay is None or base is None or self.position is None:
            return {}
        canvas = base.copy()
        pos = self.position
        marks = self._marks()
        for (row, col), items in marks.items():
            self._draw_marks(canvas, lay, row, col, items, here=(row, col) == (pos.row, pos.col))
        if (pos.row, pos.col) not in marks:
            self._draw_marks(canvas, lay, pos.row, pos.col, [], here=True)
        self._draw_bump(canvas, lay)
        return {y: canvas.strip(y) for y in canvas.touched}

    def _note(self, room: Size, lines: list[str]) -> Canvas:
        canvas = Canvas(room, self.rich_style)
        style = self._style("note")
        top = max(0, (room.height - len(lines)) // 2)
        for i, text in enumerate(lines):
            canvas.text(max(0, (room.width - len(text)) // 2), top + i, text, style)
        return canvas

    def _draw_lines(self, canvas: Canvas, lay: Layout) -> None:
        """The frame, the walls between cells and faint dotted lines where a move can pass."""
        g, w, h = self.grid, lay.cell_w, lay.cell_h
        wall, gap = self._style("wall"), self._style("gap")
        for r in range(g.rows + 1):
            y = lay.top + r * (h + 1)
            for c in range(g.cols + 1):
                x = lay.left + c * (w + 1)
                arms = (
                    r > 0 and g.wall_at(r - 1, c),
                    r < g.rows and g.wall_at(r, c),
                    c > 0 and r in (0, g.rows),
                    c < g.cols and r in (0, g.rows),
                )
                if any(arms):
                    canvas.put(x, y, JUNCTIONS[arms], wall)
                if c < g.cols and r in (0, g.rows):
                    canvas.text(x + 1, y, "━" * w, wall)
            if r < g.rows:
                for c in range(g.cols + 1):
                    x = lay.left + c * (w + 1)
                    is_wall = g.wall_at(r, c)
                    for dy in range(h):
                        canvas.put(x, y + 1 + dy, "┃" if is_wall else "┆", wall if is_wall else gap)

    def _cell_origin(self, lay: Layout, row: int, col: int) -> tuple[int, int]:
        return lay.left + 1 + col * (lay.cell_w + 1), lay.top + 1 + row * (lay.cell_h + 1)

    def _tile_class(self, tile: str) -> str:
        family = self.grid.family
        if family == "taxi":
            return PAD_CLASSES.get(tile, "floor")
        if family == "frozenlake":
            return LAKE_CLASSES.get(tile, "floor")
        return CLIFF_CLASSES.get(tile, "floor")

    def _draw_tile(self, canvas: Canvas, lay: Layout, row: int, col: int) -> None:
        """A cell's floor, its letter (a pad, S, H, G, C) and the marks that never move."""
        x0, y0 = self._cell_origin(lay, row, col)
        w, h = lay.cell_w, lay.cell_h
        tile = self.grid.tile(row, col)
        base = self._style(self._tile_class(tile))
        for dy in range(h):
            canvas.text(x0, y0 + dy, " " * w, base)
        if tile.strip() and tile != "." and (self.grid.family == "taxi" or tile in "SGHC"):
            canvas.put(x0, y0, tile, base)  # the tile's style colours its letter
        fixed = {"H": HOLE * 3, "C": CLIFF * 3}.get(tile) if self.grid.family != "taxi" else None
        if fixed:
            if h == 1:
                canvas.put(x0 + w - 1, y0, fixed[0], base)
            else:
                canvas.text(x0 + max(0, (w - len(fixed)) // 2), y0 + h - 1, fixed, base)
        if tile == "G" and self.grid.family != "taxi":
            canvas.put(x0 + w - 1, y0, DESTINATION, base + self._style("destination", partial=True))

    def _draw_letter(self, canvas: Canvas, lay: Layout, row: int, col: int) -> None:
        """A tile's letter again, over the map's colours, so the pads and holes stay named."""
        tile = self.grid.tile(row, col)
        if tile.strip() and tile != "." and (self.grid.family == "taxi" or tile in "SGHC"):
            x0, y0 = self._cell_origin(lay, row, col)
            canvas.put(x0, y0, tile, self._style(self._tile_class(tile)))

    def _marks(self) -> dict[tuple[int, int], list[str]]:
        """Taxi's moving marks by cell: the waiting passenger and the destination."""
        pos = self.position
        marks: dict[tuple[int, int], list[str]] = {}
        if isinstance(pos, TaxiState):
            locs = self.grid.locs
            if pos.passenger != TAXI_IN_TAXI:
                marks.setdefault(locs[pos.passenger], []).append(PASSENGER)
            marks.setdefault(locs[pos.destination], []).append(DESTINATION)
        return marks

    def _draw_marks(self, canvas: Canvas, lay: Layout, row: int, col: int, marks: list[str], here: bool) -> None:
        """The passenger (bottom centre), the destination (top right) and the taxi (middle) in a cell."""
        x0, y0 = self._cell_origin(lay, row, col)
        w, h = lay.cell_w, lay.cell_h
        base = self._style(self._tile_class(self.grid.tile(row, col)))
        passenger = base + self._style("passenger", partial=True)
        destination = base + self._style("destination", partial=True)
        if h == 1:
            # One line: the letter, then the taxi (or the passenger), then the destination.
            x = x0 + 1
            if here:
                text, style = self._body(1)
                canvas.put(x, y0, text, style)
                x += 1
            for mark in marks:
                if x < x0 + w:
                    canvas.put(x, y0, mark, passenger if mark == PASSENGER else destination)
                    x += 1
            return
        if DESTINATION in marks:
            canvas.put(x0 + w - 1, y0, DESTINATION, destination)
        if PASSENGER in marks:
            if h == 2 and here:  # no spare line: beside the letter
                canvas.put(x0 + 2, y0, PASSENGER, passenger)
            else:
                canvas.put(x0 + w // 2, y0 + h - 1, PASSENGER, passenger)
        if here:
            text, style = self._body(w - 2 if w >= 5 else w)
            canvas.text(x0 + (w - len(text)) // 2, y0 + h // 2, text, style)

    def _body(self, width: int) -> tuple[str, Style]:
        """The taxi (or the agent of a grid world) as text of ``width`` characters, and its style."""
        pos = self.position
        if isinstance(pos, TaxiState):
            loaded = pos.passenger == TAXI_IN_TAXI
            style = self._style("penalty" if self.penalty else "taxi-loaded" if loaded else "taxi-empty")
            name = "taxi" if width >= 5 else "T"
            text = name + (PASSENGER if loaded else "") + ("!" if self.penalty else SLIP if self.slipped else "")
        else:
            style = self._style("penalty" if self.penalty else "agent")
            mark = "!" if self.penalty else DESTINATION if self.done else SLIP if self.slipped else ""
            text = "@" + mark
        return text[:width].center(width), style

    def _draw_bump(self, canvas: Canvas, lay: Layout) -> None:
        """Mark the wall the last move bumped into with a thick block."""
        if self.bump not in BUMP_GLYPHS or self.position is None:
            return
        x0, y0 = self._cell_origin(lay, self.position.row, self.position.col)
        w, h, glyph, style = lay.cell_w, lay.cell_h, BUMP_GLYPHS[self.bump], self._style("bump")
        if self.bump in ("east", "west"):
            x = x0 + w if self.bump == "east" else x0 - 1
            for dy in range(h):
                canvas.put(x, y0 + dy, glyph, style)
        else:
            y = y0 - 1 if self.bump == "north" else y0 + h
            canvas.text(x0, y, glyph * w, style)

    def on_click(self, event: events.Click) -> None:
        lay = self.layout()
        if lay is None:
            return
        x, y = event.x - lay.left - 1, event.y - lay.top - 1
        col, dx = divmod(x, lay.cell_w + 1)
        row, dy = divmod(y, lay.cell_h + 1)
        if 0 <= row < self.grid.rows and 0 <= col < self.grid.cols and dx < lay.cell_w and dy < lay.cell_h:
            self.post_message(self.CellClicked(self, row, col))
