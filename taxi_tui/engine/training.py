"""One entry point for both trainers."""

from __future__ import annotations

from taxi_tui.engine.envs import is_exact_table
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.qlearning import ProgressFn, StepLearner, StopFn, TrainConfig, TrainResult

TRAINERS = ("auto", "bulk", "step")


def pick_trainer(config: TrainConfig, trainer: str = "auto") -> str:
    """``bulk`` when the env's table holds all its dynamics, else ``step``; or what was asked."""
    if trainer not in TRAINERS:
        raise TaxiTuiError(f"unknown trainer {trainer!r} (use {', '.join(TRAINERS)})")
    if trainer == "auto":
        return "bulk" if is_exact_table(config.env) else "step"
    return trainer


def train(
    config: TrainConfig,
    trainer: str = "auto",
    on_progress: ProgressFn | None = None,
    should_stop: StopFn | None = None,
) -> TrainResult:
    """Train a Q-table with the chosen trainer (see :func:`pick_trainer`)."""
    if pick_trainer(config, trainer) == "bulk":
        from taxi_tui.engine.bulk import train_bulk

        return train_bulk(config, on_progress, should_stop)
    return StepLearner(config).train(on_progress, should_stop)
