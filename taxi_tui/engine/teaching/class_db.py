"""The class's state, in one SQLite file in the server's saves folder: who is in the class, the page
the presenter is on and who follows it, the questions posed and every answer, each student's best
table.

Every tab's app is a process of its own, and a restarted server must keep the class's results: a
database in WAL mode lets them all read while one writes, and survives the server. The server opens
a row per tab and gives its app the file and the row's id (:data:`DB_ENV_VAR`,
:data:`SESSION_ENV_VAR`); the app writes only its own row and its own answers. A follower reads
the presenter's page when the presenter's tab rings the file beside it
(:mod:`~taxi_tui.engine.teaching.class_signal`), or with a small poll where it cannot be watched
(a read of one row, well under a millisecond): no channel to keep alive either way.
"""

from __future__ import annotations

import json
import os
import sqlite3
import threading
import time
from collections.abc import Iterator
from contextlib import closing, contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.teaching.class_signal import Watch, ring, signal_path, watch

#: The class's file in the saves folder.
DB_NAME = "class.sqlite3"
#: The variables the server gives each tab's app: the file, and the app's own row in it.
DB_ENV_VAR = "TAXI_TUI_CLASS_DB"
SESSION_ENV_VAR = "TAXI_TUI_CLASS_SESSION"
ROLES = ("teacher", "student")
#: A display name: short enough for the class board's column.
NAME_CHARS = 24
#: The choices a question offers (Taxi's six actions; a question names its own).
MAX_CHOICES = 8
#: Seconds a writer waits for another process's write before giving up.
BUSY_SECONDS = 5.0

SCHEMA = """
CREATE TABLE IF NOT EXISTS sessions (
    id INTEGER PRIMARY KEY, role TEXT NOT NULL CHECK (role IN ('teacher', 'student')),
    name TEXT NOT NULL DEFAULT '', page INTEGER NOT NULL DEFAULT 0, following INTEGER NOT NULL DEFAULT 1,
    connected INTEGER NOT NULL DEFAULT 1, best TEXT, joined REAL NOT NULL);
CREATE TABLE IF NOT EXISTS lead (
    id INTEGER PRIMARY KEY CHECK (id = 1), page INTEGER NOT NULL, settings TEXT NOT NULL,
    question INTEGER, changed REAL NOT NULL);
CREATE TABLE IF NOT EXISTS questions (
    id INTEGER PRIMARY KEY, page INTEGER NOT NULL, state INTEGER NOT NULL, env TEXT NOT NULL,
    choices TEXT NOT NULL, rights TEXT NOT NULL, q TEXT NOT NULL, revealed INTEGER NOT NULL DEFAULT 0,
    posed REAL NOT NULL);
CREATE TABLE IF NOT EXISTS answers (
    question INTEGER NOT NULL REFERENCES questions(id), session INTEGER NOT NULL REFERENCES sessions(id),
    choice INTEGER NOT NULL, at REAL NOT NULL, PRIMARY KEY (question, session));
"""


class ClassError(TaxiTuiError):
    """A class file that cannot be used, or a request it refuses (one line)."""


def clean_name(text: str) -> str:
    """A display name as the class sees it: printable, single spaces, at most :data:`NAME_CHARS`."""
    printable = "".join(c if c.isprintable() else " " for c in text)
    return " ".join(printable.split())[:NAME_CHARS].strip()


@dataclass(frozen=True)
class Lead:
    """What the presenter shows: the page (0-based), its settings, the question posed (or None)."""

    page: int
    settings: dict[str, Any]
    question: int | None


@dataclass(frozen=True)
class Question:
    """A question posed to the class: the state, the choices' names, the right ones, the Q-values."""

    id: int
    page: int
    state: int
    #: The env as the board ran it (its map and rewards: ``EnvConfig.to_json``).
    config: dict[str, Any]
    choices: tuple[str, ...]
    rights: tuple[int, ...]
    q: tuple[float, ...]
    revealed: bool

    @property
    def env(self) -> str:
        """The env's id."""
        return str(self.config.get("id", ""))


