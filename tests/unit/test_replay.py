"""Replay round trips: record, save, load, re-simulate, for every driver and for stochastic envs."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from taxi_tui.engine.rl.agents import make_agent
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.episode import Episode
from taxi_tui.engine.rl.qlearning import DEFAULT_PRESET, preset
from taxi_tui.engine.files.replay import (
    REPLAY_FORMAT, REPLAY_VERSION, ReplayStep, list_replays, load_replay, replay_from_episode, resimulate,
    save_replay,
)
from taxi_tui.engine.files.storage import load_qtable
from taxi_tui.engine.training import train_and_save

#: From the tutorial's state 328: a bump into the wall west, an illegal pickup, then the delivery.
HUMAN_ACTIONS = [3, 4, 1, 3, 0, 0, 4, 1, 1, 1, 1, 5]
CREATED = "2025-01-02T03:04:05+00:00"
RAINY = EnvConfig("Taxi-v4", {"is_rainy": True})


@pytest.fixture(scope="module")
def saves(tmp_path_factory) -> Path:
    """A saves folder holding one Q-table trained with the default preset."""
    folder = tmp_path_factory.mktemp("saves")
    train_and_save(preset(DEFAULT_PRESET, seed=0), folder, eval_episodes=0)
    return folder


def play(config: EnvConfig, driver: str, seed: int, qtable=None, start_state=None) -> Episode:
    episode = Episode(config, seed, start_state)
    if driver == "human":
        for action in HUMAN_ACTIONS:
            episode.step(action)
        return episode
    agent = make_agent(driver, episode.n_actions, None if qtable is None else qtable.q, seed, 0.2)
    while not episode.done:
        episode.step(agent.act(episode.state))
    return episode


def round_trip(episode: Episode, driver: str, folder: Path, qtable=None):
    replay = replay_from_episode(episode, driver, qtable, agent_seed=episode.seed, created=CREATED)
    path = save_replay(replay, folder)
    loaded = load_replay(path, saves=folder)
    return replay, path, loaded


@pytest.mark.parametrize("driver", ["human", "random", "q", "epsilon"])
def test_round_trip_for_each_driver(driver, saves, tmp_path):
    qtable = None
    if driver in ("q", "epsilon"):
        qtable = load_qtable(next(saves.glob("*.npz")))
    episode = play(EnvConfig(), driver, seed=11, qtable=qtable, start_state=328 if driver == "human" else None)
    replay, path, loaded = round_trip(episode, driver, saves, qtable)

    assert loaded == replay
    assert loaded.path == path
    assert [s.action for s in loaded.steps] == [r.action for r in episode.history]
    assert loaded.records() == tuple(episode.history)
    assert loaded.summary.timesteps == episode.tally.timesteps
    assert loaded.summary.penalties == episode.tally.penalties
    assert loaded.summary.total_reward == episode.tally.total_reward
    check = resimulate(loaded)
    assert check.matches and check.first_divergence is None
    assert check.states == loaded.states
    assert check.rewards == tuple(s.reward for s in loaded.steps)
    if qtable is not None:
        assert loaded.driver.qtable == qtable.path.name
        assert loaded.qtable_path == qtable.path
        assert len(loaded.driver.qtable_sha256) == 64


def test_human_counters_from_state_328(tmp_path):
    episode = play(EnvConfig(), "human", seed=0, start_state=328)
    _, _, loaded = round_trip(episode, "human", tmp_path)
    last = loaded.records()[-1].tally
    assert (last.timesteps, last.penalties, last.bumps, last.total_reward) == (12, 1, 1, 0.0)
    assert loaded.summary.delivered and loaded.start_state == 328


def test_file_holds_what_issue_4_lists(tmp_path):
    episode = play(EnvConfig(), "human", seed=5, start_state=328)
    _, path, _ = round_trip(episode, "human", tmp_path)
    data = json.loads(path.read_text())
    assert data["format"] == REPLAY_FORMAT and data["format_version"] == REPLAY_VERSION
    assert data["env"] == {"id": "Taxi-v4", "kwargs": {}, "max_steps": 200}
    assert (data["seed"], data["start_state"], data["created"]) == (5, 328, CREATED)
    assert [d["kind"] for d in data["drivers"]] == ["human"]
    assert set(data["steps"][0]) == {"action", "reward", "next_state", "terminated", "truncated", "driver"}
    assert data["summary"] == {"timesteps": 12, "penalties": 1, "total_reward": 0.0, "delivered": True}
    assert path.name == "replay-taxi-v4-human-20250102-030405-seed5.json"


@pytest.mark.parametrize(
    "config",
    [RAINY, EnvConfig("Taxi-v4", {"fickle_passenger": True}), EnvConfig("FrozenLake-v1", {"is_slippery": True}),
     EnvConfig("CliffWalking-v1")],
    ids=["rainy", "fickle", "slippery-lake", "cliff"],
)
def test_stochastic_envs_re_simulate_from_the_seed(config, tmp_path):
    episode = play(config, "random", seed=3)
    _, _, loaded = round_trip(episode, "random", tmp_path)
    assert resimulate(loaded).matches


def test_rainy_taxi_depends_on_the_seed(tmp_path):
    """Same actions with another seed give other states: the env's seed is what the file relies on."""
    episode = play(RAINY, "random", seed=3)
    _, _, loaded = round_trip(episode, "random", tmp_path)
    assert resimulate(loaded).matches
    # With the start pinned by hand, only the rain (the env's generator) can make the steps differ.
    pinned = replace(loaded, seed=loaded.seed + 1, start_forced=True)
    other = resimulate(pinned)
    assert not other.matches and other.first_divergence is not None
    assert other.reason.startswith(f"step {other.first_divergence + 1}:")


