"""How the app starts: one settings class per first screen, filled by the command line.

No Textual here, so the CLI checks its options and builds these before the app is imported.
Every kind carries the saves folder: the app reads it from here, and from nowhere else.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from taxi_tui.engine.rl.envs import EnvConfig

if TYPE_CHECKING:  # only named in annotations: the drive screen starts without the replay format
    from taxi_tui.engine.files.replay import Replay, ReplayCheck
    from taxi_tui.engine.files.storage import QTable
    from taxi_tui.engine.rl.qlearning import TrainConfig


@dataclass(frozen=True)
class Settings:
    """What every start shares: the saves folder."""

    saves: Path = Path("saves")


@dataclass(frozen=True)
class PlaySettings(Settings):
    """``taxi-tui play`` / ``watch``: the drive screen."""

    env: EnvConfig = field(default_factory=EnvConfig)
    seed: int = 0
    start_state: int | None = None
    driver: str = "human"
    qtable: QTable | None = None
    speed: float = 5.0
    autoplay: bool = False
    record: bool = False
    max_steps: int | None = None
    epsilon: float = 0.1
    train_if_missing: bool = True
    #: Why ``qtable`` was picked when the command chose it by itself (shown at start).
    qtable_note: str = ""


@dataclass(frozen=True)
class ReplaySettings(Settings):
    """``taxi-tui replay PATH``: the replay viewer, with the file's re-simulation."""

    replay: Replay | None = None
    check: ReplayCheck | None = None
    speed: float = 5.0


@dataclass(frozen=True)
class LearnSettings(Settings):
    """``taxi-tui learn``: the Learn screen, learning one update per step."""

    config: TrainConfig | None = None
    qtable: QTable | None = None
    speed: float = 5.0
    autoplay: bool = False


@dataclass(frozen=True)
class TeachSettings(Settings):
    """``taxi-tui lesson``, ``compare``, ``curves`` and ``quiz``: a teaching screen first.

    ``screen`` names it; ``pages`` are the lesson's (:class:`taxi_tui.engine.teaching.lesson.Page`), ``qtable``
    the table the comparison and the quiz use, ``chosen`` the tables the curves start with.
    """

    screen: str = "lesson"
    env: EnvConfig = field(default_factory=EnvConfig)
    pages: tuple = ()
    start: int = 0
    qtable: QTable | None = None
    episodes: int = 100
    seed: int = 0
    speed: float = 30.0
    chosen: tuple[Path, ...] = ()
    #: The two algorithms the side-by-side run ("race") learns with.
    algorithms: tuple[str, ...] = ("sarsa", "q-learning")  # engine.teaching.race.RACE_PAIR, without importing it
