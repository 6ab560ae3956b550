"""Q-tables on disk: one ``.npz`` with arrays ``q``, ``meta`` (a JSON string), the learning
curves and, for Double Q, ``tables`` (its two, whose mean is ``q``); never pickles, always written
atomically, read only within fixed bounds.
"""

from __future__ import annotations

import io
import json
import time
import zipfile
import zlib
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from taxi_tui import __version__
from taxi_tui.engine.files.atomic import NameTaken, write_atomic
from taxi_tui.engine.rl.algorithms import DEFAULT_ALGORITHM
from taxi_tui.engine.rl.envs import ENV_SPEC, EnvConfig, describe_env
from taxi_tui.engine.errors import SaveError, TaxiTuiError, printable
from taxi_tui.engine.rl.evaluate import MAX_FIGURE, SUMMARY_SPEC, Summary
from taxi_tui.engine.files.reading import FileProblem, read_bounded
from taxi_tui.engine.rl.qlearning import MAX_EPISODES, TRAIN_SPEC, Curves, TrainConfig
from taxi_tui.engine.files.schema import Bool, Fields, Int, Maybe, Num, SchemaError, Str

QTABLE_FORMAT = "taxi-tui-qtable"
QTABLE_VERSION = 1

#: Bounds checked before anything is unpacked: a Q-table of these envs is a few kilobytes.
MAX_FILE_BYTES = 16 * 2**20
MAX_UNPACKED_BYTES = 32 * 2**20
MAX_CELLS = 1_000_000
#: Saved learning curves keep at most this many points (longer runs: means of consecutive episodes).
MAX_CURVE_POINTS = 100_000
CURVE_ARRAYS = ("returns", "steps", "penalties")
GREEDY_ARRAYS = ("greedy_episodes", "greedy_returns")
MEMBERS = {f"{name}.npy" for name in ("q", "meta", "tables", *CURVE_ARRAYS, *GREEDY_ARRAYS)}


@dataclass(frozen=True)
class TableMeta:
    """The header of a saved Q-table: what it was trained on, how, and what it is worth."""

    env: EnvConfig
    train: TrainConfig | None = None
    episodes: int | None = None
    trainer: str | None = None
    env_steps: int | None = None
    #: A planner's planning updates, apart from its env steps (None: not a planner, or an older file).
    planning_updates: int | None = None
    training_seconds: float | None = None
    cancelled: bool = False
    created: str | None = None
    taxi_tui_version: str | None = None
    summary: Summary | None = None

    @property
    def preset(self) -> str | None:
        return None if self.train is None else self.train.preset

    @property
    def seed(self) -> int | None:
        return None if self.train is None else self.train.seed

    @property
    def algorithm(self) -> str:
        """The algorithm that learned the table (Q-learning for files that do not say)."""
        return DEFAULT_ALGORITHM if self.train is None else self.train.algorithm

    def to_json(self) -> dict[str, Any]:
        train = self.train
        return {
            "env": self.env.to_json(),
            "train": None if train is None else train.to_json(),
            "algorithm": self.algorithm,
            # For people reading the file; taxi-tui reads ``train``.
            "hyperparameters": None if train is None else {
                "alpha": train.alpha.describe(), "gamma": train.gamma.describe(),
                "epsilon": train.epsilon.describe(), "q_init": train.q_init,
            },
            "episodes": self.episodes,
            "seed": self.seed,
            "trainer": self.trainer,
            "env_steps": self.env_steps,
            "planning_updates": self.planning_updates,
            "training_seconds": self.training_seconds,
            "cancelled": self.cancelled,
            "created": self.created or time.strftime("%Y-%m-%dT%H:%M:%S%z"),
            "taxi_tui_version": self.taxi_tui_version or __version__,
            "evaluation": None if self.summary is None else self.summary.to_json(),
        }


