"""Training a Q-table on the spot, for a Q-agent asked to drive when the saves folder has none.

Runs in a thread worker (like Textual's ``guide/workers/weather05.py``): progress about ten times a
second, cancelled with the screen. numba is imported here, lazily, and only if the bulk trainer runs.
"""

from __future__ import annotations

from pathlib import Path

from textual import work
from textual.worker import get_current_worker

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.storage import QTable


class TrainsQTable:
    """A screen mixin. The screen provides ``session`` (a DriveSession), ``saves``, ``autoplay``,
    ``train_if_missing``, ``_training``, ``playing``, ``_show()`` and ``_show_status(note)``."""

    def start_training(self) -> None:
        if self._training:
            return
        if not self.train_if_missing:
            self.notify("No Q-table for this env: run taxi-tui train first.", severity="warning")
            return
        self._training = True
        self.notify(
            f"No Q-table for {self.session.config.id} in {self.saves}: training one now (fast preset).",
            title="Q-agent", timeout=4,
        )
        self._show_status(note="training 0%")
        self.train_qtable()

    @work(thread=True, exclusive=True, group="train", exit_on_error=False)
    def train_qtable(self) -> None:
        """Train with the default preset in a thread, save the table, then hand it to the agent."""
        worker = get_current_worker()
        from taxi_tui.engine.qlearning import DEFAULT_PRESET, preset
        from taxi_tui.engine.storage import load_qtable
        from taxi_tui.engine.training import train

        s = self.session
        try:
            config = preset(DEFAULT_PRESET, env=s.config, seed=s.seed)
            result = train(
                config,
                on_progress=lambda p: self.app.call_from_thread(self._show_status, f"training {p.fraction:.0%}"),
                should_stop=lambda: worker.is_cancelled,
            )
            if result.cancelled or worker.is_cancelled:
                return
            path = _save_training(result, self.saves)
            qtable = load_qtable(path)
        except (TaxiTuiError, OSError) as exc:
            self.app.call_from_thread(self._training_failed, str(exc))
            return
        self.app.call_from_thread(self._trained, qtable)

    def _training_failed(self, message: str) -> None:
        self._training = False
        self._show_status(note="")
        self.notify(f"Training failed: {message}", severity="error")

    def _trained(self, qtable: QTable) -> None:
        self._training = False
        self.session.set_qtable(qtable)
        self.notify(f"Trained and saved {qtable.path}", title="Q-agent", timeout=4)
        self._show_status(note="")
        self._show()
        if self.autoplay and self.session.driver != "human":
            self.playing = True


def _save_training(result, folder: Path) -> Path:
    """Save a training run with its evaluation summary (the summary is skipped if it cannot be made)."""
    from taxi_tui.engine.summary import save_training, summarise

    try:
        summary = summarise(result)
    except TaxiTuiError:
        summary = None
    return save_training(result, folder, summary)
