"""Messages between the app and its screens (screens never import each other or the app)."""

from __future__ import annotations

from textual.message import Message

from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.files.storage import QTable


class QTableOpened(Message):
    """The app opened ``table`` for the current screen; ``drive``: hand the wheel to the Q-agent.

    A screen that can use a table handles it and stops it; otherwise it reaches the app, which
    says where the table can be used.
    """

    def __init__(self, table: QTable, drive: bool = False) -> None:
        super().__init__()
        self.table = table
        self.drive = drive


class TrainRequested(Message):
    """A screen asks the app for the Train screen for ``env``; the table trained there comes back
    to that screen as :class:`QTableOpened` (with ``drive`` set)."""

    def __init__(self, env: EnvConfig) -> None:
        super().__init__()
        self.env = env


class TableInfoRequested(Message):
    """A screen asks the app to show what ``table`` is and how it was learned."""

    def __init__(self, table: QTable) -> None:
        super().__init__()
        self.table = table


class LearnRequested(Message):
    """A screen asks the app for the Learn screen for ``env``."""

    def __init__(self, env: EnvConfig) -> None:
        super().__init__()
        self.env = env


class ScreenRequested(Message):
    """A screen asks the app for another one by name (see :data:`SCREEN_NAMES`) for ``env``.

    ``session`` hands over a drive session or a learner to go on with (the lesson's boards, opened
    full screen); ``table`` is the Q-table the screen uses (the comparison, the quiz).
    """

    def __init__(self, name: str, env: EnvConfig, *, session: object | None = None,
                 table: QTable | None = None) -> None:
        super().__init__()
        self.name = name
        self.env = env
        self.session = session
        self.table = table


#: The screens a :class:`ScreenRequested` can ask for.
SCREEN_NAMES = ("drive", "learn", "train", "compare", "curves", "quiz", "lesson")
