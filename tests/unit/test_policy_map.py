"""The policy map's slices: arrows are argmax (ties shown as ties), values max Q, untouched cells
marked; the text and JSON of ``taxi-tui policy``; rewards changed by name."""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import run_cli

from taxi_tui.engine.rl.envs import EnvConfig, encode_state, make_env
from taxi_tui.engine.errors import EnvError
from taxi_tui.engine.rl.evaluate import value_iteration
from taxi_tui.engine.rl.model import compile_model, env_model
from taxi_tui.engine.rl.policy import disagreements, policy_slice, slice_lines, terminal_states

@pytest.fixture(scope="module")
def taxi():
    env = make_env(EnvConfig())
    return env, value_iteration(compile_model(env), 200).q


@pytest.mark.parametrize("passenger, destination", [(2, 0), (4, 1), (0, 3)])
def test_every_cells_arrows_are_argmax_with_ties(taxi, passenger, destination):
    env, q = taxi
    cut = policy_slice(env, q, passenger, destination)
    for row in range(5):
        for col in range(5):
            state = encode_state(env, (row, col, passenger, destination))
            best = set(np.flatnonzero(q[state] >= q[state].max() - 1e-9))
            assert set(cut.best[row][col]) == best and cut.values[row, col] == q[state].max()
    assert any(len(cell) > 1 for row in cut.best for cell in row)  # the optimum ties on many routes


def test_untouched_and_ending_cells_are_marked():
    env = make_env(EnvConfig("FrozenLake-v1", {"map_name": "4x4"}))
    q = np.zeros((16, 4))
    q[0, 2] = 0.5
    cut = policy_slice(env, q, start_value=0.0)
    assert cut.cell_glyph(0, 0) == "→" and cut.cell_glyph(0, 1) == "·"
    assert cut.terminal[1, 1] and cut.terminal[3, 3] and cut.cell_glyph(1, 1) == "■"
    taxi_env = make_env(EnvConfig())  # the passenger at the destination: delivered, no step starts there
    assert terminal_states(taxi_env)[encode_state(taxi_env, (0, 0, 0, 0))]
    # The cliff's goal: P lets steps start there, but every step into it ends (it read "→↓ -1.00").
    ends = terminal_states(make_env(EnvConfig("CliffWalking-v1")))
    assert ends[47] and not ends[36] and ends.sum() == 1


def test_disagreements_with_the_optimum(taxi):
    env, q = taxi
    wrong = q.copy()
    state = encode_state(env, (3, 1, 2, 0))
    wrong[state] = 0.0
    wrong[state, 3] = 100.0  # west, into the wall
    learned, optimal = policy_slice(env, wrong, 2, 0), policy_slice(env, q, 2, 0)
    differs = disagreements(learned, optimal)
    assert differs[3, 1] and differs.sum() == 1
    assert any("*" in line for line in slice_lines(learned, optimal))


def test_policy_command_prints_text_and_json(capsys, tmp_path):
    result = run_cli(capsys, "policy", "--optimal", "--json", "--passenger", "Y", "--destination", "R")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert len(data["actions"]) == 5 and len(data["values"][0]) == 5
    assert data["actions"][4][0] == "pickup" and data["values"][4][0] == 15.0
    text = run_cli(capsys, "policy", "--optimal").stdout
    assert "passenger at Y, destination R" in text and "p pick up, d drop off" in text
    lake = run_cli(capsys, "policy", "--optimal", "--env", "FrozenLake-v1").stdout
    assert "■ ends" in lake and "pick up" not in lake  # the lake has no pickup: its legend says none
    bad = run_cli(capsys, "policy", "--saves", tmp_path)
    assert bad.returncode == 2 and "no Q-table" in bad.stderr and "Traceback" not in bad.stderr


def test_rewards_are_named_checked_and_change_the_optimum():
    assert value_iteration(env_model(EnvConfig(rewards={"step": 0.0})), 200).mean_return == 20.0
    holes = value_iteration(env_model(EnvConfig("FrozenLake-v1", rewards={"hole": -1.0})), 100)
    plain = value_iteration(env_model(EnvConfig("FrozenLake-v1")), 100)
    assert holes.mean_return < plain.mean_return
    assert value_iteration(env_model(EnvConfig("CliffWalking-v1", rewards={"fall": -1000.0})), 500).mean_return \
        == value_iteration(env_model(EnvConfig("CliffWalking-v1")), 500).mean_return  # the optimum never falls
    for bad in ({"bogus": 1.0}, {"step": float("nan")}, {"illegal": -1.0}, {"step": 1e9}):
        with pytest.raises(EnvError):
            make_env(EnvConfig(rewards=bad))


def test_reward_options_on_the_command_line(capsys, tmp_path):
    helps = run_cli(capsys, "train", "--help").stdout
    assert "Taxi: step, delivery, illegal" in " ".join(helps.split())
    bad = run_cli(capsys, "eval", "--reward", "speed=3")
    assert bad.returncode == 2 and "unknown reward 'speed'" in bad.stderr and len(bad.stderr.splitlines()) == 1
    out = run_cli(capsys, "eval", "--json", "--episodes", "5", "--reward", "step=0", "--saves", tmp_path)
    data = json.loads(out.stdout)
    assert data["env"]["rewards"] == {"step": 0.0} and data["optimum"]["mean_return"] == 20.0


@pytest.mark.parametrize("reward", ["hole=-1", "step=-0.01"])
def test_end_cells_are_worth_nothing_under_changed_rewards(capsys, reward):
    data = json.loads(run_cli(capsys, "policy", "--env", "FrozenLake-v1", "--reward", reward, "--optimal",
                              "--json").stdout)
    ends = [(1, 1), (1, 3), (2, 3), (3, 0), (3, 3)]  # the four holes and the goal of the 4x4 map
    assert [data["values"][r][c] for r, c in ends] == [0.0] * 5
    assert data["values"][3][2] > 0.5  # beside the goal: the goal's reward is in the step into it


def test_a_delivered_slice_is_worth_nothing(taxi):
    env, q = taxi
    cut = policy_slice(env, q, 1, 1)  # passenger at G, destination G: delivered
    assert cut.terminal.all() and not cut.values.any()
