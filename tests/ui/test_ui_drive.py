"""Driving by hand: every key is one env.step, and the counters follow."""

from __future__ import annotations

import re

from helpers import SIZE

from taxi_tui.engine.rl.envs import TaxiState
from taxi_tui.widgets.banner import EpisodeBanner
from taxi_tui.widgets.stats import StatsPanel
from taxi_tui.widgets.taxi_grid import TaxiGrid

#: From the tutorial's state 328 (taxi row 3 col 1, passenger at Y, destination R) on Taxi-v4.
OPTIMAL_FROM_328 = ["up", "left", "down", "down", "p", "up", "up", "up", "up", "d"]


def stats_text(app) -> str:
    return app.screen.query_one(StatsPanel).render().plain


def value(text: str, label: str) -> str:
    match = re.search(rf"^{re.escape(label)}\s+(\S+)", text, re.MULTILINE)
    assert match, f"{label!r} not in {text!r}"
    return match.group(1)


async def test_optimal_path_from_328_delivers_with_every_counter(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        session = app.screen.session
        assert session.episode.state == 328
        await pilot.press(*OPTIMAL_FROM_328)
        tally = session.episode.tally
        assert (tally.timesteps, tally.penalties, tally.total_reward, tally.bumps) == (10, 0, 11.0, 0)
        assert session.episode.terminated
        text = stats_text(app)
        assert value(text, "Timesteps") == "10"
        assert value(text, "Penalties") == "0"
        assert value(text, "Reward (last)") == "+20"
        assert value(text, "Reward (total)") == "+11"
        assert value(text, "Reward per move") == "1.10"
        assert value(text, "Wall bumps") == "0"
        assert value(text, "Last action") == "dropoff"
        assert value(text, "Episode") == "1"
        banner = app.screen.query_one(EpisodeBanner)
        assert banner.has_class("-ended")
        assert "Delivered!" in banner.render().plain
        # The episode is over: moves no longer step.
        await pilot.press("down")
        assert session.episode.tally.timesteps == 10


async def test_illegal_pickup_counts_one_penalty(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("p")
        episode = app.screen.session.episode
        assert episode.state == 328
        assert (episode.tally.timesteps, episode.tally.penalties, episode.tally.total_reward) == (1, 1, -10.0)
        assert value(stats_text(app), "Penalties") == "1"
        assert app.screen.query_one(TaxiGrid).penalty


async def test_wall_bump_costs_a_step_and_shows(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("left")  # a wall between columns 0 and 1 on row 3
        episode = app.screen.session.episode
        assert episode.state == 328 and episode.tally.bumps == 1 and episode.tally.total_reward == -1
        grid = app.screen.query_one(TaxiGrid)
        assert grid.bump == "west"
        assert value(stats_text(app), "Wall bumps") == "1"


async def test_digit_keys_take_the_numbered_action(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("0", "1", "2", "3", "4", "5")
        actions = [r.action for r in app.screen.session.episode.history]
        assert actions == [0, 1, 2, 3, 4, 5]


async def test_back_restores_state_and_counters_exactly(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        episode = app.screen.session.episode
        seen = [(episode.state, episode.tally)]
        for key in ["left", "p", "up", "left", "d", "down"]:
            await pilot.press(key)
            seen.append((episode.state, episode.tally))
        for expected in reversed(seen[:-1]):
            await pilot.press("b")
            assert (episode.state, episode.tally) == expected
            assert app.screen.query_one(TaxiGrid).position == TaxiState(*app.screen.session.env.unwrapped.decode(expected[0]))
        assert value(stats_text(app), "Timesteps") == "0"
        await pilot.press("b")  # nothing left to undo
        assert episode.tally.timesteps == 0


async def test_next_episode_follows_the_seeded_sequence(make_app):
    from taxi_tui.engine.rl.episode import Episode

    app = make_app(start_state=328, seed=7)
    async with app.run_test(size=SIZE) as pilot:
        session = app.screen.session
        await pilot.press("down", "r")
        assert session.episode_number == 2
        assert session.episode.seed == 8
        assert session.episode.start_state == Episode(session.config, 8).start_state
        assert session.episode.tally.timesteps == 0
        assert value(stats_text(app), "Episode") == "2"


async def test_grid_click_posts_cell_clicked_and_does_not_crash(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()  # let the first layout settle before reading where the cells are
        grid = app.screen.query_one(TaxiGrid)
        posted = []
        original = grid.post_message
        grid.post_message = lambda message: posted.append(message) or original(message)
        layout = grid.layout()
        assert layout is not None
        x = layout.left + 1 + 2 * (layout.cell_w + 1) + 1
        y = layout.top + 1 + 1 * (layout.cell_h + 1) + 1
        await pilot.click(TaxiGrid, offset=(x, y))
        await pilot.click(TaxiGrid, offset=(0, 0))  # outside the grid: no message
        await pilot.pause()
        cells = [(m.row, m.col) for m in posted if isinstance(m, TaxiGrid.CellClicked)]
        assert cells == [(1, 2)]
        assert app.is_running and app.screen.session.episode.tally.timesteps == 0


async def test_an_ended_episode_keeps_its_hint_in_a_narrow_banner(make_app):
    """At 80x24 the summary wrapped and pushed "Press r" out of the banner's two lines."""
    app = make_app(start_state=328)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press(*OPTIMAL_FROM_328)
        await pilot.pause()
        banner = app.screen.query_one(EpisodeBanner)
        lines = banner.render().plain.split("\n")
        assert lines[0].startswith("✔ Delivered!") and "Press r" in lines[1]
        assert all(len(line) <= banner.content_size.width for line in lines)
