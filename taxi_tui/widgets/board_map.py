"""What a Board's map and state editor hold, apart from the widget: the map's slice and source
(with the optimum computed once), and the state being edited.

The map draws one slice of the table: for Taxi, one passenger place and destination (``,`` and ``.``
step through all 20; by default the slice of the current state, or after a delivery the slice just
driven, the passenger aboard), for the grid worlds the only one.
Its source is the learned table, the exact optimum (value iteration), or the learned table with the
cells where it differs from the optimum marked ``*``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, TAXI_LOCATIONS, decode_state, encode_state, grid_shape
from taxi_tui.widgets.map_layer import MapView

if TYPE_CHECKING:
    import gymnasium as gym
    import numpy as np

SOURCES = ("learned", "optimal", "differences")
SOURCE_LABELS = {"learned": "the learned table", "optimal": "the exact optimum (value iteration)",
                 "differences": "the learned table; * where it differs from the optimum"}
MOVES = {"south": (1, 0), "north": (-1, 0), "east": (0, 1), "west": (0, -1)}


class BoardMap:
    """The map's choices for the env ``env_of()`` gives, of ``family``; ``optimum`` gives the exact
    optimal Q of the env as it is now (its time limit and rewards can change under the map: the
    callable's own cache keeps it cheap). The env is asked for only when a map is drawn: a Board's
    first frame is drawn before its env is made."""

    def __init__(self, env_of: Callable[[], gym.Env], family: str, optimum: Callable[[], np.ndarray]) -> None:
        self._env_of = env_of
        self.family = family
        self.source = "learned"
        self.slice: tuple[int, int] | None = None  # (passenger, destination); None: the current state's
        self.optimum_q = optimum
        self._terminal: np.ndarray | None = None

    @property
    def env(self) -> gym.Env:
        return self._env_of()

    def current_slice(self, parts: tuple[int, ...]) -> tuple[int, int] | tuple[None, None]:
        """The Taxi slice shown: the one chosen with , and ., else that of the state ``parts``."""
        if self.family != "taxi":
            return None, None
        if self.slice is not None:
            return self.slice
        passenger, destination = int(parts[2]), int(parts[3])
        if passenger == destination:
            # Delivered: that slice is all ends (■); show the one the taxi just drove, passenger aboard.
            return TAXI_IN_TAXI, destination
        return passenger, destination

    def next_passenger(self, parts: tuple[int, ...]) -> None:
        from taxi_tui.engine.rl.policy import PASSENGER_PLACES

        passenger, destination = self.current_slice(parts)
        self.slice = ((passenger + 1) % len(PASSENGER_PLACES), destination)

    def next_destination(self, parts: tuple[int, ...]) -> None:
        passenger, destination = self.current_slice(parts)
        self.slice = (passenger, (destination + 1) % len(TAXI_LOCATIONS))

    def next_source(self) -> str:
        """The next source; returns what the map now shows, in words."""
        self.source = SOURCES[(SOURCES.index(self.source) + 1) % len(SOURCES)]
        return SOURCE_LABELS[self.source]

    def view(self, q: np.ndarray | None, start: float | None, parts: tuple[int, ...]) -> MapView:
        """What the map draws for the table ``q`` (None: only the optimum) around the state ``parts``."""
        # Imported here: the first frame draws no map.
        from taxi_tui.engine.rl.policy import disagreements, policy_slice, terminal_states, value_bins

        if self._terminal is None:
            self._terminal = terminal_states(self.env)
        passenger, destination = self.current_slice(parts)
        optimal = None
        if self.source != "learned" or q is None:
            optimal = policy_slice(self.env, self.optimum_q(), passenger, destination, None, self._terminal)
        if self.source == "optimal" or q is None:
            cut, differs, source = optimal, None, "optimal (value iteration)"
        else:
            cut = policy_slice(self.env, q, passenger, destination, start, self._terminal)
            differs = disagreements(cut, optimal) if optimal is not None else None
            source = "learned" if differs is None else "learned, * differs from the optimum"
        shown = ~cut.terminal & ~cut.fresh
        return MapView(cut, value_bins(cut.values, shown), differs, source)


class StateEditor:
    """A state of ``env`` being put together by hand: walls do not stop the taxi here."""

    def __init__(self, env: gym.Env, state: int) -> None:
        self.env = env
        self.parts = tuple(int(x) for x in decode_state(env, state))

    @property
    def state(self) -> int:
        return int(encode_state(self.env, self.parts))

    def move(self, direction: str) -> None:
        rows, cols = grid_shape(self.env)
        drow, dcol = MOVES[direction]
        self.place(min(max(self.parts[0] + drow, 0), rows - 1), min(max(self.parts[1] + dcol, 0), cols - 1))

    def place(self, row: int, col: int) -> None:
        self.parts = (int(row), int(col), *self.parts[2:])

    def cycle(self, index: int) -> None:
        """The passenger place (index 2) or the destination (index 3), to the next one."""
        if len(self.parts) < 4:
            return
        parts = list(self.parts)
        places = TAXI_IN_TAXI + 1 if index == 2 else len(TAXI_LOCATIONS)
        parts[index] = (parts[index] + 1) % places
        if parts[2] == parts[3]:  # a passenger waiting at the destination is no state an episode is in
            parts[index] = (parts[index] + 1) % places
        self.parts = tuple(parts)
