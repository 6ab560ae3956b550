import gymnasium as gym
import numpy as np
import pytest

from taxi_tui.engine.rl.envs import (
    EnvConfig, GridState, TaxiState, action_mask, action_names, decode_state, describe_state, encode_state,
    is_exact_table, make_env, parse_env_args, start_states,
)
from taxi_tui.engine.errors import EnvError


@pytest.fixture(scope="module")
def taxi():
    return make_env(EnvConfig())


def test_default_is_taxi_v4_with_200_step_limit(taxi):
    assert taxi.spec.id == "Taxi-v4"
    assert EnvConfig().time_limit() == 200
    assert taxi.observation_space.n == 500 and taxi.action_space.n == 6


def test_tutorial_state_328_decodes(taxi):
    assert decode_state(taxi, 328) == TaxiState(3, 1, 2, 0)
    assert encode_state(taxi, (3, 1, 2, 0)) == 328
    assert describe_state(taxi, 328) == "taxi at row 3, col 1; passenger at Y; destination R"


def test_every_taxi_state_round_trips(taxi):
    for s in range(500):
        parts = decode_state(taxi, s)
        assert encode_state(taxi, parts) == s
        assert tuple(parts) == tuple(taxi.unwrapped.decode(s))


@pytest.mark.parametrize(
    "config, shape",
    [
        (EnvConfig("FrozenLake-v1", {"map_name": "4x4"}), (4, 4)),
        (EnvConfig("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}), (8, 8)),
        (EnvConfig("CliffWalking-v1"), (4, 12)),
    ],
)
def test_grid_states_round_trip(config, shape):
    env = make_env(config)
    rows, cols = shape
    assert env.observation_space.n == rows * cols
    for s in range(rows * cols):
        parts = decode_state(env, s)
        assert isinstance(parts, GridState)
        assert 0 <= parts.row < rows and 0 <= parts.col < cols
        assert encode_state(env, parts) == s


def test_taxi_has_300_start_states(taxi):
    starts = start_states(taxi)
    assert len(starts) == 300
    for s in starts:
        t = decode_state(taxi, int(s))
        assert t.passenger < 4 and t.passenger != t.destination


def test_action_mask_agrees_with_taxis_own(taxi):
    for s in range(500):
        assert np.array_equal(action_mask(taxi, s), taxi.unwrapped.action_mask(s))


def test_action_names():
    assert action_names(make_env(EnvConfig())) == ("south", "north", "east", "west", "pickup", "dropoff")
    assert action_names(make_env(EnvConfig("FrozenLake-v1")))[0] == "left"
    assert action_names(make_env(EnvConfig("CliffWalking-v1")))[0] == "up"


def test_env_kwargs_reach_gymnasium():
    env = make_env(EnvConfig(kwargs={"is_rainy": True, "rainy_probability": 0.9}))
    assert env.unwrapped.rainy_probability == 0.9
    assert len(env.unwrapped.P[328][0]) == 3


def test_parse_env_args_types():
    assert parse_env_args(["is_rainy=true", "rainy_probability=0.7", "map_name=8x8", "n=3"]) == {
        "is_rainy": True, "rainy_probability": 0.7, "map_name": "8x8", "n": 3,
    }
    with pytest.raises(EnvError, match="KEY=VALUE"):
        parse_env_args(["oops"])


@pytest.mark.parametrize(
    "config, message",
    [
        (EnvConfig("Taxi-v99"), "unknown environment"),
        (EnvConfig(kwargs={"is_windy": True}), "takes no argument 'is_windy'"),
        (EnvConfig("CartPole-v1"), "not a tabular env"),
    ],
)
def test_bad_envs_are_one_line_errors(config, message):
    with pytest.raises(EnvError, match=message) as info:
        make_env(config)
    assert "\n" not in str(info.value)


def test_tables_must_be_distributions():
    from taxi_tui.engine.rl.envs import _check_table

    with pytest.raises(EnvError, match="between 0 and 1"):  # refused before the env is made
        make_env(EnvConfig(kwargs={"is_rainy": True, "rainy_probability": 1.5}))
    with pytest.raises(EnvError, match="not a distribution"):
        _check_table(EnvConfig(), {0: {0: [(0.5, 0, -1.0, False)]}})
    make_env(EnvConfig(kwargs={"is_rainy": 1}))  # 1 and 0 are fine for a flag


def test_fickle_taxi_is_not_an_exact_table():
    assert is_exact_table(EnvConfig())
    assert is_exact_table(EnvConfig(kwargs={"is_rainy": True}))
    assert not is_exact_table(EnvConfig(kwargs={"fickle_passenger": True}))


def test_decode_out_of_range(taxi):
    with pytest.raises(EnvError, match="out of range"):
        decode_state(taxi, 500)


def test_gymnasium_taxi_v3_is_not_the_default():
    assert gym.spec("Taxi-v4").max_episode_steps == 200


def test_a_table_is_checked_once_per_env_and_a_bad_one_every_time(monkeypatch):
    from taxi_tui.engine.rl import envs

    checked = []
    check = envs._check_table
    monkeypatch.setattr(envs, "_check_table", lambda config, table: (checked.append(config), check(config, table)))
    monkeypatch.setattr(envs, "_TABLES_CHECKED", set())
    config = EnvConfig(kwargs={"is_rainy": True})
    make_env(config)
    make_env(EnvConfig(kwargs={"is_rainy": True}, rewards={"step": 0}))  # the same table: rewards come after
    assert len(checked) == 1

    def refuse(config, table):
        checked.append(config)
        raise EnvError("refused")

    monkeypatch.setattr(envs, "_check_table", refuse)
    for _ in range(2):
        with pytest.raises(EnvError, match="refused"):
            make_env(EnvConfig(kwargs={"is_rainy": False}))
    assert len(checked) == 3  # a table refused is looked at again the next time
