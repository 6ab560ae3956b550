import json
import os
import zipfile

import numpy as np
import pytest

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.errors import SaveError
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.files.saves import list_qtables, pick_qtable, saves_dir
from taxi_tui.engine.files.storage import QTABLE_FORMAT, QTABLE_VERSION, load_qtable, save_qtable
from taxi_tui.engine.training import train, train_and_save

META = {"env": {"id": "Taxi-v4", "kwargs": {}}}


@pytest.fixture(scope="module")
def result():
    return train(preset("fast", seed=0))


def save_training(result, folder, eval_episodes: int = 0):
    """Save a finished run as the pipeline does (training again is cheap and gives the same table)."""
    return train_and_save(result.config, folder, eval_episodes=eval_episodes).path


def test_saved_table_round_trips_with_full_header(tmp_path, result):
    path = save_training(result, tmp_path, eval_episodes=5)
    assert path.parent == tmp_path and path.suffix == ".npz"
    raw = np.load(path, allow_pickle=False)
    assert raw["q"].dtype == np.float64 and raw["q"].shape == (500, 6)
    assert np.array_equal(raw["q"], result.q)
    meta = json.loads(str(raw["meta"]))
    for key in ("format_version", "env", "hyperparameters", "episodes", "seed", "env_steps",
                "training_seconds", "created", "taxi_tui_version", "evaluation", "train"):
        assert key in meta, key
    assert meta["env"]["id"] == "Taxi-v4"
    loaded = load_qtable(path, expect_env=EnvConfig(), shape=(500, 6))
    assert np.array_equal(loaded.q, result.q) and loaded.meta.seed == 0
    assert loaded.meta.train == result.config and loaded.meta.summary.eval_episodes == 5
    # The learning curves travel with the table.
    assert np.array_equal(loaded.curves.returns, result.returns)
    assert np.array_equal(loaded.curves.steps, result.steps)
    assert np.array_equal(loaded.curves.penalties, result.penalties)


def test_saves_dir_precedence(monkeypatch, tmp_path):
    monkeypatch.delenv("TAXI_TUI_SAVES", raising=False)
    assert str(saves_dir()) == "saves"
    monkeypatch.setenv("TAXI_TUI_SAVES", str(tmp_path))
    assert saves_dir() == tmp_path
    assert str(saves_dir("elsewhere")) == "elsewhere"


def _npz(path, **arrays):
    with open(path, "wb") as f:
        np.savez(f, **arrays)
    return path


def _meta(**changes):
    return np.array(json.dumps({"format": QTABLE_FORMAT, "format_version": QTABLE_VERSION, **META, **changes}))


@pytest.mark.parametrize(
    "make, problem",
    [
        (lambda p: p.write_text("hello"), "not an .npz"),
        (lambda p: _npz(p, q=np.array([object()], dtype=object), meta=_meta()), "pickled object"),
        (lambda p: _npz(p, q=np.zeros((500, 6))), "missing array(s) meta"),
        (lambda p: _npz(p, q=np.zeros(6), meta=_meta()), "expected (states, actions)"),
        (lambda p: _npz(p, q=np.zeros((500, 6), dtype=np.float32), meta=_meta()), "dtype float32"),
        (lambda p: _npz(p, q=np.full((500, 6), np.nan), meta=_meta()), "NaN or infinite"),
        (lambda p: _npz(p, q=np.zeros((500, 6)), meta=np.array("{oops")), "not valid JSON"),
        (lambda p: _npz(p, q=np.zeros((500, 6)), meta=_meta(format_version=99)), "format version 99"),
        (lambda p: _npz(p, q=np.zeros((500, 4)), meta=_meta()), "the env needs (500, 6)"),
        (lambda p: _npz(p, q=np.zeros((500, 6)), meta=_meta(env={"id": "CliffWalking-v1", "kwargs": {}})),
         "trained on CliffWalking-v1"),
        # Curves of no length at all (0-d arrays): len() of them raised a TypeError in every command.
        (lambda p: _npz(p, q=np.zeros((500, 6)), meta=_meta(), returns=np.float64(1), steps=np.float64(1),
                        penalties=np.float64(1)), "is not a list of"),
    ],
)
def test_bad_files_are_clear_errors(tmp_path, make, problem):
    path = tmp_path / "bad.npz"
    make(path)
    with pytest.raises(SaveError) as info:
        load_qtable(path, expect_env=EnvConfig(), shape=(500, 6))
    message = str(info.value)
    assert str(path) in message and problem in message and "\n" not in message


