"""The map and the state editor of a :class:`~taxi_tui.widgets.board.Board`: its ``v , . V``,
``e``, ``enter``, ``escape`` and a click on a cell (the arrows, p and d reach the editor through the
Board's own action keys). A mixin of Board, which holds the reactives and the messages used here."""

from __future__ import annotations

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.widgets.board_map import StateEditor
from taxi_tui.widgets.map_layer import MapView
from taxi_tui.widgets.taxi_grid import TaxiGrid


class MapAndEditor:
    """Board's map and editor actions (``self`` is the Board)."""

    # The map.
    def action_toggle_map(self) -> None:
        """Show or hide the map."""
        self.map_on = not self.map_on

    def watch_map_on(self) -> None:
        self.show_map()
        self.screen.refresh_bindings()

    def action_map_passenger(self) -> None:
        self.map.next_passenger(self.state_parts)
        self.show_map()

    def action_map_destination(self) -> None:
        self.map.next_destination(self.state_parts)
        self.show_map()

    def action_map_source(self) -> None:
        self.notify(f"Map: {self.map.next_source()}", timeout=2)
        self.show_map()

    def map_view(self) -> MapView | None:
        """What the map draws now (None when it is off)."""
        if not self.map_on:
            return None
        q, start = self.source.table()
        return self.map.view(q, start, self.state_parts)

    def show_map(self) -> None:
        """Draw the map on the grid again, or take it away (call it when the source changed elsewhere)."""
        grids = self.query(TaxiGrid)  # one walk of the board's widgets (asked twice, it walked them twice)
        grid = grids.first() if grids else None
        if grid is None:
            return
        if not self.map_on and grid.policy is None:
            return
        view = self.map_view()
        grid.policy = view
        self.post_message(self.MapChanged(self, view))

    # The state editor.
    def action_edit_state(self) -> None:
        """Start (or leave) the state editor at the env's state."""
        if self.editing:
            self.action_edit_cancel()
            return
        self.playing = False
        self.editor = StateEditor(self.source.env, self.source.state())
        self.editing = True
        self.notify("State editor: arrows move, p and d choose passenger and destination, enter puts it there, "
                    "esc cancels.", timeout=4)

    def watch_editing(self) -> None:
        self.screen.refresh_bindings()
        self._edited(moved=False)

    def _edited(self, moved: bool = True) -> None:
        if moved:  # the map follows the edited state's slice again
            self.map.slice = None
        self.show_map()
        self.post_message(self.StateEdited(self, self.edited_state))

    def action_edit_apply(self) -> None:
        """Go to the state the editor shows."""
        if self.editing:
            state = self.editor.state
            self.editing = False
            self.put(state)

    def action_edit_cancel(self) -> None:
        self.editing = False

    def put(self, state: int) -> None:
        """Put the source in ``state``."""
        try:
            said = self.source.put(state)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        if said:
            self.notify(said, timeout=2)
        self.show_map()
        self.post_message(self.StatePut(self, state))

    def on_taxi_grid_cell_clicked(self, event: TaxiGrid.CellClicked) -> None:
        """A click puts the taxi in that cell (in the editor: there it is shown; else it goes there)."""
        event.stop()
        if not self.source.EDITABLE:
            return
        if self.editing:
            self.editor.place(event.row, event.col)
            self._edited()
            return
        editor = StateEditor(self.source.env, self.source.state())
        editor.place(event.row, event.col)
        self.put(editor.state)
