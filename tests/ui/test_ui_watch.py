"""Watching agents: step, play, pause, speed, back, and switching drivers mid-episode."""

from __future__ import annotations

from dataclasses import replace

from helpers import SIZE, FakeClock, wait_for

from taxi_tui.engine.pacer import SPEEDS
from taxi_tui.widgets.q_values import BEST, QValues
from taxi_tui.widgets.status_bar import StatusBar


async def test_random_agent_steps_plays_and_pauses(make_app):
    app = make_app(driver="random", start_state=328, max_steps=0, speed=60)
    async with app.run_test(size=SIZE) as pilot:
        screen, episode = app.screen, app.screen.session.episode
        clock = FakeClock()
        screen.board.clock = clock
        await pilot.press("n")
        assert episode.tally.timesteps == 1 and not screen.board.playing
        await pilot.press("space")
        assert screen.board.playing
        clock.advance(0.25)
        screen.board.tick()
        assert episode.tally.timesteps == 1 + 4  # one tick takes at most a burst: 4 steps at 60/s
        clock.advance(0.02)
        screen.board.tick()
        assert episode.tally.timesteps == 6  # then one step per tick again, no backlog
        await pilot.press("space")
        assert not screen.board.playing
        frozen = episode.tally.timesteps
        clock.advance(1.0)
        screen.board.tick()
        assert episode.tally.timesteps == frozen


async def test_speed_keys_walk_the_speed_ladder(make_app):
    app = make_app(driver="random", speed=5)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        await pilot.press("plus")
        assert screen.board.speed == 10
        for _ in range(len(SPEEDS)):
            await pilot.press("plus")
        assert screen.board.speed == SPEEDS[-1] and screen.board.steps_per_tick() > 1
        for _ in range(len(SPEEDS) + 1):
            await pilot.press("minus")
        assert screen.board.speed == SPEEDS[0]
        assert "1 step/s" in screen.query_one(StatusBar).render().plain


async def test_back_then_step_replays_the_agents_same_choices(make_app):
    app = make_app(driver="random", start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        episode = app.screen.session.episode
        await pilot.press(*"nnnnnn")
        first = list(episode.history)
        await pilot.press(*"bbbbbb")
        assert episode.tally.timesteps == 0 and episode.state == 328
        await pilot.press(*"nnnnnn")
        assert episode.history == first


async def test_switching_drivers_keeps_the_episode(make_app, optimal_qtable):
    app = make_app(start_state=328, qtable=optimal_qtable)
    async with app.run_test(size=SIZE) as pilot:
        session = app.screen.session
        episode = session.episode
        await pilot.press("up", "left")  # you drive two steps
        await pilot.press("m")
        assert session.driver == "random" and session.episode is episode
        await pilot.press("n")
        await pilot.press("m")
        assert session.driver == "q" and session.episode is episode
        await pilot.press("n")
        await pilot.press("m", "m")
        assert session.driver == "human" and session.episode is episode
        assert episode.tally.timesteps == 4
        assert [r.t for r in episode.history] == [1, 2, 3, 4]


async def test_greedy_agent_delivers_from_328_and_shows_its_choice(make_app, optimal_qtable):
    app = make_app(driver="q", start_state=328, qtable=optimal_qtable)
    async with app.run_test(size=SIZE) as pilot:
        panel = app.screen.query_one(QValues)
        rows = panel.render().plain.splitlines()
        best = int(optimal_qtable.q[328].argmax())
        assert BEST in rows[best] and sum(BEST in r for r in rows) == 1
        # Masked actions (west into the wall, pickup, dropoff at 328) are dimmed and marked.
        assert all(rows[a].endswith("·") for a in (3, 4, 5) if a != best)
        await pilot.press(*"n" * 10)
        tally = app.screen.session.episode.tally
        assert app.screen.session.episode.terminated
        assert (tally.timesteps, tally.penalties, tally.total_reward) == (10, 0, 11.0)


async def test_human_play_shows_what_the_agent_would_do(make_app, optimal_qtable):
    app = make_app(start_state=328, qtable=optimal_qtable)
    async with app.run_test(size=SIZE) as pilot:
        panel = app.screen.query_one(QValues)
        assert panel.values is not None and "what the agent would do here" in str(panel.border_subtitle)
        await pilot.press("down")
        assert panel.state == 428 and panel.values == tuple(optimal_qtable.q[428])


async def test_watch_q_without_a_table_trains_one_on_the_spot(make_app, isolated_saves, monkeypatch):
    from taxi_tui.engine import training

    real_train = training.train
    # A short step-wise run keeps the test fast (and numba out of it); the flow is the real one.
    monkeypatch.setattr(
        training, "train",
        lambda config, trainer="auto", **kw: real_train(replace(config, episodes=50), trainer="step", **kw),
    )
    app = make_app(driver="q", start_state=328, autoplay=True, speed=60)
    async with app.run_test(size=SIZE) as pilot:
        session = app.screen.session
        await wait_for(pilot, lambda: session.qtable is not None, "the table trained on the spot", timeout=30)
        assert session.qtable.path.parent == isolated_saves and session.qtable.path.exists()
        await wait_for(pilot, lambda: session.episode.tally.timesteps > 0, "the Q-agent's first step")
        messages = [n.message for n in app._notifications]
        assert any("training one now" in m for m in messages)
        assert any(m.startswith("Trained qtable-taxi-v4-fast-") and "optimal from" in m for m in messages)


async def test_time_limit_can_be_lifted_for_the_tutorials_long_random_run(make_app):
    app = make_app(driver="random", start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        session = app.screen.session
        assert session.time_limit == 200
        await pilot.press("l")
        assert session.time_limit == 0
        assert "Time limit none" in app.screen.query_one(StatusBar).render().plain
        for _ in range(400):  # past the usual 200-step limit, without the timer
            if session.episode.done:
                break
            session.agent_step()
        assert not session.episode.truncated
        await pilot.press("l")
        assert session.time_limit == 200
