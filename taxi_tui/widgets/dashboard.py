"""The grid and every panel together, fed one :class:`BoardFrame` at a time.

The drive screen and the replay viewer both show a ``Dashboard``; they own the engine objects and
build frames with :meth:`BoardFrame.of`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from textual.app import ComposeResult
from textual.content import Content
from textual.containers import Horizontal, Vertical, VerticalScroll
from textual.reactive import reactive
from textual.widget import Widget

from taxi_tui.engine.rl.env_facts import EnvFacts
from taxi_tui.engine.rl.envs import GridState, TaxiState, action_mask, action_names, decode_state, encoding
from taxi_tui.engine.rl.episode import StepRecord, Tally
from taxi_tui.engine.errors import printable
from taxi_tui.widgets.banner import EpisodeBanner
from taxi_tui.engine.rl.grid_map import DIRECTIONS
from taxi_tui.widgets.legend import GridLegend
from taxi_tui.widgets.map_layer import MapView
from taxi_tui.widgets.map_legend import MapLegend
from taxi_tui.widgets.q_values import QValues
from taxi_tui.widgets.reward_table import Outcome, RewardTable, outcomes_of
from taxi_tui.widgets.state_panel import StatePanel
from taxi_tui.widgets.stats import StatsPanel

if TYPE_CHECKING:
    import gymnasium as gym
    import numpy as np

    from taxi_tui.engine.session import DriveSession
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
    #: How the state is numbered (its parts put in the encoding).
    encoding: str = ""
    #: True while the state editor shows this state (not yet the env's).
    editing: bool = False
    #: What the last step's slip did, e.g. "meant right, slid down" ("" when it did not slip).
    slip: str = ""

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
            encoding=encoding(env, state),
            slip=slip_text(env, last),
        )

    @classmethod
    def of_drive(cls, session: DriveSession, edited: int | None = None) -> BoardFrame:
        """The frame of a drive session now, or of the state ``edited`` in the state editor (an
        episode not yet started there: nothing counted, no last step)."""
        if edited is not None:
            frame = cls.of(session.env, edited, Tally(), None, session.episode_number, session.q)
            return replace(frame, editing=True)
        episode = session.episode
        return cls.of(session.env, episode.state, episode.tally, episode.last, session.episode_number, session.q)


def slip_text(env: gym.Env, last: StepRecord | None) -> str:
    """``meant right, slid down``: the intended move and where the agent went instead. A slip that
    leaves the agent where it was says so without "edge": it is a slip, not one of the Edge bumps."""
    if last is None or not last.slipped or last.intended is None:
        return ""
    names = action_names(env)
    here, meant, went = (decode_state(env, s) for s in (last.state, last.intended, last.next_state))
    if last.next_state == last.state:
        return f"meant {move_name(names, here, meant)}, slipped, stayed put"
    return f"meant {move_name(names, here, meant)}, slid {move_name(names, here, went)}"


def move_name(names: tuple[str, ...], here, there) -> str:
    """The env's name for the move from ``here`` to ``there`` ("nowhere" when it did not move)."""
    step = (there.row - here.row, there.col - here.col)
    if step == (0, 0):
        return "into the edge"
    direction = {(1, 0): "south", (-1, 0): "north", (0, 1): "east", (0, -1): "west"}.get(
        (max(-1, min(1, step[0])), max(-1, min(1, step[1]))), "")
    return next((n for n in names if DIRECTIONS.get(n) == direction), direction or "elsewhere")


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
        #panels > Horizontal.-narrow { layout: vertical; }
        GridLegend.-short { display: none; }
        MapLegend { display: none; }
        MapLegend.-on { display: block; }
        GridLegend.-off { display: none; }
    }
    """

    # The dashboard itself draws nothing: repainting it would repaint every child on every step.
    frame: reactive[BoardFrame | None] = reactive(None, always_update=True, repaint=False)

    #: What the panels that show a state say until the first frame comes (a drive screen whose env
    #: is still being made: it comes a fraction of a second later).
    WAITING = "Making the env (gymnasium)…"

    def __init__(self, env: gym.Env | EnvFacts, frame: BoardFrame | None = None, **kwargs) -> None:
        """``env``: a made env, or its facts."""
        super().__init__(**kwargs)
        facts = env if isinstance(env, EnvFacts) else EnvFacts.of(env)
        self.family = facts.family
        self.names = facts.names
        self.grid_map = facts.grid
        self.slippery = facts.slippery
        #: The env's largest reward, in size: the Q panel's bars are scaled to at least this much.
        self.reward_scale = facts.reward_scale
        self.set_reactive(Dashboard.frame, frame)
        self._q_source: str | None = None
        self._waiting = self.WAITING if frame is None else ""

    def compose(self) -> ComposeResult:
        # The panels are kept as they are made: a grandchild is not always mounted yet when this
        # widget's Mount arrives (seen under load), so a query there could miss it.
        self._grid = TaxiGrid(self.grid_map, id="grid")
        self._legend = GridLegend(self.family, id="legend")
        self._banner = EpisodeBanner(self.family, id="banner")
        self._stats = StatsPanel(self.names, self.family, self.slippery, id="stats")
        self._state = StatePanel(self.names, id="state")
        self._q = QValues(self.names, self.reward_scale, id="q-values")
        self._table = RewardTable(self.names, id="reward-table")
        self._columns = Horizontal()
        # The layout chosen before the first frame (from the terminal's size; on_resize corrects it),
        # so the app does not start in the wrong one; before the children are mounted, so they are
        # styled once, in it.
        self._fit_layout(self.app.size.width, self.app.size.height - 3, update=False)
        with Vertical(id="grid-column"):
            yield self._grid
            yield self._legend
            yield self._banner
        with VerticalScroll(id="panels", can_focus=False):
            with self._columns:
                with Vertical(classes="panel-column"):
                    yield self._stats
                    yield self._state
                with Vertical(classes="panel-column"):
                    yield self._q
                    yield self._table

    def on_mount(self) -> None:
        self._wait(self._waiting)
        self._show(self.frame)

    def _wait(self, note: str) -> None:
        # Until the first frame, the panels that show a state say ``note`` instead of figures they
        # do not have yet (the grid shows the map alone; the counters are the start's, all true).
        self._waiting = note
        for panel in (self._state, self._q, self._table):
            panel.note = note
        if note:
            self._table.border_title = RewardTable.TITLE

    def watch_frame(self, frame: BoardFrame | None) -> None:
        if self.is_mounted:
            self._show(frame)

    def on_resize(self) -> None:
        self._fit_layout(self.size.width, self.size.height)

    def _fit_layout(self, width: int, height: int, update: bool = True) -> None:
        # One column of panels when they fit in height (the grid gets more room) or when the
        # terminal is narrow; else two columns side by side. The classes go on the widgets they
        # change, not on the dashboard: a class there restyled all of it (a lesson page's board,
        # sized under its plot, spent a fifth of its build there).
        self._columns.set_class(height >= 36 or width < 110, "-narrow", update=update)
        # The legend is in the help screen too: give its lines to the grid when space is short.
        self._legend.set_class(height < 30, "-short", update=update)

    def show_map_legend(self, view: MapView | None) -> None:
        """The map's legend in place of the grid's, while the map is shown."""
        # The classes go on the two legends, not on the dashboard: a class on the dashboard restyles
        # every widget in it (a quarter of a second per v on a loaded machine).
        self._legend.set_class(view is not None, "-off")
        shown = self.query(MapLegend)
        if shown:
            shown.first().view = view
            shown.first().set_class(view is not None, "-on")
        elif view is not None:
            # Mounted when the map is first shown: hidden, it would still cost the first frame its styling.
            legend = MapLegend(id="map-legend", classes="-on")
            legend.set_reactive(MapLegend.view, view)
            self.query_one("#grid-column").mount(legend, after="#legend")

    def describe_q(self, source: str, missing: str | None = None) -> None:
        """Say where the Q-values come from (under the panel), or why there are none."""
        q = self.query_one(QValues)
        if missing is not None:
            q.missing = missing
        if self._q_source != source:  # Content, not str: a str border title is parsed as markup
            self._q_source = source
            q.border_subtitle = Content(printable(source))

    def _show(self, frame: BoardFrame | None) -> None:
        if frame is None:
            return
        if self._waiting:
            self._wait("")
        last = frame.last
        grid = self._grid
        grid.position = frame.decoded
        grid.bump = DIRECTIONS.get(self.names[last.action]) if last is not None and last.bump else None
        grid.penalty = bool(last is not None and last.penalty)
        grid.done = bool(last is not None and (last.terminated or last.truncated))
        grid.slipped = bool(last is not None and last.slipped)
        self._banner.last = last
        stats = self._stats
        stats.tally, stats.last, stats.episode, stats.slip = frame.tally, last, frame.episode, frame.slip
        state = self._state
        state.state, state.decoded, state.mask = frame.state, frame.decoded, frame.mask
        state.encoding, state.editing = frame.encoding, frame.editing
        q = self._q
        q.values, q.mask, q.state = frame.q_values, frame.mask, frame.state
        title = f"Q-values of state {frame.state}"
        if q.border_title != title:
            q.border_title = title
        table = self._table
        table.state, table.outcomes = frame.state, frame.outcomes
