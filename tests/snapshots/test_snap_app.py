"""SVG snapshots of the app at a fixed size: seeded, paused, no clock, no notifications.

Update with ``pytest tests/snapshots --snapshot-update`` and look at the SVGs before keeping them.
"""

from __future__ import annotations

import pytest

from taxi_tui.app import PlaySettings, TaxiApp
from taxi_tui.engine.envs import EnvConfig

SIZE = (120, 40)


@pytest.fixture
def app(isolated_saves):
    def build(**changes) -> TaxiApp:
        return TaxiApp(PlaySettings(**{"seed": 0, "start_state": 328, "saves": isolated_saves, **changes}))

    return build


async def settle(pilot) -> None:
    await pilot.pause()
    await pilot.pause()


def test_play_from_328_after_a_bump(snap_compare, app):
    assert snap_compare(app(), press=["down", "left"], terminal_size=SIZE, run_before=settle)


def test_play_light_theme_after_an_illegal_pickup(snap_compare, app):
    async def light(pilot):
        pilot.app.theme = "textual-light"
        await settle(pilot)

    assert snap_compare(app(), press=["down", "p"], terminal_size=SIZE, run_before=light)


def test_play_carrying_the_passenger(snap_compare, app, optimal_qtable):
    keys = ["up", "left", "down", "down", "p", "up"]
    assert snap_compare(app(qtable=optimal_qtable), press=keys, terminal_size=SIZE, run_before=settle)


def test_play_delivered_banner(snap_compare, app):
    keys = ["up", "left", "down", "down", "p", "up", "up", "up", "up", "d"]
    assert snap_compare(app(), press=keys, terminal_size=SIZE, run_before=settle)


def test_watch_q_agent_paused(snap_compare, app, optimal_qtable):
    settings = {"driver": "q", "qtable": optimal_qtable, "speed": 10}
    assert snap_compare(app(**settings), press=["n"] * 3, terminal_size=SIZE, run_before=settle)


def test_watch_random_agent_narrow_terminal(snap_compare, app):
    assert snap_compare(app(driver="random"), press=["n"] * 4, terminal_size=(80, 24), run_before=settle)


def test_frozen_lake_8x8(snap_compare, app):
    env = EnvConfig("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False})
    assert snap_compare(app(env=env, start_state=None), press=["right", "down"], terminal_size=SIZE,
                        run_before=settle)


def test_cliff_walking(snap_compare, app):
    assert snap_compare(app(env=EnvConfig("CliffWalking-v1"), start_state=None), press=["up", "right"],
                        terminal_size=SIZE, run_before=settle)


def test_terminal_too_small(snap_compare, app):
    assert snap_compare(app(), terminal_size=(60, 18), run_before=settle)


def test_help_screen(snap_compare, app):
    assert snap_compare(app(), press=["question_mark"], terminal_size=SIZE, run_before=settle)
