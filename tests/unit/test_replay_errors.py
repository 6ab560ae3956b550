"""Bad replay files: each problem is a ReplayError naming the file; nothing else ever escapes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.episode import Episode
from taxi_tui.engine.errors import ReplayError, TaxiTuiError
from taxi_tui.engine.files.replay import Replay, dumps_replay, load_replay, replay_from_episode, resimulate
from taxi_tui.engine.files.storage import QTable, save_qtable

ACTIONS_328 = [1, 3, 0, 0, 4, 1, 1, 1, 1, 5]


def good_replay(qtable: QTable | None = None, driver: str = "human") -> Replay:
    episode = Episode(EnvConfig(), seed=0, start_state=328)
    for action in ACTIONS_328:
        episode.step(action)
    return replay_from_episode(episode, driver, qtable, created="2025-01-02T03:04:05+00:00")


def good_data() -> dict:
    return json.loads(dumps_replay(good_replay()))


def write(tmp_path: Path, content: str | bytes | dict, name: str = "r.json") -> Path:
    path = tmp_path / name
    if isinstance(content, dict):
        content = json.dumps(content)
    if isinstance(content, str):
        content = content.encode()
    path.write_bytes(content)
    return path


def expect_error(path: Path, *words: str) -> str:
    with pytest.raises(ReplayError) as info:
        load_replay(path, saves=path.parent)
    message = str(info.value)
    assert message.startswith(f"{path}: ")
    assert "\n" not in message
    for word in words:
        assert word in message
    return message


def edited(change) -> dict:
    data = good_data()
    change(data)
    return data


def test_empty_file(tmp_path):
    expect_error(write(tmp_path, b""), "empty")
    expect_error(write(tmp_path, b"  \n"), "empty")


def test_not_json(tmp_path):
    expect_error(write(tmp_path, "hello, world"), "not JSON")


def test_not_utf8(tmp_path):
    expect_error(write(tmp_path, b"\xff\xfe\x00garbage"), "not UTF-8")


@pytest.mark.parametrize("keep", [0.1, 0.5, 0.99])
def test_truncated_file(tmp_path, keep):
    text = dumps_replay(good_replay())
    expect_error(write(tmp_path, text[: int(len(text) * keep)]), "truncated")


def test_not_an_object(tmp_path):
    expect_error(write(tmp_path, "[1, 2, 3]"), "must be an object")


def test_wrong_format(tmp_path):
    expect_error(write(tmp_path, edited(lambda d: d.update(format="gym-replay"))), "not a taxi-tui replay")
    # A Q-table header is JSON too, but not a replay.
    expect_error(write(tmp_path, {"format": "taxi-tui-qtable", "format_version": 1}), "not a taxi-tui replay")


@pytest.mark.parametrize("version", [3, 0, "1", None, True])
def test_wrong_version(tmp_path, version):
    expect_error(write(tmp_path, edited(lambda d: d.update(format_version=version))), "version")


def test_unknown_env(tmp_path):
    expect_error(write(tmp_path, edited(lambda d: d["env"].update(id="NoSuchEnv-v9"))), "unknown environment")


def test_env_that_is_not_tabular(tmp_path):
    expect_error(write(tmp_path, edited(lambda d: d["env"].update(id="CartPole-v1"))), "not a tabular env")


def test_unknown_env_argument(tmp_path):
    expect_error(write(tmp_path, edited(lambda d: d["env"].update(kwargs={"speed": 3}))), "no argument 'speed'")


@pytest.mark.parametrize("action", [6, -1, 99])
def test_action_out_of_range(tmp_path, action):
    expect_error(write(tmp_path, edited(lambda d: d["steps"][3].update(action=action))), "steps[3].action", "0..5")


def test_state_out_of_range(tmp_path):
    expect_error(write(tmp_path, edited(lambda d: d.update(start_state=500))), "start_state", "0..499")
    expect_error(write(tmp_path, edited(lambda d: d["steps"][0].update(next_state=-3))), "steps[0].next_state")


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda d: d.update(seed="0"), ("seed must be a whole number", "a string")),
        (lambda d: d.update(seed=1.5), ("seed must be a whole number",)),
        (lambda d: d.update(start_state=True), ("start_state must be a whole number", "a boolean")),
        (lambda d: d["steps"][1].update(reward="-1"), ("steps[1].reward must be a number",)),
        (lambda d: d["steps"][1].update(reward=float("nan")), ("steps[1].reward must be finite",)),
        (lambda d: d["steps"][1].update(terminated=0), ("steps[1].terminated must be true or false",)),
        (lambda d: d["steps"][2].pop("action"), ("missing field 'steps[2].action'",)),
        (lambda d: d.update(steps={"0": 1}), ("steps must be a list",)),
        (lambda d: d["steps"].__setitem__(0, 4), ("steps[0] must be an object",)),
        (lambda d: d.update(drivers="human"), ("drivers must be a list",)),
        (lambda d: d["drivers"][0].update(kind="robot"), ("drivers[0].kind 'robot'",)),
        (lambda d: d["steps"][0].update(driver="q"), ("steps[0].driver 'q' is not one of the file's drivers",)),
        (lambda d: d.update(env={"kwargs": {}}), ("missing field 'env.id'",)),
        (lambda d: d["env"].update(max_steps=-5), ("env.max_steps",)),
        (lambda d: d.update(created=20250102), ("created must be a string",)),
        (lambda d: d.pop("summary"), ("missing field 'summary'",)),
    ],
)
def test_bad_types(tmp_path, change, words):
    expect_error(write(tmp_path, edited(change)), *words)


@pytest.mark.parametrize(
    ("change", "words"),
    [
        (lambda d: d["summary"].update(timesteps=3), ("10 steps",)),
        (lambda d: d["summary"].update(penalties=2), ("penalties",)),
        (lambda d: d["summary"].update(total_reward=100), ("total reward",)),
        (lambda d: d["summary"].update(delivered=False), ("not delivered",)),
        (lambda d: d["steps"][2].update(terminated=True), ("steps[2] ends the episode",)),
    ],
)
def test_summary_and_flags_must_agree_with_the_steps(tmp_path, change, words):
    expect_error(write(tmp_path, edited(change)), *words)


@pytest.mark.parametrize("name", ["../secret.npz", "/etc/passwd", "sub/q.npz", "..", ""])
def test_qtable_name_must_be_a_plain_file_name(tmp_path, name):
    expect_error(write(tmp_path, edited(lambda d: d["drivers"][0].update(kind="q", qtable=name))),
                 "plain file name")


def test_qtable_hash_must_match(tmp_path):
    qpath = save_qtable(tmp_path / "table.npz", np.zeros((500, 6)), {"env": EnvConfig().to_json()})
    replay = good_replay(QTable(np.zeros((500, 6)), {}, qpath), driver="q")
    path = write(tmp_path, dumps_replay(replay))
    assert load_replay(path).qtable_path == qpath
    save_qtable(qpath, np.ones((500, 6)), {"env": EnvConfig().to_json()})  # replaced after recording
    expect_error(path, "table.npz", "sha256 differs")


def test_qtable_found_in_the_saves_folder(tmp_path):
    saves = tmp_path / "saves"
    qpath = save_qtable(saves / "table.npz", np.zeros((500, 6)), {"env": EnvConfig().to_json()})
    path = write(tmp_path, dumps_replay(good_replay(QTable(np.zeros((500, 6)), {}, qpath), driver="q")))
    assert load_replay(path, saves=saves).qtable_path == qpath
    qpath.write_bytes(qpath.read_bytes() + b"x")
    with pytest.raises(ReplayError, match="sha256 differs"):
        load_replay(path, saves=saves)


def test_missing_qtable_still_loads(tmp_path):
    def drive_with_a_lost_table(d):
        d["drivers"][0].update(kind="q", qtable="gone.npz", qtable_sha256="0" * 64)
        for step in d["steps"]:
            step["driver"] = "q"

    data = edited(drive_with_a_lost_table)
    assert load_replay(write(tmp_path, data), saves=tmp_path).qtable_path is None


def test_missing_file(tmp_path):
    with pytest.raises(ReplayError, match="cannot read"):
        load_replay(tmp_path / "nope.json")


def test_version_1_files_still_load(tmp_path):
    """A version 1 file names one driver for the episode; its steps carry none."""
    def as_version_1(d):
        d.update(format_version=1, driver=d.pop("drivers")[0])
        for step in d["steps"]:
            del step["driver"]

    replay = load_replay(write(tmp_path, edited(as_version_1)), saves=tmp_path)
    assert [d.kind for d in replay.drivers] == ["human"] and {s.driver for s in replay.steps} == {"human"}
    assert resimulate(replay).matches


def test_replay_error_is_the_projects_error():
    assert issubclass(ReplayError, TaxiTuiError)


def check_loader(tmp_path: Path, content: str | bytes) -> None:
    """The property: a file either loads (and then re-simulates or says why not) or raises ReplayError."""
    path = write(tmp_path, content)
    try:
        replay = load_replay(path, saves=tmp_path)
    except ReplayError as exc:
        assert "\n" not in str(exc)
        return
    try:
        resimulate(replay)
    except ReplayError:
        pass


json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=20),
    lambda children: st.lists(children, max_size=5) | st.dictionaries(st.text(max_size=10), children, max_size=5),
    max_leaves=30,
)
FUZZ = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@FUZZ
@given(raw=st.binary(max_size=300))
def test_arbitrary_bytes(tmp_path, raw):
    check_loader(tmp_path, raw)


@FUZZ
@given(value=json_values)
def test_arbitrary_json(tmp_path, value):
    check_loader(tmp_path, json.dumps(value))


def _paths(data, prefix=()):
    """Every (path) to a value inside nested dicts and lists."""
    yield prefix
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _paths(value, (*prefix, key))
    elif isinstance(data, list):
        for i, value in enumerate(data[:3]):
            yield from _paths(value, (*prefix, i))


GOOD = good_data()
GOOD_PATHS = [p for p in _paths(GOOD) if p]


@FUZZ
@given(where=st.sampled_from(GOOD_PATHS), value=json_values)
def test_a_good_replay_with_one_value_replaced(tmp_path, where, value):
    """Arbitrary values deep inside an otherwise valid file reach every check of the loader."""
    data = json.loads(json.dumps(GOOD))
    target = data
    for key in where[:-1]:
        target = target[key]
    target[where[-1]] = value
    check_loader(tmp_path, json.dumps(data))


GOOD_TEXT = dumps_replay(good_replay())


@FUZZ
@given(cut=st.integers(min_value=0, max_value=len(GOOD_TEXT.rstrip()) - 1))
def test_any_truncation(tmp_path, cut):
    """A file cut anywhere before its closing brace is refused (only the final newline may go)."""
    with pytest.raises(ReplayError):
        load_replay(write(tmp_path, GOOD_TEXT[:cut]), saves=tmp_path)


def test_an_unwritable_folder_is_a_clear_error(tmp_path):
    from taxi_tui.engine.files.replay import save_replay

    (tmp_path / "file").write_text("")
    episode = Episode(EnvConfig(), seed=0)
    episode.step(0)
    with pytest.raises(ReplayError, match="cannot write"):
        save_replay(replay_from_episode(episode, "human"), tmp_path / "file")