@dataclass(frozen=True)
class Tally:
    """The class's answers to one question: a count per choice, who answered, who has not yet."""

    question: Question
    counts: tuple[int, ...]
    answered: tuple[str, ...]
    waiting: tuple[str, ...]


class ClassDB:
    """The class file at ``path`` (made when missing), WAL mode, one short transaction per call."""

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        #: The file the presenter's writes ring (see :meth:`watch`).
        self.signal = signal_path(self.path)
        self._lock = threading.RLock()
        try:
            self.db = sqlite3.connect(self.path, timeout=BUSY_SECONDS, isolation_level=None,
                                      check_same_thread=False)
            self.db.execute("PRAGMA journal_mode=WAL")
            self.db.execute("PRAGMA synchronous=NORMAL")  # WAL keeps it consistent; a power cut may lose the last answer
            self.db.executescript(SCHEMA)
        except sqlite3.Error as exc:
            raise ClassError(f"{self.path}: not a class file that can be used ({exc})") from None

    @classmethod
    def in_folder(cls, saves: Path) -> ClassDB:
        return cls(Path(saves) / DB_NAME)

    def close(self) -> None:
        self.db.close()

    def watch(self) -> Watch | None:
        """A watch that rings at each write of the presenter's that a follower needs (None: poll)."""
        return watch(self.signal)

    def version(self) -> int:
        """A number that changes whenever another connection (another tab) has changed the file
        since this one last asked (``PRAGMA data_version``: no row is read)."""
        with self._lock:
            return self.db.execute("PRAGMA data_version").fetchone()[0]

    @contextmanager
    def _transaction(self) -> Iterator[sqlite3.Connection]:
        """One write transaction, taken at once (BEGIN IMMEDIATE): a read-then-write (a name made
        unique, a best kept) cannot interleave with another tab's. The lock keeps a training
        thread's write and the app's own apart on the one connection."""
        with self._lock:
            self.db.execute("BEGIN IMMEDIATE")
            try:
                yield self.db
            except BaseException:
                self.db.execute("ROLLBACK")
                raise
            self.db.execute("COMMIT")

    def _write(self, sql: str, args: tuple = ()) -> sqlite3.Cursor:
        with self._transaction() as db:
            return db.execute(sql, args)

    # The server's: one row per tab.
    def open_session(self, role: str) -> int:
        """A new tab's row (its name chosen later, by the student)."""
        if role not in ROLES:
            raise ClassError(f"no role {role!r}")
        lead = self.lead()
        cursor = self._write("INSERT INTO sessions (role, page, joined) VALUES (?, ?, ?)",
                             (role, lead.page if lead else 0, time.time()))
        return int(cursor.lastrowid)

    def close_session(self, session: int) -> None:
        self._write("UPDATE sessions SET connected = 0 WHERE id = ?", (session,))

    def close_all(self) -> None:
        """A server starting: no tab of the last one is connected any more, and no question is open
        (the last class's, perhaps of another lesson, would greet every student who joins)."""
        with self._transaction() as db:
            db.execute("UPDATE sessions SET connected = 0")
            db.execute("UPDATE lead SET question = NULL")

    # A tab's own row.
    def set_name(self, session: int, wanted: str) -> str:
        """Give ``session`` the name ``wanted`` (cleaned; with a number when another tab connected has
        it: a student whose tab reloaded, or who comes back after a restart, keeps their name)."""
        base = clean_name(wanted) or f"Student {session}"
        with self._transaction():
            taken = {row[0].casefold() for row in self.db.execute(
                "SELECT name FROM sessions WHERE id != ? AND name != '' AND connected = 1", (session,))}
            name, n = base, 2
            while name.casefold() in taken:
                suffix = f" {n}"
                name, n = base[:NAME_CHARS - len(suffix)] + suffix, n + 1
            self.db.execute("UPDATE sessions SET name = ? WHERE id = ?", (name, session))
        return name

    def name(self, session: int) -> str:
        row = self.db.execute("SELECT name FROM sessions WHERE id = ?", (session,)).fetchone()
        return row[0] if row else ""

    def role(self, session: int) -> str | None:
        row = self.db.execute("SELECT role FROM sessions WHERE id = ?", (session,)).fetchone()
        return row[0] if row else None

    def set_page(self, session: int, page: int, following: bool) -> None:
        self._write("UPDATE sessions SET page = ?, following = ? WHERE id = ?", (int(page), int(following), session))

    def record_best(self, session: int, figures: dict[str, Any]) -> bool:
        """Keep ``figures`` of a trained table (``return``, ``steps``, ...) if it beats the session's
        best (:func:`best_key`); whether it did."""
        with self._transaction():
            row = self.db.execute("SELECT best FROM sessions WHERE id = ?", (session,)).fetchone()
            if row is None:
                return False
            best = json.loads(row[0]) if row[0] else None
            if best is not None and best_key(best) >= best_key(figures):
                return False
            self.db.execute("UPDATE sessions SET best = ? WHERE id = ?", (json.dumps(figures), session))
        return True

    # The presenter's.
    def lead(self) -> Lead | None:
        """The presenter's page (None before a presenter has shown one)."""
        row = self.db.execute("SELECT page, settings, question FROM lead WHERE id = 1").fetchone()
        return None if row is None else Lead(row[0], json.loads(row[1]), row[2])

    def set_lead(self, page: int, settings: dict[str, Any]) -> None:
        """The presenter shows ``page`` with ``settings``; the question posed is put away."""
        self._write("INSERT INTO lead (id, page, settings, question, changed) VALUES (1, ?, ?, NULL, ?) "
                    "ON CONFLICT (id) DO UPDATE SET page = excluded.page, settings = excluded.settings, "
                    "question = NULL, changed = excluded.changed", (int(page), json.dumps(settings), time.time()))
        ring(self.signal)

    def set_settings(self, settings: dict[str, Any]) -> None:
        """The presenter's board runs on ``settings`` now, on the page it shows (a question stays posed)."""
        self._write("UPDATE lead SET settings = ?, changed = ? WHERE id = 1", (json.dumps(settings), time.time()))
        ring(self.signal)

    def pose(self, page: int, state: int, env: dict[str, Any], choices: list[str], rights: list[int],
             q: list[float]) -> int:
        """Pose a question to the class about ``state`` of the env ``env`` (``EnvConfig.to_json``); its id."""
        if not 0 < len(choices) <= MAX_CHOICES or len(q) != len(choices):
            raise ClassError("a question has 1 to 8 choices, a Q-value each")
        with self._transaction():
            cursor = self.db.execute(
                "INSERT INTO questions (page, state, env, choices, rights, q, posed) VALUES (?, ?, ?, ?, ?, ?, ?)",
                (int(page), int(state), json.dumps(env), json.dumps(choices), json.dumps([int(r) for r in rights]),
                 json.dumps([float(v) for v in q]), time.time()))
            question = int(cursor.lastrowid)
            self.db.execute("UPDATE lead SET question = ?, changed = ? WHERE id = 1", (question, time.time()))
        ring(self.signal)
        return question

    def reveal(self, question: int) -> None:
        self._write("UPDATE questions SET revealed = 1 WHERE id = ?", (question,))
        ring(self.signal)

    def put_away(self) -> None:
        """The presenter closes the question: the class goes back to the page."""
        self._write("UPDATE lead SET question = NULL, changed = ? WHERE id = 1", (time.time(),))
        ring(self.signal)

    def question(self, question: int) -> Question | None:
        row = self.db.execute("SELECT id, page, state, env, choices, rights, q, revealed FROM questions "
                              "WHERE id = ?", (question,)).fetchone()
        if row is None:
            return None
        # A question of an older class file kept only the env's id.
        config = json.loads(row[3]) if row[3].startswith("{") else {"id": row[3]}
        if not isinstance(config, dict):
            raise ClassError(f"question {question}: its env is not an env's description")
        return Question(row[0], row[1], row[2], config, tuple(json.loads(row[4])), tuple(json.loads(row[5])),
                        tuple(json.loads(row[6])), bool(row[7]))

    # A student's answer: one row, one small number.
    def answer(self, question: int, session: int, choice: int) -> None:
        """``session``'s answer to ``question`` (a later one replaces it, until the reveal: both read
        and written in one transaction, so no answer lands after the reveal)."""
        with self._transaction() as db:
            asked = self.question(question)
            if asked is None or asked.revealed or not 0 <= int(choice) < len(asked.choices):
                raise ClassError("no such question open, or no such choice")
            db.execute("INSERT INTO answers (question, session, choice, at) VALUES (?, ?, ?, ?) "
                       "ON CONFLICT (question, session) DO UPDATE SET choice = excluded.choice, at = excluded.at",
                       (question, session, int(choice), time.time()))

    def my_answer(self, question: int, session: int) -> int | None:
        row = self.db.execute("SELECT choice FROM answers WHERE question = ? AND session = ?",
                              (question, session)).fetchone()
        return None if row is None else row[0]

    def tally(self, question: int, everyone: bool = False) -> Tally | None:
        """The answers so far of the students connected now, as the presenter's line counts them (a
        student whose tab reloaded answers again from their new tab, and is counted once); with
        ``everyone``, of every tab that answered (the class's record, after it)."""
        asked = self.question(question)
        if asked is None:
            return None
        counts = [0] * len(asked.choices)
        answered = []
        for choice, name in self.db.execute(
                "SELECT a.choice, s.name FROM answers a JOIN sessions s ON s.id = a.session "
                f"WHERE a.question = ?{'' if everyone else ' AND s.connected = 1'} ORDER BY s.id", (question,)):
            counts[choice] += 1
            answered.append(name)
        waiting = [row[0] for row in self.db.execute(
            "SELECT name FROM sessions WHERE role = 'student' AND connected = 1 AND id NOT IN "
            "(SELECT session FROM answers WHERE question = ?) ORDER BY id", (question,))]
        return Tally(asked, tuple(counts), tuple(answered), tuple(waiting))

    def students(self) -> int:
        """How many students' tabs are connected."""
        return self.db.execute(
            "SELECT COUNT(*) FROM sessions WHERE role = 'student' AND connected = 1").fetchone()[0]

    def counts(self, question: int | None) -> tuple[int, int, int]:
        """(students connected, following the presenter's page, answered ``question``)."""
        lead = self.lead()
        page = lead.page if lead else 0
        connected, following = self.db.execute(
            "SELECT COUNT(*), COALESCE(SUM(following AND page = ?), 0) FROM sessions "
            "WHERE role = 'student' AND connected = 1", (page,)).fetchone()
        answered = 0 if question is None else self.db.execute(
            "SELECT COUNT(*) FROM answers a JOIN sessions s ON s.id = a.session "
            "WHERE a.question = ? AND s.connected = 1", (question,)).fetchone()[0]
        return connected, following, answered

    # The whole class, as ``taxi-tui class`` and the class board show it.
    def report(self, connected_only: bool = False) -> dict[str, Any]:
        """``{"sessions": [...], "questions": [...]}``: each tab's name, role, page (1-based),
        following, answers and best table; each question with its right answers and its counts."""
        questions = {}
        for row in self.db.execute("SELECT id FROM questions ORDER BY id"):
            asked = self.question(row[0])
            questions[asked.id] = asked
        answers: dict[int, list[dict[str, Any]]] = {}
        for question, session, choice in self.db.execute(
                "SELECT question, session, choice FROM answers ORDER BY question"):
            asked = questions[question]
            answers.setdefault(session, []).append(
                {"question": question, "choice": asked.choices[choice], "right": choice in asked.rights})
        sessions = []
        where = " WHERE connected = 1" if connected_only else ""
        for sid, role, name, page, following, connected, best in self.db.execute(
                f"SELECT id, role, name, page, following, connected, best FROM sessions{where} ORDER BY id"):
            mine = answers.get(sid, [])
            sessions.append({"id": sid, "role": role, "name": name, "page": page + 1,
                             "following": bool(following), "connected": bool(connected), "answers": mine,
                             "score": sum(a["right"] for a in mine), "best": json.loads(best) if best else None})
        listed = []
        for asked in questions.values():
            tally = self.tally(asked.id, everyone=not connected_only)
            listed.append({"id": asked.id, "page": asked.page + 1, "state": asked.state, "env": asked.env,
                           "choices": list(asked.choices), "right": [asked.choices[r] for r in asked.rights],
                           "counts": dict(zip(asked.choices, tally.counts)), "answered": len(tally.answered),
                           "revealed": asked.revealed})
        return {"sessions": sessions, "questions": listed}


