"""The grid and the learning panels together, fed one :class:`LearnFrame` at a time.

The Learn screen and the lesson's learning pages both show a ``LearnView``; they own the
:class:`~taxi_tui.engine.rl.learning.LearnSession` and build frames with :meth:`LearnFrame.of`.
"""

from __future__ import annotations

from dataclasses import dataclass

import gymnasium as gym
from textual.app import ComposeResult
from textual.containers import Vertical, VerticalScroll
from textual.reactive import reactive
from textual.widget import Widget

from taxi_tui.engine.rl.algorithms import DEFAULT_ALGORITHM
from taxi_tui.engine.rl.envs import GridState, TaxiState, action_mask, action_names, decode_state, family_of, penalty_names
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.rl.qlearning import Update
from taxi_tui.engine.teaching.code_view import CodeFrame, code_frame
from taxi_tui.widgets.code_panel import CodePanel
from taxi_tui.widgets.learn_panels import LearnStats, UpdatePanel
from taxi_tui.widgets.legend import GridLegend
from taxi_tui.widgets.map_layer import MapView
from taxi_tui.widgets.map_legend import MapLegend
from taxi_tui.widgets.q_values import QValues
from taxi_tui.widgets.taxi_grid import TaxiGrid, minimum_size


@dataclass(frozen=True)
class LearnFrame:
    """Everything a learn view shows for one moment of learning."""

    position: TaxiState | GridState
    penalty: bool
    done: bool
    updates: tuple[Update, ...]
    episode: int
    episodes: int
    step: int
    schedule: tuple[float, float, float]
    visited: tuple[int, int]
    last: tuple[float, int, int] | None
    greedy: float | None
    q_state: int
    q_values: tuple[float, ...]
    q_mask: tuple[int, ...]
    #: The action whose value the last update changed (None in the editor or before the first).
    changed: int | None
    #: Where the learner stands in the loop the code view shows.
    code: CodeFrame | None = None
    #: The planners: (env steps, planning updates, pairs tried, queue or -1); None for the others.
    planning: tuple[int, int, int, int] | None = None

    @classmethod
    def of(cls, session: LearnSession, editing_state: int | None = None) -> LearnFrame:
        """The frame of ``session`` now; ``editing_state``: the state the editor shows, if open."""
        s, env = session, session.env
        last = s.recent[-1] if s.recent else None
        editing = editing_state is not None
        shown = editing_state if editing else s.shown_state
        state = shown if editing or last is None else last.state
        learner = s.learner
        return cls(
            position=decode_state(env, shown),
            penalty=bool(last is not None and last.reward == learner.penalty and not editing),
            done=bool(last is not None and learner.state is None and not editing),
            updates=tuple(s.recent),
            # A run its env steps ended is done before its last episode: "all N done" then too.
            episode=s.episode, episodes=s.episode if s.done else s.config.episodes, step=s.t,
            schedule=s.schedule_now(), visited=(s.visited, s.q.size),
            last=(learner.returns[-1], learner.steps[-1], learner.penalties[-1]) if learner.returns else None,
            greedy=learner.greedy_returns[-1] if learner.greedy_returns else None,
            q_state=state,
            q_values=tuple(float(v) for v in s.q[state]),
            q_mask=tuple(int(b) for b in action_mask(env, state)),
            changed=None if editing or last is None else last.action,
            code=code_frame(learner, action_names(env)),
            planning=None if learner.learned is None else (
                learner.env_steps, learner.planning_updates, learner.learned.pairs_seen,
                learner.learned.queued if s.config.algorithm == "prioritized-sweeping" else -1),
        )


def reward_scale(env: gym.Env) -> float:
    """The env's largest reward, in size: the Q panel's bars are scaled to at least this much."""
    table = env.unwrapped.P
    return max(abs(float(r)) for actions in table.values() for outs in actions.values() for _, _, r, _ in outs) or 1.0


