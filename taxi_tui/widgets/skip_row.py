"""The Learn screen's bottom row: how many episodes ``k`` skips ahead, the rewards, the algorithm
(a change starts the run over: the screen answers ``Select.Changed``), and the skip itself, run in a thread worker this row owns; it posts :class:`SkipRow.Skipped` or
:class:`SkipRow.Failed` from the worker (``post_message`` is thread-safe)."""

from __future__ import annotations

from dataclasses import dataclass

from textual import work
from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.message import Message
from textual.widgets import Input, Label, Select, Static
from textual.worker import Worker, WorkerState, get_current_worker

from taxi_tui.engine.errors import printable
from taxi_tui.engine.fields import ALGORITHM_CHOICES
from taxi_tui.engine.rl.rewards import reward_text
from taxi_tui.widgets.ordered_input import OrderedInput


class SkipRow(Horizontal):
    """The skip field, the rewards field, the algorithm and a note; :meth:`skip` runs ``session.skip`` in a thread."""

    @dataclass
    class Skipped(Message):
        """The skip ended: ``run`` says how many episodes, steps and seconds it took."""

        row: SkipRow
        run: object

        @property
        def control(self) -> SkipRow:
            return self.row

    @dataclass
    class Failed(Message):
        """The skip broke off: ``message`` says why."""

        row: SkipRow
        message: str

        @property
        def control(self) -> SkipRow:
            return self.row

    def __init__(self, session, family: str, *, id: str | None = None) -> None:
        super().__init__(id=id)
        self.session = session
        self.family = family

    def compose(self) -> ComposeResult:
        yield Label("Skip ahead (k):")
        yield OrderedInput("1000", id="skip-episodes", type="integer")
        yield Label(" episodes  Rewards:")
        yield OrderedInput(reward_text(self.family, self.session.config.env.rewards), id="learn-rewards")
        yield Label(" Algorithm (a): ")
        yield Select(ALGORITHM_CHOICES, allow_blank=False, value=self.session.config.algorithm, compact=True,
                     id="learn-algorithm")
        yield Static("", id="skip-note", markup=False)

    @property
    def count(self) -> int:
        """The episodes typed in the skip field (0 when it is no whole number)."""
        try:
            return int(self.query_one("#skip-episodes", Input).value)
        except ValueError:
            return 0

    def show_algorithm(self, algorithm: str) -> None:
        """Show ``algorithm`` chosen (without announcing a change: the screen made it)."""
        select = self.query_one("#learn-algorithm", Select)
        with self.prevent(Select.Changed):
            select.value = algorithm

    def skip(self, count: int) -> None:
        """Run ``count`` more episodes from where the learner stands, in a thread."""
        self._skip(count)

    @work(thread=True, exclusive=True, group="skip", exit_on_error=False)
    def _skip(self, count: int) -> None:
        worker = get_current_worker()
        run = self.session.skip(count, should_stop=lambda: worker.is_cancelled)
        self.post_message(self.Skipped(self, run))

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        if event.worker.group == "skip" and event.state == WorkerState.ERROR:
            self.post_message(self.Failed(self, printable(event.worker.error)[:200]))
