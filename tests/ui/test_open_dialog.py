"""The open dialog: the saves folder's replays and Q-tables with summaries; bad files never crash."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from helpers import SIZE, viewer_app, wait_for

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.episode import Episode
from taxi_tui.engine.files.replay import replay_from_episode, resimulate, save_replay
from taxi_tui.engine.rl.evaluate import Summary
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.files.storage import TableMeta, save_qtable
from taxi_tui.screens.open_dialog import OpenDialog, saved_files
from taxi_tui.screens.replay_viewer import ReplayViewer
from taxi_tui.widgets.banner import EpisodeBanner
from textual.widgets import DataTable

ACTIONS_328 = [1, 3, 0, 0, 4, 1, 1, 1, 1, 5]


@pytest.fixture
def saves(isolated_saves):
    """A saves folder with a good replay, a broken one and a Q-table."""
    isolated_saves.mkdir(parents=True, exist_ok=True)
    episode = Episode(EnvConfig(), seed=0, start_state=328)
    for action in ACTIONS_328:
        episode.step(action)
    good = save_replay(replay_from_episode(episode, "human", created="2025-01-02T03:04:05+00:00"), isolated_saves)
    (isolated_saves / "broken.json").write_text('{"format": "taxi-tui-replay", "format_version": 1, "env":')
    summary = Summary(eval_episodes=100, reward_per_move=0.6, mean_timesteps=13.1, mean_penalties=0.0,
                      mean_return=7.9, std_return=2.5, success_rate=1.0, optimum_return=7.93,
                      optimum_timesteps=13.07, horizon=200, optimal_starts=300, total_starts=300, sweep_return=7.93)
    meta = TableMeta(env=EnvConfig(), train=preset("fast", episodes=3000), episodes=3000,
                     created="2025-01-01T00:00:00+0000", summary=summary)
    save_qtable(isolated_saves / "qtable-taxi.npz", np.zeros((500, 6)), meta)
    return isolated_saves, good


def test_saved_files_summarise_each_file(saves):
    folder, good = saves
    rows = {f.path.name: f for f in saved_files(folder)}
    assert set(rows) == {good.name, "broken.json", "qtable-taxi.npz"}
    replay = rows[good.name]
    assert (replay.kind, replay.driver, replay.env, replay.steps, replay.penalties, replay.reward) == (
        "replay", "human", "Taxi-v4", "10 ✔", "0", "11")
    assert replay.date == "2025-01-02 03:04:05"
    assert "truncated" in rows["broken.json"].error
    table = rows["qtable-taxi.npz"]
    assert (table.kind, table.driver, table.steps, table.penalties) == (
        "Q-table", "trained: fast, optimal 300/300", "3,000 ep.", "0.00/ep.")
    assert table.date == "2025-01-01 00:00:00"


async def open_dialog(app, pilot) -> OpenDialog:
    await pilot.press("o")
    assert isinstance(app.screen, OpenDialog)
    await wait_for(pilot, lambda: app.screen.listed, "the folder listed")
    return app.screen


def row_of(dialog: OpenDialog, name: str) -> int:
    return next(i for i, f in enumerate(dialog.files) if f.path.name == name)


async def test_the_dialog_lists_and_opens_a_replay(saves):
    folder, good = saves
    first = replay_from_episode(Episode(EnvConfig(), seed=1), "human", created="2025-01-01T00:00:00+00:00")
    app = viewer_app(first, resimulate(first), folder)
    async with app.run_test(size=SIZE) as pilot:
        dialog = await open_dialog(app, pilot)
        table = dialog.query_one(DataTable)
        assert table.row_count == 3
        table.move_cursor(row=row_of(dialog, good.name))
        await pilot.press("enter")
        assert isinstance(app.screen, ReplayViewer)
        assert app.screen.replay.path == good and app.screen.length == 10
        assert "esc to close" in app.screen.query_one(EpisodeBanner).hint[0]  # over the first: esc goes back
        await pilot.press("escape")  # back to the first viewer
        assert app.screen.replay is first


async def test_a_bad_file_is_a_notification_and_the_app_keeps_running(saves):
    folder, _ = saves
    first = replay_from_episode(Episode(EnvConfig(), seed=1), "human", created="2025-01-01T00:00:00+00:00")
    app = viewer_app(first, resimulate(first), folder)
    async with app.run_test(size=SIZE, notifications=True) as pilot:
        dialog = await open_dialog(app, pilot)
        dialog.query_one(DataTable).move_cursor(row=row_of(dialog, "broken.json"))
        await pilot.pause()
        assert "truncated" in str(dialog.query_one("#detail").render())
        await pilot.press("enter")
        assert app.screen.replay is first and app.is_running
        messages = [n.message for n in app._notifications]
        assert any("broken.json" in m and "truncated" in m for m in messages)


async def test_escape_cancels(saves):
    folder, _ = saves
    first = replay_from_episode(Episode(EnvConfig(), seed=1), "human", created="2025-01-01T00:00:00+00:00")
    app = viewer_app(first, resimulate(first), folder)
    async with app.run_test(size=SIZE) as pilot:
        await open_dialog(app, pilot)
        await pilot.press("escape")
        assert app.screen.replay is first


async def test_an_empty_folder_says_how_to_fill_it(isolated_saves):
    first = replay_from_episode(Episode(EnvConfig(), seed=1), "human", created="2025-01-01T00:00:00+00:00")
    app = viewer_app(first, resimulate(first), isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        dialog = await open_dialog(app, pilot)
        assert "No replays or Q-tables" in str(dialog.query_one("#dialog-hint").render())
        await pilot.press("enter")  # nothing to open: the dialog stays
        assert app.screen is dialog


async def test_the_drive_screen_opens_a_qtable_and_a_replay(saves, make_app):
    folder, good = saves
    app = make_app(saves=folder, driver="human")
    async with app.run_test(size=SIZE, notifications=True) as pilot:
        drive = app.screen
        assert drive.session.qtable is None
        dialog = await open_dialog(app, pilot)
        dialog.query_one(DataTable).move_cursor(row=row_of(dialog, "qtable-taxi.npz"))
        await pilot.press("enter")
        assert app.screen is drive and drive.session.qtable.path.name == "qtable-taxi.npz"
        dialog = await open_dialog(app, pilot)
        dialog.query_one(DataTable).move_cursor(row=row_of(dialog, good.name))
        await pilot.press("enter")
        assert isinstance(app.screen, ReplayViewer) and app.screen.replay.path == good
        await pilot.press("escape")
        assert app.screen is drive and app.is_running


async def test_a_qtable_of_another_env_is_refused_with_a_notification(saves, make_app):
    folder, _ = saves
    save_qtable(folder / "qtable-cliff.npz", np.zeros((48, 4)), {"env": EnvConfig("CliffWalking-v1").to_json()})
    app = make_app(saves=folder)
    async with app.run_test(size=SIZE, notifications=True) as pilot:
        drive = app.screen
        dialog = await open_dialog(app, pilot)
        dialog.query_one(DataTable).move_cursor(row=row_of(dialog, "qtable-cliff.npz"))
        await pilot.press("enter")
        assert app.screen is drive and drive.session.qtable is None
        assert any("CliffWalking-v1" in n.message for n in app._notifications)


async def test_a_folder_slow_to_read_never_holds_the_dialog(saves, monkeypatch):
    """The listing runs in a thread: the dialog opens, says it is reading, and closes at once,
    whatever the files cost (10,000 of them froze the app for 18 s when read in its __init__)."""
    from taxi_tui.screens import open_dialog

    folder, _ = saves
    release = threading.Event()
    real = open_dialog.iter_saved_files

    def slow(folder, should_stop=None):
        for item in real(folder, should_stop):
            release.wait(10)
            yield item

    monkeypatch.setattr(open_dialog, "iter_saved_files", slow)
    first = replay_from_episode(Episode(EnvConfig(), seed=1), "human", created="2025-01-01T00:00:00+00:00")
    app = viewer_app(first, resimulate(first), folder)
    try:
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("o")
            dialog = app.screen
            assert isinstance(dialog, OpenDialog) and not dialog.listed
            assert "Reading the saves folder" in str(dialog.query_one("#dialog-hint").render())
            await pilot.press("escape")
            assert app.screen.replay is first
            release.set()
            await pilot.press("o")
            await wait_for(pilot, lambda: app.screen.listed, "the folder listed")
            assert app.screen.query_one(DataTable).row_count == 3
    finally:
        release.set()


async def test_the_table_is_given_rows_a_page_at_a_time_as_the_cursor_nears_the_end(saves, make_app, monkeypatch):
    from taxi_tui.screens import open_dialog as module

    monkeypatch.setattr(module, "SHOWN_PAGE", 2)
    monkeypatch.setattr(module, "SHOWN_AHEAD", 1)
    app = make_app(saves=saves[0])
    async with app.run_test(size=SIZE) as pilot:
        dialog = await open_dialog(app, pilot)
        table = dialog.query_one(DataTable)
        assert len(dialog.files) == 3 and table.row_count == 2
        assert "2 shown, more as you scroll" in str(dialog.query_one("#dialog-hint").render())
        await pilot.press("down")
        assert table.row_count == 3 and "shown" not in str(dialog.query_one("#dialog-hint").render())


async def test_at_80_columns_the_line_below_says_what_the_table_cannot_show(saves):
    # The reward and the date were off to the right of the table, unseen unless scrolled.
    folder, good = saves
    first = replay_from_episode(Episode(EnvConfig(), seed=1), "human", created="2025-01-01T00:00:00+00:00")
    app = viewer_app(first, resimulate(first), folder)
    async with app.run_test(size=(80, 24)) as pilot:
        dialog = await open_dialog(app, pilot)
        dialog.query_one(DataTable).move_cursor(row=row_of(dialog, good.name))
        await pilot.pause()
        said = str(dialog.query_one("#detail").render())
        assert said.startswith("reward 11 · saved 2025-01-02 03:04:05 · ") and good.name in said
    async with viewer_app(first, resimulate(first), folder).run_test(size=SIZE) as pilot:
        dialog = await open_dialog(pilot.app, pilot)
        dialog.query_one(DataTable).move_cursor(row=row_of(dialog, good.name))
        await pilot.pause()
        assert not str(dialog.query_one("#detail").render()).startswith("reward")  # the table shows them
