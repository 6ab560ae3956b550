"""A bad file never takes anything else down: a saves folder full of broken files beside one good
table, and every command that picks a table, and the open dialog, go on with the good one, naming
each broken file in one line. Loaders bound their work before reading (size, inflation, nesting,
numbers) and open only regular files."""

from __future__ import annotations

import json
import os
import re
import time
import tracemalloc
import warnings
import zipfile

import numpy as np
import pytest
from hostile import no_control, run_cli, write_replay, write_table
from helpers import wait_for

from taxi_tui.app import TaxiApp
from taxi_tui.engine.errors import ReplayError, SaveError
from taxi_tui.engine.files.replay import MAX_REPLAY_BYTES, load_replay
from taxi_tui.engine.files.storage import MAX_FILE_BYTES, QTABLE_FORMAT, QTABLE_VERSION, load_qtable
from taxi_tui.screens.open_dialog import OpenDialog
from taxi_tui.settings import PlaySettings


def meta_of(table, **changes) -> dict:
    return {**table.meta.to_json(), "format": QTABLE_FORMAT, "format_version": QTABLE_VERSION, **changes}


def npy(shape: tuple[int, ...], body: bytes = b"") -> bytes:
    """An .npy member whose header declares ``shape`` of float64, followed by ``body``."""
    header = f"{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}".encode()
    header += b" " * (63 - len(header) % 64) + b"\n"
    return b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header + body


def zip_of(path, members: dict[str, bytes], compression=zipfile.ZIP_DEFLATED):
    with zipfile.ZipFile(path, "w", compression=compression) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return path


def nested(depth: int) -> str:
    """JSON text nested ``depth`` objects deep (too deep for json.dumps to write)."""
    return '{"x":' * depth + "1" + "}" * depth


def with_field(data: dict, key: str, raw_json: str) -> str:
    """``data`` as JSON text with ``key`` set to the raw JSON ``raw_json``."""
    text = json.dumps({**data, key: None})
    return text.replace(f'"{key}": null', f'"{key}": {raw_json}', 1)


def encrypted(path):
    """``path`` with the zip "encrypted" bit set on every member (one bit: zipfile then raises)."""
    data = bytearray(path.read_bytes())
    for signature, offset in ((b"PK\x03\x04", 6), (b"PK\x01\x02", 8)):
        at = data.find(signature)
        while at >= 0:
            data[at + offset] |= 1
            at = data.find(signature, at + 4)
    path.write_bytes(bytes(data))
    return path


def many_members(path, table, copies: int = 2000):
    """A table with thousands of copies of one member: each would be read and parsed."""
    with zipfile.ZipFile(path, "w") as archive, warnings.catch_warnings():
        warnings.simplefilter("ignore")  # zipfile warns of each duplicate name: that is the point
        archive.writestr("q.npy", _npy_bytes(table.q))
        archive.writestr("meta.npy", _npy_bytes(np.array(json.dumps(meta_of(table)))))
        for _ in range(copies):
            archive.writestr("steps.npy", _npy_bytes(np.zeros(1)))
    return path


def _npy_bytes(array) -> bytes:
    import io

    buffer = io.BytesIO()
    np.save(buffer, array)
    return buffer.getvalue()


#: Broken Q-tables a folder might hold, by name: how to make each (given the folder and a good table).
BROKEN_TABLES = {
    "not-a-zip": lambda d, t: (d / "qtable-not-a-zip.npz").write_text("hello"),
    "empty": lambda d, t: (d / "qtable-empty.npz").write_bytes(b""),
    "deep-meta": lambda d, t: write_table(d / "qtable-deep.npz", t.q, with_field(meta_of(t), "env", nested(5000))),
    "huge-number-meta": lambda d, t: write_table(d / "qtable-hugenum.npz", t.q,
                                                 meta_of(t, episodes=10**30)),
    "wrong-types": lambda d, t: write_table(d / "qtable-types.npz", t.q,
                                            meta_of(t, episodes="many", cancelled="yes", format_version=True)),
    "version-true": lambda d, t: write_table(d / "qtable-vtrue.npz", t.q, meta_of(t, format_version=True)),
    "q-1e308": lambda d, t: write_table(d / "qtable-1e308.npz", np.full((500, 6), 1e308), meta_of(t)),
    "q-nan": lambda d, t: write_table(d / "qtable-nan.npz", np.full((500, 6), np.nan), meta_of(t)),
    "pickle": lambda d, t: np.savez(d / "qtable-pickle.npz", q=np.array([object()], dtype=object),
                                    meta=np.array(json.dumps(meta_of(t)))),
    "zip-bomb": lambda d, t: zip_of(d / "qtable-bomb.npz", {"q.npy": npy((100_000, 100_000), bytes(2**22)),
                                                            "meta.npy": npy((1,))}),
    "declared-shape-lie": lambda d, t: zip_of(d / "qtable-lie.npz", {"q.npy": npy((10**9, 6)),
                                                                     "meta.npy": npy((1,))}),
    "dangling-link": lambda d, t: os.symlink(d / "nowhere.npz", d / "qtable-dangling.npz"),
    "dev-zero-link": lambda d, t: os.symlink("/dev/zero", d / "qtable-zero.npz"),
    "fifo": lambda d, t: os.mkfifo(d / "qtable-fifo.npz"),
    "folder": lambda d, t: (d / "qtable-folder.npz").mkdir(),
    "encrypted-flag": lambda d, t: encrypted(write_table(d / "qtable-encrypted.npz", t.q, meta_of(t))),
    "same-member-twice": lambda d, t: many_members(d / "qtable-twice.npz", t),
    "other-env": lambda d, t: write_table(d / "qtable-cliff.npz", np.zeros((48, 4)),
                                          meta_of(t, env={"id": "CliffWalking-v1", "kwargs": {}})),
}