def test_an_edited_seed_is_caught_at_the_start(tmp_path):
    """reset(seed) drew the start state, so another seed is found out before the first step."""
    episode = play(EnvConfig(), "random", seed=3)
    _, _, loaded = round_trip(episode, "random", tmp_path)
    assert not loaded.start_forced
    other = resimulate(replace(loaded, seed=4))
    assert not other.matches and other.first_divergence == 0
    assert other.reason.startswith("the start: reset(seed=4) gives state")


def test_a_start_set_by_hand_is_recorded_and_re_simulates(tmp_path):
    episode = Episode(EnvConfig(), seed=0, start_state=328)
    for action in (1, 1, 3):
        episode.step(action)
    _, _, loaded = round_trip(episode, "human", tmp_path)
    assert loaded.start_forced and loaded.start_state == 328
    assert resimulate(loaded).matches


def test_stepping_back_keeps_the_episode_re_simulable(tmp_path):
    """``b`` in the app undoes steps, the env's random state included: the replay still matches."""
    episode = Episode(RAINY, seed=8)
    for action in (0, 1, 2, 3, 0, 1):
        episode.step(action)
    episode.back()
    episode.back()
    for action in (2, 2, 3):
        episode.step(action)
    _, _, loaded = round_trip(episode, "human", tmp_path)
    assert resimulate(loaded).matches


def test_unfinished_and_unlimited_episodes(tmp_path):
    episode = Episode(EnvConfig(), seed=2, max_steps=0)
    for action in (0, 0, 1):
        episode.step(action)
    _, _, loaded = round_trip(episode, "human", tmp_path)
    assert loaded.env.max_steps == 0 and not loaded.summary.delivered
    assert resimulate(loaded).matches


def test_a_changed_step_is_found(tmp_path):
    episode = play(EnvConfig(), "human", seed=0, start_state=328)
    replay, _, _ = round_trip(episode, "human", tmp_path)
    steps = list(replay.steps)
    steps[4] = replace(steps[4], next_state=(steps[4].next_state + 100) % 500)
    check = resimulate(replace(replay, steps=tuple(steps)))
    assert not check.matches and check.first_divergence == 4
    assert "next state" in check.reason
    assert len(check.states) == len(steps) + 1  # the rest is still re-simulated for the viewer


def test_file_longer_than_the_episode_diverges(tmp_path):
    episode = play(EnvConfig(), "human", seed=0, start_state=328)
    replay, _, _ = round_trip(episode, "human", tmp_path)
    # The file claims the delivery did not end the episode and goes on.
    steps = (*replay.steps[:-1], replace(replay.steps[-1], terminated=False), ReplayStep(0, -1.0, 100, False, False))
    check = resimulate(replace(replay, steps=steps))
    assert check.first_divergence == len(steps) - 2
    assert "terminated" in check.reason


def test_save_names_are_unique(tmp_path):
    episode = play(EnvConfig(), "human", seed=1, start_state=328)
    replay = replay_from_episode(episode, "human", created=CREATED)
    paths = {save_replay(replay, tmp_path) for _ in range(3)}
    assert len(paths) == 3
    assert not list(tmp_path.glob("*.tmp"))


def test_env_arguments_are_in_the_name(tmp_path):
    episode = play(RAINY, "random", seed=4)
    _, path, _ = round_trip(episode, "random", tmp_path)
    assert path.name.startswith("replay-taxi-v4-is_rainy-true-random-")


def test_list_replays_newest_first_with_errors(tmp_path):
    for seed in (1, 2):
        round_trip(play(EnvConfig(), "random", seed=seed), "random", tmp_path)
    (tmp_path / "zz-broken.json").write_text("{")
    listing = list_replays(tmp_path)
    assert len(listing) == 3
    broken = [item for item in listing if item.replay is None]
    assert len(broken) == 1 and "truncated" in broken[0].error
    assert list_replays(tmp_path / "missing") == []


ASSETS = Path(__file__).resolve().parents[2] / "assets"


@pytest.mark.parametrize("path", sorted(ASSETS.glob("replay-*.json")), ids=lambda p: p.name)
def test_the_readme_examples_still_re_simulate(path):
    """The example replays shipped in assets/ must keep working as the engine changes."""
    replay = load_replay(path, saves=ASSETS)
    assert resimulate(replay).matches
