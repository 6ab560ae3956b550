"""The map editor: draw a FrozenLake map, from the env's own or an empty one, and make it the env.

Arrows move the cursor, ``s`` ``f`` ``h`` ``g`` put a start, frozen ice, a hole or a goal there (a
click puts the next tile), ``+`` and ``-`` make the lake larger or smaller (up to 12 x 12), ``e``
empties it. The map is checked as it is drawn; enter makes it the env: the screen that asked is made
again on it (the Learn screen with the same run's settings, learning from the start), in its place.
Escape leaves everything as it was.
"""

from __future__ import annotations

from dataclasses import replace
from typing import ClassVar

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding, BindingType
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Static

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.envs import EnvConfig, make_env
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.rl.lake_maps import MapDraft
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.messages import ScreenRequested
from taxi_tui.widgets.lake_canvas import CELL, LakeCanvas

KEYS = ("arrows move · s f h g: start, frozen, hole, goal (or click a cell) · + - size · e empty · "
        "enter: make it the env · esc: leave it")


class MapEditor(ModalScreen[None]):
    """Draw the lake of ``config`` (a FrozenLake env) for the screen of ``session`` (a drive session or
    a learner), which is made again on the drawn map."""

    DEFAULT_CSS = """
    MapEditor {
        align: center middle;
        #map-box { width: auto; max-width: 100%; height: auto; border: round $accent; padding: 0 1;
                   background: $surface; }
        #map-keys { width: 48; color: $text-muted; }
        #map-check { width: 48; height: 2; }
        #map-check.-bad { color: $text-error; }
        #map-check.-good { color: $text-success; }
    }
    """

    BINDINGS: ClassVar[list[BindingType]] = [
        Binding("up", "navigate(-1, 0)", "Up", show=False),
        Binding("down", "navigate(1, 0)", "Down", show=False),
        Binding("left", "navigate(0, -1)", "Left", show=False),
        Binding("right", "navigate(0, 1)", "Right", show=False),
        Binding("s,S", "paint('S')", "Start", tooltip="The start here (the old one becomes ice)."),
        Binding("f,F", "paint('F')", "Frozen", tooltip="Frozen ice here."),
        Binding("h,H", "paint('H')", "Hole", tooltip="A hole here: the episode ends in it, with nothing."),
        Binding("g,G", "paint('G')", "Goal", tooltip="A goal here: reaching it pays 1."),
        Binding("plus,equals_sign", "resize(1)", "Larger", key_display="+", tooltip="One row and column more."),
        Binding("minus", "resize(-1)", "Smaller", tooltip="One row and column less."),
        Binding("e", "clear", "Empty", tooltip="An empty lake of this size: the start top left, the goal bottom right."),
        Binding("enter", "apply", "Use map", tooltip="Make the drawn map the env (when it can be used)."),
        Binding("escape", "cancel", "Leave", tooltip="Leave the editor; the env keeps its map."),
    ]

    def __init__(self, config: EnvConfig, rows, session: object | None = None) -> None:
        super().__init__()
        self.config = config
        self.session = session
        self.draft = MapDraft(rows)

    @classmethod
    def of(cls, config: EnvConfig, session: object | None = None) -> MapEditor:
        """The editor over ``config``'s own map."""
        env = make_env(config)
        try:
            return cls(config, GridMap.from_env(env).tiles, session)
        finally:
            env.close()

    def compose(self) -> ComposeResult:
        with Vertical(id="map-box"):
            yield LakeCanvas(self.draft, id="lake")
            yield Static(id="map-check", markup=False)
            yield Static(KEYS, id="map-keys", markup=False)

    def on_mount(self) -> None:
        self.query_one("#map-box").border_title = "Draw the lake"
        self._changed()

    def _changed(self) -> None:
        problem = self.draft.problem()
        rows, cols = self.draft.size
        canvas = self.query_one(LakeCanvas)
        canvas.styles.height, canvas.styles.width = rows, cols * CELL  # the box fits the lake
        canvas.refresh()
        check = self.query_one("#map-check", Static)
        check.update(f"{rows} x {cols}: " + (problem or "ready (enter makes it the env)"))
        check.set_class(problem is not None, "-bad")
        check.set_class(problem is None, "-good")

    def action_navigate(self, rows: int, cols: int) -> None:
        self.draft.move(rows, cols)
        self._changed()

    def action_paint(self, tile: str) -> None:
        self.draft.paint(tile)
        self._changed()

    def action_resize(self, by: int) -> None:
        self.draft.resize(max(self.draft.size) + by)
        self._changed()

    def action_clear(self) -> None:
        self.draft.clear()
        self._changed()

    @on(LakeCanvas.CellClicked)
    def _clicked(self, event: LakeCanvas.CellClicked) -> None:
        self.draft.cycle(event.row, event.col)
        self._changed()

    def action_apply(self) -> None:
        """Make the screen that asked again on the drawn map, once it can be used."""
        problem = self.draft.problem()
        if problem is not None:
            self.notify(problem, title="Map", severity="warning")
            return
        kwargs = {k: v for k, v in self.config.kwargs.items() if k != "map_name"}
        config = replace(self.config, kwargs={**kwargs, "desc": list(self.draft.rows)})
        try:
            make_env(config).close()
            request = self._screen_on(config)
        except TaxiTuiError as exc:
            self.notify(str(exc), title="Map", severity="error")
            return
        # Handled once this editor is gone: the new screen takes the place of the one that asked.
        self.app.post_message(request)
        self.dismiss(None)

    def _screen_on(self, config: EnvConfig) -> ScreenRequested:
        """The request for the asking screen made again on ``config``: a learner learns from the start
        with the same run's settings (and seed); a drive starts with you at the wheel (no table fits yet)."""
        if isinstance(self.session, LearnSession):
            session = LearnSession(replace(self.session.config, env=config))
            return ScreenRequested("learn", config, session=session, replace=True)
        return ScreenRequested("drive", config, replace=True)

    def action_cancel(self) -> None:
        self.dismiss(None)

