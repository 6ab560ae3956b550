"""The one owner of "train, evaluate, save" in the background: a hidden widget that runs the engine's
pipeline (:func:`~taxi_tui.engine.training.train_and_save`) in a thread worker and posts what
happens as messages, from the worker thread (``post_message`` is thread-safe).

The Train panel and the drive screen's "train on the spot" both use it, so a run that fails (a
project error, or anything unexpected) is reported the same way: one :class:`TrainRunner.Failed`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from textual import work
from textual.message import Message
from textual.widget import Widget
from textual.worker import Worker, WorkerState, get_current_worker

from taxi_tui.engine.errors import TaxiTuiError, printable

if TYPE_CHECKING:  # the trainer is loaded by the worker that trains, not to draw the first frame
    from taxi_tui.engine.rl.qlearning import Progress, TrainConfig


@dataclass
class RunMessage(Message):
    """A message about run number ``run`` of a :class:`TrainRunner`."""

    runner: TrainRunner
    run: int

    @property
    def control(self) -> TrainRunner:
        return self.runner


class TrainRunner(Widget):
    """Runs one training at a time; a new :meth:`start` makes the messages of the older run stop."""

    DEFAULT_CSS = "TrainRunner { display: none; }"

    @dataclass
    class OptimumKnown(RunMessage):
        """The exact optimum's mean return for the run's env (asked for with ``optimum=True``)."""

        value: float

    @dataclass
    class Progressed(RunMessage):
        """The run went on (about ten times a second)."""

        progress: Progress

    @dataclass
    class Trained(RunMessage):
        """The run ended with a table (finished or cancelled); ``problem`` says why it was not saved."""

        trained: object
        problem: str | None

    @dataclass
    class Failed(RunMessage):
        """The run could not train: ``message`` says why."""

        message: str

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.run = 0
        #: The last run that has said its last word (Trained or Failed).
        self._ended = 0
        self._worker: Worker | None = None

    @property
    def running(self) -> bool:
        # Not the worker's own state: that turns to SUCCESS after its last message is posted, and no
        # message says so to the widgets around (Worker.StateChanged does not bubble), so a panel
        # that read it when Trained arrived could keep its Start button disabled for good.
        return self.run != self._ended

    def start(self, config: TrainConfig, saves: Path, *, trainer: str = "auto", optimum: bool = False) -> int:
        """Train ``config`` into ``saves`` in a thread; returns the run's number."""
        self.run += 1
        self._worker = self._train(config, Path(saves), trainer, optimum, self.run)
        return self.run

    def cancel(self) -> None:
        """Ask the run to stop (it still ends with :class:`Trained`, marked cancelled)."""
        if self._worker is not None:
            self._worker.cancel()

    def _post(self, message: RunMessage) -> None:
        if message.run == self.run:  # an older run's news is no news
            if isinstance(message, (self.Trained, self.Failed)):
                self._ended = message.run
            self.post_message(message)

    @work(thread=True, exclusive=True, group="train-runner", exit_on_error=False)
    def _train(self, config: TrainConfig, saves: Path, trainer: str, optimum: bool, run: int) -> None:
        from taxi_tui.engine.rl.evaluate import optimum as optimum_of
        from taxi_tui.engine.training import NotSaved, train_and_save

        worker = get_current_worker()
        problem = None
        try:
            if optimum:
                value = optimum_of(config.env).mean_return
                self._post(self.OptimumKnown(self, run, value))
            trained = train_and_save(config, saves, trainer=trainer, should_stop=lambda: worker.is_cancelled,
                                     on_progress=lambda p: self._post(self.Progressed(self, run, p)))
        except NotSaved as exc:
            trained, problem = exc.trained, str(exc)
        except TaxiTuiError as exc:
            self._post(self.Failed(self, run, str(exc)))
            return
        self._post(self.Trained(self, run, trained, problem))

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        # Not a project error (those are caught): still one message, never a silent "training 0%".
        if event.state == WorkerState.ERROR and event.worker is self._worker:
            error = event.worker.error
            self._post(self.Failed(self, self.run, f"{type(error).__name__}: {printable(error)[:200]}"))
