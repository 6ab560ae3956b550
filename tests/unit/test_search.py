from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.search import SearchSpace, rank, run_search


def test_grid_covers_every_combination():
    space = SearchSpace(alphas=(0.1, 1.0), gammas=(0.6, 0.9), epsilons=(0.1,), epsilon_decays=("constant", "linear:0"))
    assert len(space.configs()) == 8


def test_search_ranks_by_reward_per_timestep_in_process():
    progress = []
    space = SearchSpace(episodes=1500, alphas=(0.05, 1.0), gammas=(0.9,), epsilons=(1.0,),
                        epsilon_decays=("linear:0",), seeds=2)
    rows = run_search(space, workers=1, on_progress=lambda d, t: progress.append((d, t)))
    assert progress[-1] == (4, 4)
    assert [r.config.alpha.start for r in rows] == [1.0, 0.05]
    assert rows == rank(list(reversed(rows)))
    best = rows[0]
    assert best.seeds == 2 and best.optimal_share > rows[1].optimal_share
    assert 0.5 < best.reward_per_move <= 7.93 / 13.07 + 1e-9
    assert best.to_json()["alpha"] == "1"


def test_search_uses_worker_processes_and_stochastic_envs():
    space = SearchSpace(env=EnvConfig(kwargs={"is_rainy": True}), episodes=300, alphas=(0.5,), gammas=(0.9,),
                        epsilons=(0.2,), seeds=2)
    rows = run_search(space, workers=2)
    assert len(rows) == 1 and rows[0].seeds == 2
    assert rows[0].optimal_share is None  # no sweep on a stochastic env: sampled evaluation instead
