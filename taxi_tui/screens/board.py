"""The base of every screen that shows the grid: the policy and value map of the whole table, and
(where the screen allows it) the state editor.

The map (``v``) draws one slice of the table: for Taxi, one passenger place and destination (``,``
and ``.`` step through all 20; by default the slice of the current state), for the grid worlds the
only one. ``V`` switches between the learned table, the exact optimum (value iteration) and the
learned table with the cells where it differs from the optimum marked ``*``.

The editor (``e``, or a click on a cell) puts the taxi anywhere: arrows move it, ``p`` and ``d``
choose the passenger's place and the destination, ``enter`` puts the env in that state.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from textual import on
from textual.binding import Binding
from textual.reactive import reactive

from taxi_tui.engine.rl.envs import (
    TAXI_IN_TAXI, TAXI_LOCATIONS, EnvConfig, action_names, decode_state, encode_state, family_of, grid_shape,
)
from taxi_tui.engine.rl.policy import PASSENGER_PLACES, disagreements, policy_slice, terminal_states, value_bins
from taxi_tui.screens.action_keys import direction_action
from taxi_tui.screens.playback import PlaybackScreen
from taxi_tui.widgets.map_layer import MapView
from taxi_tui.widgets.taxi_grid import TaxiGrid

MAP = Binding.Group("Map", compact=True)
SOURCES = ("learned", "optimal", "differences")
SOURCE_LABELS = {"learned": "the learned table", "optimal": "the exact optimum (value iteration)",
                 "differences": "the learned table; * where it differs from the optimum"}
MAP_ACTIONS = {"map_passenger", "map_destination", "map_source"}
EDIT_ACTIONS = {"edit_apply"}


class BoardScreen(PlaybackScreen):
    """A playback screen with a grid. Subclasses say what the grid shows (:meth:`board_env`,
    :meth:`board_table`, :meth:`board_state`) and, if ``EDITABLE``, how to go to a state
    (:meth:`apply_state`)."""

    EDITABLE = True
    #: Whether ``escape`` quits the app when this is its only screen (the drive screen's q does).
    CLOSE_QUITS = True

    BINDINGS = [
        Binding("v", "toggle_map", "Map", tooltip="Show or hide the policy and value map of the whole table."),
        Binding("comma", "map_passenger", "Passenger", group=MAP, key_display=",",
                tooltip="Map: the next passenger place (R, G, Y, B, in the taxi)."),
        Binding("full_stop", "map_destination", "Destination", group=MAP, key_display=".",
                tooltip="Map: the next destination (R, G, Y, B)."),
        Binding("V", "map_source", "Learned/optimal", group=MAP, key_display="V",
                tooltip="Map: the learned table, the exact optimum, or the learned one with * where they differ."),
        Binding("e", "edit_state", "Edit state",
                tooltip="State editor: arrows move the taxi, p and d choose passenger and destination, enter goes."),
        Binding("enter", "edit_apply", "Put it there", show=False, tooltip="State editor: go to the state shown."),
        Binding("escape", "close", "Close", tooltip="Leave the state editor; else close this screen and go back."),
    ]

    map_on: reactive[bool] = reactive(False, init=False)
    editing: reactive[bool] = reactive(False, init=False)

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.map_source = "learned"
        self.map_slice: tuple[int, int] | None = None  # (passenger, destination); None: the current state's
        self.edit_parts: tuple[int, ...] | None = None
        self._optimum_q: np.ndarray | None = None
        self._terminal: np.ndarray | None = None

    # What a subclass provides.
    def board_env(self) -> gym.Env:
        raise NotImplementedError

    def board_config(self) -> EnvConfig:
        raise NotImplementedError

    def board_table(self) -> tuple[np.ndarray | None, float | None]:
        """The table the map draws and its start value (None: unknown), or (None, None)."""
        return None, None

    def board_state(self) -> int:
        """The state the env is in now."""
        raise NotImplementedError

    def apply_state(self, state: int) -> None:
        """Go to ``state`` (the editor's enter)."""

    def board_changed(self) -> None:
        """Show the board again (the editor moved, the map changed)."""

    # The map.
    @property
    def family(self) -> str:
        env = self.board_env()
        return family_of(env.spec.id if env.spec else "")

    def check_map(self, action: str) -> bool | None:
        """``check_action``'s answer for the map and editor actions (None: not one of them)."""
        if action in MAP_ACTIONS:
            if not self.map_on:
                return False
            return self.family == "taxi" or action == "map_source"
        if action == "edit_state":
            return self.EDITABLE
        if action in EDIT_ACTIONS:
            return self.editing
        if action == "close":
            return self.editing or self.CLOSE_QUITS or self.stacked
        return None

    @property
    def stacked(self) -> bool:
        """Whether this screen was opened over another (escape goes back to it)."""
        stack = self.app.screen_stack
        return bool(stack) and stack[0] is not self

    def action_toggle_map(self) -> None:
        """Show or hide the map."""
        self.map_on = not self.map_on

    def watch_map_on(self) -> None:
        self.show_map()
        self.refresh_bindings()

    def current_slice(self) -> tuple[int, int] | tuple[None, None]:
        """The Taxi slice the map shows: the one chosen with , and ., else the current state's."""
        if self.family != "taxi":
            return None, None
        if self.map_slice is not None:
            return self.map_slice
        parts = self.edit_parts if self.editing and self.edit_parts else decode_state(self.board_env(),
                                                                                         self.board_state())
        return int(parts[2]), int(parts[3])

    def action_map_passenger(self) -> None:
        passenger, destination = self.current_slice()
        self.map_slice = ((passenger + 1) % len(PASSENGER_PLACES), destination)
        self.show_map()

    def action_map_destination(self) -> None:
        passenger, destination = self.current_slice()
        self.map_slice = (passenger, (destination + 1) % len(TAXI_LOCATIONS))
        self.show_map()

    def action_map_source(self) -> None:
        self.map_source = SOURCES[(SOURCES.index(self.map_source) + 1) % len(SOURCES)]
        self.notify(f"Map: {SOURCE_LABELS[self.map_source]}", timeout=2)
        self.show_map()

    def optimum_q(self) -> np.ndarray:
        """The exact optimal Q of the env (value iteration over its time limit), computed once."""
        if self._optimum_q is None:
            from taxi_tui.engine.rl.evaluate import value_iteration  # with the map, not the first frame
            from taxi_tui.engine.rl.model import compile_model

            config = self.board_config()
            self._optimum_q = value_iteration(compile_model(self.board_env()), config.time_limit() or 1000).q
        return self._optimum_q

    def map_view(self) -> MapView | None:
        """What the map draws now (None when it is off or there is no table to draw)."""
        q, start = self.board_table()
        if not self.map_on:
            return None
        env = self.board_env()
        if self._terminal is None:
            self._terminal = terminal_states(env)
        passenger, destination = self.current_slice()
        optimal = None
        if self.map_source != "learned" or q is None:
            optimal = policy_slice(env, self.optimum_q(), passenger, destination, None, self._terminal)
        if self.map_source == "optimal" or q is None:
            cut, differs, source = optimal, None, "optimal (value iteration)"
        else:
            cut = policy_slice(env, q, passenger, destination, start, self._terminal)
            differs = disagreements(cut, optimal) if optimal is not None else None
            source = "learned" if differs is None else "learned, * differs from the optimum"
        shown = ~cut.terminal & ~cut.fresh
        return MapView(cut, value_bins(cut.values, shown), differs, source)

    def show_map(self) -> None:
        """Draw the map on the grid (or take it away)."""
        if not self.query(TaxiGrid):  # not composed yet (is_mounted is False in on_mount, when it may be called)
            return
        view = self.map_view()
        self.board_grid().policy = view
        self.map_shown(view)

    def board_grid(self) -> TaxiGrid:
        """The grid the map is drawn on."""
        return self.query_one(TaxiGrid)

    def map_shown(self, view: MapView | None) -> None:
        """Tell the legend what the map shows (subclasses place the legend)."""

    # The state editor.
    def action_edit_state(self) -> None:
        """Start (or leave) the state editor at the env's state."""
        if not self.EDITABLE:
            return
        if self.editing:
            self.action_edit_cancel()
            return
        self.playing = False
        self.edit_parts = tuple(int(x) for x in decode_state(self.board_env(), self.board_state()))
        self.editing = True
        self.notify("State editor: arrows move, p and d choose passenger and destination, enter puts it there, "
                    "esc cancels.", timeout=4)

    def watch_editing(self) -> None:
        self.refresh_bindings()
        self.board_changed()
        self.show_map()

    def edited_state(self) -> int:
        return encode_state(self.board_env(), self.edit_parts)

    def edit_move(self, direction: str) -> None:
        """Move the edited taxi one cell (walls do not stop the editor)."""
        rows, cols = grid_shape(self.board_env())
        drow, dcol = {"south": (1, 0), "north": (-1, 0), "east": (0, 1), "west": (0, -1)}[direction]
        parts = list(self.edit_parts)
        parts[0] = min(max(parts[0] + drow, 0), rows - 1)
        parts[1] = min(max(parts[1] + dcol, 0), cols - 1)
        self._set_parts(parts)

    def edit_cycle(self, index: int) -> None:
        """The edited passenger place (index 2) or destination (index 3), to the next one."""
        if len(self.edit_parts) < 4:
            return
        parts = list(self.edit_parts)
        places = TAXI_IN_TAXI + 1 if index == 2 else len(TAXI_LOCATIONS)
        parts[index] = (parts[index] + 1) % places
        if parts[2] == parts[3]:  # a passenger waiting at the destination is no state an episode is in
            parts[index] = (parts[index] + 1) % places
        self._set_parts(parts)

    def _set_parts(self, parts) -> None:
        self.edit_parts = tuple(parts)
        self.map_slice = None
        self.board_changed()
        self.show_map()

    def action_edit_apply(self) -> None:
        """Go to the state the editor shows."""
        if self.editing:
            state = self.edited_state()
            self.editing = False
            self.apply_state(state)

    def action_edit_cancel(self) -> None:
        self.editing = False

    # Closing.
    def action_close(self) -> None:
        """Leave the editor; else close the screen (back to the one below, or quit when it is the only one)."""
        if self.editing:
            self.action_edit_cancel()
            return
        self.playing = False
        self.closing()
        if self.stacked:
            self.dismiss()
        elif self.CLOSE_QUITS:
            self.app.exit(0)

    def closing(self) -> None:
        """Stop what the screen runs, before it closes."""

    # The env's action keys: the editor's keys while it is open, else the screen's take_action.
    def take_action(self, action: int) -> None:
        """What the screen does with an action key (drive with it, answer with it); nothing by default."""

    def action_move(self, direction: str) -> None:
        """Move one cell (a bump into a wall still costs the step); in the editor, move the taxi."""
        if self.editing:
            self.edit_move(direction)
            return
        action = direction_action(action_names(self.board_env()), direction)
        if action is not None:
            self.take_action(action)

    def action_pickup(self) -> None:
        """Pick up; in the editor, the next passenger place."""
        self._named_action("pickup", 2)

    def action_dropoff(self) -> None:
        """Drop off; in the editor, the next destination."""
        self._named_action("dropoff", 3)

    def _named_action(self, name: str, part: int) -> None:
        if self.editing:
            self.edit_cycle(part)
            return
        names = action_names(self.board_env())
        if name in names:
            self.take_action(names.index(name))

    def action_take(self, action: int) -> None:
        """Take the action with this number (not in the editor)."""
        if not self.editing:
            self.take_action(int(action))

    @on(TaxiGrid.CellClicked)
    def cell_clicked(self, event: TaxiGrid.CellClicked) -> None:
        """A click puts the taxi in that cell (in the editor: there it is shown; else it goes there)."""
        event.stop()
        if not self.EDITABLE:
            return
        was_editing = self.editing
        if not was_editing:
            self.edit_parts = tuple(int(x) for x in decode_state(self.board_env(), self.board_state()))
        parts = list(self.edit_parts)
        parts[0], parts[1] = event.row, event.col
        self._set_parts(parts)
        if not was_editing:
            self.apply_state(self.edited_state())
