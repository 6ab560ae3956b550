"""Chapter 6's cliff: SARSA against Q-learning on the same seeds, the side-by-side command and the lesson."""

from __future__ import annotations

import numpy as np
from helpers import run_cli

from taxi_tui.cli.compare import algorithm_pair
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.evaluate import optimum
from taxi_tui.engine.rl.model import env_model
from taxi_tui.engine.teaching.lesson import load_pages, page_session
from taxi_tui.engine.teaching.race import TAIL, greedy_path, race

CLIFF = EnvConfig("CliffWalking-v1")


def test_sarsa_does_better_while_learning_and_q_learning_learns_the_edge():
    sarsa, q = race(CLIFF, ("sarsa", "q-learning"), runs=3)
    assert len(sarsa.online) == len(q.online) == 500 and len(sarsa.tail) == 3
    # The book: about -25 against -50 per episode at the end of 500 episodes.
    assert sarsa.tail.mean() > q.tail.mean() + 10
    assert list(q.path_steps) == [13, 13, 13] and q.path_ends.all() and np.all(q.greedy == -13.0)
    assert q.to_json()[f"online_last_{TAIL}"] == [float(x) for x in q.tail]


def test_the_greedy_path_of_the_optimum_walks_the_edge():
    model = env_model(CLIFF)
    best = optimum(CLIFF, model)
    path = greedy_path(model, best.q, best.horizon)
    assert path.ends and path.steps == 13 and path.describe() == "greedy path 13 steps to the end"
    assert path.states[0] == 36 and path.states[-1] == 47 and set(path.states[1:-1]) == set(range(24, 36))
    assert not greedy_path(model, np.zeros_like(best.q), best.horizon).ends  # "up" from the start, into the wall


def test_the_cliff_lesson_learns_with_the_books_settings():
    pages = load_pages(lesson="cliff")
    assert [p.live for p in pages] == ["drive", "learn", "learn", "race"]
    sarsa = page_session(pages[1])
    assert sarsa.config.algorithm == "sarsa" and sarsa.config.alpha.start == 0.5 and sarsa.config.epsilon.start == 0.1
    assert page_session(pages[2]).config.algorithm == "q-learning"


def test_compare_takes_two_algorithms_and_prints_the_figures(capsys):
    assert algorithm_pair("sarsa, q-learning") == ("sarsa", "q-learning")
    refused = run_cli(capsys, "compare", "--algorithms", "sarsa")
    twice = run_cli(capsys, "compare", "--algorithms", "sarsa,sarsa")
    assert twice.returncode == 2 and "two different algorithms" in twice.stderr
    assert refused.returncode == 2 and "expected two of" in refused.stderr
    done = run_cli(capsys, "compare", "--algorithms", "expected-sarsa,q-learning", "--env", "CliffWalking-v1",
                   "--figures")
    assert done.returncode == 0 and done.stdout.startswith("Expected SARSA: online return over the last 100")
