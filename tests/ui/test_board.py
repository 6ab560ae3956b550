"""The Board widget on its own, mounted in a tiny app: play and pause by key, step, back, the map,
the state editor, and the keys an env lacks."""

from __future__ import annotations

import math

from helpers import FakeClock
from textual.app import App, ComposeResult

from taxi_tui.engine.rl.envs import EnvConfig, encode_state
from taxi_tui.engine.pacer import MAX_TICKS_PER_SECOND, SERVED_TICKS_PER_SECOND
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.session import DriveSession
from taxi_tui.screens.base import merged_bindings
from taxi_tui.theme import variables
from taxi_tui.widgets.board import Board
from taxi_tui.widgets.board_sources import DriveSource
from taxi_tui.widgets.taxi_grid import TaxiGrid


class BoardApp(App):
    """One Board with a bare grid in it, and what it posts."""

    def __init__(self, session: DriveSession, clock: FakeClock) -> None:
        super().__init__()
        self.session = session
        self.clock = clock
        self.posted: list[type] = []

    def get_theme_variable_defaults(self) -> dict[str, str]:
        return variables(self.current_theme.dark)  # the grid's colours

    def compose(self) -> ComposeResult:
        with Board(DriveSource(self.session), speed=10, clock=self.clock):
            yield TaxiGrid(GridMap.from_env(self.session.env))

    def on_board_stepped(self, event: Board.Stepped) -> None:
        self.posted.append(type(event))

    def on_board_stepped_back(self, event: Board.SteppedBack) -> None:
        self.posted.append(type(event))

    def on_board_state_put(self, event: Board.StatePut) -> None:
        self.posted.append(type(event))

    def on_board_map_changed(self, event: Board.MapChanged) -> None:
        self.posted.append(type(event))


def board_app(driver: str = "random", env: EnvConfig | None = None) -> BoardApp:
    start = None if env else 328  # the tutorial's state
    return BoardApp(DriveSession(env or EnvConfig(), 0, start_state=start, driver=driver), FakeClock())


async def test_space_plays_and_pauses_paced_by_the_clock():
    app = board_app()
    async with app.run_test() as pilot:
        board, episode = app.query_one(Board), app.session.episode
        assert app.focused is board
        await pilot.press("space")
        assert board.playing
        app.clock.advance(0.35)
        board.tick()
        assert episode.tally.timesteps == 3  # 10 steps per second for 0.35 s
        await pilot.press("space")
        assert not board.playing
        app.clock.advance(1.0)
        board.tick()
        assert episode.tally.timesteps == 3
        await pilot.press("plus")
        assert board.speed == 20


async def test_n_steps_and_b_steps_back():
    app = board_app()
    async with app.run_test() as pilot:
        board, episode = app.query_one(Board), app.session.episode
        assert board.check_action("back", ()) is None  # nothing to undo yet: shown dimmed
        await pilot.press("n", "n")
        assert episode.tally.timesteps == 2
        await pilot.press("b")
        await pilot.pause()
        assert episode.tally.timesteps == 1
        assert Board.Stepped in app.posted and Board.SteppedBack in app.posted


async def test_the_map_toggles_and_its_keys_follow():
    app = board_app()
    async with app.run_test() as pilot:
        board, grid = app.query_one(Board), app.query_one(TaxiGrid)
        assert board.check_action("map_passenger", ()) is False
        await pilot.press("v")
        assert board.map_on and grid.policy is not None
        assert board.check_action("map_passenger", ()) is True
        await pilot.press("comma")
        passenger = grid.policy.cut.passenger
        await pilot.press("comma")
        assert grid.policy.cut.passenger == (passenger + 1) % 5
        await pilot.press("v")
        await pilot.pause()
        assert not board.map_on and grid.policy is None and Board.MapChanged in app.posted


async def test_the_editor_moves_the_taxi_and_enter_puts_it_there():
    app = board_app(driver="human")
    async with app.run_test() as pilot:
        board, session = app.query_one(Board), app.session
        await pilot.press("e")
        assert board.editing and board.edited_state == 328
        await pilot.press("up", "right", "p")
        parts = board.editor.parts
        assert parts[:2] == (2, 2) and session.episode.tally.timesteps == 0  # the editor takes no step
        await pilot.press("enter")
        await pilot.pause()
        assert not board.editing and session.episode.state == encode_state(session.env, parts)
        assert Board.StatePut in app.posted


async def test_keys_an_env_lacks_are_not_bound():
    app = board_app(driver="human", env=EnvConfig("FrozenLake-v1", {"map_name": "4x4"}))
    async with app.run_test():
        keys = {k.strip() for b in merged_bindings(app.query_one(Board)) for k in b.key.split(",")}
        assert {"up", "down", "left", "right", "3"} <= keys
        assert not keys & {"p", "d", "4", "5"}


async def test_a_served_app_plays_in_fewer_bigger_ticks(monkeypatch):
    # One machine draws every tab of a class: sixty agents' pages at 60 frames a second wanted thirty cores.
    from taxi_tui import app as taxi_app

    assert taxi_app.TaxiApp().max_ticks_per_second == MAX_TICKS_PER_SECOND
    monkeypatch.setattr(taxi_app, "served", lambda app: True)
    assert taxi_app.TaxiApp().max_ticks_per_second == SERVED_TICKS_PER_SECOND
    app = board_app()
    app.max_ticks_per_second = SERVED_TICKS_PER_SECOND
    async with app.run_test():
        board = app.query_one(Board)
        board.speed = 250
        assert board.steps_per_tick() == math.ceil(250 / SERVED_TICKS_PER_SECOND)
        board.playing = True
        app.clock.advance(1.0)
        board.tick()
        assert app.session.episode.tally.timesteps == 4 * math.ceil(250 / SERVED_TICKS_PER_SECOND)  # a tick's burst


async def test_a_playing_board_takes_the_apps_new_rate_at_its_next_tick_on_the_same_clock():
    # A class grew while its tabs played an agent's page: they play at the class's share at once.
    app = board_app()
    app.max_ticks_per_second = SERVED_TICKS_PER_SECOND
    async with app.run_test():
        board = app.query_one(Board)
        board.speed = 30
        board.playing = True
        for _ in range(5):
            app.clock.advance(0.1)
            board.tick()
        assert app.session.episode.tally.timesteps == 15
        app.max_ticks_per_second = 2
        app.clock.advance(0.5)
        board.tick()
        assert board.steps_per_tick() == 15 and app.session.episode.tally.timesteps == 30  # no step lost



async def test_a_tick_the_app_holds_waits_and_the_next_takes_its_steps():
    # A follower told that the presenter turned holds its agent's ticks: sixty tabs' ticks took the
    # cores from the turn.
    import time

    app = board_app()
    app.max_ticks_per_second = 2  # a class's share: a tick takes many steps, and catches up a held one
    async with app.run_test():
        board = app.query_one(Board)
        board.speed = 30
        board.playing = True
        app.ticks_held_until = time.monotonic() + 60
        app.clock.advance(0.5)
        board.tick()
        assert app.session.episode.tally.timesteps == 0 and board.playing
        app.ticks_held_until = 0.0
        board.tick()
        assert app.session.episode.tally.timesteps == 15  # no step lost