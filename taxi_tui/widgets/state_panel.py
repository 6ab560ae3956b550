"""The state panel: the state's number, what it decodes to, and its action mask."""

from __future__ import annotations

from textual.content import Content
from textual.reactive import reactive

from taxi_tui.engine.rl.envs import TAXI_IN_TAXI, TAXI_LOCATIONS, GridState, TaxiState
from taxi_tui.widgets.panel import Panel


class StatePanel(Panel):
    """``State 328``, decoded (taxi row/col, passenger, destination), and the action mask.

    Feed it ``state``, ``decoded`` and ``mask`` (1: the action changes the state).
    """

    TITLE = "State"

    state: reactive[int] = reactive(0)
    decoded: reactive[TaxiState | GridState | None] = reactive(None)
    mask: reactive[tuple[int, ...]] = reactive(tuple)
    #: How the state is numbered, e.g. ``((3*5 + 1)*5 + 2)*4 + 0``.
    encoding: reactive[str] = reactive("")
    #: "editing" while the state editor shows a state that is not (yet) the env's.
    editing: reactive[bool] = reactive(False)

    def __init__(self, action_names: tuple[str, ...], **kwargs) -> None:
        super().__init__(**kwargs)
        self.action_names = action_names

    def rows(self) -> list[Content]:
        d = self.decoded
        rows = [self.line(f"State {self.state}" + ("  (editor: enter puts it there)" if self.editing else ""),
                          "bad" if self.editing else "strong")]
        if self.encoding:
            rows.append(self.line(f"  = {self.encoding}", "label"))
        if isinstance(d, TaxiState):
            passenger = "in the taxi" if d.passenger == TAXI_IN_TAXI else f"at {TAXI_LOCATIONS[d.passenger]}"
            rows += [
                self.pair("Taxi", f"row {d.row}, col {d.col}", 13),
                self.pair("Passenger", passenger, 13),
                self.pair("Destination", TAXI_LOCATIONS[d.destination], 13),
            ]
        elif d is not None:
            rows.append(self.pair("Position", f"row {d.row}, col {d.col}", 13))
        bits = " ".join(str(b) for b in self.mask)
        rows.append(self.pair("Action mask", f"[{bits}]", 13))
        useful = [name for i, name in enumerate(self.action_names) if i < len(self.mask) and self.mask[i]]
        for k, chunk in enumerate(wrapped(useful or ["none"], VALUE_WIDTH)):
            rows.append(self.pair("Has effect" if k == 0 else "", chunk, 13))
        return rows


#: Room for a value beside a 13-column label in the panel's 37 columns (border and padding aside).
VALUE_WIDTH = 20


def wrapped(words: list[str], width: int) -> list[str]:
    """``words`` joined by spaces into lines of at most ``width`` characters (a longer word alone)."""
    lines: list[str] = []
    for word in words:
        if lines and len(lines[-1]) + 1 + len(word) <= width:
            lines[-1] += " " + word
        else:
            lines.append(word)
    return lines
