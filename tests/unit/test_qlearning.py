import numpy as np
import pytest

from taxi_tui.engine.rl.agents import choose_action
from taxi_tui.engine.rl.bulk import train_bulk
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.qlearning import PRESETS, StepLearner, TrainConfig, preset, q_update
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.training import pick_trainer, train


def test_update_is_the_tutorials_formula():
    q = np.zeros((3, 2))
    q[1] = [2.0, 5.0]
    old, next_max, new = q_update(q, 0, 1, -1.0, 1, False, alpha=0.1, gamma=0.6)
    assert (old, next_max) == (0.0, 5.0)
    assert new == pytest.approx((1 - 0.1) * 0 + 0.1 * (-1 + 0.6 * 5.0))
    assert q[0, 1] == new


def test_terminated_step_does_not_bootstrap():
    q = np.zeros((2, 1))
    q[1, 0] = 100.0
    _, next_max, new = q_update(q, 0, 0, 20.0, 1, True, alpha=1.0, gamma=0.9)
    assert next_max == 0.0 and new == 20.0


def test_truncated_step_still_bootstraps():
    # The learner passes only `terminated` to the update: a time-limit cut is not an end of the task.
    cfg = TrainConfig(env=EnvConfig(max_steps=1), episodes=1, alpha=Schedule(1.0), gamma=Schedule(1.0),
                      epsilon=Schedule(0.0), q_init=5.0, seed=0)
    learner = StepLearner(cfg)
    update = learner.step()
    assert update.truncated and not update.terminated
    assert update.next_max == 5.0
    assert update.new_q == update.reward + 5.0


def test_ties_are_broken_at_random():
    row = np.array([1.0, 3.0, 3.0, 0.0, 3.0])
    picks = {choose_action(row, 0.0, u)[0] for u in np.linspace(0, 0.999, 30)}
    assert picks == {1, 2, 4}
    assert choose_action(np.array([0.0, 9.0]), 0.0, 0.99) == (1, False)


def test_exploration_covers_all_actions():
    row = np.zeros(6)
    row[2] = 1.0
    explored = {choose_action(row, 0.5, u) for u in np.linspace(0, 0.49, 60)}
    assert {a for a, _ in explored} == set(range(6)) and all(e for _, e in explored)


@pytest.mark.parametrize(
    "schedule, expected",
    [
        (Schedule(0.5), [0.5, 0.5, 0.5, 0.5, 0.5]),
        (Schedule(1.0, "linear", end=0.0), [1.0, 0.75, 0.5, 0.25, 0.0]),
        (Schedule(1.0, "linear", end=0.2, over=3), [1.0, 0.6, 0.2, 0.2, 0.2]),
        (Schedule(1.0, "exp", rate=0.5, end=0.2), [1.0, 0.5, 0.25, 0.2, 0.2]),
        (Schedule(0.1, "exp", rate=0.5, end=0.5), [0.5, 0.5, 0.5, 0.5, 0.5]),  # the floor always holds
    ],
)
def test_schedules(schedule, expected):
    assert np.allclose(schedule.values(5), expected)
    assert Schedule.from_json(schedule.to_json()) == schedule


@pytest.mark.parametrize("episodes", [1, 2, 5, 3000])
def test_linear_over_the_whole_run_is_linear_without_a_length(episodes):
    """``linear:END:N`` with N the run's length is ``linear:END``: both end at END on the last episode."""
    whole = Schedule.parse(1.0, "linear:0")
    explicit = Schedule.parse(1.0, f"linear:0:{episodes}")
    assert np.array_equal(explicit.values(episodes), whole.values(episodes))
    if episodes > 1:
        assert whole.values(episodes)[-1] == 0.0


def test_linear_over_n_reaches_its_end_at_episode_n():
    values = Schedule.parse(1.0, "linear:0.1:10").values(20)
    assert values[9] == pytest.approx(0.1) and values[8] > 0.1 and np.all(values[9:] == values[9])


def test_schedule_parse():
    assert Schedule.parse(0.9, "linear:0.1:500") == Schedule(0.9, "linear", end=0.1, over=500)
    assert Schedule.parse(0.9, "exp:0.99:0.05") == Schedule(0.9, "exp", rate=0.99, end=0.05)
    assert Schedule.parse(0.9, None) == Schedule(0.9)
    for bad in ("cosine:1", "linear", "exp:x", "exp:2", "linear:0:nan", "linear:0:inf", "linear:0:1.9", "exp:0.9:nan"):
        with pytest.raises(TaxiTuiError):
            Schedule.parse(0.9, bad)


def test_config_validation():
    with pytest.raises(TaxiTuiError, match="alpha"):
        TrainConfig(alpha=Schedule(1.5))
    with pytest.raises(TaxiTuiError, match="episodes"):
        TrainConfig(episodes=0)
    with pytest.raises(TaxiTuiError, match="unknown preset"):
        preset("nope")