META_SPEC = Fields(
    required={"format": Str(64, (QTABLE_FORMAT,)), "format_version": Int(QTABLE_VERSION, QTABLE_VERSION),
              "env": ENV_SPEC},
    optional={
        "train": (Maybe(TRAIN_SPEC), None),
        "episodes": (Maybe(Int(0, MAX_EPISODES)), None),
        "trainer": (Maybe(Str(16)), None),
        "env_steps": (Maybe(Int(0)), None),
        "planning_updates": (Maybe(Int(0)), None),
        "training_seconds": (Maybe(Num(0, MAX_FIGURE)), None),
        "cancelled": (Maybe(Bool()), False),
        "created": (Maybe(Str(64)), None),
        "taxi_tui_version": (Maybe(Str(64)), None),
        "evaluation": (Maybe(SUMMARY_SPEC), None),
        # For people reading the file, as "hyperparameters": taxi-tui reads ``train.algorithm``.
        "algorithm": (Maybe(Str(32)), None),
    },
    build=lambda f: TableMeta(
        env=f["env"], train=f["train"], episodes=f["episodes"], trainer=f["trainer"], env_steps=f["env_steps"],
        planning_updates=f["planning_updates"], training_seconds=f["training_seconds"],
        cancelled=bool(f["cancelled"]), created=f["created"], taxi_tui_version=f["taxi_tui_version"],
        summary=f["evaluation"],
    ),
)


@dataclass(frozen=True, eq=False)
class QTable:
    """A loaded (or just trained) Q-table with its header and, when saved with them, its curves."""

    q: np.ndarray
    meta: TableMeta
    path: Path | None = None
    curves: Curves | None = None
    #: Double Q's two tables, shape (2, states, actions), that learning goes on from; ``q`` is their mean.
    tables: np.ndarray | None = None

    @property
    def env(self) -> EnvConfig:
        return self.meta.env

    @property
    def name(self) -> str:
        return printable(self.path.name) if self.path else "(unsaved)"


