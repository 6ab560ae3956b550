"""The Learn screen as a class sees it: each update with its numbers, the map, the editor, skipping."""

from __future__ import annotations

import threading

import numpy as np
from helpers import SIZE, FakeClock, wait_for

from taxi_tui.app import TaxiApp
from taxi_tui.engine.rl.envs import EnvConfig, encode_state, make_env
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.learn import LearnScreen
from taxi_tui.settings import LearnSettings
from taxi_tui.widgets.learn_panels import UpdatePanel
from taxi_tui.widgets.optimum_finder import OptimumFinder
from taxi_tui.widgets.q_values import QValues
from taxi_tui.widgets.status_bar import StatusBar
from taxi_tui.widgets.taxi_grid import TaxiGrid


def learn_app(saves, **changes) -> TaxiApp:
    return TaxiApp(LearnSettings(saves=saves, config=preset("tutorial", seed=0), **changes))


def panel_text(screen, widget) -> str:
    return screen.query_one(widget).render().plain


async def test_each_update_is_written_out_with_the_numbers_put_in(isolated_saves):
    app = learn_app(isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        q = np.zeros((500, 6))
        for _ in range(12):
            await pilot.press("n")
            u = screen.session.recent[-1]
            bootstrap = 0.0 if u.terminated else q[u.next_state].max()
            expected = 0.9 * q[u.state, u.action] + 0.1 * (u.reward + 0.6 * bootstrap)
            assert u.new_q == expected
            q[u.state, u.action] = expected
            text = " ".join(panel_text(screen, UpdatePanel).split())
            name = screen.names[u.action]
            assert f"Q({u.state}, {name}) <- (1 - 0.10) * " in text
            assert ("explored: draw" if u.explored else "greedy: draw") in text
        assert np.array_equal(screen.session.q, q)
        panel = screen.query_one(QValues)
        assert panel.state == u.state and panel.changed == u.action and "updated" in panel_text(screen, QValues)


async def test_playing_is_paced_by_the_clock(isolated_saves):
    app = learn_app(isolated_saves, speed=60)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        clock = FakeClock()
        screen.board.clock = clock
        await pilot.press("space")
        clock.advance(0.051)
        screen.board.tick()
        assert screen.session.learner.env_steps == 3  # 60 updates per second for 51 ms
        await pilot.press("space")
        assert not screen.board.playing


async def test_skipping_ahead_equals_watching(isolated_saves):
    app = learn_app(isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        await pilot.press(*"nnnnn")
        screen.query_one("#skip-episodes").value = "30"
        await pilot.press("k")
        await wait_for(pilot, lambda: not screen.source.busy, "the skip", timeout=60)
        watched = LearnSession(preset("tutorial", seed=0))
        while watched.episode < screen.session.episode:
            watched.step()
        assert screen.session.episode == 30 and np.array_equal(watched.q, screen.session.q)
        assert any("Skipped 30 episodes" in n.message for n in app._notifications)


async def test_the_map_draws_argmax_of_each_cell_and_follows_the_slice_keys(isolated_saves):
    app = learn_app(isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        screen.query_one("#skip-episodes").value = "2000"
        await pilot.press("k")
        await wait_for(pilot, lambda: not screen.source.busy, "the skip", timeout=60)
        await pilot.press("v")
        view = screen.query_one(TaxiGrid).policy
        assert view is not None
        env, q = screen.session.env, screen.session.q
        passenger, destination = view.cut.passenger, view.cut.destination
        for row in range(5):
            for col in range(5):
                state = encode_state(env, (row, col, passenger, destination))
                if not view.cut.terminal[row, col]:
                    assert set(view.cut.best[row][col]) == set(np.flatnonzero(q[state] >= q[state].max() - 1e-9))
        if (passenger + 1) % 5 == destination:  # that slice is a delivered passenger's: every cell an end
            await pilot.press("full_stop")
        await pilot.press("comma")
        assert screen.query_one(TaxiGrid).policy.cut.passenger == (passenger + 1) % 5
        await pilot.press("V")
        assert screen.query_one(TaxiGrid).policy.source.startswith("optimal")
        text = "\n".join(line.text for line in screen.query_one(TaxiGrid).lines)
        assert "↑" in text or "↓" in text


async def test_the_editor_numbers_states_as_encode_does(make_app):
    app = make_app(start_state=328)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        await pilot.press("e", "up", "right", "p", "d")
        env = make_env(EnvConfig())
        parts = screen.board.editor.parts
        state = encode_state(env, parts)
        text = panel_text(screen, "#state")
        assert f"State {state}" in text and f"(({parts[0]}*5 + {parts[1]})*5 + {parts[2]})*4 + {parts[3]}" in text
        await pilot.press("enter")
        assert not screen.board.editing and screen.session.episode.state == state
        assert screen.session.episode.start_forced and screen.session.episode.tally.timesteps == 0
        lay = screen.query_one(TaxiGrid).layout()
        await pilot.click(TaxiGrid, offset=(lay.left + 2, lay.top + 1))  # a click on the top-left cell: there
        assert screen.session.episode.state == encode_state(env, (0, 0, parts[2], parts[3]))


async def test_the_learn_screen_opens_from_the_drive_screen_and_closes(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("ctrl+l")
        await wait_for(pilot, lambda: isinstance(app.screen, LearnScreen), "the Learn screen")
        await pilot.press("n", "escape")
        await wait_for(pilot, lambda: isinstance(app.screen, DriveScreen), "the drive screen")


async def test_a_changed_reward_applies_and_moves_the_optimum(isolated_saves, monkeypatch):
    """The new optimum is computed in a thread, the board saying so: on the UI thread it froze the
    screen for as long as value iteration took, keys piling up behind it."""
    from taxi_tui.widgets import optimum_finder

    computed, solve = threading.Event(), optimum_finder.optimum
    monkeypatch.setattr(optimum_finder, "optimum", lambda config: computed.wait(10) and solve(config))
    app = learn_app(isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        field = screen.query_one("#learn-rewards")
        field.value = "step=0 delivery=20 illegal=-10"
        field.focus()
        await pilot.press("enter", "n")
        assert len(screen.session.recent) == 1  # the board answers while the optimum is computed
        assert "computing the optimum" in screen.query_one(StatusBar).note
        computed.set()
        await wait_for(pilot, lambda: screen.query_one(OptimumFinder).finding is None, "the new optimum")
        await pilot.pause()
        assert screen.query_one(StatusBar).note == ""
        assert screen.session.config.env.rewards == {"step": 0.0} and screen.optimum.mean_return == 20.0
        await pilot.press("n")
        assert screen.session.recent[-1].reward in (0.0, -10.0, 20.0)


async def test_another_algorithm_starts_the_run_over_and_writes_its_own_updates(isolated_saves):
    from dataclasses import replace

    from textual.widgets import Select

    app = learn_app(isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        for _ in range(5):
            await pilot.press("n")
        await pilot.press("a")  # the next algorithm after Q-learning
        assert screen.session.config.algorithm == "sarsa" and screen.session.learner.env_steps == 0
        assert screen.query_one("#learn-algorithm", Select).value == "sarsa"
        assert screen.query_one(UpdatePanel).border_title == "SARSA updates (newest first)"
        await pilot.press("n", "n")
        first, second = screen.session.recent
        assert second.action == first.next_action  # the a' drawn is the action taken
        assert f"a' = {screen.names[first.next_action]} drawn now" in " ".join(panel_text(screen, UpdatePanel).split())
        screen.query_one("#learn-algorithm", Select).value = "double-q"
        await pilot.pause()
        await pilot.press("n", "n", "n")
        assert screen.session.config.algorithm == "double-q" and "learns" in panel_text(screen, UpdatePanel)
        fresh = LearnSession(replace(preset("tutorial", seed=0), algorithm="double-q"))
        fresh.advance(3)
        assert np.array_equal(fresh.q, screen.session.q)  # as if it had started with Double Q


async def test_the_code_view_runs_the_loop_one_line_at_a_time(isolated_saves):
    from taxi_tui.widgets.code_panel import CodePanel

    app = learn_app(isolated_saves)
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        panel = screen.query_one(CodePanel)
        assert not panel.display
        await pilot.press("c")
        assert panel.display and not screen.query_one("#learn-right").display
        program = panel.frame.program
        assert panel.frame.line == program.marks["reset"]  # the first episode has been reset
        for phase in ("choose", "step", "update"):
            await pilot.press("n")
            assert screen.session.learner.phase == phase
            assert panel.frame.line == program.marks[phase]
        u = screen.session.recent[-1]
        assert screen.session.learner.env_steps == 1 and u.t == 1
        assert f"Q[{u.state}, {u.action}" in panel.render().plain  # the update's values beside its line
        await pilot.press("c", "n")  # hidden, a step is a whole update again
        assert not panel.display and screen.session.learner.env_steps == 2
        await pilot.press("question_mark")  # the help lists the key (it opened on a learner's screen)
        assert type(app.screen).__name__ == "HelpScreen"
        assert any(b.action == "code_view" for b, _ in app.screen.bindings)
        await pilot.press("escape", "c")
        assert panel.display
        # A planner has no loop written out: the view closes rather than show another algorithm's loop.
        from textual.widgets import Select

        screen.query_one("#learn-algorithm", Select).value = "dyna-q"
        await pilot.pause()
        assert screen.session.config.algorithm == "dyna-q" and not panel.display
        await pilot.press("c")
        assert not panel.display
        assert any("plans between steps" in n.message for n in app._notifications)
