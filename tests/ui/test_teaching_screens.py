"""The comparison played side by side (its final table is eval --json's), runs compared by their
curves, and the quiz's scoring, each as a class would use it."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
from helpers import FakeClock, wait_for
from textual.widgets import DataTable, SelectionList, Static

from taxi_tui.__main__ import main
from taxi_tui.app import TaxiApp
from taxi_tui.engine.teaching.comparison import SideBySide
from taxi_tui.engine.rl.envs import EnvConfig, make_env
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.files.storage import load_qtable
from taxi_tui.engine.tables import comparison_rows
from taxi_tui.engine.training import train_and_save
from taxi_tui.screens.compare import CompareScreen
from taxi_tui.screens.curves import CurvesScreen
from taxi_tui.screens.quiz import QuizScreen
from taxi_tui.settings import TeachSettings
from taxi_tui.widgets.curves_plot import RunsPlot
from taxi_tui.widgets.q_values import QValues
from taxi_tui.widgets.taxi_grid import TaxiGrid

SIZE = (120, 40)


def eval_json(capsys, table, episodes: int, seed: int) -> dict:
    assert main(["eval", "--json", "--qtable", str(table.path), "--episodes", str(episodes), "--seed", str(seed)]) == 0
    return json.loads(capsys.readouterr().out)


async def test_the_comparison_ends_with_eval_jsons_figures(make_app, optimal_qtable, capsys):
    episodes, seed = 6, 3
    expected = eval_json(capsys, optimal_qtable, episodes, seed)
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        clock = FakeClock()
        screen = CompareScreen(SideBySide(EnvConfig(), optimal_qtable, episodes, seed), speed=1000, clock=clock)
        await app.push_screen(screen)
        await pilot.pause()
        assert screen.board.playing
        starts = []
        while not screen.side.done:
            if screen.side.random_episode.tally.timesteps == 0:
                # Both agents start each episode in the same state.
                assert screen.side.random_episode.state == screen.side.q_episode.state
                starts.append(screen.side.q_episode.state)
            clock.advance(0.1)
            screen.board.tick()
            await pilot.pause()
        random, q = screen.side.results()
        for key in ("reward_per_move", "mean_penalties", "mean_timesteps", "mean_return", "std_return",
                    "success_rate"):
            assert random.to_json()[key] == expected["random_unbounded"][key], key
            assert q.to_json()[key] == expected["q"][key], key
        shown = screen._table()
        rows = comparison_rows([expected["random_unbounded"], expected["q"]], expected["optimum"],
                               short=screen.size.width < 100)
        assert [list(c.cells) for c in shown.columns] == [list(c) for c in zip(*rows)]
        assert "eval --json" in str(screen.query_one("#compare-note").content)
        assert len(set(starts)) > 1


async def test_the_random_agents_long_episodes_are_fast_forwarded_and_it_says_so(isolated_saves, optimal_qtable):
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="compare", qtable=optimal_qtable, episodes=2, seed=0,
                                speed=1000))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        screen.board.playing = False
        # The Q-agent is done in a dozen steps; the random agent goes on until SHOWN_STEPS, then jumps.
        screen.board.play(400)
        await pilot.pause()
        assert screen.side.fast_forwarded > 0 or screen.side.index == 1
        note = str(screen.query_one("#compare-note").content)
        assert "fast-forwarded" in note
        # Played in a thread (the random agent's episodes take seconds), the screen saying so meanwhile.
        import threading

        go, run_to_end = threading.Event(), screen.side.run_to_end
        screen.side.run_to_end = lambda: (go.wait(10), run_to_end())
        await pilot.press("f")
        await pilot.pause()
        assert screen.finishing and "remaining episodes at once" in str(screen.query_one("#compare-note").content)
        assert not screen.check_action("next_episode", ())  # the episodes are the worker's meanwhile
        go.set()
        await wait_for(pilot, lambda: not screen.finishing, "the remaining episodes", timeout=20)
        assert screen.side.done
        note = str(screen.query_one("#compare-note").content)
        played = sum(screen.side.results()[0].steps)
        assert f"{screen.side.fast_forwarded:,} in all, of the {played:,} it took" in note


def saved_run(folder, name: str, **values):
    """A short run saved with its curves; ``values``: alpha, gamma (the tutorial's otherwise)."""
    changes = {key: Schedule(value) for key, value in values.items()}
    config = replace(preset("tutorial", seed=0, episodes=1500), preset=None, **changes)
    return train_and_save(config, folder, path=folder / f"{name}.npz").table


async def test_three_runs_compared_by_their_curves(isolated_saves):
    isolated_saves.mkdir(parents=True, exist_ok=True)
    tables = [saved_run(isolated_saves, "tutorial"), saved_run(isolated_saves, "alpha-1", alpha=1.0),
              saved_run(isolated_saves, "fast-gamma", alpha=1.0, gamma=0.99)]
    chosen = tuple(t.path for t in tables)
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="curves", env=EnvConfig(), chosen=chosen))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        assert isinstance(screen, CurvesScreen)
        await pilot.pause()
        plot = screen.query_one(RunsPlot)
        assert len(plot.runs) == 3
        for (label, curves), table in zip(plot.runs, tables):
            assert np.array_equal(curves.greedy_returns, load_qtable(table.path).curves.greedy_returns)
        grid = screen.query_one(DataTable)
        assert grid.row_count == 3
        alpha = [str(column.label) for column in grid.columns.values()].index("alpha")  # the table's own columns
        alphas = [str(grid.get_row_at(i)[alpha]) for i in range(3)]
        assert alphas == ["0.1", "1", "1"]
        # Deselecting one takes it off the plot and the table.
        picker = screen.query_one(SelectionList)
        picker.deselect(2)
        await pilot.pause()
        assert len(plot.runs) == 2 and grid.row_count == 2
        # The list says which runs are on the plot in its text, not in the colour of its boxes alone.
        marks = [str(picker.get_option_at_index(i).prompt)[:1] for i in range(3)]
        assert marks == ["✓", "✓", " "]
        await pilot.press("g")
        assert plot.measure == "returns"


