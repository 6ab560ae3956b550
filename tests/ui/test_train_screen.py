"""The Train screen (ctrl+t): train from the app, cancel, refuse bad input, grid-search, hand the table over."""

from __future__ import annotations

import io
import subprocess
import sys
import time

import numpy as np
from conftest import SIZE
from rich.console import Console
from textual.widgets import DataTable, Input, Select, Static, TabbedContent

from taxi_tui.engine.envs import EnvConfig
from taxi_tui.engine.qlearning import preset
from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.help import HelpScreen
from taxi_tui.screens.search_panel import SearchPanel
from taxi_tui.screens.train_form import build_config, schedule_spec
from taxi_tui.screens.train_screen import TrainScreen
from taxi_tui.widgets.learning_curve import LearningCurve, bin_means


async def wait_for(pilot, condition, timeout: float = 30.0) -> None:
    """Bounded polling: return once ``condition()`` holds, fail after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out waiting for the Train screen"
        await pilot.pause(0.05)


def text(screen, selector: str) -> str:
    """A Static's text, its Rich tables (the summary, the help's keys) printed wide."""
    content = screen.query_one(selector, Static).content
    if isinstance(content, str):
        return content
    console = Console(width=250, file=io.StringIO())
    console.print(content)
    return console.file.getvalue()


def fill(screen, **values: str) -> None:
    for field, value in values.items():
        screen.query_one(f"#{field.replace('_', '-')}", Input).value = value


async def open_train(app, pilot) -> TrainScreen:
    await pilot.press("ctrl+t")
    await wait_for(pilot, lambda: isinstance(app.screen, TrainScreen))
    await pilot.pause()
    return app.screen


def test_fields_map_onto_a_preset_like_the_cli():
    env = EnvConfig()
    fast = preset("fast", env=env)
    values = {"episodes": "3000", "seed": "7", "alpha": "1", "alpha-decay": "constant", "gamma": "0.8",
              "gamma-decay": "", "epsilon": "1", "epsilon-decay": schedule_spec(fast.epsilon), "q-init": "3"}
    config = build_config(env, "fast", values)
    assert config.preset == "fast" and config.seed == 7 and config.epsilon == fast.epsilon
    assert build_config(env, "fast", {**values, "alpha": "0.5"}).preset is None
    assert schedule_spec(build_config(env, "fast", {**values, "alpha-decay": "exp:0.99:0.1"}).alpha) == "exp:0.99:0.1"


def test_bins_are_means_of_consecutive_episodes():
    assert bin_means(np.arange(6), 3) == [0.5, 2.5, 4.5]
    assert bin_means(np.arange(2), 10) == [0.0, 1.0]
    assert bin_means(np.array([]), 5) == []


def test_opening_the_screen_does_not_import_numba():
    code = ("import sys; import taxi_tui.app, taxi_tui.screens.train_screen; "
            "assert 'numba' not in sys.modules, 'numba imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


async def test_train_a_small_run_save_it_and_drive_with_it(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        drive = app.screen
        screen = await open_train(app, pilot)
        assert screen.query_one("#preset", Select).value == "fast"
        assert screen.query_one("#epsilon-decay", Input).value == "linear:0"
        fill(screen, episodes="300", seed="0")
        await pilot.press("ctrl+r")
        await wait_for(pilot, lambda: screen.result is not None)
        await pilot.pause()
        summary = text(screen, "#train-summary")
        # 300 episodes is not the preset any more, so the run is "custom" (as with taxi-tui train).
        assert "trained Taxi-v4 (custom, bulk trainer, seed 0)" in summary
        assert "300" in summary and "29,935" in summary and "start states optimal" in summary
        assert text(screen, "#train-live").startswith("Done: 300 episodes · 29,935 env steps")
        saved = list(drive.saves.glob("*.npz"))
        assert len(saved) == 1 and saved[0].name.startswith("qtable-taxi-v4-custom-seed0-")
        assert str(saved[0]) in text(screen, "#train-saved")
        assert screen.query_one(LearningCurve).curves is not None
        await pilot.press("ctrl+d")
        await wait_for(pilot, lambda: isinstance(app.screen, DriveScreen))
        assert app.screen is drive and drive.session.qtable is not None
        assert drive.session.qtable.path == saved[0]
        np.testing.assert_array_equal(drive.session.qtable.q, screen.result.q)


async def test_choosing_a_preset_refills_the_form(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        screen.query_one("#preset", Select).value = "tutorial"
        await pilot.pause()
        values = {f: screen.query_one(f"#{f}", Input).value for f in ("episodes", "alpha", "gamma", "epsilon")}
        assert values == {"episodes": "100000", "alpha": "0.1", "gamma": "0.6", "epsilon": "0.1"}
        assert screen.query_one("#epsilon-decay", Input).value == "constant"


async def test_cancel_a_long_run_shows_the_cancelled_result(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        screen.query_one("#preset", Select).value = "tutorial"
        screen.query_one("#trainer", Select).value = "step"
        await pilot.pause()
        fill(screen, seed="0")
        await pilot.press("ctrl+r")
        await wait_for(pilot, lambda: "env steps" in text(screen, "#train-live") and screen.training)
        await pilot.press("ctrl+x")
        await wait_for(pilot, lambda: screen.result is not None)
        await pilot.pause()
        assert screen.result.cancelled and screen.result.episodes_done < 100_000
        assert "(cancelled)" in text(screen, "#train-summary")
        assert text(screen, "#train-live").startswith("Cancelled")
        assert screen.qtable is not None and not screen.training


async def test_bad_input_gives_a_message_and_no_crash(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        good = {"alpha": "1", "epsilon-decay": "linear:0", "episodes": "300"}
        for field, value, words in (("alpha", "2", "alpha: Must be between 0.0 and 1.0"),
                                    ("epsilon-decay", "cosine", "epsilon schedule: bad schedule 'cosine'"),
                                    ("episodes", "0", "Episodes: Must be greater than or equal to 1")):
            fill(screen, **{field: value})
            await pilot.pause()
            assert words in text(screen, "#form-problem")
            assert screen.query_one(f"#{field}", Input).has_class("-invalid")
            await pilot.press("ctrl+r")
            await pilot.pause()
            assert not screen.training and screen.result is None
            assert isinstance(app.screen, TrainScreen) and app.focused is screen.query_one(f"#{field}")
            fill(screen, **{field: good[field]})
            await pilot.pause()
            assert text(screen, "#form-problem") == ""


async def test_every_action_is_in_the_footer_palette_and_help(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        commands = [c.title for c in app.get_system_commands(screen)]
        assert any(c.startswith("Start (") for c in commands) and any(c.startswith("Close (") for c in commands)
        screen.query_one("#train-start").focus()
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        keys = text(app.screen, "#help-keys")
        for label in ("Start", "Cancel", "Drive with it", "Search", "Close", "Train tab"):
            assert label in keys
        await pilot.press("escape")
        await pilot.press("escape")
        assert isinstance(app.screen, DriveScreen)


async def test_grid_search_ranks_rows_and_a_row_fills_the_train_tab(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        await pilot.press("f3")
        assert screen.query_one(TabbedContent).active == "search-tab"
        screen.query_one(SearchPanel).set_values(alpha="0.5,1", gamma="0.9", epsilon="0.1", epsilon_decay="constant",
                                                  q_init="0", episodes="400", seeds="1", workers="1")
        await pilot.press("ctrl+g")
        table = screen.query_one("#search-table", DataTable)
        await wait_for(pilot, lambda: table.row_count == 2 and not screen.searching)
        first = table.get_row_at(0)
        assert first[0] == "1" and {first[1], table.get_row_at(1)[1]} == {"0.5", "1"}
        assert float(first[5]) >= float(table.get_row_at(1)[5])
        table.focus()
        table.move_cursor(row=1)
        await pilot.press("enter")
        await pilot.pause()
        assert screen.query_one(TabbedContent).active == "train-tab"
        chosen = screen.query_one(SearchPanel).rows[1].config
        assert screen.query_one("#alpha", Input).value == f"{chosen.alpha.start:g}"
        assert screen.query_one("#gamma", Input).value == "0.9"
        assert screen.query_one("#epsilon", Input).value == "0.1"
        assert screen.query_one("#episodes", Input).value == "400"
        assert screen.query_one("#preset", Select).value == "custom"


async def test_a_bad_search_list_is_refused(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        await pilot.press("f3")
        screen.query_one(SearchPanel).set_values(alpha="0.1,x")
        await pilot.press("ctrl+g")
        await pilot.pause()
        assert "alpha: expected comma-separated numbers" in text(screen, "#search-status")
        assert not screen.searching
