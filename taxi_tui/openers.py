"""The screens the app opens by name (:class:`~taxi_tui.messages.ScreenRequested`, and the teaching
commands' first screens), built from what the request carries or, failing that, the saves folder.

The app imports this module only when a screen is asked for, so the drive screen starts without
loading the teaching screens.
"""

from __future__ import annotations

from pathlib import Path

from textual.screen import Screen

from taxi_tui.engine.rl.envs import EnvConfig, make_env, space_sizes
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.teaching.lesson import Page, load_pages
from taxi_tui.engine.rl.qlearning import preset
from taxi_tui.engine.files.saves import pick_qtable
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.files.storage import QTable
from taxi_tui.messages import ScreenRequested


def lesson(pages: list[Page] | None = None, start: int = 0) -> Screen:
    """The guided lesson (the package's own pages when ``pages`` is None) at page ``start`` (0-based)."""
    from taxi_tui.screens.lesson import LessonScreen

    return LessonScreen(pages or load_pages(), start=start)


def table_for(env: EnvConfig, saves: Path, table: QTable | None = None) -> QTable:
    """``table``, else the best-evaluated table for ``env`` in ``saves``.

    Raises:
        TaxiTuiError: when there is none (saying how to get one).
    """
    if table is not None:
        return table
    picked = pick_qtable(saves, env, space_sizes(env)).table
    if picked is None:
        raise TaxiTuiError(f"no Q-table for {env.id} in {saves}: train one first (ctrl+t, or taxi-tui train)")
    return picked


def comparison(env: EnvConfig, table: QTable, episodes: int = 100, seed: int = 0, speed: float = 30.0) -> Screen:
    """The tutorial's comparison, played side by side."""
    from taxi_tui.screens.compare import CompareScreen

    return CompareScreen.of(env, table, episodes, seed, speed)


def curves(env: EnvConfig, saves: Path, chosen: tuple[Path, ...] = ()) -> Screen:
    """Runs of ``env`` in the saves folder compared by their curves."""
    from taxi_tui.screens.curves import CurvesScreen

    return CurvesScreen(env, saves, chosen)


def quiz(table: QTable, seed: int = 0) -> Screen:
    """"What would the agent do?" on ``table``."""
    from taxi_tui.screens.quiz import QuizScreen

    return QuizScreen(make_env(table.env), table, seed=seed)


def requested(event: ScreenRequested, saves: Path) -> Screen:
    """The screen ``event`` asks for.

    Raises:
        TaxiTuiError: when it cannot be made (no table for a comparison, an env that fails).
    """
    env, session = event.env, event.session
    if event.name == "drive":
        from taxi_tui.screens.drive import DriveScreen

        if not isinstance(session, DriveSession):
            session = DriveSession(env, 0, qtable=event.table)
        return DriveScreen(session, autoplay=session.driver != "human", train_if_missing=False)
    if event.name == "learn":
        from taxi_tui.screens.learn import LearnScreen

        if not isinstance(session, LearnSession):
            session = LearnSession(preset("tutorial", env=env))
        return LearnScreen(session)
    if event.name == "train":
        from taxi_tui.screens.train import TrainScreen

        return TrainScreen(env)
    if event.name == "compare":
        return comparison(env, table_for(env, saves, event.table))
    if event.name == "curves":
        return curves(env, saves)
    if event.name == "quiz":
        return quiz(table_for(env, saves, event.table))
    if event.name == "lesson":
        return lesson()
    raise TaxiTuiError(f"no screen called {event.name!r}")
