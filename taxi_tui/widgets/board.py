"""A Board: one engine session on a grid, its playback, its map and its state editor, and its keys.

A Board owns a :class:`~taxi_tui.widgets.board_sources.BoardSource` (a drive session, a learner, a
replay cursor, a quiz, one side of a comparison) and plays it: a ``set_interval`` timer started and
stopped by the ``playing`` reactive (like Textual's demo game), paced by the clock so a late tick
catches up and a long stall drops steps instead of queueing them
(:class:`~taxi_tui.engine.pacer.Pacer`). Its keys are its own ``BINDINGS`` (active while it, or a
widget in it, has focus): the env's action keys, ``n``/``b``, ``space`` and the speeds, the map
(``v , . V``) and the editor (``e``, arrows/p/d in it, ``enter``, ``escape``, a click on a cell).
Keys the source cannot use are hidden by ``check_action``; a key that cannot act now says why.

The screen composes what the Board shows inside it (``with Board(source): yield Dashboard(...)``)
and answers the Board's messages; the Board draws the map on the :class:`TaxiGrid` inside it.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cache
from typing import Callable

from textual import events
from textual.binding import Binding
from textual.message import Message
from textual.reactive import reactive
from textual.timer import Timer
from textual.widget import Widget

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.pacer import MAX_TICKS_PER_SECOND, Pacer, faster, slower
from taxi_tui.messages import ScreenRequested
from taxi_tui.widgets.bindings import key_reason
from taxi_tui.widgets.board_editing import MapAndEditor
from taxi_tui.widgets.board_keys import BOARD_KEYS, DRAW_MAP_KEY, action_bindings, direction_action
from taxi_tui.widgets.board_map import BoardMap, StateEditor
from taxi_tui.widgets.board_sources import AGENT_ACTIONS, ENV_ACTIONS, BoardSource, Played
from taxi_tui.widgets.map_layer import MapView

MAP_ACTIONS = frozenset({"map_passenger", "map_destination", "map_source"})
EDITOR_KEYS = frozenset({"move", "pickup", "dropoff"})


@cache
def board_type(names: tuple[str, ...], family: str, source: type[BoardSource]) -> type[Board]:
    """The Board class for an env with the actions ``names``, playing a ``source``: its keys are
    the env's own (FrozenLake has no p or d) and the source's ``n``/``b``."""
    keys = action_bindings(names, family) + BOARD_KEYS
    if source.STEP is not None:
        keys.append(Binding("n", "advance", source.STEP[0], tooltip=source.STEP[1]))
    if source.BACK is not None:
        keys.append(Binding("b", "back", source.BACK[0], tooltip=source.BACK[1]))
    if source.DRAWS_MAP:  # on every family, so that W on Taxi says what it is for rather than nothing
        keys.append(DRAW_MAP_KEY)
    return type(f"{family.capitalize()}{source.__name__.removesuffix('Source')}Board", (Board,), {"BINDINGS": keys})


@dataclass
class BoardMessage(Message):
    """A message a :class:`Board` posts about itself."""

    board: Board

    @property
    def control(self) -> Board:
        return self.board


class Board(MapAndEditor, Widget, can_focus=True):
    """One source on a grid, with its playback, map, editor and keys.

    ``Board(source, ...)`` makes an instance of the Board class for that source's env and kind
    (:func:`board_type`), so each Board's ``BINDINGS`` are exactly its keys.

    Args:
        source: what the Board plays and shows.
        speed: steps per second.
        clock: the time source of the pacer (tests give a fake one and call :meth:`tick`).
    """

    DEFAULT_CSS = """
    Board { layout: vertical; height: 1fr; }
    """

    playing: reactive[bool] = reactive(False, init=False)
    speed: reactive[float] = reactive(5.0, init=False)
    map_on: reactive[bool] = reactive(False, init=False)
    editing: reactive[bool] = reactive(False, init=False)

    @dataclass
    class Stepped(BoardMessage):
        """The source took ``taken`` steps (played, ``n``, or an action key); ``ended``: the episode ended."""

        taken: int
        ended: bool

    @dataclass
    class SteppedBack(BoardMessage):
        """One step was undone (``b``)."""

    @dataclass
    class PlaybackChanged(BoardMessage):
        """``playing`` or ``speed`` changed."""

        playing: bool
        speed: float

    @dataclass
    class StateEdited(BoardMessage):
        """The editor opened, moved or closed: ``state`` is the state it shows (None: it is closed)."""

        state: int | None

    @dataclass
    class StatePut(BoardMessage):
        """The env was put in ``state`` (the editor's enter, or a click on a cell)."""

        state: int

    @dataclass
    class MapChanged(BoardMessage):
        """The map now shows ``view`` (None: it is off), for the legend beside the grid."""

        view: MapView | None

    def __new__(cls, source: BoardSource, *args, **kwargs):
        if cls is Board:
            cls = board_type(source.names, source.family, type(source))
        return super().__new__(cls)

    def __init__(self, source: BoardSource, *, speed: float = 5.0, clock: Callable[[], float] | None = None,
                 id: str | None = None, classes: str | None = None) -> None:
        super().__init__(id=id, classes=classes)
        self.source = source
        self.set_reactive(Board.speed, float(speed))
        self.clock = clock or time.monotonic
        self.map = BoardMap(lambda: source.env, source.family, source.optimum_q)
        self.editor: StateEditor | None = None
        self._timer: Timer | None = None
        self._pacer: Pacer | None = None

    def watch_has_focus(self, _has_focus: bool) -> None:
        # Textual restyles the whole subtree of a widget that gains or loses focus. No rule styles a
        # Board's children by the Board's own focus, so restyling the Board alone is enough, and it
        # spares the first frame (and every focus change) a second styling of the grid and panels.
        # A rule such as ``Board:focus TaxiGrid`` would need Widget.watch_has_focus back.
        self.app.stylesheet.update_nodes([self], animate=True)

    @property
    def edited_state(self) -> int | None:
        """The state the editor shows (None when it is closed)."""
        return self.editor.state if self.editing and self.editor is not None else None

    @property
    def state_parts(self) -> tuple[int, ...]:
        """The parts of the state shown: the editor's, else the env's."""
        if self.editing and self.editor is not None:
            return self.editor.parts
        return StateEditor(self.source.env, self.source.state()).parts

    # Keys.
    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        source = self.source
        if action == "map_source":  # with no table of its own to show, the map shows only the optimum
            return source.MAPS and self.map_on and source.table()[0] is not None
        if action in MAP_ACTIONS:
            return source.MAPS and self.map_on and self.map.family == "taxi"
        if action == "toggle_map":
            return source.MAPS
        if action == "edit_state":
            return source.EDITABLE
        if action in ("edit_apply", "edit_cancel"):
            return self.editing
        if action == "draw_map":
            drawable = source.family == "frozenlake" and not self.editing and not getattr(source, "busy", False)
            return True if drawable else None
        if self.editing:
            return action in EDITOR_KEYS or (action not in ENV_ACTIONS | AGENT_ACTIONS and source.check(action))
        if action == "toggle_play" and self.playing:
            return True
        return source.check(action)

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        if self.editing and action in ENV_ACTIONS | AGENT_ACTIONS:
            return "The state editor is open: enter puts it there, esc cancels."
        if action == "draw_map" and self.source.family != "frozenlake":
            return "W draws FrozenLake maps: try taxi-tui play --env FrozenLake-v1."
        return self.source.why_not(action)

    def binding_context(self, action: str) -> str:
        """When a key applies, for the help screen."""
        return self.source.context(action.split("(")[0])

    def on_key(self, event: events.Key) -> None:
        # Bindings run after the key has bubbled up to the app: here the Board can tell that none
        # of the key's bindings on the way up can act, and say why instead of doing nothing.
        reason = key_reason(self, event.key)
        if reason:
            self.notify(reason, timeout=2)

    # Playback.
    def can_play(self) -> bool:
        """Whether the source has anything to play from here."""
        return self.source.can_play()

    @property
    def dropped_steps(self) -> int:
        """Steps given up since playback started, because the app fell too far behind."""
        return 0 if self._pacer is None else self._pacer.dropped

    def steps_per_tick(self) -> int:
        """Steps each timer tick takes at the current speed (above 60 steps/s, more than one)."""
        return Pacer(self.speed, 0.0, self._ticks()).nominal

    def watch_playing(self, playing: bool) -> None:
        self._restart_timer(playing)
        self.post_message(self.PlaybackChanged(self, playing, self.speed))

    def watch_speed(self, speed: float) -> None:
        if self.playing:
            self._restart_timer(True)
        self.post_message(self.PlaybackChanged(self, self.playing, speed))

    def _restart_timer(self, playing: bool) -> None:
        if self._timer is not None:
            self._timer.stop()
            self._timer = None
        if playing:
            ticks = self._ticks()
            self._pacer = Pacer(self.speed, self.clock(), ticks)
            self._timer = self.set_interval(1 / ticks, self.tick)

    def _ticks(self) -> float:
        """Timer ticks a second at this speed: one a step, up to the app's rate."""
        return min(self.speed, getattr(self.app, "max_ticks_per_second", MAX_TICKS_PER_SECOND))

    def tick(self) -> None:
        """One timer tick: the steps due by the clock, then playback stops if nothing is left. A tick
        before the app's ``ticks_held_until`` (``time.monotonic``; set by a follower's tab the
        presenter rang, see :class:`~taxi_tui.widgets.class_watch.ClassWatch`) waits: the next one
        takes its steps."""
        if not self.playing or self._pacer is None:
            return
        if time.monotonic() < getattr(self.app, "ticks_held_until", 0.0):
            return
        ticks = self._ticks()
        if self._pacer.ticks_per_second != ticks and self._timer is not None:
            # The app's rate changed (a class grew or shrank): the same clock, ticking at the new rate.
            self._pacer.ticks_per_second = ticks
            self._timer.stop()
            self._timer = self.set_interval(1 / ticks, self.tick)
        due = self._pacer.due(self.clock())
        taken = self.play(due) if due else 0
        self._pacer.took(taken)
        if (due and not taken) or not self.source.can_play():
            self.playing = False

    def play(self, steps: int) -> int:
        """Take up to ``steps`` steps of the source now; returns how many were taken."""
        try:
            played = self.source.play(steps)
        except TaxiTuiError as exc:
            self.playing = False
            self.notify(str(exc), severity="error")
            return 0
        self._stepped(played)
        return played.taken

    def _stepped(self, played: Played) -> None:
        # An ended episode stops playback only when the source has nothing more to play (a learner
        # and the comparison go on to their next episode): tick() asks can_play.
        if played.taken:
            self.show_map()
            self.post_message(self.Stepped(self, played.taken, played.ended))

    def action_toggle_play(self) -> None:
        """Play or pause."""
        refused = None if self.playing else self.source.play_refused()
        if refused:
            self.notify(refused)
            return
        if not self.playing:
            self.source.before_play()
        self.playing = not self.playing and self.source.can_play()

    def action_faster(self) -> None:
        """Play faster (the next of the speeds)."""
        self.speed = faster(self.speed)

    def action_slower(self) -> None:
        """Play slower (the previous of the speeds)."""
        self.speed = slower(self.speed)

    def action_advance(self) -> None:
        """One step (pausing playback)."""
        if self.source.can_play():
            self.playing = False
            self.play(1)

    def action_back(self) -> None:
        """Undo the last step."""
        self.playing = False
        if self.source.back():
            self.show_map()
            self.post_message(self.SteppedBack(self))

    # The env's action keys: the editor's keys while it is open, else the source's take.
    def action_draw_map(self) -> None:
        """Open the map editor on this lake (it makes the screen again on the map drawn)."""
        self.playing = False
        self.post_message(ScreenRequested("map", self.source.config, session=self.source.session))

    def take(self, action: int) -> None:
        try:
            played = self.source.take(action)
        except TaxiTuiError as exc:
            self.notify(str(exc), severity="error")
            return
        self._stepped(played)

    def action_move(self, direction: str) -> None:
        """Move one cell (a bump into a wall still costs the step); in the editor, move the taxi."""
        if self.editing:
            self.editor.move(direction)
            self._edited()
            return
        action = direction_action(self.source.names, direction)
        if action is not None:
            self.take(action)

    def action_pickup(self) -> None:
        """Pick up; in the editor, the next passenger place."""
        self._named_action("pickup", 2)

    def action_dropoff(self) -> None:
        """Drop off; in the editor, the next destination."""
        self._named_action("dropoff", 3)

    def _named_action(self, name: str, part: int) -> None:
        if self.editing:
            self.editor.cycle(part)
            self._edited()
        elif name in self.source.names:
            self.take(self.source.names.index(name))

    def action_take(self, action: int) -> None:
        """Take the action with this number (not in the editor)."""
        if not self.editing:
            self.take(int(action))
