"""The loops the code view shows are the code that runs: run as written, they learn the learner's table
bit for bit, and the highlighted line follows the learner phase by phase as the loop's own lines run."""

from __future__ import annotations

import sys

import numpy as np
import pytest

from taxi_tui.engine.rl.algorithms import ALGORITHMS
from taxi_tui.engine.rl.envs import EnvConfig, make_env
from taxi_tui.engine.rl.qlearning import StepLearner, TrainConfig, preset
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.teaching.code_view import (
    PROGRAMS,
    code_frame,
    program_for,
    run_program,
)

NAMES = ("south", "north", "east", "west", "pickup", "dropoff")


def _config(algorithm: str, episodes: int = 12) -> TrainConfig:
    # Explores most of the time, so episodes run into the time limit (truncated) as well as ending.
    return preset("fast", episodes=episodes, seed=7, algorithm=algorithm, alpha=Schedule(0.5),
                  epsilon=Schedule(0.6), env=EnvConfig(max_steps=60))


@pytest.mark.parametrize("algorithm", list(PROGRAMS))
def test_the_shown_loop_learns_the_learners_table(algorithm):
    config = _config(algorithm)
    learned = StepLearner(config).train()
    env = make_env(config.env)
    q = np.zeros_like(learned.q)
    tables = np.zeros((2, *q.shape)) if algorithm == "double-q" else None
    run_program(PROGRAMS[algorithm], env, config, q, tables)
    assert np.array_equal(q, learned.q) and learned.q.any()
    if tables is not None:
        assert np.array_equal(tables, learned.tables)
    assert len(PROGRAMS[algorithm].lines) <= 20


def _lines_run(algorithm: str, config: TrainConfig, shape) -> list[int]:
    """The marked lines of the loop in the order they run (0-based), traced as it runs."""
    program = PROGRAMS[algorithm]
    marked = set(program.marks.values())
    seen: list[int] = []
    name = f"<{algorithm} loop>"

    def trace(frame, event, arg):
        if frame.f_code.co_filename != name:
            return None
        if event == "line" and frame.f_lineno - 1 in marked:
            seen.append(frame.f_lineno - 1)
        return trace

    q = np.zeros(shape)
    tables = np.zeros((2, *shape)) if algorithm == "double-q" else None
    sys.settrace(trace)
    try:
        run_program(program, make_env(config.env), config, q, tables)
    finally:
        sys.settrace(None)
    return seen


@pytest.mark.parametrize("algorithm", list(PROGRAMS))
def test_the_highlighted_line_follows_the_learners_phase(algorithm):
    config = _config(algorithm, episodes=3)
    learner = StepLearner(config)
    program = PROGRAMS[algorithm]
    shown: list[int] = []
    phases: list[str] = []
    while not (learner.done and learner.next_phase() != "end"):
        phases.append(learner.step_phase())
        frame = code_frame(learner, NAMES)
        shown.append(frame.line)
        if phases[-1] == "step":  # the values beside env.step are the env's answer
            s2, r, *_ = learner.outcome
            assert frame.notes[program.marks["step"]].startswith(f"next_state = {s2}, reward = {r:g}")
        if phases[-1] == "update":
            u = learner.last_update
            assert f"Q[{u.state}, {u.action} ({NAMES[u.action]})]" in frame.notes[program.marks["update"]]
    assert shown == _lines_run(algorithm, config, learner.q.shape)
    assert set(phases) == {"reset", "choose", "step", "update", "end"}
    assert np.array_equal(learner.q, StepLearner(config).train().q)  # phase by phase learns the same table


def test_the_model_free_algorithms_have_their_loop_and_the_planners_none():
    # A planner's steps are a model-free update plus planning: another algorithm's loop in its
    # place would not be the code that runs (its update line shows the planning).
    assert program_for("sarsa").algorithm == "sarsa"
    assert set(PROGRAMS) == {"q-learning", "sarsa", "expected-sarsa", "double-q"} < set(ALGORITHMS)
    for planner in ("dyna-q", "prioritized-sweeping"):
        assert program_for(planner) is None
        assert code_frame(StepLearner(_config(planner, episodes=1)), ("a",) * 6) is None