@pytest.fixture
def hostile_saves(tmp_path, good_table):
    """A saves folder of every broken table above, a good table, and a few broken replays."""
    folder = tmp_path / "saves"
    folder.mkdir()
    for make in BROKEN_TABLES.values():
        make(folder, good_table)
    write_table(folder / "qtable-good.npz", good_table.q, meta_of(good_table))
    os.mkfifo(folder / "replay-fifo.json")
    os.symlink("/dev/zero", folder / "replay-zero.json")
    (folder / "replay-nested.json").write_text("[" * 100_000 + "]" * 100_000)
    (folder / "replay-huge.json").write_text("{}")
    os.truncate(folder / "replay-huge.json", MAX_REPLAY_BYTES * 12)  # 200 MB, sparse
    return folder


def skipped_lines(err: str) -> list[str]:
    return [line for line in err.splitlines() if "skipp" in line.lower()]


@pytest.mark.parametrize("command", [
    ["eval", "--episodes", "3"],
    ["policy"],
    ["record", "--agent", "q", "--episodes", "1"],
], ids=["eval", "policy", "record"])
def test_commands_that_pick_a_table_skip_broken_files_in_one_line_each(capsys, hostile_saves, command):
    start = time.perf_counter()
    code, out, err = run_cli(capsys, *command, "--saves", hostile_saves)
    assert code == 0, err
    assert "Traceback" not in err and no_control(err)
    assert "qtable-good.npz" in err  # the one it chose, and why
    # Each broken Taxi table is named once (a table of another env is simply not a candidate).
    named = {name for name in os.listdir(hostile_saves) if name.startswith("qtable-") and name in err}
    assert named >= {"qtable-not-a-zip.npz", "qtable-bomb.npz", "qtable-fifo.npz", "qtable-zero.npz",
                     "qtable-1e308.npz", "qtable-types.npz", "qtable-deep.npz"}
    assert "qtable-cliff.npz" not in err
    assert time.perf_counter() - start < 30


def test_play_and_watch_pick_the_good_table_the_same_way(hostile_saves):
    from taxi_tui.cli.qtables import find_qtable
    from taxi_tui.engine.rl.envs import EnvConfig

    table = find_qtable(None, EnvConfig(), hostile_saves, quiet=True)
    assert table is not None and table.path.name == "qtable-good.npz"


async def test_the_open_dialog_lists_broken_files_with_the_reason_and_opens_none_of_them(hostile_saves):
    app = TaxiApp(PlaySettings(saves=hostile_saves))
    async with app.run_test(size=(140, 50)) as pilot:
        await pilot.press("o")
        await wait_for(pilot, lambda: isinstance(app.screen, OpenDialog) and app.screen.listed, "the dialog, listed")
        dialog = app.screen
        await pilot.pause(0.3)
        shown = app.export_screenshot()
        assert no_control(shown)
        for path in sorted(hostile_saves.iterdir()):
            if path.name == "qtable-good.npz":
                continue
            app.open_path(path)  # what choosing it does
            await pilot.pause()
        await pilot.pause()
        assert app.is_running and app._exception is None
        errors = [n for n in app._notifications if n.severity == "error"]
        assert errors and all(no_control(n.message) for n in errors)
        assert app.screen is dialog or isinstance(app.screen, OpenDialog)


@pytest.mark.parametrize("name", [n for n in BROKEN_TABLES if n != "other-env"])
def test_each_broken_table_is_a_one_line_save_error_quickly_and_in_little_memory(tmp_path, good_table, name):
    BROKEN_TABLES[name](tmp_path, good_table)
    (path,) = [p for p in tmp_path.iterdir() if p.name.startswith("qtable-")]
    tracemalloc.start()
    start = time.perf_counter()
    with pytest.raises(SaveError) as info:
        load_qtable(path)
    seconds = time.perf_counter() - start
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    message = str(info.value)
    assert "\n" not in message and no_control(message) and path.name in message
    assert seconds < 5 and peak < 4 * MAX_FILE_BYTES, (seconds, peak)


