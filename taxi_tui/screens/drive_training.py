"""Training a table on the spot, for a Q-agent handed the wheel with no table for its env: the drive
screen's part that trains (a mixin: its own concern, kept out of the screen's class).

The host screen gives ``session``, ``saves``, ``train_if_missing``, ``autoplay``, ``board``,
``_show_status`` and ``_changed``; the runner's widget is mounted when it first trains.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # loaded with the runner, when it first trains (not for the first frame)
    from taxi_tui.widgets.train_runner import TrainRunner


class SpotTraining:
    """Train a table with the env's default preset in a worker, and drive with it when it is done."""

    _training = False

    def start_training(self) -> None:
        """Train a table with the default preset on the spot, for a Q-agent asked to drive."""
        from taxi_tui.engine.rl.qlearning import default_config

        if self._training:
            return
        if not self.train_if_missing:
            self.notify("No Q-table for this env: run taxi-tui train first.", severity="warning")
            return
        self._training = True
        s, config = self.session, default_config(self.session.config, seed=self.session.seed)
        self.notify(f"No Q-table for {s.config.id} in {self.saves}: training one now (preset {config.preset}).",
                    title="Q-agent", timeout=4)
        self._show_status(note="training 0%")
        self._train_runner().start(config, self.saves)

    def _train_runner(self) -> TrainRunner:
        """The screen's training runner, mounted when first needed: most drives never train on the
        spot, and the first frame need not wait for it (its module and its widget)."""
        from taxi_tui.widgets.train_runner import TrainRunner

        runner = next(iter(self.query(TrainRunner)), None)
        if runner is None:
            runner = TrainRunner()
            self.mount(runner)
        return runner

    # The runner's messages, by name: the runner's class is loaded with it (see _train_runner).
    def on_train_runner_progressed(self, event: TrainRunner.Progressed) -> None:
        self._show_status(f"training {event.progress.fraction:.0%}")

    def on_train_runner_failed(self, event: TrainRunner.Failed) -> None:
        self._training = False
        self._show_status(note="")
        self.notify(f"Training failed: {event.message}", severity="error")

    def on_train_runner_trained(self, event: TrainRunner.Trained) -> None:
        from taxi_tui.engine.files.saves import describe_table

        note = f" (not saved: {event.problem})" if event.problem else ""
        self._training = False
        self.session.set_qtable(event.trained.table)
        self.notify(f"Trained {describe_table(event.trained.table)}{note}", title="Q-agent", timeout=6,
                    severity="warning" if note else "information")
        self._show_status(note="")
        self._changed()
        if self.autoplay and self.session.driver != "human":
            self.board.playing = True
