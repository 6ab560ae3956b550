"""Every screen the app shows is made here, from a name and what asks for it.

The first screen comes from the command line's settings (:func:`first_screen`); every later one
from a :class:`~taxi_tui.messages.ScreenRequested` (env, session, table) with the saves folder.
Screens are imported only when one is made, so the drive screen starts without loading the
others (the lesson, the plots, the teaching screens).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.settings import (
    LearnSettings,
    PlaySettings,
    ReplaySettings,
    Settings,
    TeachSettings,
)

if TYPE_CHECKING:
    from textual.screen import Screen

    from taxi_tui.engine.files.storage import QTable
    from taxi_tui.engine.rl.envs import EnvConfig


def first_screen(settings: Settings) -> Screen:
    """The screen the command line asked for, with every option it set."""
    if isinstance(settings, ReplaySettings):
        if settings.replay is not None and settings.check is not None:
            return make_screen("replay", settings)
        settings = PlaySettings(saves=settings.saves)
    if isinstance(settings, LearnSettings):
        return make_screen("learn", settings)
    if isinstance(settings, TeachSettings):
        return make_screen(settings.screen, settings)
    return make_screen("drive", settings if isinstance(settings, PlaySettings) else PlaySettings(saves=settings.saves))


def make_screen(name: str, settings: Settings, *, env: EnvConfig | None = None, session: object | None = None,
                table: QTable | None = None) -> Screen:
    """The screen called ``name`` (one of :data:`SCREENS`).

    Args:
        name: which screen.
        settings: the saves folder; settings of the screen's own kind (:class:`PlaySettings` for
            "drive" ...) also give its options, as the command line set them for the first screen.
        env: the env the asking screen shows (ignored when ``settings`` are of the screen's kind).
        session: a drive session or a learner to go on with (the lesson's boards, full screen).
        table: the Q-table the asking screen uses.

    Raises:
        TaxiTuiError: when the screen cannot be made (no such screen, no table for a comparison,
            an env that fails).
    """
    build = SCREENS.get(name)
    if build is None:
        raise TaxiTuiError(f"no screen called {name!r}")
    return build(settings, env, session, table)


def table_for(env: EnvConfig, saves: Path, table: QTable | None = None) -> QTable:
    """``table``, else the best-evaluated table for ``env`` in ``saves``.

    Raises:
        TaxiTuiError: when there is none (saying how to get one).
    """
    from taxi_tui.engine.files.saves import pick_qtable
    from taxi_tui.engine.rl.envs import space_sizes

    if table is not None:
        return table
    picked = pick_qtable(saves, env, space_sizes(env)).table
    if picked is None:
        raise TaxiTuiError(f"no Q-table for {env.id} in {saves}: train one first (ctrl+t, or taxi-tui train)")
    return picked


def _drive(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.engine.session import DriveSession
    from taxi_tui.screens.drive import DriveScreen

    s = settings
    if not isinstance(s, PlaySettings):
        # Asked for by another screen: go on with its session, or start one on its env and table;
        # an agent handed over goes on driving, and nothing is trained behind the user's back.
        driver = session.driver if isinstance(session, DriveSession) else "human"
        s = PlaySettings(saves=s.saves, env=env, qtable=table, autoplay=driver != "human", train_if_missing=False)
    if not isinstance(session, DriveSession):
        # The command line's first screen draws its first frame before the env is made, when it can;
        # with a table, numpy is loaded already and the command line has made the env.
        session = DriveSession(s.env, s.seed, start_state=s.start_state, max_steps=s.max_steps, driver=s.driver,
                               qtable=s.qtable, epsilon=s.epsilon, defer=s is settings and s.qtable is None)
    return DriveScreen(session, speed=s.speed, autoplay=s.autoplay, record=s.record,
                       train_if_missing=s.train_if_missing, qtable_note=s.qtable_note)


def _learn(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.engine.rl.envs import EnvConfig
    from taxi_tui.engine.rl.learning import LearnSession
    from taxi_tui.engine.rl.qlearning import learning_config
    from taxi_tui.screens.learn import LearnScreen

    if isinstance(settings, LearnSettings):
        start = None if settings.qtable is None else settings.qtable
        session = LearnSession(settings.config or learning_config(env or EnvConfig()), start and start.q,
                               start and start.tables)
        return LearnScreen(session, speed=settings.speed, autoplay=settings.autoplay)
    if not isinstance(session, LearnSession):
        session = LearnSession(learning_config(env))
    return LearnScreen(session)


def _train(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.train import TrainScreen

    return TrainScreen(env)


def _train_tutorial(settings: Settings, env, session, table) -> Screen:
    """The Train screen on the tutorial's preset: the lesson's pages about the tutorial's training
    open it so (its env's default, ``fast``, is another alpha and epsilon than the page's)."""
    from taxi_tui.screens.train import TrainScreen

    return TrainScreen(env, preset_name="tutorial")


def _replay(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.replay_viewer import ReplayViewer

    if not isinstance(settings, ReplaySettings) or settings.replay is None or settings.check is None:
        raise TaxiTuiError("the replay viewer needs a replay and its re-simulation")
    return ReplayViewer(settings.replay, settings.check, speed=settings.speed)


def _table(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.table_info import TableInfo

    if table is None:
        raise TaxiTuiError("no Q-table to describe: open or train one first")
    return TableInfo(table)


def _open(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.open_dialog import OpenDialog

    return OpenDialog(settings.saves)


def _teaching(settings: Settings, name: str, env, table) -> TeachSettings:
    """The teaching screen's settings: the command line's, else the defaults on the asking screen's env."""
    if isinstance(settings, TeachSettings):
        return settings
    return TeachSettings(saves=settings.saves, screen=name, env=env, qtable=table)


def _compare(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.compare import CompareScreen

    s = _teaching(settings, "compare", env, table)
    return CompareScreen.of(s.env, table_for(s.env, s.saves, s.qtable), s.episodes, s.seed, s.speed)


def _race(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.race import RaceScreen

    s = _teaching(settings, "race", env, table)
    return RaceScreen(s.env, s.algorithms, s.seed, speed=s.speed)


def _curves(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.curves import CurvesScreen

    s = _teaching(settings, "curves", env, table)
    return CurvesScreen(s.env, s.saves, s.chosen)


def _quiz(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.engine.rl.envs import make_env
    from taxi_tui.screens.quiz import QuizScreen

    s = _teaching(settings, "quiz", env, table)
    qtable = table_for(s.env, s.saves, s.qtable)
    return QuizScreen(make_env(qtable.env), qtable, seed=s.seed)


def _lesson(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.engine.teaching.lesson import load_pages
    from taxi_tui.screens.lesson import LessonScreen

    s = _teaching(settings, "lesson", env, table)
    return LessonScreen(list(s.pages) or load_pages(), start=s.start)


def _map(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.map_editor import MapEditor

    if env is None or env.family != "frozenlake":
        raise TaxiTuiError("the map editor draws FrozenLake maps: open it on a FrozenLake env")
    return MapEditor.of(env, session)


def _seat():
    from taxi_tui.engine.teaching.class_db import class_seat

    seat = class_seat()
    if seat is None:
        raise TaxiTuiError("this tab is not in a class (taxi-tui serve lesson makes one)")
    return seat


def _class_question(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.class_quiz import ClassQuestionScreen, ClassTallyScreen

    seat = _seat()
    lead = seat.db.lead()
    asked = None if lead is None or lead.question is None else seat.db.question(lead.question)
    if asked is None:
        raise TaxiTuiError("no question is posed to the class")
    return (ClassTallyScreen if seat.teacher else ClassQuestionScreen)(seat, asked)


def _class_board(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.class_board import ClassBoardScreen

    return ClassBoardScreen(_seat())


def _class_name(settings: Settings, env, session, table) -> Screen:
    from taxi_tui.screens.class_name import ClassNameScreen

    return ClassNameScreen(_seat())


#: Every screen by name: each builder takes (settings, env, session, table).
SCREENS: dict[str, Callable[..., Screen]] = {
    "drive": _drive, "learn": _learn, "train": _train, "train-tutorial": _train_tutorial, "replay": _replay,
    "table": _table, "open": _open,
    "compare": _compare, "race": _race, "curves": _curves, "quiz": _quiz, "lesson": _lesson, "map": _map,
    "class-question": _class_question, "class-tally": _class_question, "class-board": _class_board,
    "class-name": _class_name,
}
