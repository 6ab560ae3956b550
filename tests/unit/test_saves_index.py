"""A big saves folder is read once: each file's header is kept in the folder's index (by name,
size and time), picking the best table loads that table only, a broken or lying index costs a
re-read and nothing worse, and what a killed atomic write left behind is cleaned once stale."""

from __future__ import annotations

import json
import os
import time

import pytest

from taxi_tui.engine.files import saves_index, storage
from taxi_tui.engine.files.saves import QTABLE_READER, pick_qtable, qtable_header
from taxi_tui.engine.files.saves_index import INDEX_NAME, MAX_INDEX_ENTRIES, TMP_NAME, Reader, list_headers
from taxi_tui.engine.rl.envs import EnvConfig

#: The tables of a "big" folder: the folders here get an index from 4 files on, not 64 (cheaper).
MANY = 8


def counting(reads: list[str]) -> Reader:
    def read(path):
        reads.append(path.name)
        return qtable_header(path)

    return Reader(read, QTABLE_READER.valid)


@pytest.fixture
def big_folder(tmp_path, optimal_qtable, monkeypatch):
    """MANY copies of a good table (the newest last written) and a broken file, big enough for an index."""
    monkeypatch.setattr(saves_index, "INDEX_FROM", 4)
    data = optimal_qtable.path.read_bytes()
    for i in range(MANY):
        path = tmp_path / f"qtable-{i:03}.npz"
        path.write_bytes(data)
        os.utime(path, (1_700_000_000 + i, 1_700_000_000 + i))
    (tmp_path / "qtable-broken.npz").write_bytes(b"not a zip")
    return tmp_path


def test_a_big_folder_is_read_once_then_from_its_index(big_folder):
    reads: list[str] = []
    first = list(list_headers(big_folder, {".npz": counting(reads)}))
    assert len(reads) == MANY + 1 and (big_folder / INDEX_NAME).is_file()
    reads.clear()
    again = list(list_headers(big_folder, {".npz": counting(reads)}))
    assert reads == [] and [(f.path, f.header) for f in again] == [(f.path, f.header) for f in first]
    changed = big_folder / "qtable-005.npz"
    changed.write_bytes(b"changed")
    headers = {f.path: f.header for f in list_headers(big_folder, {".npz": counting(reads)})}
    assert headers[changed]["error"].startswith("not an .npz")
    assert reads == ["qtable-005.npz"]  # only the file whose size and time changed
    data = json.loads((big_folder / INDEX_NAME).read_text())
    assert data["format"] == "taxi-tui-index" and len(data["files"]) == MANY + 1 <= MAX_INDEX_ENTRIES


def test_a_small_folder_gets_no_index_file(tmp_path, optimal_qtable):
    (tmp_path / "qtable-a.npz").write_bytes(optimal_qtable.path.read_bytes())
    assert len(list(list_headers(tmp_path, {".npz": QTABLE_READER}))) == 1
    assert [p.name for p in tmp_path.iterdir()] == ["qtable-a.npz"]


def test_picking_the_best_table_loads_that_table_only(big_folder, monkeypatch):
    best = big_folder / f"qtable-{MANY - 1:03}.npz"  # all equal: the newest wins
    assert pick_qtable(big_folder, EnvConfig(), (500, 6)).table.path == best
    loads = []
    real = storage.load_qtable
    monkeypatch.setattr(storage, "load_qtable", lambda path, **kw: loads.append(path) or real(path, **kw))
    pick = pick_qtable(big_folder, EnvConfig(), (500, 6))
    assert loads == [best] and pick.table.path == best and pick.candidates == MANY
    assert [p.name for p, _ in pick.skipped] == ["qtable-broken.npz"]


@pytest.mark.parametrize("index", ["{", "[]", '{"format": "taxi-tui-index", "version": 1, "files": {"x": 1}}',
                                   "lying"])
def test_a_broken_or_lying_index_costs_a_read_and_nothing_worse(big_folder, index):
    list(list_headers(big_folder, {".npz": QTABLE_READER}))
    path = big_folder / INDEX_NAME
    if index == "lying":
        # The index says the broken file is the best table of all; loading it says otherwise.
        data = json.loads(path.read_text())
        good = json.loads(json.dumps(data["files"]["qtable-000.npz"][2]))
        good["summary"] = {**(good["summary"] or {}), "optimal_starts": 1, "total_starts": 1, "mean_return": 99.0,
                           "mean_penalties": 0.0, "success_rate": 1.0}
        data["files"]["qtable-broken.npz"][2] = good
        path.write_text(json.dumps(data))
    else:
        path.write_text(index)
    pick = pick_qtable(big_folder, EnvConfig(), (500, 6))
    assert pick.table.path.name == f"qtable-{MANY - 1:03}.npz"
    assert "qtable-broken.npz" in [p.name for p, _ in pick.skipped]


def test_stale_temporary_files_of_atomic_writes_are_removed(tmp_path):
    stale, fresh = tmp_path / ".qtable-a.npz.taxi-tui-k3j_x9q2.tmp", tmp_path / ".qtable-b.npz.taxi-tui-a8bz01qq.tmp"
    # Not ours, though they look like temporary files: a user's own are never removed.
    others = [tmp_path / "notes.tmp", tmp_path / ".thesis.draft01.tmp", tmp_path / ".qtable-c.npz.k3j_x9q2.tmp"]
    for path in (stale, fresh, *others):
        path.write_bytes(b"half a table")
    old = time.time() - 2 * 3600
    for path in (stale, *others):
        os.utime(path, (old, old))
    assert list(list_headers(tmp_path, {".npz": QTABLE_READER})) == []
    assert not stale.exists() and fresh.exists() and all(path.exists() for path in others)
    # The name a write gives its temporary file is one the scan knows.
    from taxi_tui.engine.files.atomic import write_atomic

    seen = []
    write_atomic(tmp_path / "x.json", lambda f: seen.extend(p.name for p in tmp_path.glob(".x.json.*")))
    assert len(seen) == 1 and TMP_NAME.match(seen[0])