@dataclass(frozen=True)
class Seat:
    """This app's place in a class: the file and its own row (from the server's variables)."""

    db: ClassDB
    session: int
    role: str

    @property
    def teacher(self) -> bool:
        return self.role == "teacher"


def seat_from_environment(environ=os.environ) -> Seat | None:
    """This process's seat in the class the server gave it, or None (not served, or no such row)."""
    path, session = environ.get(DB_ENV_VAR), environ.get(SESSION_ENV_VAR)
    if not path or not session or not session.isdigit():
        return None
    try:
        db = ClassDB(Path(path))
    except ClassError:
        return None
    role = db.role(int(session))
    if role is None:
        db.close()
        return None
    return Seat(db, int(session), role)


def read_report(saves: Path) -> dict[str, Any]:
    """The class in ``saves`` as :meth:`ClassDB.report` gives it, read from its file.

    Raises:
        ClassError: when there is no class file there, or it cannot be read.
    """
    path = Path(saves) / DB_NAME
    if not path.is_file():
        raise ClassError(f"no class in {saves} (taxi-tui serve keeps one in its saves folder)")
    try:
        with closing(ClassDB(path)) as db:
            return db.report()
    except sqlite3.Error as exc:
        raise ClassError(f"{path}: cannot read the class ({exc})") from None
    except (ValueError, KeyError, IndexError, TypeError) as exc:  # a row damaged by hand: JSON, an orphan
        raise ClassError(f"{path}: the class file is damaged ({type(exc).__name__}: {exc})") from None


