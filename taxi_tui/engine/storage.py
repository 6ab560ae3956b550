"""Q-tables on disk: one ``.npz`` with arrays ``q`` and ``meta`` (a JSON string); never pickles."""

from __future__ import annotations

import json
import os
import time
import zipfile
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from taxi_tui.engine.atomic import NameTaken, write_atomic
from taxi_tui.engine.envs import EnvConfig, describe_env
from taxi_tui.engine.errors import SaveError

QTABLE_FORMAT = "taxi-tui-qtable"
QTABLE_VERSION = 1
SAVES_ENV_VAR = "TAXI_TUI_SAVES"


def saves_dir(override: str | os.PathLike | None = None) -> Path:
    """The saves folder: ``override``, else ``$TAXI_TUI_SAVES``, else ``./saves``."""
    return Path(override or os.environ.get(SAVES_ENV_VAR) or "saves")


def timestamp() -> str:
    """Local time for file names, sortable."""
    return time.strftime("%Y%m%d-%H%M%S")


def slug(text: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "-" for c in text).strip("-").lower()


@dataclass(frozen=True, eq=False)
class QTable:
    """A loaded Q-table with its metadata."""

    q: np.ndarray
    meta: dict[str, Any]
    path: Path | None = None

    @property
    def env(self) -> EnvConfig:
        return EnvConfig.from_json(self.meta["env"])

    @property
    def name(self) -> str:
        return self.path.name if self.path else "(unsaved)"


def save_qtable(path: Path, q: np.ndarray, meta: dict[str, Any], *, overwrite: bool = True) -> Path:
    """Write ``q`` and ``meta`` atomically to ``path`` (``.npz``).

    With ``overwrite=False`` a taken name gets ``-2``, ``-3`` ... instead (two runs in one second).
    """
    q = np.ascontiguousarray(q, dtype=np.float64)
    full = {"format": QTABLE_FORMAT, "format_version": QTABLE_VERSION, **meta}
    text = json.dumps(full, sort_keys=True, default=_jsonable)
    path, base, n = Path(path), Path(path), 2
    while True:
        try:
            return write_atomic(path, lambda f: np.savez(f, q=q, meta=np.array(text)), overwrite=overwrite)
        except NameTaken:
            path = base.with_name(f"{base.stem}-{n}{base.suffix}")
            n += 1
        except OSError as exc:
            raise SaveError(f"cannot write {path}: {exc.strerror or exc}") from None


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def load_qtable(path: Path, expect_env: EnvConfig | None = None, shape: tuple[int, int] | None = None) -> QTable:
    """Load and validate a Q-table.

    Raises:
        SaveError: naming the file and what is wrong with it.
    """
    path = Path(path)

    def fail(problem: str) -> SaveError:
        return SaveError(f"{path}: {problem}")

    if not path.is_file():
        raise fail("no such file")
    if not zipfile.is_zipfile(path):
        raise fail("not an .npz file (not a zip archive)")
    try:
        with np.load(path, allow_pickle=False) as data:
            names = set(data.files)
            missing = {"q", "meta"} - names
            if missing:
                raise fail(f"missing array(s) {', '.join(sorted(missing))}")
            q = data["q"]
            meta_arr = data["meta"]
    except SaveError:
        raise
    except ValueError as exc:
        if "pickle" in str(exc).lower():
            raise fail("holds a pickled object; refusing to load it") from None
        raise fail(f"unreadable array: {exc}") from None
    except (OSError, zipfile.BadZipFile, EOFError, zlib.error) as exc:
        raise fail(f"unreadable: {exc}") from None
    if not isinstance(q, np.ndarray) or not isinstance(meta_arr, np.ndarray):
        raise fail("holds an array that is not numpy .npy data")
    if q.dtype != np.float64:
        raise fail(f"array q has dtype {q.dtype}, expected float64")
    if q.ndim != 2:
        raise fail(f"array q has shape {q.shape}, expected (states, actions)")
    if not np.all(np.isfinite(q)):
        raise fail("array q holds NaN or infinite values")
    if meta_arr.dtype.kind != "U" or meta_arr.ndim != 0:
        raise fail("array meta is not a JSON string")
    try:
        meta = json.loads(str(meta_arr))
    except json.JSONDecodeError as exc:
        raise fail(f"meta is not valid JSON: {exc.msg}") from None
    if not isinstance(meta, dict) or meta.get("format") != QTABLE_FORMAT:
        raise fail("meta is not a taxi-tui Q-table header")
    if meta.get("format_version") != QTABLE_VERSION:
        raise fail(f"format version {meta.get('format_version')!r} is not supported (expected {QTABLE_VERSION})")
    env = meta.get("env")
    if not isinstance(env, dict) or not isinstance(env.get("id"), str):
        raise fail("meta names no environment")
    if not isinstance(env.get("kwargs") or {}, dict):
        raise fail("meta's env kwargs are not an object")
    if not (env.get("max_steps") is None or type(env.get("max_steps")) is int):
        raise fail("meta's env max_steps is not a whole number")
    table = QTable(q=q, meta=meta, path=path)
    problem = qtable_mismatch(table, expect_env, shape)
    if problem:
        raise fail(problem)
    return table


def qtable_mismatch(table: QTable, env: EnvConfig | None, shape: tuple[int, int] | None) -> str | None:
    """Why ``table`` does not fit ``env`` and ``shape`` (each checked when given), or None."""
    if env is not None:
        got = table.env
        if got.id != env.id or dict(got.kwargs) != dict(env.kwargs):
            return f"trained on {describe_env(got)}, not on {describe_env(env)}"
    if shape is not None and table.q.shape != tuple(shape):
        return f"array q has shape {table.q.shape}, the env needs {tuple(shape)}"
    return None


def list_qtables(folder: Path) -> list[Path]:
    """Q-table files in ``folder``, newest first."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    return sorted(folder.glob("*.npz"), key=lambda p: p.stat().st_mtime, reverse=True)


def newest_qtable(
    folder: Path, env: EnvConfig | None = None, shape: tuple[int, int] | None = None
) -> QTable | None:
    """The newest loadable Q-table in ``folder`` (for ``env`` and of ``shape`` when given), or None."""
    for path in list_qtables(folder):
        try:
            return load_qtable(path, expect_env=env, shape=shape)
        except SaveError:
            continue
    return None


def qtable_path(folder: Path, env: EnvConfig, label: str, seed: int | None) -> Path:
    """A readable file name for a new Q-table: env (with its arguments), label, seed and time."""
    name = "-".join([env.id, *(f"{k}-{v}" for k, v in sorted(env.kwargs.items()))])
    return Path(folder) / f"qtable-{slug(name)}-{slug(label)}-seed{seed}-{timestamp()}.npz"
