"""The hardening tests' fixtures: a good table and a good replay to copy and spoil."""

from __future__ import annotations

import pytest


@pytest.fixture(scope="session")
def good_table(optimal_qtable):
    """A valid Taxi-v4 table (the exact optimum) to copy and spoil."""
    return optimal_qtable


@pytest.fixture(scope="session")
def good_replay_json(tmp_path_factory):
    """A valid replay's JSON (a random agent's short episode), to copy and spoil."""
    from taxi_tui.engine.rl.envs import EnvConfig
    from taxi_tui.engine.session import DriveSession

    session = DriveSession(EnvConfig(), 5, driver="random")
    for _ in range(12):
        if session.episode.done:
            break
        session.agent_step()
    from taxi_tui.engine.files.replay import replay_from_episode, replay_to_json

    return replay_to_json(replay_from_episode(session.episode, "random", agent_seed=5))
