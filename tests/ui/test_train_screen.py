"""The Train screen (ctrl+t): train from the app, cancel, refuse bad input, grid-search, hand the table over."""

from __future__ import annotations

import io
import subprocess
import sys

import numpy as np
from helpers import SIZE, wait_for
from rich.console import Console
from textual.widgets import DataTable, Input, Select, Static, TabbedContent

from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.help import HelpScreen
from taxi_tui.screens.train import SEARCH_TAB, TrainScreen
from taxi_tui.widgets.curves_plot import CurvesPlot
from taxi_tui.widgets.search_panel import SearchPanel
from taxi_tui.widgets.train_panel import TrainPanel


def text(screen, selector: str) -> str:
    """A Static's text, its Rich tables (the summary, the help's keys) printed wide."""
    content = screen.query_one(selector, Static).content
    if isinstance(content, str):
        return content
    console = Console(width=250, file=io.StringIO())
    console.print(content)
    return console.file.getvalue()


def trained(screen):
    return screen.query_one(TrainPanel).trained


def fill(screen, **values: str) -> None:
    for field, value in values.items():
        screen.query_one(f"#{field.replace('_', '-')}", Input).value = value


async def open_train(app, pilot) -> TrainScreen:
    await pilot.press("ctrl+t")
    await wait_for(pilot, lambda: isinstance(app.screen, TrainScreen), "the Train screen")
    await pilot.pause()
    return app.screen


