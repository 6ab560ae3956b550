"""The grid: Taxi, FrozenLake or CliffWalking, drawn from the env's own map, scaled to fit.

Drawn line by line with ``render_line`` and styled through ``COMPONENT_CLASSES`` (like Textual's
checkerboard example), so themes restyle it. Colour is never the only cue: pads carry their letter,
the taxi's glyph changes when loaded, the passenger is ``●``, the destination ``★``, a bumped wall a
thick block, a hole ``○``, the cliff ``▒``.

The widget keeps the layers and repaints only what changed; what each layer holds is painted by its
own module: :mod:`~taxi_tui.widgets.grid_tiles` (frame, walls, tiles), :mod:`~taxi_tui.widgets.map_layer`
(the policy map) and :mod:`~taxi_tui.widgets.grid_pieces` (taxi, passenger, destination, bump), at the
cell size :mod:`~taxi_tui.widgets.grid_geometry` fits.
"""

from __future__ import annotations

from functools import cache

from rich.style import Style
from textual import events
from textual.geometry import Region, Size
from textual.message import Message
from textual.reactive import reactive
from textual.strip import Strip
from textual.widget import Widget

from taxi_tui.engine.rl.envs import GridState, TaxiState
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.widgets.canvas import Canvas
from taxi_tui.widgets.grid_geometry import Layout, fit, minimum_size
from taxi_tui.widgets.grid_pieces import Pieces, draw_pieces
from taxi_tui.widgets.grid_tiles import draw_letter, draw_note, draw_tiles
from taxi_tui.widgets.map_layer import HEAT_CLASSES, MapView, cell_signature, draw_cell

#: The component classes every grid draws with (lines, the moving parts, the map) and those of each
#: family's tiles and pieces. A grid declares only its own family's: Textual styles each declared
#: class for the first frame, and a Taxi grid has no use for the lake's or the cliff's.
SHARED_CLASSES = frozenset({"wall", "gap", "floor", "bump", "note", "penalty", "passenger", "destination",
                            *HEAT_CLASSES, "map-fresh", "map-end", "map-glyph", "map-value", "map-differs"})
FAMILY_CLASSES = {
    "taxi": frozenset({"pad-r", "pad-g", "pad-y", "pad-b", "taxi-empty", "taxi-loaded", "passenger-badge",
                       "destination-badge"}),
    "frozenlake": frozenset({"start", "ice", "hole", "goal", "agent"}),
    "cliffwalking": frozenset({"start", "goal", "cliff", "agent"}),
    "generic": frozenset({"agent"}),
}


@cache
def grid_type(family: str) -> type[TaxiGrid]:
    """The grid class of ``family``: a :class:`TaxiGrid` that declares the classes it draws with (Textual
    adds a class's component classes to those of its bases)."""
    names = FAMILY_CLASSES.get(family, FAMILY_CLASSES["generic"])
    return type(f"TaxiGrid{family.capitalize()}", (TaxiGrid,), {"COMPONENT_CLASSES": {f"taxi-grid--{n}" for n in names}})


class TaxiGrid(Widget):
    """A view of one state of a grid env (its colours are the ``$taxi-...`` theme variables of
    :mod:`taxi_tui.theme`, which the app defines).

    Feed it with the reactives: ``position`` (the decoded state), ``bump`` (the direction of a wall
    just bumped into, or None), ``penalty`` (the last step was penalised) and ``done``.
    """

    #: The shared ones; each family's grid class adds its own (:func:`grid_type`).
    COMPONENT_CLASSES = {f"taxi-grid--{name}" for name in SHARED_CLASSES}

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
        & > .taxi-grid--passenger-badge { background: $taxi-passenger; color: $taxi-badge-ink; text-style: bold; }
        & > .taxi-grid--destination-badge { background: $taxi-destination; color: $taxi-badge-ink; text-style: bold; }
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

    def __new__(cls, grid: GridMap, *args, **kwargs):
        return super().__new__(grid_type(grid.family) if cls is TaxiGrid else cls)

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
        self._base_key: tuple[Size, bool] | None = None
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
        if self._base_key != self._key() or self._layer is None:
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
        if self._base_key != self._key() or self._layer is None or self._overlay is None:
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
        if self._base_key != self._key() or self._base_canvas is None:
            self._draw_base(self.size)
            self._base_key = self._key()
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
                    x0, y0 = lay.cell_origin(row, col)
                    draw_cell(self._layer, view, row, col, x0, y0, lay.cell_w, lay.cell_h, self._style)
                    draw_letter(self._layer, self.grid, lay, row, col, self._style)
                    changed.update(range(y0, y0 + lay.cell_h))
        for y in changed:
            self._layer_strips.pop(y, None)
        return changed

    def layout(self) -> Layout | None:
        """Where the grid is drawn at the widget's current size (and whether the map is shown)."""
        return fit(self.grid, self.size, self.policy is not None)

    def _key(self) -> tuple[Size, bool]:
        # The map asks for cells that hold its arrows and the pieces beside them (MAP_CELL_SIZES).
        return self.size, self.policy is not None

    def _style(self, name: str, partial: bool = False) -> Style:
        return self.get_component_rich_style(f"taxi-grid--{name}", partial=partial)

    def _draw_base(self, room: Size) -> None:
        layout = fit(self.grid, room, self.policy is not None)
        if layout is None:
            need = minimum_size(self.grid)
            self._base_canvas = draw_note(room, [f"grid needs {need.width}x{need.height}",
                                                 f"has {room.width}x{room.height}"], self.rich_style, self._style)
            return
        canvas = Canvas(room, self.rich_style)
        draw_tiles(canvas, self.grid, layout, self._style)
        self._base_canvas = canvas

    def _draw_overlay(self) -> dict[int, Strip]:
        """The lines that differ from the layer below, drawn over copies of it."""
        lay, base = self.layout(), self._layer
        if lay is None or base is None or self.position is None:
            return {}
        canvas = base.copy()
        pieces = Pieces(self.position, self.bump, self.penalty, self.done, self.slipped)
        draw_pieces(canvas, self.grid, lay, pieces, self._style, mapped=self.policy is not None)
        return {y: canvas.strip(y) for y in canvas.touched}

    def on_click(self, event: events.Click) -> None:
        lay = self.layout()
        if lay is None:
            return
        x, y = event.x - lay.left - 1, event.y - lay.top - 1
        col, dx = divmod(x, lay.cell_w + 1)
        row, dy = divmod(y, lay.row_step)
        if 0 <= row < self.grid.rows and 0 <= col < self.grid.cols and dx < lay.cell_w and dy < lay.cell_h:
            self.post_message(self.CellClicked(self, row, col))
