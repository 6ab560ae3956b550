"""The walls the grid draws are exactly the moves the env's table ``P`` blocks, for Taxi-v4 and
every map the app draws: a move into a drawn wall leaves the agent where it is, every other move
goes to the next cell (or, on CliffWalking, over the edge of the cliff and back to the start)."""

from __future__ import annotations

import pytest

from taxi_tui.engine.rl.envs import EnvConfig, action_names, decode_state, make_env, shape_of
from taxi_tui.engine.rl.grid_map import DIRECTIONS, GridMap

MAPS = [
    EnvConfig(),
    EnvConfig("FrozenLake-v1", {"map_name": "4x4", "is_slippery": False}),
    EnvConfig("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False}),
    EnvConfig("CliffWalking-v1"),
]


def drawn_wall(grid: GridMap, row: int, col: int, direction: str) -> bool:
    """Whether the grid draws a wall on that side of the cell (inner walls are vertical only)."""
    if direction == "east":
        return grid.wall_at(row, col + 1)
    if direction == "west":
        return grid.wall_at(row, col)
    return row == 0 if direction == "north" else row == grid.rows - 1


@pytest.mark.parametrize("config", MAPS, ids=lambda c: "-".join([c.id, *map(str, c.kwargs.values())]))
def test_drawn_walls_are_the_moves_that_p_blocks(config):
    env = make_env(config)
    grid, table = GridMap.from_env(env), env.unwrapped.P
    checked = 0
    for state in range(shape_of(env)[0]):
        here = decode_state(env, state)
        if grid.family != "taxi" and grid.tile(here.row, here.col) in "HGC":
            continue  # holes, the goal and the cliff end an episode: nothing moves from them
        for action, name in enumerate(action_names(env)):
            direction = DIRECTIONS.get(name)
            if direction is None:
                continue
            (_, after, reward, _), = table[state][action]
            there = decode_state(env, after)
            moved = (there.row, there.col) != (here.row, here.col) or reward <= -100  # a fall is a move
            assert moved != drawn_wall(grid, here.row, here.col, direction), (state, name)
            checked += 1
    assert checked >= 4 * grid.rows * grid.cols // 2
