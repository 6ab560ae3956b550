"""The replay viewer: stepping both ways, jumping, playback, and a file that does not re-simulate."""

from __future__ import annotations

import shutil
from dataclasses import replace

import pytest
from helpers import SIZE, FakeClock, viewer_app

from taxi_tui.engine.rl.agents import GreedyAgent, make_agent
from taxi_tui.engine.rl.envs import EnvConfig, decode_state
from taxi_tui.engine.rl.episode import Episode
from taxi_tui.engine.files.replay import load_replay, replay_from_episode, resimulate, save_replay
from taxi_tui.screens.replay_viewer import ReplayViewer
from taxi_tui.widgets.banner import EpisodeBanner
from taxi_tui.widgets.q_values import QValues
from taxi_tui.widgets.stats import StatsPanel
from taxi_tui.widgets.status_bar import StatusBar
from taxi_tui.widgets.taxi_grid import TaxiGrid
from taxi_tui.widgets.timeline import Timeline, position_at

CREATED = "2025-01-02T03:04:05+00:00"


@pytest.fixture
def q_replay(optimal_qtable, isolated_saves):
    """A greedy Q-agent's episode from state 328, saved with its Q-table in the saves folder."""
    isolated_saves.mkdir(parents=True, exist_ok=True)
    shutil.copy(optimal_qtable.path, isolated_saves / optimal_qtable.path.name)
    episode = Episode(EnvConfig(), seed=0, start_state=328)
    agent = GreedyAgent(optimal_qtable.q)
    while not episode.done:
        episode.step(agent.act(episode.state))
    path = save_replay(replay_from_episode(episode, "q", optimal_qtable, created=CREATED), isolated_saves)
    return load_replay(path, saves=isolated_saves)


@pytest.fixture
def random_replay(isolated_saves):
    """A random agent's 200 steps on rainy Taxi."""
    episode = Episode(EnvConfig("Taxi-v4", {"is_rainy": True}), seed=4)
    agent = make_agent("random", episode.n_actions, None, 4)
    while not episode.done:
        episode.step(agent.act(episode.state))
    path = save_replay(replay_from_episode(episode, "random", created=CREATED), isolated_saves)
    return load_replay(path, saves=isolated_saves)


def viewer(app) -> ReplayViewer:
    assert isinstance(app.screen, ReplayViewer)
    return app.screen


def shown_tally(app):
    return app.screen.query_one(StatsPanel).tally


async def test_opens_at_the_start_and_says_it_matches(q_replay, isolated_saves):
    app = viewer_app(q_replay, resimulate(q_replay), isolated_saves)
    async with app.run_test(size=SIZE):
        screen = viewer(app)
        assert screen.position == 0 and screen.length == len(q_replay.steps) == 10
        assert screen.query_one(TaxiGrid).position == decode_state(screen.env, 328)
        assert "✔ Re-simulated" in str(screen.query_one("#verdict").render())
        assert screen.query_one(StatusBar).note == "✔ matches"
        assert screen.query_one(Timeline).divergence is None
        # The Q-table is still there, so its values are shown.
        assert screen.query_one(QValues).values == tuple(screen.qtable.q[328])