class LearnView(Widget):
    """The grid (with its legend, or the map's) beside the update, learning and Q-value panels."""

    DEFAULT_CSS = """
    LearnView {
        layout: horizontal;
        height: 1fr;
        #learn-left { width: 1fr; height: 1fr; }
        #learn-right { width: 58; height: 1fr; scrollbar-size-vertical: 1; }
        /* The updates grow with each one shown; past half the column they pushed the learning
           figures and the Q-values (what the updates change) out of sight: the oldest are cut. */
        #learn-right UpdatePanel { max-height: 50%; }
        MapLegend { display: none; }
        MapLegend.-on { display: block; }
        GridLegend.-off { display: none; }
        &.-short GridLegend { display: none; }
        CodePanel { display: none; width: 80; }
        &.-code CodePanel { display: block; }
        &.-code #learn-right { display: none; }
        &.-code.-narrow #learn-left { display: none; }
        &.-code.-narrow CodePanel { width: 1fr; }
        &.-wide-grid #learn-right { width: 1fr; }
    }
    """

    #: The panels' columns beside the grid (``#learn-right``), unless the grid needs some of them.
    PANELS_WIDTH = 58

    #: Beside the code, the grid needs at least this many columns (else the code takes them all).
    GRID_ROOM = 24

    frame: reactive[LearnFrame | None] = reactive(None, always_update=True, repaint=False)

    def __init__(self, env: gym.Env, frame: LearnFrame | None = None, *, optimum: float | None = None,
                 updates_shown: int = 4, algorithm: str = DEFAULT_ALGORITHM, width: int | None = None,
                 **kwargs) -> None:
        """``width``: the columns the view will have, if known (else the terminal's), to start in its layout."""
        super().__init__(**kwargs)
        self.expected_width = width
        self.env = env
        self.family = family_of(env.spec.id if env.spec else "")
        self.names = action_names(env)
        self.optimum = optimum
        self.updates_shown = updates_shown
        self.algorithm = algorithm
        self.set_reactive(LearnView.frame, frame)

    def compose(self) -> ComposeResult:
        position = self.frame.position if self.frame is not None else None
        grid = GridMap.from_env(self.env)
        left = Vertical(id="learn-left")
        # The layout chosen before the children exist (on_resize corrects it), so they are styled
        # once, in it: chosen once the view had its size, it restyled all of it, a quarter of what
        # building a lesson's page of learning cost each tab of a class.
        self._fit(left, self.expected_width or self.app.size.width, minimum_size(grid).width, update=False)
        with left:
            yield TaxiGrid(grid, position, id="grid")
            yield GridLegend(self.family, id="legend")
            yield MapLegend(id="map-legend")
        with VerticalScroll(id="learn-right", can_focus=False):
            yield UpdatePanel(self.names, self.updates_shown, self.algorithm, id="updates")
            yield LearnStats(penalty_names(self.family), id="learn-stats")
            yield QValues(self.names, reward_scale(self.env), id="q-values")
        yield CodePanel(id="code")

    def on_mount(self) -> None:
        self.query_one(LearnStats).optimum = self.optimum
        self._show(self.frame)

    def on_resize(self) -> None:
        self._fit(self.query_one("#learn-left"), self.size.width, minimum_size(self.query_one(TaxiGrid).grid).width)

    def _fit(self, left: Widget, width: int, need: int, update: bool = True) -> None:
        self.set_class(width < 80 + self.GRID_ROOM, "-narrow", update=update)
        # A wide grid (the cliff's 12 columns, an 8 x 8 lake) takes the columns it needs from the panels.
        wide = width - self.PANELS_WIDTH < need
        self.set_class(wide, "-wide-grid", update=update)
        left.styles.min_width = need if wide else None

    @property
    def showing_code(self) -> bool:
        return self.has_class("-code")

    def show_code(self, shown: bool) -> None:
        """Show the loop that runs in place of the panels (and of the grid, where there is no room)."""
        self.set_class(shown, "-code")
        if shown and self.frame is not None:
            self.query_one(CodePanel).frame = self.frame.code

    def watch_frame(self, frame: LearnFrame | None) -> None:
        if self.is_mounted:
            self._show(frame)

    def set_optimum(self, optimum: float) -> None:
        self.optimum = optimum
        self.query_one(LearnStats).optimum = optimum

    def show_algorithm(self, algorithm: str) -> None:
        self.algorithm = algorithm
        self.query_one(UpdatePanel).show_algorithm(algorithm)

    def show_map(self, view: MapView | None) -> None:
        """Draw ``view`` on the grid with its legend in place of the grid's (None: take it away)."""
        self.query_one(TaxiGrid).policy = view
        # On the legends, not on this view: a class here would restyle every widget in it.
        self.query_one(GridLegend).set_class(view is not None, "-off")
        legend = self.query_one(MapLegend)
        legend.view = view
        legend.set_class(view is not None, "-on")

    def _show(self, f: LearnFrame | None) -> None:
        if f is None:
            return
        grid = self.query_one(TaxiGrid)
        grid.position, grid.penalty, grid.done = f.position, f.penalty, f.done
        if self.showing_code:
            self.query_one(CodePanel).frame = f.code
        self.query_one(UpdatePanel).updates = f.updates
        stats = self.query_one(LearnStats)
        stats.episode, stats.episodes, stats.step = f.episode, f.episodes, f.step
        stats.schedule, stats.visited, stats.planning = f.schedule, f.visited, f.planning
        if f.last is not None:
            stats.last = f.last
        if f.greedy is not None:
            stats.greedy = f.greedy
        q = self.query_one(QValues)
        q.values, q.state, q.mask, q.changed = f.q_values, f.q_state, f.q_mask, f.changed
        title = f"Q-values of state {f.q_state}" + ("" if f.changed is None else ", just updated")
        if q.border_title != title:
            q.border_title = title
