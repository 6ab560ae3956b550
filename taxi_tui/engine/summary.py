"""What a finished training run is worth: greedy evaluation, optimality, and its saved header."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from taxi_tui import __version__
from taxi_tui.engine.agents import GreedyAgent
from taxi_tui.engine.envs import EnvConfig, make_env, penalty_reward
from taxi_tui.engine.evaluate import evaluate, optimality, value_iteration
from taxi_tui.engine.model import Model, compile_model
from taxi_tui.engine.qlearning import TrainResult
from taxi_tui.engine.storage import qtable_path, save_qtable


def env_model(config: EnvConfig) -> Model:
    """The compiled model of ``config``'s env."""
    env = make_env(config)
    try:
        return compile_model(env)
    finally:
        env.close()


def summarise(result: TrainResult, episodes: int = 100, model: Model | None = None) -> dict[str, Any]:
    """Greedy evaluation over ``episodes`` seeded episodes, plus optimality where it is defined."""
    config = result.config.env
    model = model or env_model(config)
    greedy = evaluate(config, lambda _seed: GreedyAgent(result.q), episodes, seed=10_000, name="q")
    optimum = value_iteration(model, config.time_limit())
    opt = optimality(model, result.q, optimum, penalty_reward(config.id))
    return {
        "greedy": greedy.to_json(),
        "optimum": optimum.to_json(),
        "optimality": None if opt is None else opt.to_json(),
    }


def training_meta(result: TrainResult, summary: dict[str, Any] | None = None) -> dict[str, Any]:
    """The ``meta`` header of a saved Q-table."""
    cfg = result.config
    return {
        "env": cfg.env.to_json(),
        "train": cfg.to_json(),
        "hyperparameters": {
            "alpha": cfg.alpha.describe(),
            "gamma": cfg.gamma.describe(),
            "epsilon": cfg.epsilon.describe(),
            "q_init": cfg.q_init,
        },
        "episodes": result.episodes_done,
        "seed": cfg.seed,
        "trainer": result.trainer,
        "env_steps": result.env_steps,
        "training_seconds": result.seconds,
        "cancelled": result.cancelled,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "taxi_tui_version": __version__,
        "evaluation": summary,
    }


def save_training(result: TrainResult, folder: Path, summary: dict[str, Any] | None = None,
                  path: Path | None = None) -> Path:
    """Save a run's Q-table with its header; returns the path written."""
    meta = training_meta(result, summary)
    if path:
        return save_qtable(Path(path), result.q, meta)
    label = result.config.preset or "custom"
    target = qtable_path(Path(folder), result.config.env, label, result.config.seed)
    return save_qtable(target, result.q, meta, overwrite=False)
