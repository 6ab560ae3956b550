"""What the Learn screen writes of each update: arithmetic a class can check by hand, ties said as
ties (in the update line and the Q panel), the state the learner stands in after a skip, and a quiz
whose printed values tell the actions apart."""

from __future__ import annotations

import re

import numpy as np
from textual.app import App, ComposeResult

from taxi_tui.engine.rl.envs import EnvConfig, decode_state, make_env
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.qlearning import StepLearner, Update, preset
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.teaching.quiz import Quiz, told_apart
from taxi_tui.engine.teaching.update_lines import choice, formula
from taxi_tui.widgets.learn_panels import LearnStats
from taxi_tui.widgets.q_values import BEST, TIED, QValues

NAMES = ("south", "north", "east", "west", "pickup", "dropoff")
NUMBER = r"(-?[\d.]+(?:e-?\d+)?)"
LINE = re.compile(rf"<- \(1 - {NUMBER}\) \* {NUMBER} \+ {NUMBER} \* \({NUMBER}(?: \+ {NUMBER} \* max Q\(\d+\) = "
                  rf"{NUMBER})?\) = {NUMBER}$")


def by_hand(line: str) -> tuple[str, str]:
    """The line's result worked out from its printed operands, at the line's own decimals, and the result."""
    alpha, old, alpha2, reward, gamma, next_max, result = LINE.search(line).groups()
    assert alpha == alpha2
    target = float(reward) + (float(gamma) * float(next_max) if gamma else 0.0)
    worked = (1 - float(alpha)) * float(old) + float(alpha) * target
    decimals = len(result.partition(".")[2]) if "e" not in result else None
    return (f"{worked:.{decimals}f}" if decimals else f"{worked:.2g}"), result


def update(**changes) -> Update:
    fields = {"episode": 0, "t": 1, "state": 306, "action": 2, "reward": -1.0, "next_state": 306,
              "terminated": False, "truncated": False, "explored": False, "alpha": 0.1, "gamma": 0.6,
              "epsilon": 0.1, "old_q": -2.4249, "next_max": -2.4249,
              "new_q": 0.9 * -2.4249 + 0.1 * (-1 + 0.6 * -2.4249), "draw": 0.5}
    return Update(**{**fields, **changes})


def test_the_written_arithmetic_gives_the_written_result():
    line = formula(update(), NAMES)
    worked, result = by_hand(line)
    assert worked == result and result == "-2.428", line  # two decimals gave -2.43, by hand -2.42
    assert "-2.4249" in formula(update(), NAMES, exact=True)
    learner = StepLearner(preset("tutorial", seed=3, episodes=20))
    for _ in range(500):
        u = learner.step()
        worked, result = by_hand(formula(u, NAMES))
        assert worked == result, formula(u, NAMES)


def test_a_tie_is_said_and_every_tied_best_is_marked():
    learner = StepLearner(preset("tutorial", seed=0, episodes=5, epsilon=Schedule(0.0)))
    first = learner.step()  # every value still 0: the greedy choice draws among all six
    assert first.tied == tuple(range(6)) and first.action in first.tied
    assert choice(first, NAMES).endswith(f"tie: drew {NAMES[first.action]} among " + ", ".join(NAMES))
    assert "tie" not in choice(update(), NAMES)


class PanelsApp(App):
    def compose(self) -> ComposeResult:
        yield QValues(NAMES)
        yield LearnStats()


async def test_the_q_panel_marks_every_tied_best_and_a_finished_run_is_no_episode_past_its_end():
    session = LearnSession(preset("fast", seed=0, episodes=3))
    session.advance(10_000)  # the whole run
    app = PanelsApp()
    async with app.run_test(size=(60, 20)):
        panel, stats = app.query_one(QValues), app.query_one(LearnStats)
        panel.values = (6.37, 1.0, -3.0, 6.37, -10.0, -10.0)  # state 221's north and west, as the issue found
        rows = panel.rows()
        assert [TIED in row.plain for row in rows[:6]] == [True, False, False, True, False, False]
        panel.values = (6.37, 1.0, -3.0, 6.36, -10.0, -10.0)
        assert [BEST in row.plain for row in panel.rows()[:6]] == [True] + [False] * 5
        panel.values = (-2.431, -2.428, -2.433, -2.43, -7.21, -4.46)  # all -2.43 at two decimals
        assert "-2.428" in panel.rows()[1].plain and "-2.431" in panel.rows()[0].plain
        stats.episode, stats.episodes = session.episode, session.config.episodes
        assert session.done and stats.rows()[0].plain.endswith("all 3 done")


def test_after_a_skip_the_grid_shows_where_the_learner_stands():
    # The fickle passenger's Taxi skips step by step: no compiled kernel to load, the same skip() after it.
    env = EnvConfig(kwargs={"fickle_passenger": True})
    session = LearnSession(preset("fast", seed=0, episodes=30, env=env))
    session.advance(5)
    session.skip(10)
    state = session.shown_state
    assert session.state == state and state in np.flatnonzero(session.env.unwrapped.initial_state_distrib)
    nxt = session.step()
    assert nxt.state == state and nxt.t == 1


def test_the_quiz_asks_where_the_printed_values_tell_the_actions_apart():
    env = make_env(EnvConfig())
    q = np.full((500, 6), -2.4899)
    clear = [s for s in range(500) if decode_state(env, s)[2] != decode_state(env, s)[3]][:40:2]
    for s in clear:
        q[s, 1] = -1.0
    q[clear[0] + 4, 2] = -2.4849  # -2.48 against -2.49: told apart, though barely
    quiz = Quiz(env, q, q, np.random.default_rng(0))
    other = next(s for s in range(500) if s not in clear and s != clear[0] + 4)
    assert told_apart(q[clear[0]]) and not told_apart(q[other]) and not told_apart(np.zeros(6))
    asked = {quiz.draw() for _ in range(200)}
    assert asked <= set(clear) | {clear[0] + 4}


def test_a_whole_value_has_the_decimals_of_the_values_beside_it():
    # The first dropoff of a run: Q(114, dropoff) <- 0.90 * 0.00 + 0.10 * (-10 + 0.60 * 0.00) = -1.00,
    # not "= -1" beside "-0.10" (issue 18); the reward stays whole, as rewards are.
    line = formula(update(state=114, action=5, reward=-10.0, next_state=114, old_q=0.0, next_max=0.0,
                          new_q=-1.0), NAMES)
    assert line.endswith("(-10 + 0.60 * max Q(114) = 0.00) = -1.00"), line
    assert "* 0.00 +" in line
