"""What a newcomer met in the app in the first hour (issue 8), each tried as they tried it."""

from __future__ import annotations

import io
import multiprocessing
import re
import time

from helpers import SIZE, wait_for
from rich.console import Console
from textual.widgets import DataTable, Select, Static

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.episode import Episode
from taxi_tui.engine.files.replay import replay_from_episode, resimulate, save_replay
from taxi_tui.engine.session import DriveSession
from taxi_tui.screens.help import HelpScreen, key_table
from taxi_tui.screens.train import TrainScreen
from taxi_tui.widgets.banner import EpisodeBanner
from taxi_tui.widgets.curves_plot import CurvesPlot
from taxi_tui.widgets.search_panel import SearchPanel
from taxi_tui.widgets.stats import StatsPanel
from taxi_tui.widgets.status_bar import StatusBar
from taxi_tui.widgets.taxi_grid import TaxiGrid
from taxi_tui.widgets.train_panel import TrainPanel


def plain(renderable, width: int = 200) -> str:
    console = Console(width=width, file=io.StringIO())
    console.print(renderable)
    return console.file.getvalue()


def value(text: str, label: str) -> str | None:
    """The value beside ``label`` in a panel's text (None when the label is not there)."""
    match = re.search(rf"^\s*{re.escape(label)}\s+(.+?)\s*$", text, re.MULTILINE)
    return match.group(1) if match else None


def messages(app) -> list[str]:
    return [n.message for n in app._notifications]


async def open_search(app, pilot) -> tuple[TrainScreen, SearchPanel]:
    await pilot.press("ctrl+t")
    await wait_for(pilot, lambda: isinstance(app.screen, TrainScreen), "the Train screen")
    await pilot.press("f3")
    return app.screen, app.screen.query_one(SearchPanel)


