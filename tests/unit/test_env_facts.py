"""The facts the drive screen's first frame is drawn from before gymnasium loads are the env's own."""

import pytest

from taxi_tui.engine.rl.env_facts import KNOWN_IDS, EnvFacts, known_facts
from taxi_tui.engine.rl.envs import EnvConfig, make_env


@pytest.mark.parametrize("env_id", KNOWN_IDS)
def test_the_known_facts_are_those_of_the_env_gymnasium_makes(env_id):
    config = EnvConfig(env_id)
    env = make_env(config)
    assert known_facts(config) == EnvFacts.of(env)
    assert known_facts(config.with_time_limit(0)) == known_facts(config)  # the limit is no fact of the map


@pytest.mark.parametrize("config", [
    EnvConfig("Taxi-v4", {"is_rainy": True}),  # moves slip: another table
    EnvConfig("Taxi-v4", rewards={"step": 0.0}),  # another reward scale
    EnvConfig("FrozenLake-v1"),
    EnvConfig("Taxi-v99"),  # not registered: making it says so
])
def test_other_envs_are_made_to_be_known(config):
    assert known_facts(config) is None


def test_play_refuses_a_start_state_out_of_range_as_the_env_does(tmp_path):
    from taxi_tui.cli.parser import build_parser
    from taxi_tui.cli.play import settings_from_args
    from taxi_tui.engine.errors import EnvError
    from taxi_tui.engine.rl.envs import decode_state

    with pytest.raises(EnvError) as known:  # no table in the folder: checked on the known facts
        settings_from_args(build_parser("play").parse_args(["play", "--state", "500", "--saves", str(tmp_path)]))
    with pytest.raises(EnvError) as made:
        decode_state(make_env(EnvConfig()), 500)
    assert str(known.value) == str(made.value)
