"""The grid and every panel together, fed one :class:`BoardFrame` at a time.

The drive screen and the replay viewer both show a ``Dashboard``; they own the engine objects and
build frames with :meth:`BoardFrame.of`.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
import numpy as np
from textual.app import ComposeResult
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.reactive import reactive
from textual.widget import Widget

from taxi_tui.engine.envs import GridState, TaxiState, action_mask, action_names, decode_state, family_of
from taxi_tui.engine.episode import StepRecord, Tally
from taxi_tui.widgets.banner import EpisodeBanner
from taxi_tui.engine.grid_map import DIRECTIONS, GridMap
from taxi_tui.widgets.legend import GridLegend
from taxi_tui.widgets.q_values import QValues
from taxi_tui.widgets.reward_table import Outcome, RewardTable, outcomes_of
from taxi_tui.widgets.state_panel import StatePanel
from taxi_tui.widgets.stats import StatsPanel
from taxi_tui.widgets.taxi_grid import TaxiGrid


@dataclass(frozen=True)
class BoardFrame:
    """Everything the dashboard shows for one moment of an episode."""

    state: int
    decoded: TaxiState | GridState
    mask: tuple[int, ...]
    outcomes: tuple[tuple[Outcome, ...], ...]
    tally: Tally
    last: StepRecord | None
    episode: int
    q_values: tuple[float, ...] | None

    @classmethod
    def of(
        cls,
        env: gym.Env,
        state: int,
        tally: Tally,
        last: StepRecord | None,
        episode: int,
        q: np.ndarray | None = None,
    ) -> BoardFrame:
        """The frame of ``env`` in ``state`` after ``last`` (None at the start); ``episode`` is 1-based."""
        return cls(
            state=int(state),
            decoded=decode_state(env, state),
            mask=tuple(int(b) for b in action_mask(env, state)),
            outcomes=outcomes_of(env.unwrapped.P, state),
            tally=tally,
            last=last,
            episode=episode,
            q_values=None if q is None else tuple(float(v) for v in q[state]),
        )


class Dashboard(Widget):
    """The grid (with its legend and the end-of-episode banner) beside the four panels."""

    DEFAULT_CSS = """
    Dashboard {
        layout: horizontal;
        height: 1fr;
        #grid-column { width: 1fr; height: 1fr; }
        #panels { width: auto; height: 1fr; scrollbar-size-vertical: 1; }
        #panels > Horizontal { width: auto; height: auto; }
        .panel-column { width: 37; height: auto; }
        &.-narrow #panels > Horizontal { layout: vertical; }
        &.-short GridLegend { display: none; }
    }
    """

    # The dashboard itself draws nothing: repainting it would repaint every child on every step.
    frame: reactive[BoardFrame | None] = reactive(None, always_update=True, repaint=False)

    def __init__(self, env: gym.Env, frame: BoardFrame | None = None, **kwargs) -> None:
        super().__init__(**kwargs)
        self.family = family_of(env.spec.id if env.spec else "")
        self.names = action_names(env)
        self.grid_map = GridMap.from_env(env)
        self.set_reactive(Dashboard.frame, frame)

    def compose(self) -> ComposeResult:
        with Vertical(id="grid-column"):
            yield TaxiGrid(self.grid_map, id="grid")
            yield GridLegend(self.family, id="legend")
            yield EpisodeBanner(self.family, id="banner")
        with VerticalScroll(id="panels", can_focus=False):
            with Horizontal():
                with Vertical(classes="panel-column"):
                    yield StatsPanel(self.names, id="stats")
                    yield StatePanel(self.names, id="state")
                with Vertical(classes="panel-column"):
                    yield QValues(self.names, id="q-values")
                    yield RewardTable(self.names, id="reward-table")

    def on_mount(self) -> None:
        self._grid = self.query_one(TaxiGrid)
        self._banner = self.query_one(EpisodeBanner)
        self._stats = self.query_one(StatsPanel)
        self._state = self.query_one(StatePanel)
        self._q = self.query_one(QValues)
        self._table = self.query_one(RewardTable)
        # Choose the layout before the first frame (from the terminal's size; on_resize corrects it),
        # so the app does not start in the wrong one.
        self._fit_layout(self.app.size.width, self.app.size.height - 3)
        self._show(self.frame)

    def watch_frame(self, frame: BoardFrame | None) -> None:
        if self.is_mounted:
            self._show(frame)

    def on_resize(self) -> None:
        self._fit_layout(self.size.width, self.size.height)

    def _fit_layout(self, width: int, height: int) -> None:
        # One column of panels when they fit in height (the grid gets more room) or when the
        # terminal is narrow; else two columns side by side.
        self.set_class(height >= 36 or width < 110, "-narrow")
        # The legend is in the help screen too: give its lines to the grid when space is short.
        self.set_class(height < 30, "-short")

    def describe_q(self, source: str, missing: str | None = None) -> None:
        """Say where the Q-values come from (under the panel), or why there are none."""
        q = self.query_one(QValues)
        if missing is not None:
            q.missing = missing
        if str(q.border_subtitle or "") != source:
            q.border_subtitle = source

    def _show(self, frame: BoardFrame | None) -> None:
        if frame is None:
            return
        last = frame.last
        grid = self._grid
        grid.position = frame.decoded
        grid.bump = DIRECTIONS.get(self.names[last.action]) if last is not None and last.bump else None
        grid.penalty = bool(last is not None and last.penalty)
        grid.done = bool(last is not None and (last.terminated or last.truncated))
        self._banner.last = last
        stats = self._stats
        stats.tally, stats.last, stats.episode = frame.tally, last, frame.episode
        state = self._state
        state.state, state.decoded, state.mask = frame.state, frame.decoded, frame.mask
        q = self._q
        q.values, q.mask, q.state = frame.q_values, frame.mask, frame.state
        title = f"Q-values of state {frame.state}"
        if q.border_title != title:
            q.border_title = title
        table = self._table
        table.state, table.outcomes = frame.state, frame.outcomes
