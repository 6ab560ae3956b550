"""What the grid widget draws, read once from the env's own map (``desc``, ``locs``, ``_cliff``).

Kept apart from the widget so the replay viewer and the tests can build a map without Textual.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from taxi_tui.engine.rl.envs import family_of, grid_shape

if TYPE_CHECKING:
    import gymnasium as gym

#: Direction of each action name, for showing which wall a move bumped into.
DIRECTIONS = {
    "south": "south", "down": "south",
    "north": "north", "up": "north",
    "east": "east", "right": "east",
    "west": "west", "left": "west",
}


@dataclass(frozen=True)
class GridMap:
    """The static part of a grid: size, tiles and walls.

    Attributes:
        family: "taxi", "frozenlake", "cliffwalking" or "generic".
        rows, cols: the grid's size.
        tiles: one string per row, one letter per cell: Taxi's pad letters (R G Y B) or a space,
            FrozenLake's S F H G, CliffWalking's S (start), G (goal), C (cliff) or ".".
        walls: cells ``(row, col)`` with a wall on their east side (between ``col`` and ``col + 1``).
        locs: Taxi's pads in the env's order (R, G, Y, B), as (row, col).
    """

    family: str
    rows: int
    cols: int
    tiles: tuple[str, ...]
    walls: frozenset[tuple[int, int]] = frozenset()
    locs: tuple[tuple[int, int], ...] = ()

    @classmethod
    def from_env(cls, env: gym.Env) -> GridMap:
        """Read the map of a Taxi, FrozenLake or CliffWalking env (any other: a plain grid)."""
        base = env.unwrapped
        family = family_of(env.spec.id if env.spec else "")
        rows, cols = grid_shape(env)
        if family == "taxi":
            return cls.of_taxi(_desc_rows(base.desc), tuple((int(r), int(c)) for r, c in base.locs))
        if family == "frozenlake":
            desc = _desc_rows(base.desc)
            return cls(family, rows, cols, tuple(desc))
        if family == "cliffwalking":
            cliff = base._cliff
            start = divmod(int(base.start_state_index), cols)
            goal = (rows - 1, cols - 1)
            tiles = tuple(
                "".join(
                    "S" if (r, c) == start else "G" if (r, c) == goal else "C" if cliff[r, c] else "."
                    for c in range(cols)
                )
                for r in range(rows)
            )
            return cls(family, rows, cols, tiles)
        return cls(family, rows, cols, tuple("." * cols for _ in range(rows)))

    @classmethod
    def of_taxi(cls, desc: list[str] | tuple[str, ...], locs: tuple[tuple[int, int], ...]) -> GridMap:
        """Read a Taxi map drawn as gymnasium's ``MAP`` is (``|`` a wall, ``:`` none, framed by ``+---+``)."""
        rows, cols = len(desc) - 2, (len(desc[0]) - 1) // 2
        tiles = tuple("".join(ch if ch in "RGYB" else " " for ch in desc[1 + r][1:-1:2]) for r in range(rows))
        walls = frozenset((r, c) for r in range(rows) for c in range(cols - 1) if desc[1 + r][2 + 2 * c] == "|")
        return cls("taxi", rows, cols, tiles, walls, locs)

    def wall_at(self, row: int, boundary: int) -> bool:
        """Whether the vertical boundary left of column ``boundary`` in ``row`` is a wall."""
        if boundary <= 0 or boundary >= self.cols:
            return True
        return (row, boundary - 1) in self.walls

    def tile(self, row: int, col: int) -> str:
        return self.tiles[row][col]


def _desc_rows(desc) -> list[str]:
    """gymnasium's ``desc`` (an array of one-byte strings) as a list of str rows."""
    return [b"".join(row).decode() for row in desc]
