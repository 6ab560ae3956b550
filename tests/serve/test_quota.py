"""A served session's share of the shared saves folder: files and bytes, counted over every write of
the process, and a save beyond it refused in the one line the app shows, leaving nothing behind."""

from __future__ import annotations

import numpy as np
import pytest

from taxi_tui.engine.errors import ReplayError, SaveError
from taxi_tui.engine.files.atomic import write_text_atomic
from taxi_tui.engine.files.quota import (
    QUOTA_ENV_VAR,
    Quota,
    QuotaReached,
    forget_session_quota,
    session_quota,
)
from taxi_tui.engine.files.replay import replay_from_episode, save_replay
from taxi_tui.engine.files.storage import save_qtable
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.episode import Episode


@pytest.fixture
def quota(monkeypatch):
    """Set this process's quota as ``taxi-tui serve`` sets each session's: ``quota(files, bytes)``."""

    def give(files: int, size: int) -> None:
        monkeypatch.setenv(QUOTA_ENV_VAR, f"{files} {size}")
        forget_session_quota()

    yield give
    monkeypatch.delenv(QUOTA_ENV_VAR, raising=False)
    forget_session_quota()


def test_without_the_variable_nothing_is_counted(monkeypatch, tmp_path):
    monkeypatch.delenv(QUOTA_ENV_VAR, raising=False)
    forget_session_quota()
    assert session_quota() is None
    for n in range(3):
        write_text_atomic(tmp_path / f"f{n}.txt", "x" * 1000)


def test_the_files_beyond_the_share_are_refused_in_the_apps_one_line(quota, tmp_path):
    quota(files=2, size=10_000_000)
    episode = Episode(EnvConfig(), seed=0, start_state=328)
    episode.step(1)
    replay = replay_from_episode(episode, "human")
    save_replay(replay, tmp_path)
    save_replay(replay, tmp_path)
    with pytest.raises(ReplayError, match="share of the classroom's saves folder") as refused:
        save_replay(replay, tmp_path)
    assert "2 files" in str(refused.value) and "\n" not in str(refused.value)
    with pytest.raises(SaveError, match="share of the classroom's saves folder"):
        save_qtable(tmp_path / "table.npz", np.zeros((500, 6)), {"env": {"id": "Taxi-v4"}})
    assert len(list(tmp_path.iterdir())) == 2  # and no temporary file left behind
    assert not list(tmp_path.glob(".*"))


def test_the_bytes_count_and_a_file_written_again_counts_once_at_its_last_size(quota, tmp_path):
    quota(files=10, size=3000)
    write_text_atomic(tmp_path / "a.txt", "x" * 2000)
    write_text_atomic(tmp_path / "a.txt", "x" * 1000)  # the same file, smaller: 1,000 bytes held
    write_text_atomic(tmp_path / "b.txt", "x" * 2000)
    with pytest.raises(QuotaReached):
        write_text_atomic(tmp_path / "c.txt", "x" * 1)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", "b.txt"]


def test_a_malformed_quota_is_a_share_of_nothing(quota, tmp_path, monkeypatch):
    monkeypatch.setenv(QUOTA_ENV_VAR, "lots")
    forget_session_quota()
    assert session_quota() == Quota(0, 0)
    with pytest.raises(QuotaReached):
        write_text_atomic(tmp_path / "a.txt", "x")
    assert Quota.parse(" 100 20000000 ").environment() == {QUOTA_ENV_VAR: "100 20000000"}
