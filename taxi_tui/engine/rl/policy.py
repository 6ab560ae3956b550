"""The whole table at a glance: for one passenger location and destination (Taxi; the grid worlds
have one slice), each cell's greedy action, ties as ties, its value (max Q), and whether learning
ever touched it. The app's policy map and ``taxi-tui policy`` both draw a :class:`PolicySlice`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, TAXI_LOCATIONS, action_names, family_of, grid_shape, shape_of
from taxi_tui.engine.rl.grid_map import DIRECTIONS

#: How a greedy move is drawn, by direction; pickup and dropoff by letter.
ARROWS = {"south": "↓", "north": "↑", "east": "→", "west": "←"}
MARKS = {"pickup": "p", "dropoff": "d"}
#: Passenger places a Taxi slice can show, in the order a key cycles them.
PASSENGER_PLACES = (*TAXI_LOCATIONS, "taxi")
#: A cell no step starts from, and one whose values were never updated.
END, FRESH = "■", "·"
#: Values are equal (a tie) when they differ by less than this.
TIE = 1e-9


def glyph(name: str) -> str:
    """``↑`` for a move north (or up), ``p`` for pickup: one character per action."""
    direction = DIRECTIONS.get(name)
    return ARROWS[direction] if direction else MARKS.get(name, name[:1])


@dataclass(frozen=True, eq=False)
class PolicySlice:
    """One slice of a Q-table laid out on the grid (arrays are rows x columns).

    Attributes:
        states: the state of each cell.
        best: the greedy actions of each cell (several on a tie), by number.
        values: the cell's value, max Q (0 at an end).
        fresh: True where every Q-value of the state is still its start value (never updated).
        terminal: True where no step starts (a hole, the goal, or Taxi's delivered passenger).
        passenger, destination: the Taxi slice shown (None for the grid worlds).
    """

    names: tuple[str, ...]
    states: np.ndarray
    best: tuple[tuple[tuple[int, ...], ...], ...]
    values: np.ndarray
    fresh: np.ndarray
    terminal: np.ndarray
    passenger: int | None = None
    destination: int | None = None

    @property
    def rows(self) -> int:
        return int(self.states.shape[0])

    @property
    def cols(self) -> int:
        return int(self.states.shape[1])

    def cell_glyph(self, row: int, col: int) -> str:
        """What the map draws in a cell: the greedy move(s), ``·`` when never updated, ``■`` terminal."""
        if self.terminal[row, col]:
            return END
        if self.fresh[row, col]:
            return FRESH
        return "".join(glyph(self.names[a]) for a in self.best[row][col])

    def title(self) -> str:
        """``passenger at Y, destination R`` for Taxi, "" for the grid worlds."""
        if self.passenger is None:
            return ""
        where = "in the taxi" if self.passenger == TAXI_IN_TAXI else f"at {TAXI_LOCATIONS[self.passenger]}"
        return f"passenger {where}, destination {TAXI_LOCATIONS[self.destination]}"

    def to_json(self) -> dict[str, Any]:
        """``actions`` (the greedy action's name, or a list of names on a tie) and ``values``."""
        def names(cell: tuple[int, ...]) -> str | list[str]:
            return self.names[cell[0]] if len(cell) == 1 else [self.names[a] for a in cell]

        return {
            "passenger": None if self.passenger is None else PASSENGER_PLACES[self.passenger],
            "destination": None if self.destination is None else TAXI_LOCATIONS[self.destination],
            "actions": [[names(cell) for cell in row] for row in self.best],
            "values": [[float(v) for v in row] for row in self.values],
            "never_updated": [[bool(f) for f in row] for row in self.fresh],
        }


def slice_states(env: gym.Env, passenger: int | None, destination: int | None) -> np.ndarray:
    """The state of each cell for this passenger location and destination (rows x columns)."""
    rows, cols = grid_shape(env)
    if family_of(env.spec.id if env.spec else "") != "taxi":
        return np.arange(rows * cols).reshape(rows, cols)
    encode = env.unwrapped.encode
    return np.array([[encode(r, c, passenger, destination) for c in range(cols)] for r in range(rows)])


def terminal_states(env: gym.Env) -> np.ndarray:
    """True for every state no step starts from: every action of it stays and ends, or it cannot be
    entered but by ending (Taxi's passenger at the destination)."""
    table = env.unwrapped.P
    n = shape_of(env)[0]
    ends = np.zeros(n, dtype=bool)
    for s in range(n):
        ends[s] = all(all(int(s2) == s and done for _, s2, _, done in table[s][a]) for a in table[s])
    if family_of(env.spec.id if env.spec else "") == "taxi":
        decode = env.unwrapped.decode
        for s in range(n):
            _, _, p, d = decode(s)
            ends[s] = ends[s] or p == d
    # A state every step into ends on (the cliff's goal: P lets a step start there, none ever does).
    entered, entered_live = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    for s in np.flatnonzero(~ends):
        for a in table[s]:
            for prob, s2, _, done in table[s][a]:
                if prob > 0 and int(s2) != s:
                    entered[s2] = True
                    entered_live[s2] |= not done
    return ends | (entered & ~entered_live)


def policy_slice(env: gym.Env, q: np.ndarray, passenger: int | None = None, destination: int | None = None,
                 start_value: float | None = None, terminal: np.ndarray | None = None) -> PolicySlice:
    """The slice of ``q`` for one passenger place (0-3 a pad, 4 in the taxi) and destination (0-3).

    ``start_value`` is the table's initial Q (a state whose values all still equal it was never
    updated); None when unknown. Raises ValueError for a slice out of range.
    """
    taxi = family_of(env.spec.id if env.spec else "") == "taxi"
    if taxi:
        passenger = 0 if passenger is None else int(passenger)
        destination = 0 if destination is None else int(destination)
        if not (0 <= passenger <= TAXI_IN_TAXI and 0 <= destination < len(TAXI_LOCATIONS)):
            raise ValueError(f"no Taxi slice for passenger {passenger} and destination {destination}")
    else:
        passenger = destination = None
    states = slice_states(env, passenger, destination)
    rows = q[states]  # rows x cols x actions
    values = rows.max(axis=2)
    best = tuple(tuple(tuple(int(a) for a in np.flatnonzero(cell >= cell.max() - TIE)) for cell in row)
                 for row in rows)
    fresh = (np.zeros(states.shape, dtype=bool) if start_value is None
             else np.all(np.abs(rows - start_value) <= TIE, axis=2))
    ends = (terminal if terminal is not None else terminal_states(env))[states]
    # Nothing follows an end, whatever a table holds there (its start value, or a Taxi optimum that
    # plans on from a delivered passenger): an end state is worth 0.
    values = np.where(ends, 0.0, values)
    names = action_names(env)
    return PolicySlice(names, states, best, values, fresh & ~ends, ends, passenger, destination)


def disagreements(learned: PolicySlice, optimal: PolicySlice) -> np.ndarray:
    """True where the greedy agent of ``learned`` (the first of its best) is not among the optimal moves."""
    out = np.zeros(learned.states.shape, dtype=bool)
    for r in range(learned.rows):
        for c in range(learned.cols):
            if not learned.terminal[r, c]:
                out[r, c] = learned.best[r][c][0] not in optimal.best[r][c]
    return out


def value_bins(values: np.ndarray, mask: np.ndarray, bins: int = 5) -> np.ndarray:
    """Edges of ``bins`` equal value ranges over the cells where ``mask`` holds (bins + 1 numbers)."""
    shown = values[mask]
    low, high = (float(shown.min()), float(shown.max())) if shown.size else (0.0, 1.0)
    if high - low < TIE:
        high = low + 1.0
    return np.linspace(low, high, bins + 1)


def slice_lines(cut: PolicySlice, optimal: PolicySlice | None = None) -> list[str]:
    """The slice as text, for slides and handouts: one row of cells per grid row, each cell the
    greedy move(s) and the value; ``*`` marks where the learned policy disagrees with the optimum."""
    differs = disagreements(cut, optimal) if optimal is not None else np.zeros(cut.states.shape, dtype=bool)
    width = 11
    lines = []
    if cut.title():
        lines.append(cut.title())
    border = "+" + "+".join("-" * width for _ in range(cut.cols)) + "+"
    lines.append(border)
    for r in range(cut.rows):
        cells = []
        for c in range(cut.cols):
            mark = cut.cell_glyph(r, c) + ("*" if differs[r, c] else "")
            value = "" if cut.terminal[r, c] else f"{cut.values[r, c]:.2f}"
            cells.append(f"{mark:<4}{value:>7}"[:width].ljust(width))
        lines.append("|" + "|".join(cells) + "|")
        lines.append(border)
    return lines