async def test_the_grid_search_runs_on_several_processes_under_the_app(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen, panel = await open_search(app, pilot)
        panel.set_values(alpha="0.5,1", gamma="0.9", epsilon="0.95", q_init="0", episodes="300", seeds="2",
                         workers="2")
        await pilot.press("ctrl+g")
        table = screen.query_one("#search-table", DataTable)
        await wait_for(pilot, lambda: table.row_count == 2 and not panel.running, "the ranked rows", timeout=90)
        assert "2 configurations ranked" in str(panel.query_one("#search-status", Static).render())


async def test_a_running_search_cancels_within_a_second_and_leaves_no_worker(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        screen, panel = await open_search(app, pilot)
        panel.set_values(alpha="0.1", gamma="0.6", epsilon="0.1", episodes="2000000", seeds="4", workers="2")
        await pilot.press("ctrl+g")
        await wait_for(pilot, lambda: len(multiprocessing.active_children()) >= 2, "the worker processes", 60)
        start = time.monotonic()
        await pilot.press("ctrl+x")
        await wait_for(pilot, lambda: not panel.running, "the search to stop", timeout=5)
        assert time.monotonic() - start < 2.0  # the search polls ten times a second; a loaded CI needs slack
        await wait_for(pilot, lambda: not multiprocessing.active_children(), "the workers to end", timeout=2)
        assert "Cancelled" in str(panel.query_one("#search-status", Static).render())


async def test_a_search_that_fails_says_so_on_the_screen(make_app, monkeypatch):
    from taxi_tui.engine.rl import search
    from taxi_tui.engine.errors import TaxiTuiError

    def broken(*args, **kwargs):
        raise TaxiTuiError("the search failed: OSError: no more processes")

    monkeypatch.setattr(search, "run_search", broken)
    app = make_app()
    async with app.run_test(size=SIZE, notifications=True) as pilot:
        screen, panel = await open_search(app, pilot)
        await pilot.press("ctrl+g")
        await wait_for(pilot, lambda: not panel.running and "failed" in str(
            panel.query_one("#search-status", Static).render()), "the failure")
        assert any("no more processes" in m for m in messages(app))


async def test_cliff_walking_counts_a_fall_as_a_fall(make_app):
    app = make_app(env=EnvConfig("CliffWalking-v1"))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("right")
        stats = plain(app.screen.query_one(StatsPanel).render())
        assert value(stats, "Falls") == "1" and value(stats, "Edge bumps") == "0" and "Penalties" not in stats
        grid = app.screen.query_one(TaxiGrid)
        assert grid.bump is None and grid.penalty
        state = plain(app.screen.query_one("#state").render())
        assert "up right" in state  # the fall has an effect: it is not masked


async def test_help_and_keys_are_frozen_lakes_own(make_app):
    app = make_app(env=EnvConfig("FrozenLake-v1", {"map_name": "4x4"}))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("question_mark")
        assert isinstance(app.screen, HelpScreen)
        keys = plain(key_table(app, app.screen.bindings))
        assert "Move left: action 0" in keys and "Take action 3: up" in keys
        assert "South" not in keys and "Pick" not in keys and "Action 4" not in keys
        about = str(app.screen.query_one("#help-about").render())
        assert "slippery ice" in about and "328" not in about


async def test_the_train_screen_fits_80x24(make_app):
    app = make_app()
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("ctrl+t")
        await wait_for(pilot, lambda: isinstance(app.screen, TrainScreen) and app.screen.is_mounted, "the Train screen")
        screen = app.screen
        screen.query_one("#episodes").value = "300"
        await pilot.press("ctrl+r")
        panel = screen.query_one(TrainPanel)
        await wait_for(pilot, lambda: panel.trained is not None and not panel.running, "the run", timeout=30)
        await pilot.pause()
        summary = plain(screen.query_one("#train-summary").content, width=screen.query_one("#train-summary").size.width)
        for label, wanted in (("episodes", "300"), ("env steps", ","), ("optimality", "start states optimal")):
            assert wanted in (value(summary, label) or ""), summary
        assert min(p.size.width for p in screen.query(CurvesPlot)) > 40
        assert screen.query_one("#preset", Select).size.width >= 14  # "tutorial" on one line


async def test_the_viewer_shows_who_drove_each_step_and_its_help_lists_its_keys(optimal_qtable, isolated_saves):
    from helpers import viewer_app

    session = DriveSession(EnvConfig(), seed=0, start_state=328, qtable=optimal_qtable, driver="q")
    for _ in range(3):
        session.agent_step()
    session.set_driver("human")
    session.step(0)
    replay = replay_from_episode(session.episode, "human", optimal_qtable, drivers=session.drivers)
    app = viewer_app(replay, resimulate(replay), isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        bar = app.screen.query_one(StatusBar)
        await pilot.press("n")
        assert bar.driver == "Q-agent (greedy)"
        await pilot.press("end")
        assert bar.driver == "you"
        await pilot.press("question_mark")
        keys = plain(key_table(app, app.screen.bindings))
        assert keys.count("Open another") + keys.count("Open a replay") == 1
        assert "One step back along the timeline" in keys and "Ten steps forward" in keys
        about = str(app.screen.query_one("#help-about").render())
        assert "╳ a penalty" in about and "exactly one env.step" not in about


async def test_keys_that_cannot_act_say_why(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE, notifications=True) as pilot:
        await pilot.press("space", "b", "plus")
        said = messages(app)
        assert any("You are driving" in m for m in said) and any("Nothing to undo" in m for m in said)
        await pilot.press("up", "left", "down", "down", "p", "up", "up", "up", "up", "d", "down")
        assert app.screen.session.episode.tally.timesteps == 10
        assert any("The episode is over" in m for m in messages(app))


async def test_small_things(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        grid = app.screen.query_one(TaxiGrid)
        before = grid.size
        await pilot.press("p", "up", "left", "down", "down", "p", "up", "up", "up", "up", "d")
        await pilot.pause()
        banner = app.screen.query_one(EpisodeBanner)
        assert banner.has_class("-ended") and "1 penalty ·" in str(banner.render())
        assert grid.size == before  # the end banner does not shrink or move the grid
        titles = [c.title for c in app.get_system_commands(app.screen)]
        assert sum(t.startswith("Quit") for t in titles) == 1 and sum(t.startswith("Theme") for t in titles) == 1


async def test_watch_with_an_epsilon_agent_shows_its_epsilon(make_app, optimal_qtable):
    app = make_app(driver="epsilon", qtable=optimal_qtable, epsilon=0.25)
    async with app.run_test(size=SIZE):
        assert "epsilon 0.25" in app.screen.query_one(StatusBar).render().plain


async def test_cliff_walkings_time_limit_is_shown_as_the_apps_own(make_app):
    app = make_app(env=EnvConfig("CliffWalking-v1"))
    async with app.run_test(size=SIZE):
        assert "500 steps (the app's own)" in app.screen.query_one(StatusBar).render().plain


async def test_frozen_lake_says_when_the_agent_slipped(make_app):
    config = EnvConfig("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True})
    seed = next(s for s in range(50) if Episode(config, seed=s).step(2).slipped)
    app = make_app(env=config, seed=seed)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("right")
        stats = plain(app.screen.query_one(StatsPanel).render())
        assert value(stats, "Slips") == "1" and "meant right, slid" in stats
        assert app.screen.query_one(TaxiGrid).slipped


async def test_the_open_dialog_tells_tables_apart(make_app, isolated_saves):
    from taxi_tui.engine.rl.qlearning import preset
    from taxi_tui.engine.training import train_and_save

    first = train_and_save(preset("fast", seed=0, episodes=100), isolated_saves).path
    second = train_and_save(preset("fast", seed=1, episodes=100), isolated_saves).path
    episode = Episode(EnvConfig(), seed=0)
    episode.step(0)
    save_replay(replay_from_episode(episode, "human"), isolated_saves)
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("o")
        table = app.screen.query_one(DataTable)
        cells = {str(table.get_row_at(i)[-1]) for i in range(table.row_count)}
        assert {first.name, second.name} <= cells  # the whole file name, in its own column
        times = [str(table.get_row_at(i)[-2]) for i in range(table.row_count)]
        assert all(len(t) == 19 for t in times)  # to the second