async def test_the_quiz_keeps_score_against_the_real_table(isolated_saves, optimal_qtable):
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="quiz", qtable=optimal_qtable, seed=1))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        assert isinstance(screen, QuizScreen)
        quiz = screen.quiz
        best = int(np.argmax(optimal_qtable.q[quiz.state]))
        await pilot.press(str(best))
        assert quiz.score == (1, 1)
        assert "Right" in str(screen.query_one("#quiz-verdict").content)
        await pilot.press(str(best))  # answered: one answer per question
        assert quiz.score == (1, 1)
        await pilot.press("n")
        row = optimal_qtable.q[quiz.state]
        wrong = next(a for a in range(6) if row[a] < row.max() - 1e-9)
        await pilot.press(str(wrong))
        assert quiz.score == (1, 2)
        assert "Not this time" in str(screen.query_one("#quiz-verdict").content)
        # The optimal table never disagrees with the optimum.
        assert quiz.table_mistakes == 0


async def test_the_quiz_shows_where_an_under_trained_table_is_not_optimal(isolated_saves):
    isolated_saves.mkdir(parents=True, exist_ok=True)
    config = preset("tutorial", seed=0, episodes=300)
    table = train_and_save(config, isolated_saves, path=isolated_saves / "short.npz").table
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="quiz", qtable=table, seed=2))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        quiz = screen.quiz
        for _ in range(10):
            await pilot.press("0", "n")
        assert quiz.score[1] == 10 and quiz.table_mistakes > 0
        assert "not optimal" in str(screen.query_one("#quiz-score").content)


async def test_the_drive_screen_opens_the_teaching_screens(make_app, optimal_qtable):
    app = make_app(qtable=optimal_qtable)
    async with app.run_test(size=SIZE) as pilot:
        drive = app.screen
        for key, kind in (("c", CompareScreen), ("z", QuizScreen), ("g", CurvesScreen)):
            await pilot.press(key)
            await wait_for(pilot, lambda: isinstance(app.screen, kind), kind.__name__)
            await pilot.press("escape")
            await wait_for(pilot, lambda: app.screen is drive, "back to the drive screen")
        await pilot.press("h")
        await wait_for(pilot, lambda: type(app.screen).__name__ == "LessonScreen", "the lesson")


async def test_a_comparison_without_a_table_says_how_to_get_one(make_app):
    app = make_app()
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("c")
        await pilot.pause()
        assert [n.message for n in app._notifications][-1].startswith("no Q-table for Taxi-v4")
        assert not isinstance(app.screen, CompareScreen)


def test_quiz_env_is_the_tables(optimal_qtable):
    screen = QuizScreen(make_env(optimal_qtable.env), optimal_qtable)
    assert screen.quiz.q is optimal_qtable.q


async def test_the_curves_screen_reads_the_folder_in_a_thread_and_lists_it_after(isolated_saves):
    """The tables named are shown at once; the saves folder's others come when read (off the UI thread)."""
    isolated_saves.mkdir(parents=True, exist_ok=True)
    named, other = saved_run(isolated_saves, "named"), saved_run(isolated_saves, "other", alpha=1.0)
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="curves", env=EnvConfig(), chosen=(named.path,)))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        assert [t.path for t in screen.tables[:1]] == [named.path]
        await wait_for(pilot, lambda: not screen.reading, "the folder's tables")
        await pilot.pause()
        picker = screen.query_one(SelectionList)
        assert [t.path for t in screen.tables] == [named.path, other.path]
        assert picker.option_count == 2 and picker.selected == [0]


