"""The exact optimum of an env worked out in the background: a hidden widget that runs
:func:`~taxi_tui.engine.rl.evaluate.optimum` in a thread worker and posts the result from it
(``post_message`` is thread-safe).

Value iteration is bounded (``MAX_PLANNING_WORK``), but on the UI thread even half a second is a
frozen screen with the keys piling up behind it: a reward typed on the Learn screen once held it
for as long as the optimum took.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from textual import work
from textual.message import Message
from textual.widget import Widget
from textual.worker import get_current_worker

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.evaluate import optimum

if TYPE_CHECKING:
    from taxi_tui.engine.rl.envs import EnvConfig
    from taxi_tui.engine.rl.evaluate import Optimum


class OptimumFinder(Widget):
    """Finds one optimum at a time: asked again before it is done, it answers only the last."""

    DEFAULT_CSS = "OptimumFinder { display: none; }"

    @dataclass
    class Found(Message):
        """The optimum of ``config`` (None when it could not be computed: ``problem`` says why)."""

        finder: OptimumFinder
        config: EnvConfig
        optimum: Optimum | None
        problem: str = ""

        @property
        def control(self) -> OptimumFinder:
            return self.finder

    def __init__(self, *, id: str | None = None) -> None:
        super().__init__(id=id)
        #: The config whose optimum is being computed (None: none is).
        self.finding: EnvConfig | None = None

    def find(self, config: EnvConfig) -> None:
        """Compute the optimum of ``config`` in a thread; :class:`Found` brings it."""
        self.finding = config
        self._find(config)

    @work(thread=True, exclusive=True, group="optimum")
    def _find(self, config: EnvConfig) -> None:
        try:
            found, problem = optimum(config), ""
        except TaxiTuiError as exc:
            found, problem = None, str(exc)
        if not get_current_worker().is_cancelled:
            self.post_message(self.Found(self, config, found, problem))

    def on_optimum_finder_found(self, event: Found) -> None:
        if event.config == self.finding:
            self.finding = None
