"""FrozenLake maps a teacher draws: rows of S (start), F (frozen), H (hole) and G (goal).

A map comes from a text file (``--env-arg desc=FILE``), from rows typed inline (``desc=SFF,FHF,FFG``),
from a lesson's folder or from the app's map editor; each is checked here the same way (rectangular,
at most 12 x 12, one start, a goal, a goal reachable from the start) and then given to gymnasium as
FrozenLake's ``desc``. The rows are kept in the env's config, so tables and replays record the map.
"""

from __future__ import annotations

import hashlib
import re
from collections import deque
from pathlib import Path

from taxi_tui.engine.errors import EnvError, printable
from taxi_tui.engine.files.reading import FileProblem, read_bounded

#: The most rows (and columns) a drawn map may have.
MAX_SIDE = 12
#: The tiles, in the order the editor names them.
TILES = "SFHG"
#: A map file is at most this big: 12 rows of 12 tiles with room for spaces and comments.
MAX_MAP_BYTES = 4096
_INLINE = re.compile(r"[SFHGsfhg]+(,[SFHGsfhg]+)+")


class MapError(EnvError):
    """A map that cannot be used; the message is one line."""


def check_map(rows) -> tuple[str, ...]:
    """``rows`` as a map (upper-case tiles), if it is one a lake can be made of.

    Raises:
        MapError: for rows of different lengths, a side beyond ``MAX_SIDE``, a tile that is not one of
            ``TILES``, no start or more than one, no goal, or no goal reachable from the start.
    """
    rows = tuple(str(r).strip().upper() for r in rows)
    if not rows or not rows[0]:
        raise MapError("the map is empty: give rows of S, F, H and G")
    widths = {len(r) for r in rows}
    if len(widths) > 1:
        raise MapError(f"the map's rows differ in length ({', '.join(str(w) for w in sorted(widths))}): "
                       "every row needs as many tiles")
    height, width = len(rows), len(rows[0])
    if width < 2:  # gymnasium's FrozenLake reads a row of one tile as a single letter and fails
        raise MapError(f"the map is {height} x 1: a row needs at least 2 tiles")
    if height > MAX_SIDE or width > MAX_SIDE:
        raise MapError(f"the map is {height} x {width} ({height * width:,} cells); at most {MAX_SIDE} x {MAX_SIDE} "
                       f"({MAX_SIDE * MAX_SIDE} cells)")
    bad = sorted(set("".join(rows)) - set(TILES))
    if bad:
        raise MapError(f"the map holds {printable(', '.join(repr(c) for c in bad[:8]))}: use only S (start), "
                       "F (frozen), H (hole) and G (goal)")
    starts = sum(r.count("S") for r in rows)
    if starts != 1:
        raise MapError(f"the map has {starts} starts (S): it needs exactly one")
    if not any("G" in r for r in rows):
        raise MapError("the map has no goal (G)")
    if not goal_reachable(rows):
        raise MapError("no goal (G) can be reached from the start (S): holes (H) block every way")
    return rows


def goal_reachable(rows: tuple[str, ...]) -> bool:
    """Whether a goal can be reached from the start by moves up, down, left and right, around holes."""
    start = next((r, c) for r, row in enumerate(rows) for c, tile in enumerate(row) if tile == "S")
    seen, todo = {start}, deque([start])
    while todo:
        r, c = todo.popleft()
        if rows[r][c] == "G":
            return True
        for dr, dc in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            nr, nc = r + dr, c + dc
            if 0 <= nr < len(rows) and 0 <= nc < len(rows[0]) and (nr, nc) not in seen and rows[nr][nc] != "H":
                seen.add((nr, nc))
                todo.append((nr, nc))
    return False


def parse_map(text: str) -> tuple[str, ...]:
    """The map in a file's text: one row a line; blank lines, spaces and ``#`` comments are ignored.

    Raises:
        MapError: for a map :func:`check_map` refuses.
    """
    rows = [line.split("#", 1)[0].replace(" ", "").replace("\t", "") for line in text.splitlines()]
    return check_map([r for r in rows if r])


