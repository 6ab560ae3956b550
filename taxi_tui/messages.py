"""The messages between the app and its screens (screens never import each other or the app).

A screen asks for another with :class:`ScreenRequested`; the app makes it (in
:mod:`taxi_tui.screens.factory`) and pushes it. A table comes back to a screen as
:class:`QTableOpened`: one the user opened, or one the screen it asked for handed back (the
Train screen's "Drive with it").
"""

from __future__ import annotations

from dataclasses import KW_ONLY, dataclass
from typing import TYPE_CHECKING

from textual.message import Message

if TYPE_CHECKING:
    from taxi_tui.engine.files.storage import QTable
    from taxi_tui.engine.rl.envs import EnvConfig


# eq=False: a message is one event, compared and hashed by identity as Textual's own are.
@dataclass(eq=False)
class QTableOpened(Message):
    """``table`` reached the current screen; ``drive``: hand the wheel to the Q-agent.

    A screen that can use a table handles it and stops it; otherwise it reaches the app, which
    says where an opened table can be used.
    """

    table: QTable
    drive: bool = False


@dataclass(eq=False)
class ScreenRequested(Message):
    """A screen asks the app for another by name (see :data:`taxi_tui.screens.factory.SCREENS`).

    ``env`` is the env the asking screen shows; ``session`` hands over a drive session or a learner
    to go on with (the lesson's boards, opened full screen); ``table`` is the Q-table the asking
    screen uses (the comparison, the quiz, the table's description). A table the new screen is
    dismissed with comes back to the asking screen as :class:`QTableOpened` with ``drive`` set.
    """

    name: str
    env: EnvConfig | None = None
    _: KW_ONLY
    session: object | None = None
    table: QTable | None = None
    #: The new screen takes the asking one's place (a drawn map's), instead of opening over it.
    replace: bool = False