_seat: list[Seat | None] = []


def class_seat() -> Seat | None:
    """This process's seat (read from the environment once), or None: not in a class."""
    if not _seat:
        _seat.append(seat_from_environment())
    return _seat[0]


def best_key(figures: dict[str, Any]) -> tuple:
    """What makes one trained table better than another: trained on the env's rewards before on
    one's own (a return on other rewards is on another scale), then the return, then fewer steps."""
    return (not figures.get("rewards"), figures["return"], -figures["steps"])


def class_figures(result, summary) -> dict[str, Any]:
    """What the class board shows of a trained table (a ``TrainResult`` and its ``Summary``)."""
    config = result.config
    share = None if summary.optimal_starts is None else summary.optimal_starts / max(summary.total_starts or 1, 1)
    return {"return": float(summary.mean_return), "steps": float(summary.mean_timesteps),
            "optimum_return": float(summary.optimum_return), "optimal_share": share,
            "episodes": int(result.episodes_done), "env": config.env.id, "alpha": config.alpha.describe(),
            "gamma": config.gamma.describe(), "epsilon": config.epsilon.describe(),
            # A return earned on rewards of one's own is no score beside the class's (see the board).
            "rewards": dict(config.env.rewards)}


def record_in_class(figures: dict[str, Any]) -> None:
    """Keep a trained table's ``figures`` as this tab's best, when it is in a class and they beat it
    (a class file that cannot be written never stops a training)."""
    seat = class_seat()
    if seat is not None:
        try:
            seat.db.record_best(seat.session, figures)
        except sqlite3.Error:
            pass


def forget_class_seat() -> None:
    """Read the environment again at the next :func:`class_seat` (tests that set the variables)."""
    _seat.clear()


class Changes:
    """Whether another tab has changed the class file since the last look: a poll that finds it
    unchanged has nothing to read (sixty tabs polling ten times a second read no rows between turns)."""

    def __init__(self, db: ClassDB) -> None:
        self.db = db
        self._seen: int | None = None

    def new(self) -> bool:
        seen, self._seen = self._seen, self.db.version()
        return seen != self._seen
