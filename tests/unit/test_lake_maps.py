"""Maps a teacher draws: checked in one line, given to FrozenLake as ``desc`` on every command, recorded
by tables and replays (a replay re-simulates on its map, a table drives only its own), with their own
optimum."""

from __future__ import annotations

import os

import numpy as np
import pytest
from helpers import run_cli

from taxi_tui.engine.rl.envs import EnvConfig, make_env, parse_env_args, start_states
from taxi_tui.engine.rl.evaluate import optimum
from taxi_tui.engine.rl.lake_maps import (
    MapError,
    check_map,
    empty_map,
    map_arg,
    parse_map,
    read_map,
)

DRAWN = ("SFFH", "FHFF", "FFFH", "HFFG")

REFUSED = {
    "ragged": (["SFF", "FG"], "differ in length"),
    "too-big": (["S" + "F" * 12, *["F" * 13] * 11, "F" * 12 + "G"], "at most 12 x 12"),
    "tile": (["SFX", "FFG"], "'X'"),
    "two-starts": (["SFS", "FFG"], "2 starts"),
    "no-start": (["FFF", "FFG"], "0 starts"),
    "no-goal": (["SFF", "FFF"], "no goal"),
    "walled-in": (["SHF", "HFF", "FFG"], "reached"),
    "empty": ([], "empty"),
    "one-column": (["S", "F", "G"], "at least 2 tiles"),  # gymnasium fails on it with a ValueError
}


@pytest.mark.parametrize("name", list(REFUSED))
def test_a_map_that_cannot_be_used_is_refused_in_one_line(name):
    rows, words = REFUSED[name]
    with pytest.raises(MapError, match=words) as caught:
        check_map(rows)
    assert "\n" not in str(caught.value)


def test_a_map_file_is_rows_with_comments_and_blank_lines_ignored(tmp_path):
    path = tmp_path / "lake.txt"
    path.write_text("# a lesson's lake\nsffh\n\nFHFF  # one hole\nF F F H\nHFFG\n")
    assert read_map(path) == DRAWN == parse_map("\n".join(DRAWN))
    assert map_arg(str(path)) == list(DRAWN) and map_arg("SFF,FHF,FFG") == ["SFF", "FHF", "FFG"]
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    for bad, words in ((fifo, "FIFO"), (tmp_path, "folder"), (tmp_path / "none", "no such file")):
        with pytest.raises(MapError, match=words):
            read_map(bad)
    assert check_map(empty_map(5)) == ("SFFFF", "FFFFF", "FFFFF", "FFFFF", "FFFFG")
    with pytest.raises(MapError, match="needs a map"):
        map_arg(" ")
    (tmp_path / "bell.txt").write_text("S\x07\nFG\n")
    with pytest.raises(MapError, match=r"\\x07") as caught:  # shown escaped, never rung
        read_map(tmp_path / "bell.txt")
    assert "\x07" not in str(caught.value)


def _value_iteration(env, horizon: int) -> np.ndarray:
    """Finite-horizon values from gymnasium's own table, written out plainly (undiscounted)."""
    table = env.unwrapped.P
    v = np.zeros(len(table))
    for _ in range(horizon):
        v = np.array([max(sum(p * (r + (0.0 if done else v[s2])) for p, s2, r, done in table[s][a])
                          for a in table[s]) for s in sorted(table)])
    return v


@pytest.mark.parametrize("slippery", [False, True])
def test_a_drawn_maps_optimum_is_value_iteration_on_it(slippery):
    config = EnvConfig("FrozenLake-v1", {"desc": parse_env_args(["desc=" + ",".join(DRAWN)])["desc"],
                                         "is_slippery": slippery})
    best = optimum(config)
    env = make_env(config)
    v = _value_iteration(env, config.horizon())
    assert np.allclose(best.values, v)
    assert best.mean_return == pytest.approx(v[start_states(env)].mean())
    assert (best.mean_return == 1.0) == (not slippery) and 0.0 < best.mean_return


def test_tables_and_replays_record_the_map(capsys, tmp_path):
    lake, other = tmp_path / "lake.txt", tmp_path / "other.txt"
    lake.write_text("\n".join(DRAWN))
    other.write_text("SFF\nFHF\nFFG\n")
    env = ["--env", "FrozenLake-v1", "--env-arg", "is_slippery=true", "--saves", tmp_path]
    done = run_cli(capsys, "train", "--env-arg", f"desc={lake}", "--episodes", "50", "--seed", "1", "--quiet",
                   "--trainer", "step", "--eval-episodes", "0", "--out", tmp_path / "t.npz", *env)
    assert done.returncode == 0, done.stderr
    done = run_cli(capsys, "eval", "--env-arg", f"desc={other}", "--qtable", tmp_path / "t.npz", "--episodes", "2",
                   *env)
    assert done.returncode == 2 and "not on FrozenLake-v1 (desc=3x3-map-" in done.stderr  # only its own map
    done = run_cli(capsys, "eval", "--qtable", tmp_path / "t.npz", "--episodes", "2", *env)
    assert done.returncode == 2 and "give it with --env-arg desc=FILE" in done.stderr  # no map given: say how
    done = run_cli(capsys, "record", "--agent", "random", "--env-arg", f"desc={lake}", "--seed", "4",
                   "--out", tmp_path, *env)
    assert done.returncode == 0, done.stderr
    replay = next(tmp_path.glob("replay-*.json"))
    lake.write_text("SFG\n")  # the replay holds its map, not the file's name
    done = run_cli(capsys, "replay", "--check", replay)
    assert done.returncode == 0 and "re-simulated step for step" in done.stdout, done.stderr


def test_a_lesson_page_ships_its_lake_beside_it(tmp_path):
    from taxi_tui.engine.teaching.lesson import (
        LessonError,
        load_pages,
        page_config,
        page_session,
    )

    (tmp_path / "lake.txt").write_text("\n".join(DRAWN))
    page = "---\ntitle: My lake\nlive: drive\nlake: {lake}\nslippery: false\n---\nCross it."
    (tmp_path / "01-lake.md").write_text(page.format(lake="lake.txt"))
    (first,) = load_pages(tmp_path)
    config = page_config(first)
    assert config == EnvConfig("FrozenLake-v1", {"desc": list(DRAWN), "is_slippery": False})
    assert page_session(first).config == config
    for lake, words in (("none.txt", "no such file"), ("../lake.txt", "beside the page")):
        (tmp_path / "01-lake.md").write_text(page.format(lake=lake))
        with pytest.raises(LessonError, match=words):
            load_pages(tmp_path)
    (tmp_path / "01-lake.md").write_text(page.format(lake="lake.txt").replace("live: drive", "live: drive\nenv: Taxi-v4"))
    with pytest.raises(LessonError, match="for FrozenLake"):
        load_pages(tmp_path)