def test_tutorial_preset_is_the_tutorials():
    cfg = PRESETS["tutorial"]
    assert (cfg.alpha.start, cfg.gamma.start, cfg.epsilon.start, cfg.episodes, cfg.q_init) == (0.1, 0.6, 0.1, 100_000, 0.0)
    assert cfg.env.id == "Taxi-v4"


def test_config_json_round_trip():
    cfg = preset("fast", seed=4)
    assert TrainConfig.from_json(cfg.to_json()) == cfg


@pytest.mark.parametrize(
    "env",
    [
        EnvConfig(),
        EnvConfig(kwargs={"is_rainy": True}),
        EnvConfig("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}),
        EnvConfig("CliffWalking-v1"),
    ],
    ids=["taxi", "rainy", "frozenlake8x8", "cliff"],
)
def test_both_trainers_give_the_same_q_table_exactly(env):
    cfg = TrainConfig(env=env, episodes=150, alpha=Schedule(0.5, "exp", rate=0.99, end=0.1), gamma=Schedule(0.9),
                      epsilon=Schedule(1.0, "linear", end=0.05), q_init=1.0, seed=11)
    bulk = train_bulk(cfg)
    step = StepLearner(cfg).train()
    assert np.array_equal(bulk.q, step.q)
    assert np.array_equal(bulk.steps, step.steps)
    assert np.array_equal(bulk.returns, step.returns)
    assert np.array_equal(bulk.penalties, step.penalties)
    assert bulk.env_steps == step.env_steps == int(step.steps.sum())


@pytest.mark.parametrize("max_steps", [7, 0], ids=["7-step-limit", "no-limit"])
def test_both_trainers_agree_under_any_time_limit(max_steps):
    cfg = TrainConfig(env=EnvConfig(max_steps=max_steps), episodes=40, alpha=Schedule(0.5), gamma=Schedule(0.9),
                      epsilon=Schedule(1.0, "linear", end=0.05), seed=3)
    bulk, step = train_bulk(cfg), StepLearner(cfg).train()
    assert np.array_equal(bulk.q, step.q) and np.array_equal(bulk.steps, step.steps)
    if max_steps:
        assert bulk.steps.max() <= max_steps
    else:
        assert bulk.steps.max() > 200  # nothing cut the random walks short


def test_both_trainers_give_the_same_table_under_the_default_preset():
    # A tenth of the preset's run: the two agree bit for bit at every step, so a longer run adds
    # time, not evidence (the preset's full result is measured by `taxi-tui bench`).
    cfg = preset("fast", seed=2, episodes=100)
    bulk, step = train_bulk(cfg), StepLearner(cfg).train()
    assert np.array_equal(bulk.q, step.q)


def test_step_learner_reports_each_update():
    learner = StepLearner(preset("tutorial", episodes=2, seed=0))
    first = learner.step()
    assert first.episode == 0 and first.t == 1
    assert first.old_q == 0.0
    assert first.new_q == learner.q[first.state, first.action]
    assert first.alpha == 0.1 and first.gamma == 0.6 and first.epsilon == 0.1


def test_fickle_passenger_trains_step_by_step():
    cfg = preset("tutorial", episodes=30, seed=0, env=EnvConfig(kwargs={"fickle_passenger": True}))
    assert pick_trainer(cfg) == "step"
    with pytest.raises(TaxiTuiError, match="outside its table P"):
        train_bulk(cfg)
    result = train(cfg)
    assert result.trainer == "step" and result.episodes_done == 30


def test_progress_and_cancel():
    seen = []
    train(preset("tutorial", episodes=20_000, seed=0), on_progress=seen.append)
    assert seen and seen[-1].episodes_done == 20_000
    assert all(b.episodes_done >= a.episodes_done for a, b in zip(seen, seen[1:]))
    # at most about ten reports a second (and the final one)
    assert len(seen) <= seen[-1].seconds / 0.1 + 2
    step_seen = []
    train(preset("tutorial", episodes=100, seed=0), trainer="step", on_progress=step_seen.append)
    assert step_seen[-1].episodes_done == 100 and len(step_seen) <= step_seen[-1].seconds / 0.1 + 2
    calls = iter(range(100))
    cancelled = train(preset("tutorial", seed=0), should_stop=lambda: next(calls) >= 2)
    assert cancelled.cancelled and 0 < cancelled.episodes_done < 100_000
    assert len(cancelled.steps) == cancelled.episodes_done


def test_same_seed_same_result_and_seedless_runs_get_a_seed():
    a, b = train(preset("fast", seed=5)), train(preset("fast", seed=5))
    assert np.array_equal(a.q, b.q)
    assert train(preset("fast", episodes=10)).config.seed is not None
