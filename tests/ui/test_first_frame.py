"""The drive screen's first frame, drawn before its session's env is made: true figures only, and
keys pressed before the env exists are neither lost nor fatal."""

from __future__ import annotations

from helpers import SIZE

from taxi_tui.screens.drive import DriveScreen
from taxi_tui.widgets.dashboard import Dashboard
from taxi_tui.widgets.state_panel import StatePanel
from taxi_tui.widgets.status_bar import StatusBar
from taxi_tui.widgets.taxi_grid import TaxiGrid


async def test_keys_before_the_env_is_made_take_their_steps(make_app, monkeypatch):
    held = []
    # Hold back what the screen does after its first frame, so the keys come before the env exists.
    monkeypatch.setattr(DriveScreen, "_start", lambda screen: held.append(screen))
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        await pilot.pause()
        assert held == [screen] and not screen.session.opened
        # What the first frame shows is true before the env exists: the map without the taxi, the
        # start's counters, no time limit yet, and the panels of the state say they wait.
        assert screen.query_one(TaxiGrid).position is None
        assert "Timesteps       0" in screen.query_one("#stats").render().plain
        assert "Time limit" not in str(screen.query_one(StatusBar).render())
        assert screen.query_one(StatePanel).note == Dashboard.WAITING

        await pilot.press("down", "down")  # the first key makes the env; both are taken (the second bumps)
        s = screen.session
        assert s.opened and s.episode.tally.timesteps == 2 and s.episode.state == 428

        monkeypatch.undo()
        DriveScreen._start(screen)  # what the first frame held back: the session's own frame
        await pilot.pause()
        assert s.episode.tally.timesteps == 2
        assert screen.query_one(StatePanel).note == "" and screen.query_one(StatePanel).state == 428
        assert "Time limit 200 steps" in str(screen.query_one(StatusBar).render())
