"""SVG snapshots of the drive screen at a fixed size: seeded, paused, no clock, no notifications.

One state per snapshot that a test of the numbers cannot show: how the grid, the panels, the
footer and the themes look. Update with ``pytest tests/snapshots --snapshot-update`` and look at
the SVGs before keeping them.
"""

from __future__ import annotations

import pytest
from helpers import SIZE

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.settings import PlaySettings

#: From the tutorial's state 328 (taxi row 3, col 1; passenger at Y): to Y, pick up, one step north.
CARRYING = ["up", "left", "down", "down", "p", "up"]
DELIVERED = ["up", "left", "down", "down", "p", "up", "up", "up", "up", "d"]


@pytest.fixture
def app(isolated_saves):
    def build(**changes) -> TaxiApp:
        return TaxiApp(PlaySettings(**{"seed": 0, "start_state": 328, "saves": isolated_saves, **changes}))

    return build


def themed(name: str):
    async def before(pilot) -> None:
        pilot.app.theme = name
        await pilot.pause()
        await pilot.pause()

    return before


async def settle(pilot) -> None:
    await pilot.pause()
    await pilot.pause()


def test_dark_carrying_the_passenger_with_q_values(snap_compare, app, optimal_qtable):
    assert snap_compare(app(qtable=optimal_qtable), press=CARRYING, terminal_size=SIZE, run_before=settle)


def test_light_a_wall_bump_then_an_illegal_pickup(snap_compare, app):
    assert snap_compare(app(), press=["left", "p"], terminal_size=SIZE, run_before=themed("textual-light"))


def test_high_contrast_delivered(snap_compare, app):
    assert snap_compare(app(), press=DELIVERED, terminal_size=SIZE, run_before=themed("taxi-high-contrast"))


def test_watch_random_agent_at_80x24(snap_compare, app):
    assert snap_compare(app(driver="random"), press=["n"] * 4, terminal_size=(80, 24), run_before=settle)


def test_frozen_lake_8x8(snap_compare, app):
    env = EnvConfig("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False})
    assert snap_compare(app(env=env, start_state=None), press=["right", "down"], terminal_size=SIZE,
                        run_before=settle)


def test_cliff_walking_a_fall(snap_compare, app):
    assert snap_compare(app(env=EnvConfig("CliffWalking-v1"), start_state=None), press=["up", "down", "right"],
                        terminal_size=SIZE, run_before=settle)


def test_terminal_too_small(snap_compare, app):
    assert snap_compare(app(), terminal_size=(60, 18), run_before=settle)


def test_help_screen(snap_compare, app):
    assert snap_compare(app(), press=["question_mark"], terminal_size=SIZE, run_before=settle)
