"""The command line as scripts call it: exact names, help everywhere, one-line errors."""

import json
import shutil
import subprocess
import sys
from contextlib import contextmanager
from types import SimpleNamespace

import numpy as np
import pytest

from helpers import run_cli

from taxi_tui import __version__
from taxi_tui.__main__ import main
from taxi_tui.cli import bench
from taxi_tui.cli.parser import COMMANDS


def cli(*args, env=None):
    """The real command in a new interpreter: its own exit status and what it writes."""
    return subprocess.run([sys.executable, "-m", "taxi_tui", *args], capture_output=True, text=True,
                          env=env, timeout=300)


def test_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"taxi-tui {__version__}"


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_help_everywhere(command, capsys):
    with pytest.raises(SystemExit) as info:
        main(["--help"] if command is None else [command, "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "usage: taxi-tui" in out
    if command is not None:
        assert "example:" in out or command in ("play", "watch", "replay", "record")


def test_train_prints_a_summary_and_saves(tmp_path, capsys):
    code = main(["train", "--episodes", "800", "--seed", "1", "--saves", str(tmp_path), "--quiet",
                 "--alpha", "1", "--gamma", "0.8", "--epsilon", "1", "--epsilon-decay", "linear:0", "--q-init", "3"])
    assert code == 0
    out = capsys.readouterr().out
    for word in ("episodes", "env steps", "steps/s", "greedy eval", "optimality", "saved"):
        assert word in out
    saved = list(tmp_path.glob("*.npz"))
    assert len(saved) == 1 and str(saved[0]) in out
    meta = json.loads(str(np.load(saved[0], allow_pickle=False)["meta"]))
    assert meta["hyperparameters"]["epsilon"] == "1 -> 0 linear" and meta["episodes"] == 800


def test_train_step_trainer_and_out_path(tmp_path, capsys):
    out = tmp_path / "mine.npz"
    assert main(["train", "--preset", "tutorial", "--episodes", "50", "--trainer", "step", "--seed", "0",
                 "--out", str(out), "--quiet", "--eval-episodes", "5"]) == 0
    assert out.is_file() and "step trainer" in capsys.readouterr().out


def test_eval_json_has_both_agents_and_the_optimum(tmp_path, capsys):
    main(["train", "--seed", "0", "--saves", str(tmp_path), "--quiet", "--eval-episodes", "0"])
    capsys.readouterr()
    assert main(["eval", "--episodes", "5", "--seed", "0", "--saves", str(tmp_path), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("random", "random_unbounded", "q", "optimum", "optimality"):
        assert key in data
    assert data["q"]["mean_penalties"] == 0.0
    assert data["random_unbounded"]["mean_timesteps"] > data["q"]["mean_timesteps"]
    assert round(data["optimum"]["mean_return"], 2) == 7.93
    assert set(data["q"]) >= {"reward_per_move", "mean_penalties", "mean_timesteps", "mean_return",
                              "std_return", "success_rate"}


def test_eval_table_trains_when_no_table_exists(tmp_path, capsys):
    assert main(["eval", "--episodes", "3", "--saves", str(tmp_path)]) == 0
    captured = capsys.readouterr()
    assert "training one" in captured.err
    assert "average rewards per move" in captured.out and "Q-agent" in captured.out
    assert list(tmp_path.glob("*.npz"))


def test_search_json(capsys):
    assert main(["search", "--episodes", "300", "--alpha", "0.5,1", "--gamma", "0.9", "--seeds", "1",
                 "--workers", "1", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert len(rows) == 2 and rows[0]["reward_per_move"] >= rows[1]["reward_per_move"]


def test_search_table(capsys):
    assert main(["search", "--episodes", "200", "--alpha", "1", "--gamma", "0.9", "--seeds", "1",
                 "--workers", "1", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "reward/step" in out and "penalties" in out and "optimal" in out


@pytest.mark.parametrize(
    "args, needle",
    [
        (["train", "--alpha", "2"], "within [0, 1]"),
        (["train", "--episodes", "zero"], "whole number"),
        (["train", "--env", "Nope-v0"], "unknown environment"),
        (["train", "--env-arg", "is_windy=1"], "is_windy"),
        (["train", "--preset", "magic"], "unknown preset"),
        (["train", "--epsilon-decay", "cosine"], "bad schedule"),
        (["train", "--trainer", "bulk", "--env-arg", "fickle_passenger=true", "--episodes", "5"], "step"),
        (["eval", "--qtable", "/nonexistent.npz"], "no such file"),
        (["search", "--alpha", "a,b"], "comma-separated"),
        (["frobnicate"], "invalid choice"),
        (["train", "--out", "/proc/nope/x.npz", "--episodes", "5"], "cannot write"),
        (["train", "--env", "FrozenLake-v1", "--env-arg", "map_name=9x9"], "cannot make FrozenLake-v1"),
        (["train", "--env-arg", "is_rainy=true", "--env-arg", "rainy_probability=5"], "between 0 and 1"),
        (["train", "--env-arg", "is_rainy=maybe"], "must be true or false"),
        (["train", "--alpha-decay", "linear:0:nan"], "finite"),
        (["bench", "--seconds", "-1"], "--seconds"),
    ],
)
def test_bad_input_is_one_line_exit_2(capsys, tmp_path, args, needle):
    result = run_cli(capsys, *args, "--saves", str(tmp_path)) if args[0] != "frobnicate" else run_cli(capsys, *args)
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert needle in lines[0]
    assert "Traceback" not in result.stderr


def test_bad_qtable_file_is_one_line(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_text("not a table")
    result = cli("eval", "--qtable", str(bad))
    assert result.returncode == 2
    assert result.stderr.strip() == f"taxi-tui eval: error: {bad}: not an .npz file (not a zip archive)"


def test_bench_json_runs_both_loops(capsys, monkeypatch, tmp_path, warm_kernel_cache):
    # The "first compile" is timed on a copy of the run's warm cache: a cold one would compile
    # every family again (ten seconds) to check the same report.
    @contextmanager
    def warm_copy(prefix):
        shutil.copytree(warm_kernel_cache, tmp_path / "numba")
        yield str(tmp_path / "numba")

    monkeypatch.setattr(bench, "tempfile", SimpleNamespace(TemporaryDirectory=warm_copy))
    result = run_cli(capsys, "bench", "--seconds", "0.3", "--episodes", "2000", "--json")
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data["ratio"] > 1
    assert data["tutorial_loop"]["env_steps"] > 0 and data["bulk"]["episodes"] == 2000
    assert data["compile"]["first"]["compile"] > 0 and data["compile"]["cached"]["compile"] > 0
    assert all(row["first"] > 0 and row["cached"] > 0 for row in data["compile"]["families"].values())
    assert set(data["compile"]["families"]) == {"model-free", "dyna-q", "prioritized sweeping"}
