"""The drive model without an app: drivers switching mid-episode, stepping back across a switch,
the next episode of the seeded sequence, and the time limit on and off."""

from __future__ import annotations

import pytest

from taxi_tui.engine.rl.agents import DRIVERS
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.session import DriveSession


@pytest.fixture
def session(optimal_qtable) -> DriveSession:
    return DriveSession(EnvConfig(), seed=0, start_state=328, qtable=optimal_qtable)


def test_drivers_switch_mid_episode_and_each_step_records_who_took_it(session):
    session.step(1)
    session.set_driver("random")
    session.agent_step()
    session.set_driver("q")
    session.agent_step()
    assert session.drivers == ("human", "random", "q")
    assert [r.t for r in session.episode.history] == [1, 2, 3]
    assert session.next_driver() == "epsilon" and DRIVERS[0] == "human"


def test_back_across_a_switch_replays_the_agents_same_draws(session):
    session.set_driver("random")
    first = [session.agent_step() for _ in range(3)]
    session.set_driver("human")
    session.step(0)
    assert session.back() and session.back() and session.back()
    assert session.drivers == ("random",)
    session.set_driver("random")
    again = [session.agent_step() for _ in range(2)]
    assert again == first[1:]


def test_back_at_the_start_is_refused(session):
    assert not session.back() and session.drivers == ()


def test_next_episode_uses_the_next_seed_and_forgets_the_drivers(session):
    session.step(1)
    episode = session.next_episode()
    assert session.episode_number == 2 and episode.seed == 1 and session.agent_seed == 1
    assert session.drivers == () and episode.tally.timesteps == 0
    assert episode.start_state != 328 or not episode.start_forced  # the hand-set start is the first's only


def test_time_limit_off_and_on(session):
    assert session.time_limit == 200
    session.set_time_limit(False)
    assert session.time_limit == 0
    session.set_driver("random")
    for _ in range(250):
        if session.episode.done:
            break
        session.agent_step()
    assert not session.episode.truncated
    session.set_time_limit(True)
    assert session.time_limit == 200 and session.next_episode().limit == 200


def test_agents_need_what_they_drive_with():
    bare = DriveSession(EnvConfig(), seed=0)
    assert bare.needs_qtable("q") and not bare.needs_qtable("random")
    with pytest.raises(TaxiTuiError, match="you are driving"):
        bare.agent_step()
    bare.set_driver("q")
    with pytest.raises(TaxiTuiError, match="no Q-table"):
        bare.agent_step()
    with pytest.raises(TaxiTuiError, match="unknown driver"):
        bare.set_driver("robot")
