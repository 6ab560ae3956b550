"""The words and figures a class reads: what is counted is named as the env counts it, figures are
written alike, a sample is told from an exact value, an axis reads round numbers (issue 18)."""

from __future__ import annotations

from dataclasses import replace

import pytest

from taxi_tui.engine.rl.envs import EnvConfig, penalty_names, penalty_reward
from taxi_tui.engine.rl.evaluate import Summary, random_expectation
from taxi_tui.engine.rl.model import env_model
from taxi_tui.engine.tables import comparison_rows
from taxi_tui.engine.teaching.comparison import SideBySide
from taxi_tui.engine.teaching.lesson import load_pages, random_text
from taxi_tui.screens.curves import greedy_cell
from taxi_tui.widgets.banner import goal_text
from taxi_tui.widgets.bindings import declared_bindings
from taxi_tui.widgets.curves_plot import round_ticks, tick_labels
from taxi_tui.widgets.lesson_board import LessonBoard
from taxi_tui.widgets.panel import counted, signed

AGENT = {"reward_per_move": -3.9004, "mean_penalties": 784.77, "mean_timesteps": 2427.93, "mean_return": -9469.86,
         "std_return": 8774.22, "success_rate": 1.0}
OPTIMUM = {"mean_return": 7.93, "mean_timesteps": 13.07}


def test_the_random_agents_exact_expectation_is_what_the_lesson_says():
    config = EnvConfig()
    exact = random_expectation(env_model(config), penalty_reward(config))
    assert (round(exact.steps), round(exact.penalties)) == (2479, 803)
    page = next(p for p in load_pages() if p.live == "random")
    assert f"{exact.steps:,.0f} steps and {exact.penalties:,.0f} penalties" in page.text
    figures = {"env": config.to_json(), "episodes": 100, "random_unbounded": AGENT}
    assert "sample of 100 episodes" in random_text(figures) and "2,479 steps and 803 penalties" in random_text(figures)


def test_counts_are_named_as_the_env_counts_them():
    assert penalty_names("frozenlake") is None  # a hole ends the episode: nothing to count
    assert penalty_names("cliffwalking") == ("fall", "falls")
    assert counted(1, penalty_names("taxi")) == "1 penalty" and counted(2, ("fall", "falls")) == "2 falls"

    def labels(family: str, short: bool = False) -> list[str]:
        return [r[0] for r in comparison_rows([AGENT], OPTIMUM, short, family)]

    assert "average number of falls per episode" in labels("cliffwalking")
    assert not any("penalt" in label for label in labels("frozenlake") + labels("frozenlake", True))
    assert "penalties/ep" in labels("taxi", True)


def test_figures_are_written_alike():
    assert signed(-14093) == "-14,093" and signed(3737) == "+3,737" and signed(-0.1) == "-0.10"
    rows = {r[0]: r[1:] for r in comparison_rows([AGENT], OPTIMUM)}
    assert rows["average number of timesteps per trip"] == ["2,427.93", "13.07"]
    assert rows["mean return +- std"] == ["-9,469.86 +- 8,774.22", "7.93"]
    # The lesson's narrow table: labels short enough never to wrap, and cells too (the return and
    # its spread in one cell wrapped at 80x24).
    assert max(len(r[0]) for r in comparison_rows([AGENT], OPTIMUM, short=True)) <= 12
    short = comparison_rows([AGENT], OPTIMUM, short=True, spread_row=True)
    assert max(len(cell) for r in short for cell in r[1:]) <= 9
    assert {r[0]: r[1:] for r in short}["return"] == ["-9,469.86", "7.93"]
    assert {r[0]: r[1:] for r in short}["  ± std"] == ["8,774.22", "-"]


def test_a_sampled_greedy_return_says_so_and_an_exact_one_never_beats_the_optimum():
    sampled = Summary(100, 0.6, 13.2, 0.0, 8.05, 2.6, 1.0, 7.93, 13.07, 200)
    assert greedy_cell(sampled) == "8.05 ± 0.51 (n=100)"
    assert greedy_cell(replace(sampled, optimal_starts=300, total_starts=300, sweep_return=7.93)) == "7.93 exact"


def test_axes_read_round_numbers():
    ticks = round_ticks(20, 100_000)
    assert tick_labels(ticks) == ["20,000", "40,000", "60,000", "80,000", "100,000"]
    assert tick_labels(round_ticks(0, 100), "%")[:2] == ["0%", "20%"]
    assert tick_labels(round_ticks(0, 0.9)) == ["0.0", "0.2", "0.4", "0.6", "0.8"]


@pytest.mark.parametrize("family", ["taxi", "frozenlake", "cliffwalking"])
def test_the_goal_keeps_its_last_line_in_a_narrow_banner(family):
    # 80x24: the banner under the grid has 38 cells inside; wrapped, the second line fell out of its height.
    assert all(len(line) <= 38 for line in goal_text(family, 38).split("\n"))
    assert "-10" in goal_text("taxi", 38) and "not allowed" in goal_text("taxi", 200)


def test_a_key_with_two_keys_keeps_both():
    faster = next(b for b in declared_bindings(LessonBoard) if b.action == "faster")
    assert faster.key.split(",") == ["plus", "equals_sign"]


def test_the_fast_forward_count_covers_every_episode_finished_at_once(optimal_qtable):
    side = SideBySide(EnvConfig(), optimal_qtable, 3, 0)
    side.run_to_end()
    random, _ = side.results()
    assert side.fast_forwarded == int(random.steps.sum())  # none of them was shown


def test_a_runs_label_names_its_algorithm_unless_it_is_q_learning(tmp_path):
    from taxi_tui.engine.rl.qlearning import preset
    from taxi_tui.engine.training import train_and_save
    from taxi_tui.screens.curves import run_label

    labels = {}
    for algorithm in ("q-learning", "sarsa"):
        config = replace(preset("fast", seed=0, episodes=5, algorithm=algorithm), preset=None)
        table = train_and_save(config, tmp_path, path=tmp_path / f"{algorithm}.npz").table
        labels[algorithm] = run_label(table)
    assert labels["sarsa"] == labels["q-learning"] + " SARSA"  # the same settings, told apart
