"""SVG snapshots of the replay viewer at a fixed size: seeded episodes, fixed dates, no clocks."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from helpers import viewer_app

from taxi_tui.engine.rl.agents import GreedyAgent, make_agent
from taxi_tui.engine.rl.envs import EnvConfig, make_env
from taxi_tui.engine.rl.episode import Episode
from taxi_tui.engine.rl.evaluate import value_iteration
from taxi_tui.engine.rl.model import compile_model
from taxi_tui.engine.files.replay import load_replay, replay_from_episode, resimulate, save_replay
from taxi_tui.engine.files.storage import load_qtable, save_qtable


SIZE = (130, 42)
CREATED = "2025-01-02T03:04:05+00:00"


def optimal_q_replay(folder: Path):
    """The greedy agent of Taxi-v4's exact optimal Q from state 328, saved beside its Q-table."""
    config = EnvConfig()
    q = value_iteration(compile_model(make_env(config)), config.time_limit()).q
    qtable = load_qtable(save_qtable(folder / "qtable-optimal.npz", q, {"env": config.to_json()}))
    episode = Episode(config, seed=0, start_state=328)
    agent = GreedyAgent(qtable.q)
    while not episode.done:
        episode.step(agent.act(episode.state))
    return load_replay(save_replay(replay_from_episode(episode, "q", qtable, created=CREATED), folder), saves=folder)


def test_viewer_mid_episode(snap_compare, tmp_path):
    replay = optimal_q_replay(tmp_path)
    # Five steps in: the taxi has just picked the passenger up at Y.
    assert snap_compare(viewer_app(replay, resimulate(replay), tmp_path), press=["n"] * 5, terminal_size=SIZE)


def test_viewer_at_the_first_difference(snap_compare, tmp_path):
    episode = Episode(EnvConfig("Taxi-v4", {"is_rainy": True}), seed=4)
    agent = make_agent("random", episode.n_actions, None, 4)
    while not episode.done:
        episode.step(agent.act(episode.state))
    replay = replay_from_episode(episode, "random", created=CREATED)
    # The start pinned by hand, another seed: the rain falls differently from some step on.
    changed = replace(replay, seed=replay.seed + 1, start_forced=True)
    assert snap_compare(viewer_app(changed, resimulate(changed), tmp_path), press=["x"], terminal_size=SIZE)