async def test_stepping_forward_and_back(q_replay, isolated_saves):
    records = q_replay.records()
    app = viewer_app(q_replay, resimulate(q_replay), isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = viewer(app)
        await pilot.press("n", "n", "n")
        assert screen.position == 3
        assert shown_tally(app) == records[2].tally
        assert screen.query_one(TaxiGrid).position == decode_state(screen.env, q_replay.states[3])
        await pilot.press("b")
        assert screen.position == 2 and shown_tally(app) == records[1].tally
        await pilot.press("b", "b", "b")  # stops at the start
        assert screen.position == 0 and shown_tally(app).timesteps == 0
        assert screen.query_one(StatsPanel).last is None


async def test_home_and_end(q_replay, isolated_saves):
    app = viewer_app(q_replay, resimulate(q_replay), isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = viewer(app)
        await pilot.press("end")
        assert screen.position == screen.length
        assert shown_tally(app) == q_replay.records()[-1].tally
        assert screen.query_one(EpisodeBanner).has_class("-ended")
        await pilot.press("n")  # nothing after the end
        assert screen.position == screen.length
        await pilot.press("home")
        assert screen.position == 0
        assert not screen.query_one(EpisodeBanner).has_class("-ended")


async def test_clicking_the_timeline_jumps(random_replay, isolated_saves):
    app = viewer_app(random_replay, resimulate(random_replay), isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = viewer(app)
        timeline = screen.query_one(Timeline)
        width = timeline.size.width
        for x in (width - 1, width // 2, 0, width // 3):
            await pilot.click(Timeline, offset=(x, 0))
            assert screen.position == position_at(x, screen.length, width)
            assert timeline.position == screen.position
            assert shown_tally(app).timesteps == screen.position
        assert screen.position not in (0, screen.length)


async def test_keys_on_the_timeline(random_replay, isolated_saves):
    app = viewer_app(random_replay, resimulate(random_replay), isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = viewer(app)
        assert screen.query_one(Timeline).has_focus
        await pilot.press("right", "right", "pagedown")
        assert screen.position == 12
        await pilot.press("left", "pageup")
        assert screen.position == 1
        await pilot.press("pageup")
        assert screen.position == 0


async def test_play_runs_to_the_end(random_replay, isolated_saves):
    app = viewer_app(random_replay, resimulate(random_replay), isolated_saves, speed=30)
    async with app.run_test(size=SIZE) as pilot:
        screen = viewer(app)
        clock = FakeClock()
        screen.board.clock = clock  # the timer still ticks, but only the fake clock says steps are due
        await pilot.press("space")
        assert screen.board.playing and screen.position == 0
        clock.advance(0.1)
        screen.board.tick()
        assert screen.position == 3  # 30 steps per second for a tenth of a second
        await pilot.press("b")  # a step pauses playback
        assert not screen.board.playing and screen.position == 2
        # Up to 1000 steps per second (several steps per tick), then play on to the end.
        await pilot.press(*["plus"] * 5, "space")
        assert screen.board.speed == 1000 and screen.board.steps_per_tick() > 1
        for _ in range(100):  # bounded: 200 steps at about 17 a tick
            if not screen.board.playing:
                break
            clock.advance(1 / 60)
            screen.board.tick()
        assert screen.position == screen.length and not screen.board.playing
        await pilot.pause()
        assert shown_tally(app) == random_replay.records()[-1].tally
        await pilot.press(*["minus"] * 5, "space")  # at the end, play starts again from the start
        assert screen.board.playing and screen.position == 0
        await pilot.press("space")
        assert not screen.board.playing


async def test_speed_keys(q_replay, isolated_saves):
    app = viewer_app(q_replay, resimulate(q_replay), isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = viewer(app)
        await pilot.press("plus", "plus")
        assert screen.board.speed == 20
        await pilot.press("minus")
        assert screen.board.speed == 10
        assert screen.query_one(StatusBar).speed == 10


async def test_a_file_that_does_not_re_simulate_is_shown_and_marked(random_replay, isolated_saves):
    changed = replace(random_replay, seed=random_replay.seed + 1)  # rainy Taxi slips elsewhere
    check = resimulate(changed)
    assert not check.matches
    app = viewer_app(changed, check, isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = viewer(app)
        first = check.first_divergence + 1
        assert screen.query_one(Timeline).divergence == first
        assert str(screen.query_one("#verdict").render()).startswith("✖ Does not re-simulate")
        await pilot.press("x")
        assert screen.position == first
        assert screen.query_one(StatusBar).note == f"✖ step {first} differs here"
        # The file's own states are shown, not the re-simulated ones.
        assert screen.query_one(TaxiGrid).position == decode_state(screen.env, changed.states[first])
        await pilot.press("end")
        assert screen.position == screen.length


async def test_without_its_q_table_the_panel_says_why(q_replay, isolated_saves):
    gone = replace(q_replay, qtable_path=None)
    app = viewer_app(gone, resimulate(gone), isolated_saves)
    async with app.run_test(size=SIZE):
        panel = viewer(app).query_one(QValues)
        assert panel.values is None and "is not beside the replay" in panel.missing


async def test_escape_keeps_the_viewer_when_it_is_the_only_screen_and_its_end_says_q_quits(q_replay, isolated_saves):
    app = viewer_app(q_replay, resimulate(q_replay), isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("escape")
        await pilot.pause()
        assert app.is_running and isinstance(app.screen, ReplayViewer)
        hint = app.screen.query_one(EpisodeBanner).hint[0]
        assert "q to quit" in hint and "esc" not in hint
