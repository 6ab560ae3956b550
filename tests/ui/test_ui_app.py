"""The app around the drive screen: help, command palette, themes, sizes, other envs, replays."""

from __future__ import annotations

import io
import json

from rich.console import Console

from helpers import SIZE

from taxi_tui.engine.rl.envs import EnvConfig, GridState
from taxi_tui.screens.base import merged_bindings
from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.help import HelpScreen, key_table
from taxi_tui.widgets.taxi_grid import TaxiGrid


async def test_help_lists_every_key_and_closes(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        console = Console(width=120, record=True, file=io.StringIO())
        console.print(key_table(app, app.screen.bindings))
        text = console.export_text()
        for binding in DriveScreen.BINDINGS:
            assert binding.description in text
        for word in ("Quit", "Help", "Theme"):
            assert word in text
        await pilot.press("escape")
        assert isinstance(app.screen, DriveScreen)


async def test_command_palette_has_an_entry_per_available_action(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        titles = [c.title for c in app.get_system_commands(app.screen)]
        for wanted in ("South (↓)", "Pick (p)", "Action 4 (4)", "Driver (m)", "Next (r)",
                       "Save (^s)", "Limit (l)", "Help (?)", "Quit (q)", "Theme (t)"):
            assert wanted in titles, wanted
        # You drive: agent-only actions are not offered; nothing to undo yet.
        assert not any(t.startswith(("Play", "Step", "Back")) for t in titles)
        await pilot.press("down")
        assert "Back (b)" in [c.title for c in app.get_system_commands(app.screen)]


async def test_palette_command_runs_its_action(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        command = next(c for c in app.get_system_commands(app.screen) if c.title.startswith("North"))
        await command.callback()
        await pilot.pause()
        assert app.screen.session.episode.state == 228


async def test_keys_that_do_not_apply_are_hidden(make_app):
    app = make_app(driver="random")
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        assert screen.board.check_action("move", ("south",)) is False
        assert screen.board.check_action("toggle_play", ()) is True
        assert screen.board.check_action("back", ()) is None  # nothing to undo yet: shown dimmed
        await pilot.press("down")
        assert screen.session.episode.tally.timesteps == 0


async def test_theme_toggle_and_light_theme_render(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        assert app.current_theme.dark
        await pilot.press("t")
        assert not app.current_theme.dark
        await pilot.press("down", "p")
        grid = app.screen.query_one(TaxiGrid)
        assert any("taxi" in line.text for line in grid.lines)
        await pilot.press("t")
        assert app.current_theme.dark


async def test_too_small_terminal_says_how_large_it_must_be(make_app):
    app = make_app()
    async with app.run_test(size=(60, 18)) as pilot:
        await pilot.pause()
        screen = app.screen
        assert screen.has_class("-too-small")
        text = str(screen.query_one("#too-small").render())
        assert "60x18" in text and "at least 80x24" in text
        await pilot.resize_terminal(*SIZE)
        await pilot.pause()
        assert not screen.has_class("-too-small")


async def test_frozen_lake_8x8_drives_with_arrows(make_app):
    app = make_app(env=EnvConfig("FrozenLake-v1", {"map_name": "8x8", "is_slippery": False}))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        # FrozenLake has four actions and no pickup: no p, d, 4 or 5 key.
        keys = {k.strip() for b in merged_bindings(screen) for k in b.key.split(",")}
        assert not any(k in keys for k in ("p", "d", "4", "5"))
        await pilot.press("right", "down")
        grid = screen.query_one(TaxiGrid)
        assert grid.position == GridState(1, 1)
        assert grid.grid.tiles[5][1] == "H"
        text = "\n".join(line.text for line in grid.lines)
        assert "○" in text and "@" in text


async def test_cliff_walking_draws_the_cliff(make_app):
    app = make_app(env=EnvConfig("CliffWalking-v1"))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("right")  # from the start, straight into the cliff
        episode = app.screen.session.episode
        assert episode.tally.penalties == 1 and episode.tally.total_reward == -100
        text = "\n".join(line.text for line in app.screen.query_one(TaxiGrid).lines)
        assert text.count("C") >= 10 and "▒" in text


async def test_ctrl_s_saves_the_episode_as_a_replay(make_app, isolated_saves):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("up", "left", "ctrl+s")
        files = sorted(isolated_saves.glob("*.json"))
        assert len(files) == 1
        data = json.loads(files[0].read_text())
        assert data["start_state"] == 328 and [s["action"] for s in data["steps"]] == [1, 3]
        assert [d["kind"] for d in data["drivers"]] == ["human"]


async def test_record_saves_every_episode(make_app, isolated_saves):
    app = make_app(start_state=328, record=True)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("up", "left", "down", "down", "p", "up", "up", "up", "up", "d")
        assert len(list(isolated_saves.glob("*.json"))) == 1
        await pilot.press("r", "down", "r")  # an unfinished episode is saved when it is left
        assert len(list(isolated_saves.glob("*.json"))) == 2