def test_opening_the_screen_does_not_import_numba():
    code = ("import sys; import taxi_tui.app, taxi_tui.screens.train; "
            "assert 'numba' not in sys.modules, 'numba imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


async def test_train_a_small_run_save_it_and_drive_with_it(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        drive = app.screen
        screen = await open_train(app, pilot)
        assert screen.query_one("#preset", Select).value == "fast"
        assert screen.query_one("#epsilon", Input).value == "0.95"
        assert screen.query_one("#epsilon-decay", Input).value == "constant"
        fill(screen, episodes="300", seed="0")
        await pilot.press("ctrl+r")
        await wait_for(pilot, lambda: trained(screen) is not None, "the run to end", timeout=30)
        await pilot.pause()
        summary = text(screen, "#train-summary")
        # 300 episodes is not the preset any more, so the run is "custom" (as with taxi-tui train).
        assert "trained Taxi-v4 (custom, bulk trainer, seed 0)" in summary
        steps = f"{trained(screen).result.env_steps:,}"
        assert "300" in summary and steps in summary and "start states optimal" in summary
        assert text(screen, "#train-live").startswith(f"Done: 300 episodes · {steps} env steps")
        saved = list(drive.saves.glob("*.npz"))
        assert len(saved) == 1 and saved[0].name.startswith("qtable-taxi-v4-custom-seed0-")
        assert str(saved[0]) in text(screen, "#train-saved")
        assert all(plot.curves is not None for plot in screen.query(CurvesPlot))
        run = trained(screen)
        await pilot.press("ctrl+d")
        await wait_for(pilot, lambda: isinstance(app.screen, DriveScreen), "the drive screen")
        await wait_for(pilot, lambda: drive.session.qtable is not None, "the table handed over")
        assert app.screen is drive and drive.session.qtable.path == saved[0]
        np.testing.assert_array_equal(drive.session.qtable.q, run.result.q)
        # "Drive with it": the Q-agent has the wheel, paused, ready to play.
        assert drive.session.driver == "q" and not drive.board.playing
        await pilot.press("space")
        assert drive.board.playing


async def check_choosing_a_preset_refills_the_form(app, pilot, screen):
    screen.query_one("#preset", Select).value = "tutorial"
    await pilot.pause()
    values = {f: screen.query_one(f"#{f}", Input).value for f in ("episodes", "alpha", "gamma", "epsilon")}
    assert values == {"episodes": "100000", "alpha": "0.1", "gamma": "0.6", "epsilon": "0.1"}
    assert screen.query_one("#epsilon-decay", Input).value == "constant"


async def test_the_algorithm_field_trains_double_q_and_saves_both_tables(make_app):
    from taxi_tui.engine.files.storage import load_qtable
    from taxi_tui.widgets.train_form import TrainForm

    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        assert screen.query_one("#algorithm", Select).value == "q-learning"
        screen.query_one("#algorithm", Select).value = "double-q"
        screen.query_one("#preset", Select).value = "tutorial"
        await pilot.pause()
        assert screen.query_one("#algorithm", Select).value == "double-q"  # a preset keeps the algorithm
        config = screen.query_one(TrainForm).read()
        assert (config.algorithm, config.preset) == ("double-q", "tutorial")
        fill(screen, episodes="50", seed="0")
        await pilot.press("ctrl+r")
        await wait_for(pilot, lambda: trained(screen) is not None, "the run to end", timeout=30)
        await pilot.pause()
        assert "Double Q-learning" in text(screen, "#train-summary")
        table = load_qtable(trained(screen).path)
        assert table.meta.algorithm == "double-q" and table.tables.shape == (2, 500, 6)
        np.testing.assert_array_equal(table.q, 0.5 * (table.tables[0] + table.tables[1]))


async def test_cancel_a_long_run_shows_the_cancelled_result(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        screen.query_one("#preset", Select).value = "tutorial"
        screen.query_one("#trainer", Select).value = "step"
        await pilot.pause()
        fill(screen, seed="0")
        await pilot.press("ctrl+r")
        await wait_for(pilot, lambda: "env steps" in text(screen, "#train-live") and screen.training, "progress")
        await pilot.press("ctrl+x")
        await wait_for(pilot, lambda: trained(screen) is not None, "the run to end", timeout=30)
        await pilot.pause()
        assert trained(screen).result.cancelled and trained(screen).result.episodes_done < 100_000
        assert "(cancelled)" in text(screen, "#train-summary")
        assert text(screen, "#train-live").startswith("Cancelled")
        assert screen.qtable is not None and not screen.training


async def check_bad_input_gives_a_message_and_no_crash(app, pilot, screen):
    good = {"alpha": "1", "epsilon-decay": "constant", "episodes": "300"}
    for field, value, words in (("alpha", "2", "alpha: Must be between 0.0 and 1.0"),
                                ("epsilon-decay", "cosine", "epsilon schedule: bad schedule 'cosine'"),
                                ("episodes", "0", "Episodes: Must be between 1 and 2000000")):
        fill(screen, **{field: value})
        await pilot.pause()
        assert words in text(screen, "#form-problem")
        assert screen.query_one(f"#{field}", Input).has_class("-invalid")
        await pilot.press("ctrl+r")
        await pilot.pause()
        assert not screen.training and trained(screen) is None
        assert isinstance(app.screen, TrainScreen) and app.focused is screen.query_one(f"#{field}")
        fill(screen, **{field: good[field]})
        await pilot.pause()
        assert text(screen, "#form-problem") == ""


async def check_every_action_is_in_the_footer_palette_and_help(app, pilot, screen):
    commands = [c.title for c in app.get_system_commands(screen)]
    assert any(c.startswith("Start (") for c in commands) and any(c.startswith("Close (") for c in commands)
    screen.query_one("#train-start").focus()
    await pilot.press("question_mark")
    assert isinstance(app.screen, HelpScreen)
    keys = text(app.screen, "#help-keys")
    for label in ("Start", "Cancel", "Drive with it", "Search", "Close", "Train tab"):
        assert label in keys
    await pilot.press("escape")


async def check_a_bad_search_list_is_refused(app, pilot, screen):
    await pilot.press("f3")
    screen.query_one(SearchPanel).set_values(alpha="0.1,x")
    await pilot.press("ctrl+g")
    await pilot.pause()
    assert "alpha: expected comma-separated numbers" in text(screen, "#search-status")
    assert not screen.searching


async def test_the_form_refuses_bad_input_refills_from_a_preset_and_lists_every_action(make_app):
    """Four checks of one Train screen, each on the form as the one before leaves it (one app,
    not four: opening the screen is most of what each costs); the Close key comes last."""
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        await check_bad_input_gives_a_message_and_no_crash(app, pilot, screen)
        await check_choosing_a_preset_refills_the_form(app, pilot, screen)
        await check_a_bad_search_list_is_refused(app, pilot, screen)
        await pilot.press("f2")
        await wait_for(pilot, lambda: screen.query_one(TabbedContent).active == "train-tab", "the Train tab")
        await check_every_action_is_in_the_footer_palette_and_help(app, pilot, screen)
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
        screen.query_one("#s-algorithm", Select).value = "expected-sarsa"
        await pilot.press("ctrl+g")
        table = screen.query_one("#search-table", DataTable)
        await wait_for(pilot, lambda: table.row_count == 2 and not screen.searching, "the ranked rows", timeout=60)
        assert {row.config.algorithm for row in screen.query_one(SearchPanel).rows} == {"expected-sarsa"}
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
        assert screen.query_one("#algorithm", Select).value == "expected-sarsa"


async def test_the_search_tab_is_filled_when_first_shown(make_app):
    """Opening the screen to train builds no search form (a third of the screen's opening cost)."""
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen = await open_train(app, pilot)
        assert not screen.query(SearchPanel) and not screen.searching
        await pilot.click(f"#--content-tab-{SEARCH_TAB}")  # a click on the tab, not f3
        await pilot.pause()
        assert screen.query_one(TabbedContent).active == SEARCH_TAB and screen.query(SearchPanel)


async def test_at_80x24_the_search_results_are_in_view_below_the_form(make_app):
    """The form at three lines a field left the status line and the ranked table below the fold."""
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        screen = await open_train(app, pilot)
        await pilot.press("f3")
        await pilot.pause()
        bottom = screen.query_one("#search-table", DataTable).region.y + 3  # its header and two rows
        assert screen.query_one("#search-status", Static).region.y > 0
        assert bottom <= screen.size.height - 1  # above the footer