def save_qtable(path: Path, q: np.ndarray, meta: TableMeta | dict[str, Any], *, overwrite: bool = True,
                curves: Curves | None = None, tables: np.ndarray | None = None) -> Path:
    """Write ``q``, ``meta``, ``curves`` and Double Q's ``tables`` atomically to ``path`` (``.npz``).

    With ``overwrite=False`` a taken name gets ``-2``, ``-3`` ... instead (two runs in one second).

    Raises:
        SaveError: when the file cannot be written (the message names it and why).
    """
    header = meta.to_json() if isinstance(meta, TableMeta) else dict(meta)
    text = json.dumps({**header, "format": QTABLE_FORMAT, "format_version": QTABLE_VERSION}, sort_keys=True,
                      default=_jsonable)
    arrays: dict[str, np.ndarray] = {"q": np.ascontiguousarray(q, dtype=np.float64), "meta": np.array(text)}
    if tables is not None:
        arrays["tables"] = np.ascontiguousarray(tables, dtype=np.float64)
    if curves is not None:
        small = curves.binned(MAX_CURVE_POINTS)
        exact = small.per_point == 1
        arrays.update(returns=np.asarray(small.returns, dtype=np.float64),
                      steps=np.asarray(small.steps, dtype=np.int64 if exact else np.float64),
                      penalties=np.asarray(small.penalties, dtype=np.int64 if exact else np.float64))
        if curves.greedy_episodes is not None and curves.greedy_returns is not None:
            arrays.update(greedy_episodes=np.asarray(curves.greedy_episodes[:MAX_CURVE_POINTS], dtype=np.int64),
                          greedy_returns=np.asarray(curves.greedy_returns[:MAX_CURVE_POINTS], dtype=np.float64))
    path, base, n = Path(path), Path(path), 2
    while True:
        try:
            return write_atomic(path, lambda f: np.savez_compressed(f, **arrays), overwrite=overwrite)
        except NameTaken:
            path = base.with_name(f"{base.stem}-{n}{base.suffix}")
            n += 1
        except (OSError, TaxiTuiError) as exc:
            reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else str(exc)
            raise SaveError(f"cannot write {printable(path)}: {reason}") from None


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def load_qtable(path: Path, expect_env: EnvConfig | None = None, shape: tuple[int, int] | None = None) -> QTable:
    """Load and validate a Q-table: a regular file, bounded before it is unpacked, no pickles.

    Raises:
        SaveError: naming the file and what is wrong with it.
    """
    path = Path(path)

    def fail(problem: str) -> SaveError:
        return SaveError(f"{printable(path)}: {problem}")

    try:
        data = read_bounded(path, MAX_FILE_BYTES)
    except FileProblem as exc:
        raise fail(str(exc)) from None
    arrays = _unpack(data, fail)
    missing = {"q", "meta"} - arrays.keys()
    if missing:
        raise fail(f"missing array(s) {', '.join(sorted(missing))}")
    q = _check_q(arrays["q"], fail)
    tables = _check_tables(arrays.get("tables"), q.shape, fail)
    meta = _read_meta(arrays["meta"], fail)
    curves = _read_curves(arrays, fail)
    if curves is not None and meta.episodes and len(curves.returns) and meta.episodes > len(curves.returns):
        # Saved as means of consecutive episodes: as many per point as the run had episodes per point.
        curves = replace(curves, per_point=-(-meta.episodes // len(curves.returns)))
    table = QTable(q=q, meta=meta, path=path, curves=curves, tables=tables)
    problem = qtable_mismatch(table, expect_env, shape)
    if problem:
        raise fail(problem)
    return table


def _unpack(data: bytes, fail) -> dict[str, np.ndarray]:
    """The archive's arrays, each checked against the declared sizes before it is inflated."""
    buffer = io.BytesIO(data)
    if not zipfile.is_zipfile(buffer):
        raise fail("not an .npz file (not a zip archive)")
    arrays: dict[str, np.ndarray] = {}
    try:
        with zipfile.ZipFile(buffer) as archive:
            infos = archive.infolist()
            odd = sorted({i.filename for i in infos} - MEMBERS)
            if odd:
                raise fail(f"holds unexpected member(s) {printable(', '.join(odd))[:80]}")
            if len(infos) != len({i.filename for i in infos}):
                # Each copy would be read and parsed: thousands of them are minutes of work.
                raise fail("holds the same member more than once")
            if any(i.flag_bits & 0x1 for i in infos):
                raise fail("holds an encrypted member (taxi-tui saves are never encrypted)")
            unpacked = sum(i.file_size for i in infos)
            if unpacked > MAX_UNPACKED_BYTES:
                raise fail(f"would unpack to {unpacked:,} bytes, over the limit of {MAX_UNPACKED_BYTES:,}")
            for info in infos:
                member = archive.read(info)  # stops at the declared size and checks the CRC
                _check_npy_header(member, info.filename, fail)
                arrays[info.filename.removesuffix(".npy")] = np.load(io.BytesIO(member), allow_pickle=False)
    except SaveError:
        raise
    except ValueError as exc:
        if "pickle" in str(exc).lower():
            raise fail("holds a pickled object; refusing to load it") from None
        raise fail("holds an array that is not numpy .npy data") from None
    except (OSError, zipfile.BadZipFile, EOFError, zlib.error, NotImplementedError, RuntimeError) as exc:
        raise fail(f"unreadable: {printable(exc)[:120]}") from None
    return arrays


def _check_npy_header(member: bytes, name: str, fail) -> None:
    """Refuse a member whose .npy header declares more data than it holds, before numpy sees it:
    ``np.load`` would allocate the declared array first (a few bytes can claim 80 GB)."""
    if not member.startswith(b"\x93NUMPY"):
        raise fail("holds an array that is not numpy .npy data")
    stream = io.BytesIO(member)
    try:
        version = np.lib.format.read_magic(stream)
        shape, _fortran, dtype = (np.lib.format.read_array_header_1_0(stream) if version == (1, 0)
                                  else np.lib.format.read_array_header_2_0(stream))
    except (ValueError, SyntaxError, TypeError) as exc:
        raise fail(f"holds an array whose header is unreadable ({printable(exc)[:60]})") from None
    if dtype.hasobject:
        raise fail("holds a pickled object; refusing to load it")
    declared = int(np.prod(shape, dtype=object)) * dtype.itemsize
    present = len(member) - stream.tell()
    if declared != present:
        raise fail(f"array {printable(name)[:20]} declares {declared:,} bytes of data but holds {present:,}")


def _check_q(q: Any, fail) -> np.ndarray:
    if not isinstance(q, np.ndarray):
        raise fail("holds an array that is not numpy .npy data")
    if q.dtype != np.float64:
        raise fail(f"array q has dtype {q.dtype}, expected float64")
    if q.ndim != 2 or q.size == 0:
        raise fail(f"array q has shape {q.shape}, expected (states, actions)")
    if q.size > MAX_CELLS:
        raise fail(f"array q has {q.size:,} values, more than any env here needs ({MAX_CELLS:,})")
    return _check_values(q, "q", fail)


def _check_values(a: np.ndarray, name: str, fail) -> np.ndarray:
    if a.dtype != np.float64:
        raise fail(f"array {name} has dtype {a.dtype}, expected float64")
    if not np.all(np.isfinite(a)):
        raise fail(f"array {name} holds NaN or infinite values")
    if np.abs(a).max() > MAX_FIGURE:
        raise fail(f"array {name} holds values beyond +-{MAX_FIGURE:g}, which no reward of these envs gives")
    return a


def _check_tables(tables: Any, shape: tuple[int, ...], fail) -> np.ndarray | None:
    """Double Q's two tables: absent, or two of ``q``'s shape with sane values."""
    if tables is None:
        return None
    if not isinstance(tables, np.ndarray) or tables.shape != (2, *shape):
        got = tables.shape if isinstance(tables, np.ndarray) else type(tables).__name__
        raise fail(f"array tables has shape {got}, expected (2, {shape[0]}, {shape[1]}) beside q")
    return _check_values(tables, "tables", fail)


def _read_meta(meta_arr: Any, fail) -> TableMeta:
    if not isinstance(meta_arr, np.ndarray) or meta_arr.dtype.kind != "U" or meta_arr.ndim != 0:
        raise fail("array meta is not a JSON string")
    try:
        data = json.loads(str(meta_arr))
    except json.JSONDecodeError as exc:
        raise fail(f"meta is not valid JSON: {exc.msg}") from None
    except (ValueError, RecursionError) as exc:
        raise fail(f"meta is not usable JSON ({type(exc).__name__})") from None
    if not isinstance(data, dict) or data.get("format") != QTABLE_FORMAT:
        raise fail("meta is not a taxi-tui Q-table header")
    version = data.get("format_version")
    if version != QTABLE_VERSION or isinstance(version, bool):
        raise fail(f"format version {printable(repr(version))[:20]} is not supported (expected {QTABLE_VERSION})")
    try:
        return META_SPEC.read(data, "meta")
    except (SchemaError, TaxiTuiError) as exc:
        raise fail(str(exc)) from None


def _read_curves(arrays: dict[str, np.ndarray], fail) -> Curves | None:
    present = [name for name in CURVE_ARRAYS if name in arrays]
    if not present:
        return None
    if len(present) != len(CURVE_ARRAYS):
        raise fail(f"holds only some learning curves ({', '.join(present)})")
    curves = [arrays[name] for name in CURVE_ARRAYS]
    # (A 0-d array has no length: its shape is asked, never its len.)
    n = curves[0].shape[0] if curves[0].ndim == 1 else 0
    for name, a in zip(CURVE_ARRAYS, curves):
        if a.ndim != 1 or a.shape[0] != n or a.dtype.kind not in "iuf":
            raise fail(f"curve {name} is not a list of {n} numbers")
        if a.size and (not np.all(np.isfinite(a)) or np.abs(a).max() > MAX_FIGURE):
            raise fail(f"curve {name} holds values that are not sane figures")
    episodes, greedy = arrays.get("greedy_episodes"), arrays.get("greedy_returns")
    if (episodes is None) != (greedy is None):
        raise fail("holds only half of the greedy curve")
    if episodes is not None and (episodes.ndim != 1 or greedy.shape != episodes.shape or episodes.dtype.kind not in "iu"
                                 or greedy.dtype.kind != "f" or not np.all(np.isfinite(greedy))
                                 or (greedy.size and np.abs(greedy).max() > MAX_FIGURE)):
        raise fail("the greedy curve is not two matching lists of sane numbers")
    return Curves(*curves, 1, episodes, greedy)


def qtable_mismatch(table: QTable, env: EnvConfig | None, shape: tuple[int, int] | None) -> str | None:
    """Why ``table`` does not fit ``env`` and ``shape`` (each checked when given), or None."""
    if env is not None:
        got = table.env
        if not got.same_env(env):
            hint = ""
            if "desc" in got.kwargs and "desc" not in env.kwargs:
                hint = " (a map of its own: give it with --env-arg desc=FILE)"
            return f"trained on {describe_env(got)}{hint}, not on {describe_env(env)}"
    if shape is not None and table.q.shape != tuple(shape):
        return f"array q has shape {table.q.shape}, the env needs {tuple(shape)}"
    return None