async def test_two_algorithms_learn_side_by_side_and_one_key_plays_both(isolated_saves):
    from taxi_tui.screens.race import RaceScreen
    from taxi_tui.widgets.race_figures import RaceFigures

    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="race", env=EnvConfig("CliffWalking-v1"),
                                algorithms=("sarsa", "q-learning"), seed=3))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        assert isinstance(screen, RaceScreen)
        left, right = screen.boards
        assert left.map_on and right.map_on
        assert [s.config.algorithm for s in screen.sessions] == ["sarsa", "q-learning"]
        assert {s.config.seed for s in screen.sessions} == {3}
        await pilot.press("n")
        assert "Q(36, " in str(screen.query_one("#race-update-0").content)
        assert str(screen.query_one("#race-update-1").content) == ""
        await pilot.press("space")
        assert left.playing and right.playing
        await pilot.press("space")
        assert not left.playing and not right.playing
        figures = screen.query_one(RaceFigures)
        await wait_for(pilot, lambda: figures.figures is not None, "the averaged runs", timeout=60)
        assert "SARSA: online return over the last 100 episodes" in str(figures.query_one(Static).content)
        await pilot.resize_terminal(80, 24)
        await pilot.pause()
        for board in screen.boards:  # the cliff's 12 columns in narrow cells, not a note of the size it needs
            text = "\n".join(line.text for line in board.query_one(TaxiGrid).lines)
            assert "needs" not in text and "┃S" in text and "G" in text, text


def compare_app(saves, table) -> TaxiApp:
    return TaxiApp(TeachSettings(saves=saves, screen="compare", qtable=table, episodes=3, seed=0, speed=1000))


async def fast_forwarded(app, pilot):
    """The comparison, its first episode fast-forwarded (``n``): the table and the note filled in."""
    screen = app.screen
    screen.board.playing = False
    await pilot.press("n")
    await wait_for(pilot, lambda: "fast-forwarded" in str(screen.query_one("#compare-note").content), "the note")
    await pilot.pause()
    return screen


async def test_at_80x24_the_comparisons_grids_and_stats_are_whole_once_the_table_fills_in(isolated_saves,
                                                                                         optimal_qtable):
    # The table's rows and the note took the room the grids had at the start: at their least height
    # (11 lines) the grids were cut off at the Y and B pads, and the episodes' lines under them hidden.
    app = compare_app(isolated_saves, optimal_qtable)
    async with app.run_test(size=(80, 24)) as pilot:
        screen = await fast_forwarded(app, pilot)
        for key in ("random", "q"):
            board = screen.query_one(f"#board-{key}")
            grid, stats = screen.query_one(f"#grid-{key}", TaxiGrid), screen.query_one(f"#stats-{key}")
            assert grid.layout() is not None, key
            assert grid.region.bottom <= stats.region.y and stats.region.bottom <= board.region.bottom, key


async def test_the_quizs_bars_are_scaled_as_the_drive_screens_to_at_least_the_largest_reward(isolated_saves,
                                                                                           optimal_qtable):
    # The quiz's panel scaled its bars to the values' own spread (with a floor of 1), so the same
    # state's bars were longer there than on the drive screen, and tiny differences looked large.
    app = TaxiApp(TeachSettings(saves=isolated_saves, screen="quiz", qtable=optimal_qtable, seed=1))
    async with app.run_test(size=SIZE) as pilot:
        screen = app.screen
        await pilot.press("0")
        row = optimal_qtable.q[screen.quiz.state]
        assert row.max() - row.min() < 20
        panel = screen.query_one("#q-values", QValues)
        assert str(panel.rows()[-1]).endswith("full = 20")


async def test_at_80x24_the_lines_under_the_comparisons_grids_keep_the_reward(isolated_saves, optimal_qtable):
    # "episode 2: 2,249 steps, 733 penalties, reward -8,825" in a side 38 columns wide lost its reward.
    app = compare_app(isolated_saves, optimal_qtable)
    async with app.run_test(size=(80, 24)) as pilot:
        screen = await fast_forwarded(app, pilot)
        for key in ("random", "q"):
            stats = screen.query_one(f"#stats-{key}")
            text = str(stats.content)
            assert len(text) <= stats.content_size.width and "reward" in text, (key, text)
