"""The saves folder: where it is, what is in it, and which Q-table a command should use.

A command that picks a table by itself takes the best-evaluated one trained for its env (not
merely the newest: one cancelled experiment must not become everyone's table), skips broken
files saying why, and says which table it took.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS, DEFAULT_ALGORITHM
from taxi_tui.engine.rl.envs import EnvConfig, arg_text, describe_env
from taxi_tui.engine.errors import SaveError, printable
from taxi_tui.engine.files import QTABLE_SUFFIX
from taxi_tui.engine.files.reading import describe_os_error
from taxi_tui.engine.files.saves_index import Listed, Reader, list_headers

if TYPE_CHECKING:  # the file format (and numpy) are loaded when a table is read
    from taxi_tui.engine.files.storage import QTable

SAVES_ENV_VAR = "TAXI_TUI_SAVES"


def saves_dir(override: str | os.PathLike | None = None) -> Path:
    """The saves folder: ``override``, else ``$TAXI_TUI_SAVES``, else ``./saves`` (``~`` expanded)."""
    return expand_home(override or os.environ.get(SAVES_ENV_VAR) or "saves")


def expand_home(path: str | os.PathLike) -> Path:
    """``path`` with a leading ``~`` or ``~user`` expanded.

    Raises:
        SaveError: for a ``~user`` whose home is unknown (Path.expanduser raises RuntimeError).
    """
    try:
        return Path(path).expanduser()
    except RuntimeError:
        raise SaveError(f"{printable(path)}: no such user's home folder") from None


def timestamp() -> str:
    """Local time for file names, sortable."""
    return time.strftime("%Y%m%d-%H%M%S")


def slug(text: str) -> str:
    """``text`` as a safe part of a file name: letters, digits, ``-``, ``_`` and ``.`` only."""
    return "".join(c if c.isalnum() and c.isascii() or c in "-_." else "-" for c in text).strip("-.").lower()


def modified(path: Path) -> float:
    """When ``path`` changed last (its link's time for a dangling link; 0 when it has gone)."""
    for stat in (os.stat, os.lstat):
        try:
            return stat(path).st_mtime
        except OSError:
            continue
    return 0.0


def list_files(folder: Path, suffix: str) -> list[Path]:
    """The entries of ``folder`` ending in ``suffix``, newest first (odd ones included: loading says
    what is wrong with them); an unreadable folder lists nothing."""
    folder = Path(folder)
    try:
        paths = [p for p in folder.iterdir() if p.name.endswith(suffix)] if folder.is_dir() else []
    except OSError:
        return []
    return sorted(paths, key=modified, reverse=True)


def folder_problem(folder: Path) -> str | None:
    """Why ``folder`` cannot be listed (``permission denied``, ``not a folder``), or None when it
    can (or does not exist yet: it is made when something is saved)."""
    folder = Path(folder)
    if not folder.exists():
        return None
    if not folder.is_dir():
        return "not a folder"
    try:
        os.listdir(folder)
    except OSError as exc:
        return describe_os_error(exc)
    return None


def list_qtables(folder: Path) -> list[Path]:
    """Q-table files in ``folder``, newest first."""
    return list_files(folder, QTABLE_SUFFIX)


def qtable_path(folder: Path, env: EnvConfig, label: str, seed: int | None) -> Path:
    """A readable file name for a new Q-table: env (with its arguments), label, seed and time."""
    return Path(folder) / f"qtable-{env_slug(env)}-{slug(label)}-seed{seed}-{timestamp()}{QTABLE_SUFFIX}"


def env_slug(env: EnvConfig) -> str:
    """The env as part of a file name: id, arguments and changed rewards (``taxi-v4-rewards-step-0``)."""
    parts = [env.id, *(f"{k}-{arg_text(k, v) if k == 'desc' else v}" for k, v in sorted(env.kwargs.items()))]
    if env.rewards:
        parts += ["rewards", *(f"{k}-{v:g}" for k, v in sorted(env.rewards.items()))]
    return slug("-".join(parts))[:100]


def describe_table(table: QTable) -> str:
    """``qtable-....npz (preset fast, 1,500 episodes, optimal from 300/300 start states)``."""
    meta, parts = table.meta, []
    if meta.algorithm != DEFAULT_ALGORITHM:  # Q-learning tables, most of them, say nothing new
        parts.append(ALGORITHM_LABELS[meta.algorithm])
    parts.append(f"preset {meta.preset}" if meta.preset else "custom settings" if meta.train else "no training record")
    if meta.episodes is not None:
        parts.append(f"{meta.episodes:,} episodes" + (", cancelled" if meta.cancelled else ""))
    summary = meta.summary
    if summary is not None and summary.optimal_starts is not None:
        parts.append(f"optimal from {summary.optimal_starts}/{summary.total_starts} start states")
    elif summary is not None:
        parts.append(f"greedy return {summary.mean_return:.2f}, success {summary.success_rate:.0%}")
    else:
        parts.append("not evaluated")
    return f"{table.name} ({', '.join(parts)})"


def qtable_header(path: Path) -> dict:
    """What the open dialog and picking a table need of a Q-table file, as JSON (kept in the saves
    folder's index): its env, shape, training and evaluation, or ``error``: why it cannot be loaded."""
    from taxi_tui.engine.files.storage import load_qtable

    try:
        table = load_qtable(path)
    except SaveError as exc:
        return {"error": str(exc).removeprefix(f"{printable(path)}: ")}
    meta, s = table.meta, table.meta.summary
    return {
        "env": env_header(meta.env), "shape": list(table.q.shape), "preset": meta.preset, "trained": meta.train is not None,
        "cancelled": meta.cancelled, "episodes": meta.episodes, "created": meta.created,
        "summary": None if s is None else {
            "optimal_starts": s.optimal_starts, "total_starts": s.total_starts, "mean_return": s.mean_return,
            "mean_penalties": s.mean_penalties, "success_rate": s.success_rate},
    }


def env_header(env: EnvConfig) -> dict:
    """An env as a file header keeps it (not ``to_json()``: an env this machine lacks still lists)."""
    return {"id": env.id, "kwargs": dict(env.kwargs), "max_steps": env.max_steps, "rewards": dict(env.rewards)}


def header_env(header: dict) -> EnvConfig:
    """The env a file's header names (see :func:`env_header`)."""
    env = header["env"]
    return EnvConfig(env["id"], env["kwargs"], env["max_steps"], env["rewards"])


def valid_header(h: object, check: Callable[[dict], bool]) -> bool:
    """Whether ``h``, taken from the index, is a header: an ``error``, or an env ``check`` accepts with the rest."""
    if not isinstance(h, dict):
        return False
    if "error" in h:
        return isinstance(h["error"], str)
    env = h.get("env")
    return (isinstance(env, dict) and isinstance(env.get("id"), str) and isinstance(env.get("kwargs"), dict)
            and isinstance(env.get("rewards"), dict) and maybe(env.get("max_steps"), int) and check(h))


def maybe(value: object, kind: type) -> bool:
    """Whether ``value`` is None or exactly of ``kind`` (a bool is no int here)."""
    return value is None or type(value) is kind


def number(value: object) -> bool:
    """Whether ``value`` is a finite int or float (a bool is none)."""
    return type(value) in (int, float) and math.isfinite(value)


def _valid_qtable_header(h: dict) -> bool:
    shape, s = h.get("shape"), h.get("summary")
    return (isinstance(shape, list) and len(shape) == 2 and all(type(n) is int for n in shape)
            and maybe(h.get("preset"), str) and isinstance(h.get("trained"), bool)
            and isinstance(h.get("cancelled"), bool) and maybe(h.get("episodes"), int)
            and maybe(h.get("created"), str)
            and (s is None or isinstance(s, dict) and maybe(s.get("optimal_starts"), int)
                 and maybe(s.get("total_starts"), int)
                 and all(number(s.get(k)) for k in ("mean_return", "mean_penalties", "success_rate"))))


QTABLE_READER = Reader(qtable_header, lambda h: valid_header(h, _valid_qtable_header))


def _rank(listed: Listed) -> tuple:
    """Sort key, best first when reversed: finished, evaluated, optimal share, return, newest."""
    h = listed.header
    s = h["summary"]
    share = -1.0 if s is None or s["optimal_starts"] is None else s["optimal_starts"] / max(s["total_starts"] or 1, 1)
    return (not h["cancelled"], s is not None, share, -1e18 if s is None else s["mean_return"], listed.mtime)


@dataclass(frozen=True)
class Pick:
    """The table a command takes by itself (None: there is none), the files skipped, and why."""

    table: QTable | None
    candidates: int
    skipped: tuple[tuple[Path, str], ...] = ()

    def describe(self, env: EnvConfig) -> str:
        """One line: which table and why it was chosen."""
        if self.table is None:
            return f"no Q-table for {describe_env(env)} in the saves folder"
        why = "the only one" if self.candidates == 1 else f"the best-evaluated of {self.candidates}"
        return f"using {describe_table(self.table)}: {why} for {describe_env(env)}"

    def skipped_lines(self) -> list[str]:
        return [f"skipped {printable(path.name)}: {reason}" for path, reason in self.skipped]


def pick_qtable(folder: Path, env: EnvConfig, shape: tuple[int, int]) -> Pick:
    """The best-evaluated loadable table for ``env`` in ``folder``; broken files are skipped, with why.

    Tables are ranked by their headers (the saves folder's index: a big folder is not read again)
    and only the best is loaded; one that no longer loads is skipped for the next best.
    Tables of other envs are not candidates and not "broken": they are simply not for this env.
    """
    from taxi_tui.engine.files.storage import load_qtable

    found: list[Listed] = []
    skipped: list[tuple[Path, str]] = []
    for listed in list_headers(folder, {QTABLE_SUFFIX: QTABLE_READER}):
        h = listed.header
        if "error" in h:
            skipped.append((listed.path, h["error"]))
        elif header_env(h).same_env(env):
            if tuple(h["shape"]) == tuple(shape):
                found.append(listed)
            else:
                skipped.append((listed.path, f"array q has shape {tuple(h['shape'])}, the env needs {tuple(shape)}"))
    # Newest first, so that among equals the newest wins, as max() over the list did.
    ranked = sorted(found, key=_rank, reverse=True)
    for listed in ranked:
        try:
            table = load_qtable(listed.path, expect_env=env, shape=shape)
        except SaveError as exc:
            skipped.append((listed.path, str(exc).removeprefix(f"{printable(listed.path)}: ")))
            continue
        return Pick(table, len(found), tuple(skipped))
    return Pick(None, len(found), tuple(skipped))