def _zip(path, members, compression=zipfile.ZIP_STORED):
    with zipfile.ZipFile(path, "w", compression=compression) as zf:
        for name, data in members.items():
            zf.writestr(name, data)
    return path


@pytest.mark.parametrize(
    "make, problem",
    [
        (lambda p: _zip(p, {"q.npy": b"not npy", "meta.npy": b"nor this"}), "not numpy .npy data"),
        (lambda p: _npz(p, q=np.zeros((500, 6)), meta=_meta(env={"id": "Taxi-v4", "kwargs": "abc"})), "kwargs"),
        (lambda p: _npz(p, q=np.zeros((500, 6)), meta=_meta(env={"id": 7})), "meta.env.id must be a string"),
        (lambda p: _npz(p, q=np.zeros((500, 6)), meta=_meta(env={"id": "Taxi-v4", "max_steps": "x"})), "max_steps"),
    ],
)
def test_odd_archives_are_clear_errors(tmp_path, make, problem):
    path = tmp_path / "odd.npz"
    make(path)
    with pytest.raises(SaveError, match=problem):
        load_qtable(path)


def test_a_corrupt_compressed_member_is_a_clear_error(tmp_path, result):
    good = tmp_path / "good.npz"
    with open(good, "wb") as f:
        np.savez_compressed(f, q=result.q, meta=_meta())
    data = bytearray(good.read_bytes())
    middle = len(data) // 3
    data[middle:middle + 64] = bytes(64)
    bad = tmp_path / "bad.npz"
    bad.write_bytes(bytes(data))
    with pytest.raises(SaveError, match="bad.npz"):
        load_qtable(bad)


def test_an_unwritable_place_is_a_clear_error(tmp_path):
    (tmp_path / "file").write_text("")
    with pytest.raises(SaveError, match="cannot write"):
        save_qtable(tmp_path / "file" / "q.npz", np.zeros((500, 6)), META)


def test_saves_get_the_usual_file_mode(tmp_path):
    old = os.umask(0o022)
    try:
        path = save_qtable(tmp_path / "q.npz", np.zeros((500, 6)), META)
    finally:
        os.umask(old)
    assert path.stat().st_mode & 0o777 == 0o644


def test_truncated_file_is_a_clear_error(tmp_path, result):
    path = save_training(result, tmp_path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(SaveError, match="bad.npz|not an .npz|unreadable"):
        load_qtable(path)


def test_missing_file(tmp_path):
    with pytest.raises(SaveError, match="no such file"):
        load_qtable(tmp_path / "nope.npz")


def test_write_is_atomic(tmp_path, monkeypatch):
    path = tmp_path / "q.npz"
    save_qtable(path, np.zeros((500, 6)), META)
    before = path.read_bytes()

    def boom(*args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(SaveError, match="cannot write .*disk full"):
        save_qtable(path, np.ones((500, 6)), META)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["q.npz"]  # no temporary file left behind
    assert zipfile.is_zipfile(path)


def test_picking_a_table_skips_other_envs_and_broken_files(tmp_path):
    old = save_qtable(tmp_path / "a.npz", np.zeros((500, 6)), META)
    os.utime(old, (1, 1))
    save_qtable(tmp_path / "b.npz", np.zeros((48, 4)), {"env": {"id": "CliffWalking-v1", "kwargs": {}}})
    (tmp_path / "c.npz").write_text("broken")
    assert len(list_qtables(tmp_path)) == 3
    pick = pick_qtable(tmp_path, EnvConfig(), (500, 6))
    assert pick.table.path == old and pick.candidates == 1
    assert [p.name for p, _ in pick.skipped] == ["c.npz"]
    assert pick_qtable(tmp_path / "missing", EnvConfig(), (500, 6)).table is None


def test_a_write_that_must_not_overwrite_leaves_the_old_file(tmp_path):
    from taxi_tui.engine.files.atomic import NameTaken, write_text_atomic

    path = write_text_atomic(tmp_path / "a.txt", "first")
    with pytest.raises(NameTaken):
        write_text_atomic(path, "second", overwrite=False)
    assert path.read_text() == "first"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_two_runs_saved_in_one_second_keep_both_tables(tmp_path, result):
    first = save_training(result, tmp_path)
    second = save_training(result, tmp_path)
    assert first != second and first.exists() and second.exists()
