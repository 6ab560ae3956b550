"""Keys pressed while a slow screen opens reach it; a storm after its first frame is still dropped."""

from __future__ import annotations

from textual import events

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.messages import ScreenRequested
from taxi_tui.screens.factory import make_screen
from taxi_tui.settings import PlaySettings, Settings
from tests.helpers import SIZE, wait_for


def press_n(app, times: int = 5) -> None:
    for _ in range(times):
        app.post_message(events.Key("n", "n"))


async def five_updates(pilot, app) -> None:
    await wait_for(pilot, lambda: type(app.screen).__name__ == "LearnScreen", "the Learn screen")
    await wait_for(pilot, lambda: len(app.screen.session.recent) >= 5, "five updates", timeout=5)
    await pilot.pause()
    assert len(app.screen.session.recent) == 5


async def test_keys_pressed_while_a_screen_is_made_and_drawn_all_reach_it(isolated_saves):
    """Five n pressed as the Learn screen opened gave one update: each waited through the opening
    (its making, then its first frame), longer than the storm filter allows, with the next behind,
    and was dropped as a storm's."""
    app = TaxiApp(PlaySettings(saves=isolated_saves, seed=0, env=EnvConfig("FrozenLake-v1", {"map_name": "4x4"})))
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.screen.session.opened, "the drive screen's env")
        # However fast the machine, an opening takes longer than this: without the fix, four are lost.
        app.key_filter.stale_seconds = 0.005
        drive = app.screen
        app.post_message(ScreenRequested("learn", drive.session.config))  # as ctrl+l's action posts it
        press_n(app)  # while the screen is made
        await five_updates(pilot, app)
        app.pop_screen()
        await wait_for(pilot, lambda: app.screen is drive, "the drive screen again")

        app.push_screen(make_screen("learn", Settings(saves=isolated_saves), env=drive.session.config))
        press_n(app)  # while it composes and draws its first frame
        await five_updates(pilot, app)
        assert app.dropped_keys == 0

        drawn = max(end for _start, end in app.key_filter.spans)
        await pilot.pause(0.01)
        for _ in range(50):
            stale = events.Key("n", "n")
            stale.time = drawn + 1e-6  # made after the first frame: a backlog is a storm's again
            app.post_message(stale)
        app.post_message(events.Key("n", "n"))
        await wait_for(pilot, lambda: app.dropped_keys >= 50, "the storm to be dropped")


async def test_a_key_pressed_as_the_drive_screen_appears_is_kept_while_its_env_is_made(isolated_saves, monkeypatch):
    """The drive screen makes its env after its first frame: a key pressed as that frame appeared,
    just before the env's making began, waited through it with the next behind and was dropped (a
    served tab lost its first arrow). Keys are kept from the screen's mount until its env is made."""
    from taxi_tui.screens.drive import DriveScreen

    seen = []
    start = DriveScreen._start

    def starting(screen):
        key_filter = screen.app.key_filter
        pressed = events.Key("down", None)
        pressed.time = key_filter.clock()  # made just now, as the env's making begins
        seen.append(key_filter.kept(pressed))
        start(screen)

    monkeypatch.setattr(DriveScreen, "_start", starting)
    app = TaxiApp(PlaySettings(saves=isolated_saves, seed=0))
    async with app.run_test(size=SIZE) as pilot:
        await wait_for(pilot, lambda: app.screen.session.opened, "the drive screen's env")
        assert seen == [True]
        after = events.Key("down", None)
        after.time = app.key_filter.clock() + 0.001
        assert not app.key_filter.kept(after)  # once the env is made, a backlog is a storm's again