def read_map(path: Path | str) -> tuple[str, ...]:
    """The map in the text file ``path`` (a regular file of at most ``MAX_MAP_BYTES``).

    Raises:
        MapError: naming the file and what is wrong with it.
    """
    name = printable(path)
    try:
        data = read_bounded(path, MAX_MAP_BYTES)
        return parse_map(data.decode("utf-8-sig"))  # an editor's byte-order mark is no tile
    except FileProblem as exc:
        raise MapError(f"map {name}: {exc}") from None
    except UnicodeDecodeError:
        raise MapError(f"map {name}: not a text file") from None
    except MapError as exc:
        raise MapError(f"map {name}: {exc}") from None


def map_arg(value: str) -> list[str]:
    """What ``--env-arg desc=VALUE`` gives FrozenLake: the rows typed inline (``SFF,FHF,FFG``) or
    those of the file named.

    Raises:
        MapError: for a map that cannot be read or used.
    """
    if not value.strip():
        raise MapError("desc= needs a map: a text file of rows of S, F, H and G, or the rows (desc=SFF,FHF,FFG)")
    if _INLINE.fullmatch(value.strip()):
        return list(check_map(value.strip().split(",")))
    return list(read_map(Path(value).expanduser()))


def empty_map(size: int) -> tuple[str, ...]:
    """A ``size`` x ``size`` lake with no holes: the start top left, the goal bottom right."""
    size = max(2, min(int(size), MAX_SIDE))
    rows = ["F" * size for _ in range(size)]
    rows[0] = "S" + rows[0][1:]
    rows[-1] = rows[-1][:-1] + "G"
    return tuple(rows)


def map_text(rows) -> str:
    """A map as its file holds it: one row a line."""
    return "\n".join(rows) + "\n"


def map_label(rows) -> str:
    """A short name of a map for file names and one-line descriptions: ``4x4-map-1a2b3c``."""
    rows = [str(r) for r in rows]
    digest = hashlib.sha256("\n".join(rows).encode()).hexdigest()[:6]
    return f"{len(rows)}x{len(rows[0]) if rows else 0}-map-{digest}"


class MapDraft:
    """A map being drawn: its tiles, the cursor, and what is wrong with it so far (the editor's model).

    Args:
        rows: the map to start from (the env's, or :func:`empty_map`'s).
    """

    def __init__(self, rows) -> None:
        self.tiles = [list(str(r).upper()) for r in rows]
        self.row = self.col = 0

    @property
    def size(self) -> tuple[int, int]:
        return len(self.tiles), len(self.tiles[0])

    @property
    def rows(self) -> tuple[str, ...]:
        return tuple("".join(r) for r in self.tiles)

    def move(self, rows: int, cols: int) -> None:
        """Move the cursor, stopping at the edges."""
        height, width = self.size
        self.row = min(max(self.row + rows, 0), height - 1)
        self.col = min(max(self.col + cols, 0), width - 1)

    def paint(self, tile: str, row: int | None = None, col: int | None = None) -> None:
        """Put ``tile`` under the cursor (or at ``row``, ``col``, where the cursor then goes). A start
        moves the start: a map has one."""
        if row is not None and col is not None:
            self.row, self.col = row, col
        if tile == "S":
            self.tiles = [["F" if t == "S" else t for t in r] for r in self.tiles]
        self.tiles[self.row][self.col] = tile

    def cycle(self, row: int, col: int) -> None:
        """A click: the next tile at (``row``, ``col``), in the order of ``TILES`` after F."""
        order = "FHGS"
        self.paint(order[(order.index(self.tiles[row][col]) + 1) % len(order)], row, col)

    def resize(self, size: int) -> None:
        """``size`` x ``size`` from the top left: new cells frozen, cut ones gone (the cursor stays inside)."""
        size = max(2, min(size, MAX_SIDE))
        self.tiles = [(r + ["F"] * size)[:size] for r in self.tiles[:size]]
        self.tiles += [["F"] * size for _ in range(size - len(self.tiles))]
        self.move(0, 0)

    def clear(self) -> None:
        """An empty lake of the same size (the start top left, the goal bottom right)."""
        self.tiles = [list(r) for r in empty_map(max(self.size))]
        self.move(0, 0)

    def problem(self) -> str | None:
        """Why the map cannot be used yet (None: it can)."""
        try:
            check_map(self.rows)
        except MapError as exc:
            return str(exc)
        return None

