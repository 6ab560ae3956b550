"""``taxi-tui record`` and ``taxi-tui replay --check`` through the real entry point."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from taxi_tui.__main__ import main
from taxi_tui.engine.files.replay import load_replay, resimulate


def record(tmp_path: Path, *extra: str) -> list[Path]:
    code = main(["record", "--out", str(tmp_path / "out"), "--saves", str(tmp_path / "saves"), *extra])
    assert code == 0
    return sorted((tmp_path / "out").glob("*.json"))


def test_random_agent_writes_one_file_per_episode(tmp_path, capsys):
    paths = record(tmp_path, "--agent", "random", "--episodes", "3", "--seed", "5")
    printed = capsys.readouterr().out.split()
    assert sorted(Path(p) for p in printed) == paths and len(paths) == 3
    replays = [load_replay(p) for p in paths]
    assert sorted(r.seed for r in replays) == [5, 6, 7]  # episode k uses seed S + k
    for replay in replays:
        assert replay.driver.kind == "random"
        assert resimulate(replay).matches


def test_q_agent_trains_a_table_when_there_is_none(tmp_path, capsys):
    [path] = record(tmp_path, "--agent", "q", "--seed", "0")
    err = capsys.readouterr().err
    assert "no Q-table" in err and "saved" in err
    [table] = (tmp_path / "saves").glob("*.npz")
    replay = load_replay(path, saves=tmp_path / "saves")
    assert replay.driver.qtable == table.name and replay.qtable_path == table
    assert replay.summary.delivered and replay.summary.penalties == 0
    assert resimulate(replay).matches

    # The next run finds that table: no training, same driver file.
    record(tmp_path, "--agent", "q", "--seed", "1")
    assert "no Q-table" not in capsys.readouterr().err
    assert len(list((tmp_path / "saves").glob("*.npz"))) == 1


def test_epsilon_agent_with_a_given_table(tmp_path, capsys):
    record(tmp_path, "--agent", "q", "--seed", "0")
    [table] = (tmp_path / "saves").glob("*.npz")
    paths = record(tmp_path, "--agent", "epsilon", "--qtable", str(table), "--epsilon", "0.5",
                   "--episodes", "2", "--seed", "9")
    epsilons = [load_replay(p) for p in paths if "epsilon" in p.name]
    assert len(epsilons) == 2
    assert all(r.driver.epsilon == 0.5 and r.driver.qtable == table.name for r in epsilons)
    assert all(resimulate(r).matches for r in epsilons)


def test_env_arguments_and_start_state(tmp_path):
    [lake] = record(tmp_path, "--agent", "random", "--seed", "2", "--env", "FrozenLake-v1",
                    "--env-arg", "map_name=8x8", "--env-arg", "is_slippery=true")
    replay = load_replay(lake)
    assert replay.env.id == "FrozenLake-v1" and replay.env.kwargs == {"map_name": "8x8", "is_slippery": True}
    assert resimulate(replay).matches
    [taxi] = record(tmp_path / "t", "--agent", "random", "--seed", "2", "--state", "328", "--env-arg", "is_rainy=1")
    assert load_replay(taxi).start_state == 328


def test_unlimited_random_run(tmp_path):
    [path] = record(tmp_path, "--agent", "random", "--seed", "0", "--max-steps", "0")
    replay = load_replay(path)
    assert replay.env.max_steps == 0 and replay.summary.delivered
    assert resimulate(replay).matches


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--agent", "q", "--qtable", "missing.npz"], "no such file"),
        (["--agent", "random", "--env", "NoSuchEnv-v0"], "unknown environment"),
        (["--agent", "random", "--state", "999"], "out of range"),
        (["--agent", "random", "--env-arg", "nonsense"], "KEY=VALUE"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, words):
    code = main(["record", "--saves", str(tmp_path), *args])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and err.startswith("taxi-tui record: error:") and words in err


def test_bad_arguments_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["record", "--episodes", "0"])
    assert info.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_replay_check(tmp_path, capsys):
    [path] = record(tmp_path, "--agent", "random", "--seed", "3", "--env-arg", "is_rainy=true")
    capsys.readouterr()
    assert main(["replay", "--check", str(path)]) == 0
    assert "matches" in capsys.readouterr().out
    data = json.loads(path.read_text())
    data["seed"] += 1  # rainy Taxi slips elsewhere with another seed
    path.write_text(json.dumps(data))
    assert main(["replay", "--check", str(path)]) == 1
    assert "differs at the start" in capsys.readouterr().out


def run_cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "TAXI_TUI_SAVES": str(cwd)}
    return subprocess.run([sys.executable, "-m", "taxi_tui", *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=120)


@pytest.mark.parametrize("content", ["", "{not json", '{"format": "taxi-tui-replay", "format_version": 7}'])
def test_bad_replay_file_in_a_subprocess(tmp_path, content):
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    proc = run_cli("replay", str(bad), cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and proc.stderr.startswith("taxi-tui replay: error:")
    assert "Traceback" not in proc.stderr and str(bad) in proc.stderr
    assert proc.stdout == ""


def test_bad_qtable_for_record_in_a_subprocess(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    proc = run_cli("record", "--agent", "q", "--qtable", str(bad), cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
