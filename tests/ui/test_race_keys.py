"""The side-by-side run (SARSA against Q-learning, chapter 6's cliff) opens from the drive and Learn
screens with one key, listed in the help and the palette (not the footer, where it pushed Quit out
of view at 120 columns), on the board's env."""

from __future__ import annotations

from helpers import SIZE, wait_for

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.screens.base import help_bindings
from taxi_tui.screens.learn import LearnScreen
from taxi_tui.screens.race import RaceScreen
from taxi_tui.widgets.key_bar import KeyBar

CLIFF = EnvConfig("CliffWalking-v1")


def footer_actions(screen) -> set[str]:
    return {key.action for key in screen.query_one(KeyBar).keys}


def race_key_active(screen) -> bool:
    binding = screen.active_bindings.get("s")
    return binding is not None and binding.enabled and binding.binding.action == "open_screen('race')"


async def opens_the_race(pilot, app) -> RaceScreen:
    """From the screen on top: the key is active and in its help, not its footer, and opens the
    race on its env (pausing the screen's board)."""
    screen = app.screen
    await wait_for(pilot, lambda: race_key_active(screen) and footer_actions(screen), "the key and the footer")
    assert "open_screen('race')" not in footer_actions(screen)
    # What the help screen lists (opening it is the help's own tests').
    assert any(b.action == "open_screen('race')" and b.key == "s" for b, _ in help_bindings(screen))
    screen.board.playing = True
    await pilot.press("s")
    await wait_for(pilot, lambda: isinstance(app.screen, RaceScreen), "the side-by-side screen")
    race = app.screen
    assert not screen.board.playing  # the board below waits while the race has the screen
    assert race.env_config == CLIFF and race.algorithms == ("sarsa", "q-learning")
    await pilot.press("escape")
    await wait_for(pilot, lambda: app.screen is screen, "back to the screen it opened from")
    return race


async def test_s_opens_sarsa_against_q_learning_from_the_drive_and_learn_screens(make_app, monkeypatch):
    from taxi_tui.widgets import race_figures

    def not_averaged(*args):
        raise TaxiTuiError("not averaged here")

    # The averaged runs are the race screen's own test's; here they would only keep the teardown waiting.
    monkeypatch.setattr(race_figures, "race", not_averaged)
    app = make_app(env=CLIFF, train_if_missing=False)
    async with app.run_test(size=SIZE) as pilot:
        await opens_the_race(pilot, app)
        await pilot.press("ctrl+l")
        await wait_for(pilot, lambda: isinstance(app.screen, LearnScreen), "the Learn screen")
        await opens_the_race(pilot, app)
