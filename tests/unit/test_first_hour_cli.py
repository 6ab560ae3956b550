"""What a newcomer met on the command line in the first hour (issue 8), each checked as they met it."""

from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import replace

import pytest
from helpers import run_cli

from taxi_tui.cli.parser import with_default_command
from taxi_tui.engine.rl.envs import EnvConfig, action_mask, make_env
from taxi_tui.engine.rl.episode import Episode
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.files.replay import load_replay, replay_from_episode, save_replay
from taxi_tui.engine.files.saves import pick_qtable
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.training import train_and_save
from taxi_tui.widgets.q_values import bar
from taxi_tui.widgets.state_panel import wrapped

CLI = [sys.executable, "-m", "taxi_tui"]


def shell(command: str, tmp_path) -> subprocess.CompletedProcess:
    env = {**os.environ, "TAXI_TUI_SAVES": str(tmp_path)}
    return subprocess.run(["bash", "-c", f"set -o pipefail; {command}"], capture_output=True, text=True,
                          env=env, timeout=300)


@pytest.fixture(scope="module")
def trained_folder(tmp_path_factory):
    folder = tmp_path_factory.mktemp("saves")
    train_and_save(preset("fast", seed=0), folder)
    return folder


@pytest.mark.parametrize("pipeline", [
    "{cli} eval --json --episodes 5 | true",
    "{cli} search --json --episodes 100 --alpha 1 --gamma 0.9 --seeds 1 --workers 1 | head -c 100",
    "{cli} replay --check {replay} | true",
])
def test_output_piped_into_a_reader_that_stops_is_no_traceback(pipeline, trained_folder, tmp_path):
    episode = Episode(EnvConfig(), seed=0, start_state=328)
    episode.step(1)
    replay = save_replay(replay_from_episode(episode, "human"), tmp_path)
    result = shell(pipeline.format(cli=" ".join(CLI), replay=replay), trained_folder)
    assert "Traceback" not in result.stderr and "BrokenPipe" not in result.stderr, result.stderr
    assert result.returncode == 0, result.stderr


def test_play_options_work_without_naming_play(capsys):
    assert with_default_command(["--state", "328"]) == ["play", "--state", "328"]
    assert with_default_command(["--saves=x"]) == ["play", "--saves=x"]
    assert with_default_command(["--help"]) == ["--help"] and with_default_command(["train"]) == ["train"]
    result = run_cli(capsys, "--state", "328", "--help")
    assert result.returncode == 0 and "--state N" in result.stdout


def test_a_fall_off_the_cliff_is_a_fall_not_a_wall_bump():
    episode = Episode(EnvConfig("CliffWalking-v1"), seed=0)
    record = episode.step(1)  # right, from the start: onto the cliff and back
    assert record.reward == -100 and record.next_state == record.state
    assert record.penalty and not record.bump and episode.tally.bumps == 0 and episode.tally.penalties == 1
    env = make_env(EnvConfig("CliffWalking-v1"))
    assert list(action_mask(env, 36)) == [1, 1, 0, 0]  # up and the fall have an effect; down and left do not


def test_a_slip_on_the_ice_is_recorded_with_where_it_meant_to_go():
    config = EnvConfig("FrozenLake-v1", {"map_name": "4x4", "is_slippery": True})
    slips = 0
    for seed in range(20):
        episode = Episode(config, seed=seed)
        record = episode.step(2)  # right
        if record.slipped:
            slips += 1
            assert record.intended == 1 and record.next_state != 1 and episode.tally.slips == 1
        else:
            assert record.next_state == 1 and record.intended is None
    assert 5 <= slips <= 18  # two times in three
    steady = Episode(EnvConfig("FrozenLake-v1", {"is_slippery": False}), seed=0)
    assert not steady.step(2).slipped


def test_a_replay_records_who_drove_each_step(optimal_qtable, tmp_path):
    session = DriveSession(EnvConfig(), seed=0, start_state=328, qtable=optimal_qtable, driver="q")
    for _ in range(5):
        session.agent_step()
    session.set_driver("human")
    session.step(1)
    replay = replay_from_episode(session.episode, "human", optimal_qtable, drivers=session.drivers)
    loaded = load_replay(save_replay(replay, tmp_path), saves=optimal_qtable.path.parent)
    assert [s.driver for s in loaded.steps] == ["q"] * 5 + ["human"]
    assert [d.kind for d in loaded.drivers] == ["q", "human"] and loaded.qtable_driver.qtable == optimal_qtable.path.name


def test_the_best_evaluated_table_is_picked_not_the_newest(tmp_path, capsys):
    good = train_and_save(preset("fast", seed=0), tmp_path).path
    worse = train_and_save(preset("fast", seed=1, episodes=50), tmp_path).path  # newer and not optimal
    os.utime(good, (1, 1))
    pick = pick_qtable(tmp_path, EnvConfig(), (500, 6))
    assert pick.table.path == good and pick.candidates == 2
    line = pick.describe(EnvConfig())
    assert good.name in line and "preset fast" in line and "optimal from 300/300" in line and "best-evaluated of 2" in line
    assert worse.exists()
    result = run_cli(capsys, "eval", "--episodes", "3", "--saves", tmp_path)
    assert f"using {good.name}" in result.stderr


def test_a_cancelled_run_is_saved_and_says_so(tmp_path):
    calls = iter(range(1000))
    trained = train_and_save(preset("tutorial", seed=0), tmp_path, should_stop=lambda: next(calls) > 2)
    assert trained.result.cancelled and "cancelled" in trained.path.name and trained.table.meta.cancelled
    assert pick_qtable(tmp_path, EnvConfig(), (500, 6)).table.meta.cancelled  # the only one, but it says so
    assert "cancelled" in pick_qtable(tmp_path, EnvConfig(), (500, 6)).describe(EnvConfig())


def test_q_bars_show_small_differences_as_small():
    assert bar(1.8e-8, 0.0, span=1.0) == bar(0.0, 0.0, span=1.0)  # FrozenLake: no full bar for 1.8e-8
    assert bar(1.0, 0.0, span=1.0) == "█" * 8 and bar(0.5, 0.0, span=1.0).count("█") in (4, 5)


def test_the_has_effect_names_wrap_into_aligned_lines():
    assert wrapped(["south", "north", "east", "west"], 20) == ["south north east", "west"]


def test_cliff_walkings_limit_is_the_apps_own_and_the_help_says_so(capsys):
    assert not EnvConfig("CliffWalking-v1").has_registered_limit() and EnvConfig().has_registered_limit()
    assert EnvConfig("CliffWalking-v1").time_limit() == 500
    result = run_cli(capsys, "play", "--help")
    assert "the app's own 500" in " ".join(result.stdout.split())


def test_the_default_preset_is_short_and_stays_optimal():
    cfg = preset("fast")
    assert cfg.episodes <= 1500 and replace(cfg, seed=None) == cfg
