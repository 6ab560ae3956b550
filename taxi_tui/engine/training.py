"""Training: pick a trainer, then the one pipeline every caller uses, train -> evaluate -> save.

``taxi-tui train``, the Train screen and the drive screen's training on the spot all call
:func:`train_and_save`, so they agree on what a run saves and on what each failure means.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

from taxi_tui import __version__
from taxi_tui.engine.rl.envs import is_exact_table, make_env
from taxi_tui.engine.errors import SaveError, TaxiTuiError
from taxi_tui.engine.rl.evaluate import Summary, summarise
from taxi_tui.engine.rl.model import Model, compile_model
from taxi_tui.engine.rl.qlearning import Curves, ProgressFn, StepLearner, StopFn, TrainConfig, TrainResult
from taxi_tui.engine.files.saves import qtable_path
from taxi_tui.engine.files.storage import QTable, TableMeta, save_qtable
from taxi_tui.engine.teaching.class_db import class_figures, record_in_class

TRAINERS = ("auto", "bulk", "step")
#: Greedy evaluation episodes after training (the summary every saved table carries).
EVAL_EPISODES = 100
#: How many times a run measures its greedy policy's return (the learning curve that shows learning).
GREEDY_POINTS = 50


def greedy_every(config: TrainConfig, points: int = GREEDY_POINTS) -> int:
    """Episodes between two measures of the greedy policy, for about ``points`` of them (0: none)."""
    return 0 if points <= 0 else max(1, -(-config.episodes // points))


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
    greedy_points: int = 0,
    model: Model | None = None,
) -> TrainResult:
    """Train a Q-table with the chosen trainer (see :func:`pick_trainer`); with ``greedy_points``,
    the greedy policy's exact return is measured that many times along the run (on ``model``,
    ``config``'s compiled model, when the caller has it). A config without a seed gets a fresh
    one: the result's config has it."""
    every = greedy_every(config, greedy_points) if is_exact_table(config.env) else 0
    if pick_trainer(config, trainer) == "bulk":
        from taxi_tui.engine.rl.bulk import train_bulk  # imports numba: only when a bulk run starts

        return train_bulk(config, on_progress, should_stop, model=model, greedy_every=every)
    return StepLearner(config, model=model).train(on_progress, should_stop, greedy_every=every)


@dataclass(frozen=True, eq=False)
class TrainedTable:
    """A finished (or cancelled) run: the table with its header and curves, and the run itself.

    ``table.path`` is where it was saved (None when it could not be, see :class:`NotSaved`).
    """

    table: QTable
    result: TrainResult

    @property
    def path(self) -> Path | None:
        return self.table.path

    @property
    def summary(self) -> Summary | None:
        return self.table.meta.summary

    @property
    def curves(self) -> Curves:
        return self.result.curves


class NotSaved(SaveError):
    """The run trained and was evaluated, but its file could not be written.

    ``trained`` holds the unsaved table, for callers that can still use it (the app drives with it).
    """

    def __init__(self, message: str, trained: TrainedTable) -> None:
        super().__init__(message)
        self.trained = trained


def training_meta(result: TrainResult, summary: Summary | None) -> TableMeta:
    """The header of a run's saved table."""
    return TableMeta(
        env=result.config.env, train=result.config, episodes=result.episodes_done, trainer=result.trainer,
        env_steps=result.env_steps, training_seconds=result.seconds, cancelled=result.cancelled,
        planning_updates=None if result.planning is None else result.planning.updates,
        taxi_tui_version=__version__, summary=summary,
    )


def train_and_save(
    config: TrainConfig,
    folder: Path,
    *,
    trainer: str = "auto",
    on_progress: ProgressFn | None = None,
    should_stop: StopFn | None = None,
    eval_episodes: int = EVAL_EPISODES,
    path: Path | None = None,
    model: Model | None = None,
) -> TrainedTable:
    """Train ``config``, evaluate the greedy policy, and save the table with its curves.

    The file goes to ``path`` when given (replacing it), else to a new name in ``folder``. A
    cancelled run (``should_stop``) is evaluated and saved too, marked as cancelled in its header
    and its name. With ``eval_episodes`` 0 the table is saved without a summary. The env is made
    once and its model compiled once (or ``model`` used): training, evaluation and the optimum
    share them.

    Raises:
        TaxiTuiError: when the config cannot train or the table cannot be evaluated (nothing saved).
        NotSaved: when only the writing failed; it carries the trained table.
    """
    pick_trainer(config, trainer)  # an unknown trainer is refused before the env is made
    env = make_env(config.env)
    try:
        model = model or compile_model(env)
        result = train(config, trainer=trainer, on_progress=on_progress, should_stop=should_stop,
                       greedy_points=GREEDY_POINTS, model=model)
        summary = summarise(config.env, result.q, eval_episodes, model, env) if eval_episodes else None
    finally:
        env.close()
    config = result.config  # with the seed the trainer drew, when it was given none
    if summary is not None and not result.cancelled:
        record_in_class(class_figures(result, summary))
    meta = training_meta(result, summary)
    table = QTable(result.q, meta, None, result.curves, result.tables)
    label = (config.preset or "custom") + ("-cancelled" if result.cancelled else "")
    target = Path(path) if path is not None else qtable_path(folder, config.env, label, config.seed)
    try:
        saved = save_qtable(target, result.q, meta, overwrite=path is not None, curves=result.curves,
                            tables=result.tables)
    except SaveError as exc:
        raise NotSaved(str(exc), TrainedTable(table, result)) from None
    return TrainedTable(replace(table, path=saved), result)