@pytest.mark.parametrize("make, problem", [
    (lambda p: os.mkfifo(p), "not a regular file (a FIFO)"),
    (lambda p: os.symlink("/dev/zero", p), "not a regular file (a device)"),
    (lambda p: (p.write_text("{}"), os.truncate(p, MAX_REPLAY_BYTES * 12)), "over the limit"),
    (lambda p: p.write_text("[" * 100_000 + "]" * 100_000), "not a usable JSON file"),
    (lambda p: p.mkdir(), "folder"),
], ids=["fifo", "dev-zero", "200MB", "nested", "folder"])
def test_a_replay_that_is_not_a_file_or_too_big_is_refused_at_once(tmp_path, make, problem):
    path = tmp_path / "replay-x.json"
    make(path)
    start = time.perf_counter()
    with pytest.raises(ReplayError, match=re.escape(problem)) as info:
        load_replay(path)
    assert time.perf_counter() - start < 5 and "\n" not in str(info.value)


def test_a_replays_qtable_is_hashed_by_streaming_it(tmp_path, monkeypatch):
    """The Q-table a replay names is hashed in chunks: never read whole, whatever its size."""
    import hashlib

    from taxi_tui.engine.files import replay as replay_module

    table = tmp_path / "qtable-big.npz"
    table.write_bytes(b"\0" * (3 * 2**20))
    chunks = []
    real = hashlib.sha256

    class Counting:
        def __init__(self):
            self.inner = real()

        def update(self, data):
            chunks.append(len(data))
            self.inner.update(data)

        def hexdigest(self):
            return self.inner.hexdigest()

    monkeypatch.setattr(replay_module.hashlib, "sha256", Counting)
    assert replay_module.file_sha256(table) == real(b"\0" * (3 * 2**20)).hexdigest()
    assert len(chunks) >= 3 and max(chunks) <= 2**20


def test_a_named_qtable_too_big_to_be_one_is_refused_unread(tmp_path, good_replay_json, monkeypatch):
    """A replay naming a 20 GiB (sparse) file beside it: refused from its size, nothing hashed."""
    from taxi_tui.engine.files import replay as replay_module

    huge = tmp_path / "huge.npz"
    with open(huge, "wb") as f:
        f.truncate(20 * 2**30)
    data = json.loads(json.dumps(good_replay_json))
    data["drivers"][0].update(kind="q", qtable="huge.npz", qtable_sha256="0" * 64)
    for step in data["steps"]:
        step["driver"] = "q"
    monkeypatch.setattr(replay_module, "file_sha256", lambda path: pytest.fail("hashed a file too big to be a table"))
    with pytest.raises(ReplayError, match="limit of a Q-table"):
        load_replay(write_replay(tmp_path / "replay.json", data), saves=tmp_path / "none")


def test_a_replay_whose_map_is_too_big_to_build_is_refused_before_it_is_built(tmp_path, good_replay_json):
    """A FrozenLake ``desc`` of 2000 x 2000 (4 million states) would take minutes and gigabytes."""
    data = {**good_replay_json, "env": {"id": "FrozenLake-v1", "max_steps": 100,
                                        "kwargs": {"desc": ["S" + "F" * 1999] + ["F" * 2000] * 1998 + ["F" * 1999 + "G"]}},
            "steps": [], "start_state": 0,
            "summary": {"timesteps": 0, "penalties": 0, "total_reward": 0.0, "delivered": False}}
    start = time.perf_counter()
    with pytest.raises(ReplayError, match="4,000,000 cells"):
        load_replay(write_replay(tmp_path / "bomb.json", data))
    assert time.perf_counter() - start < 10


@pytest.mark.parametrize("change", [
    {"format_version": True}, {"seed": 2**64}, {"seed": -1}, {"seed": "0"}, {"start_state": 10**30},
    {"steps": [{"action": 0, "reward": 1e308, "next_state": 0, "terminated": False, "truncated": False}]},
    {"created": "x" * 10_000}, {"env": "deep"},
], ids=["version-true", "seed-2**64", "seed-negative", "seed-string", "state-huge", "reward-1e308",
        "created-long", "deep-kwargs"])
def test_values_the_app_could_not_show_are_refused_on_reading(tmp_path, good_replay_json, change):
    path = tmp_path / "replay-bad.json"
    if "env" in change:
        path.write_text(with_field(good_replay_json, "env", '{"id": "Taxi-v4", "kwargs": ' + nested(3000) + "}"))
    else:
        write_replay(path, {**good_replay_json, **change})
    with pytest.raises(ReplayError) as info:
        load_replay(path)
    assert "\n" not in str(info.value) and len(str(info.value)) < 400


def test_record_refuses_a_seed_replay_would_refuse(capsys, tmp_path):
    code, _, err = run_cli(capsys, "record", "--agent", "random", "--episodes", "1", "--seed", str(2**64),
                           "--saves", tmp_path)
    assert code == 2 and "seed" in err and "Traceback" not in err
