"""Arguments and environments: an env that cannot be built here, arguments that make runs
meaningless or unrepeatable, sizes that cannot fit, writes onto what is not a regular file, ``~``
and permissions. Each is one line on stderr and exit 2, refused before anything is allocated."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from hostile import one_line_error, run_cli

#: (arguments, a word the one-line error must hold).
REFUSED = {
    "missing-dependency": (["eval", "--env", "LunarLander-v3"], "LunarLander-v3"),
    "not-tabular": (["train", "--env", "CartPole-v1", "--episodes", "5"], "not a tabular env"),
    "unknown-env": (["train", "--env", "Taxi-v99", "--episodes", "5"], "Taxi-v99"),
    "reward-schedule-text": (["train", "--env", "FrozenLake-v1", "--env-arg", "reward_schedule=abc",
                              "--episodes", "5"], "not numbers"),
    "unknown-env-arg": (["train", "--env-arg", "reward_schedule=abc", "--episodes", "5"], "reward_schedule"),
    "nan-probability": (["eval", "--env-arg", "is_rainy=true", "--env-arg", "rainy_probability=nan"], "finite"),
    "inf-probability": (["train", "--env-arg", "is_rainy=true", "--env-arg", "rainy_probability=inf",
                         "--episodes", "5"], "finite"),
    "probability-5": (["train", "--env-arg", "is_rainy=true", "--env-arg", "rainy_probability=5",
                       "--episodes", "5"], "between 0 and 1"),
    "random-map": (["eval", "--env", "FrozenLake-v1", "--env-arg", "map_name=none"], "random map"),
    "flag-maybe": (["train", "--env-arg", "is_rainy=maybe", "--episodes", "5"], "true or false"),
    "episodes-1e10": (["train", "--episodes", "10000000000"], "episodes"),
    "episodes-0": (["train", "--episodes", "0"], "episodes"),
    "seeds-1e11": (["search", "--seeds", "100000000000"], "seeds"),
    "runs-too-many": (["search", "--alpha", ",".join(str(a / 1000) for a in range(1, 200)),
                       "--gamma", ",".join(str(g / 1000) for g in range(1, 200)), "--seeds", "100"], "runs"),
    "eval-episodes": (["eval", "--episodes", "10000000"], "episodes"),
    "seed-2**64": (["train", "--seed", str(2**64), "--episodes", "5"], "seed"),
    "speed-nan": (["watch", "--speed", "nan"], "speed"),
    "alpha-2": (["train", "--alpha", "2", "--episodes", "5"], "alpha"),
    "reward-unknown": (["train", "--reward", "teleport=5", "--episodes", "5"], "teleport"),
    "reward-nan": (["train", "--reward", "step=nan", "--episodes", "5"], "step"),
    "out-dev-null": (["train", "--episodes", "5", "--out", "/dev/null"], "not a regular file"),
    "out-folder": (["train", "--episodes", "5", "--out", "{tmp}"], "folder"),
    "pages-missing": (["lesson", "--pages", "{tmp}/none"], "not a folder"),
    "replay-missing": (["replay", "{tmp}/none.json"], "no such file"),
    "eval-episodes-after-train": (["train", "--episodes", "5", "--eval-episodes", "10000000000"], "episodes"),
    "bench-episodes": (["bench", "--episodes", "10000000000"], "episodes"),
    "fickle-probability-5": (["train", "--env-arg", "fickle_passenger=true", "--env-arg", "fickle_probability=5",
                              "--episodes", "5"], "between 0 and 1"),
    "fickle-probability-text": (["train", "--env-arg", "fickle_passenger=true", "--env-arg", "fickle_probability=abc",
                                 "--episodes", "5"], "between 0 and 1"),
    "huge-map": (["train", "--env", "FrozenLake-v1", "--env-arg", "desc=" + ",".join(["F" * 100] * 100),
                  "--episodes", "5"], "cells"),
    "unknown-user-saves": (["train", "--episodes", "5", "--saves", "~nosuchuser-taxi/x"], "home"),
    "unknown-user-path": (["policy", "--qtable", "~nosuchuser-taxi/x.npz"], "home"),
    "unknown-user-replay": (["replay", "~nosuchuser-taxi/x.json"], "home"),
    # The commands that open the app refuse what the others refuse, before it starts.
    "learn-reward-nan": (["learn", "--reward", "step=nan"], "finite"),
    "learn-reward-inf": (["learn", "--reward", "step=inf"], "finite"),
    "learn-reward-1e308": (["learn", "--reward", "step=1e308"], "beyond"),
    "learn-reward-1e400": (["learn", "--reward", "step=1e400"], "out of range"),
    "learn-hole-on-taxi": (["learn", "--reward", "hole=1"], "unknown reward"),
    "learn-illegal-is-step": (["learn", "--reward", "illegal=-1"], "differ"),
    "learn-bogus-env-arg": (["learn", "--env-arg", "bogus=1"], "bogus"),
    "learn-probability-5": (["learn", "--env-arg", "rainy_probability=5"], "between 0 and 1"),
    "learn-blackjack": (["learn", "--env", "Blackjack-v1"], "not a tabular env"),
    "play-blackjack": (["play", "--env", "Blackjack-v1"], "not a tabular env"),
    "watch-reward-nan": (["watch", "--reward", "step=nan"], "finite"),
    "quiz-bogus-env-arg": (["quiz", "--env-arg", "bogus=1"], "bogus"),
    "compare-reward-nan": (["compare", "--reward", "step=nan"], "finite"),
    "curves-reward-1e400": (["curves", "--reward", "step=1e400"], "out of range"),
    "train-reward-1e400": (["train", "--reward", "step=1e400", "--episodes", "5"], "out of range"),
    "reward-twice": (["train", "--reward", "step=-2", "--reward", "step=-3", "--episodes", "5"], "twice"),
    "serve-bogus": (["serve", "--saves", "{tmp}/saves", "--bogus", "1"], "--bogus"),
    "record-out-dev-null": (["record", "--out", "/dev/null"], "a device, not a folder"),
    "train-saves-dev-null": (["train", "--episodes", "5", "--saves", "/dev/null"], "a device, not a folder"),
    "out-in-a-missing-folder": (["train", "--episodes", "5", "--out", "{tmp}/none/t.npz"], "does not exist"),
    "record-out-a-file": (["record", "--out", "{tmp}/afile"], "not a folder"),
    "policy-passenger-frozenlake": (["policy", "--env", "FrozenLake-v1", "--passenger", "B"], "no passenger"),
    "policy-destination-cliff": (["policy", "--env", "CliffWalking-v1", "--destination", "G"], "no passenger"),
}


@pytest.mark.parametrize("name", list(REFUSED))
def test_refused_in_one_line_with_exit_2(capsys, tmp_path, monkeypatch, name):
    from taxi_tui.app import TaxiApp

    def started(app, *args, **kwargs):
        raise AssertionError("the app started: the arguments were not checked before it")

    monkeypatch.setattr(TaxiApp, "run", started)
    (tmp_path / "afile").write_text("")
    args, word = REFUSED[name]
    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    if args[0] not in ("search", "bench") and "--saves" not in args:  # those two save nothing
        args += ["--saves", str(tmp_path / "saves")]
    start = time.perf_counter()
    code, _, err = run_cli(capsys, *args)
    assert one_line_error(code, err), err
    assert word.lower() in err.lower(), err
    assert time.perf_counter() - start < 20  # refused before the work, not after
    assert not (tmp_path / "saves").exists() or not any((tmp_path / "saves").glob("qtable-*"))


def test_out_onto_a_fifo_is_refused_and_the_fifo_is_left_alone(capsys, tmp_path):
    fifo = tmp_path / "pipe.npz"
    os.mkfifo(fifo)
    code, _, err = run_cli(capsys, "train", "--episodes", "5", "--out", fifo, "--saves", tmp_path)
    assert one_line_error(code, err) and "FIFO" in err
    assert fifo.is_fifo()


def test_a_tilde_in_the_saves_folder_is_the_home_folder(capsys, tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path))
    for how in ("option", "environment"):
        if how == "option":
            code, _, err = run_cli(capsys, "train", "--episodes", "20", "--seed", "1", "--quiet", "--saves",
                                   "~/my saves")
        else:
            monkeypatch.setenv("TAXI_TUI_SAVES", "~/env saves")
            code, _, err = run_cli(capsys, "train", "--episodes", "20", "--seed", "1", "--quiet")
        assert code == 0, err
    assert list((tmp_path / "my saves").glob("qtable-*.npz")) and list((tmp_path / "env saves").glob("qtable-*.npz"))
    assert not Path("~").exists()


@pytest.mark.parametrize("what", ["table", "replay", "saves folder"])
def test_what_the_user_may_not_read_is_permission_denied_in_one_line(capsys, tmp_path, optimal_qtable, monkeypatch,
                                                                    what):
    # As root every file is readable: the refusal the kernel would give is given here instead.
    saves = tmp_path / "saves"
    saves.mkdir()
    table = saves / "qtable-locked.npz"
    table.write_bytes(optimal_qtable.path.read_bytes())
    replay = tmp_path / "replay-locked.json"
    replay.write_text("{}")
    locked = {"table": table, "replay": replay, "saves folder": None}[what]
    real_open, real_scandir, real_listdir = os.open, os.scandir, os.listdir

    def refusing_open(path, *args, **kwargs):
        if Path(path) == locked:
            raise PermissionError(13, "Permission denied", str(path))
        return real_open(path, *args, **kwargs)

    def refusing_scandir(path="."):
        if what == "saves folder" and Path(path) == saves:
            raise PermissionError(13, "Permission denied", str(path))
        return real_scandir(path)

    def refusing_listdir(path="."):
        if what == "saves folder" and Path(path) == saves:
            raise PermissionError(13, "Permission denied", str(path))
        return real_listdir(path)

    monkeypatch.setattr(os, "open", refusing_open)
    monkeypatch.setattr(os, "scandir", refusing_scandir)
    monkeypatch.setattr(os, "listdir", refusing_listdir)
    args = {"table": ["eval", "--qtable", table, "--episodes", "2"], "replay": ["replay", replay],
            "saves folder": ["policy", "--saves", saves]}[what]
    code, _, err = run_cli(capsys, *args)
    assert one_line_error(code, err), err
    assert "permission denied" in err.lower() and "not a zip archive" not in err


def test_the_train_forms_reward_error_speaks_the_forms_words():
    from taxi_tui.engine.fields import FormError, build_config
    from taxi_tui.engine.rl.envs import EnvConfig

    values = {"episodes": "10", "seed": "", "alpha": "0.1", "alpha-decay": "", "gamma": "0.6", "gamma-decay": "",
              "epsilon": "0.1", "epsilon-decay": "", "q-init": "0"}
    for rewards, word in (("step", "NAME=NUMBER"), ("step=-2 step=-3", "twice"), ("step=1e400", "out of range")):
        with pytest.raises(FormError) as caught:
            build_config(EnvConfig(), "tutorial", {**values, "rewards": rewards})
        message = str(caught.value)
        assert message.startswith("Rewards: ") and word in message and "--reward" not in message, message


def test_a_lesson_page_that_starts_with_a_byte_order_mark_is_read(tmp_path):
    from taxi_tui.engine.teaching.lesson import load_pages

    (tmp_path / "01.md").write_bytes(b"\xef\xbb\xbf---\ntitle: Saved by Notepad\nlive: drive\n---\nHello.\n")
    assert load_pages(tmp_path)[0].title == "Saved by Notepad"


def test_record_help_says_it_uses_the_best_table(capsys):
    code, out, _ = run_cli(capsys, "record", "--help")
    assert code == 0 and "best-evaluated" in " ".join(out.split()) and "newest" not in out
