"""SVG snapshots of the Learn screen and the policy map: seeded, paused, no clock."""

from __future__ import annotations

from helpers import SIZE, wait_for

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.settings import LearnSettings, PlaySettings


def learn_app(saves) -> TaxiApp:
    return TaxiApp(LearnSettings(saves=saves, config=preset("tutorial", seed=0)))


def test_learn_mid_episode(snap_compare, isolated_saves):
    assert snap_compare(learn_app(isolated_saves), press=["n"] * 30, terminal_size=SIZE)


def test_learn_after_a_skip_with_the_map_and_the_curves(snap_compare, isolated_saves):
    async def skip(pilot) -> None:
        await pilot.pause()
        screen = pilot.app.screen
        screen.query_one("#skip-episodes").value = "3000"
        await pilot.press("k")
        await wait_for(pilot, lambda: not screen.source.busy, "the skip", timeout=60)
        pilot.app.clear_notifications()
        await pilot.press("v", "n")
        await pilot.pause()

    assert snap_compare(learn_app(isolated_saves), terminal_size=SIZE, run_before=skip)


def test_drive_with_the_map_against_the_optimum(snap_compare, isolated_saves, optimal_qtable):
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves, qtable=optimal_qtable))

    async def keys_then_clear(pilot) -> None:
        await pilot.press("v", "V", "V", "up")
        pilot.app.clear_notifications()
        await pilot.pause()

    assert snap_compare(app, terminal_size=SIZE, run_before=keys_then_clear)


def test_drive_map_at_80x24_on_the_light_theme(snap_compare, isolated_saves, optimal_qtable):
    """The map's one-line cells: arrows whole, the taxi and the marks beside them; the legend readable."""
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=isolated_saves, qtable=optimal_qtable))

    async def light_map(pilot) -> None:
        pilot.app.theme = "textual-light"
        await pilot.press("up", "left", "down", "down", "v")  # the taxi at Y, where the passenger waits
        pilot.app.clear_notifications()
        await pilot.pause()

    assert snap_compare(app, terminal_size=(80, 24), run_before=light_map)
