"""Replay files: one episode per versioned JSON file, and the proof that it re-simulates.

A replay holds what is needed to play the episode again (env id and kwargs, seed, start state,
the actions) and what the episode gave (rewards, next states, flags), so :func:`resimulate` can
check the second against the first. The driver's own randomness never came from the env's
generator (see :mod:`taxi_tui.engine.agents`), so the env's seed alone reproduces every step.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any

from taxi_tui import __version__
from taxi_tui.engine.agents import DRIVERS
from taxi_tui.engine.atomic import NameTaken, write_text_atomic
from taxi_tui.engine.envs import EnvConfig, make_env, penalty_reward
from taxi_tui.engine.episode import MOVE_ACTIONS, Episode, StepRecord, Tally, next_record
from taxi_tui.engine.errors import ReplayError, TaxiTuiError
from taxi_tui.engine.evaluate import reached_goal
from taxi_tui.engine.storage import QTable, saves_dir, slug

REPLAY_FORMAT = "taxi-tui-replay"
REPLAY_VERSION = 1
REPLAY_SUFFIX = ".json"

#: Stands for the steps while the header is indented, so each step can take one line.
STEPS_PLACEHOLDER = "\u0000steps\u0000"

#: Seeds gymnasium accepts (a non-negative integer); the cap keeps a file from naming a 10**400 seed.
MAX_SEED = 2**64 - 1


@dataclass(frozen=True)
class ReplayStep:
    """One recorded step: the action taken and what the env answered."""

    action: int
    reward: float
    next_state: int
    terminated: bool
    truncated: bool


@dataclass(frozen=True)
class Driver:
    """Who drove: ``kind`` is one of ``DRIVERS``; Q-agents name their table and its sha256."""

    kind: str
    epsilon: float | None = None
    agent_seed: int | None = None
    qtable: str | None = None
    qtable_sha256: str | None = None


@dataclass(frozen=True)
class ReplaySummary:
    """The episode's totals, as the stats panel shows them at its last step."""

    timesteps: int
    penalties: int
    total_reward: float
    delivered: bool


@dataclass(frozen=True)
class Replay:
    """A recorded episode.

    ``path`` is where it was loaded from or saved to; ``qtable_path`` is the driver's Q-table when
    it was found beside the replay (or in the saves folder) and its hash matched.
    """

    env: EnvConfig
    seed: int
    start_state: int
    driver: Driver
    steps: tuple[ReplayStep, ...]
    summary: ReplaySummary
    created: str
    taxi_tui_version: str = __version__
    #: True when the start state was set by hand (``--state``); otherwise ``reset(seed)`` drew it.
    start_forced: bool = False
    path: Path | None = field(default=None, compare=False)
    qtable_path: Path | None = field(default=None, compare=False)

    @property
    def states(self) -> tuple[int, ...]:
        """The start state, then the state after each step."""
        return (self.start_state, *(s.next_state for s in self.steps))

    def records(self) -> tuple[StepRecord, ...]:
        """The file's steps as the game's step records, with running counters."""
        penalty, moves = penalty_reward(self.env.id), MOVE_ACTIONS.get(self.env.family, ())
        out: list[StepRecord] = []
        tally, state = Tally(), self.start_state
        for s in self.steps:
            rec = next_record(tally, state, s.action, s.reward, s.next_state, s.terminated, s.truncated, penalty, moves)
            out.append(rec)
            tally, state = rec.tally, s.next_state
        return tuple(out)


@dataclass(frozen=True)
class ReplayCheck:
    """The result of re-simulating a replay.

    ``first_divergence`` is the index into ``steps`` of the first step whose re-simulation differs
    (None when all match); ``states`` and ``rewards`` are the re-simulated ones (``states`` starts
    with the start state), as far as the env let the recorded actions run.
    """

    matches: bool
    first_divergence: int | None
    reason: str
    states: tuple[int, ...]
    rewards: tuple[float, ...]
    records: tuple[StepRecord, ...]


@dataclass(frozen=True)
class ReplayListing:
    """A replay file in a folder: the loaded replay, or why it could not be loaded."""

    path: Path
    replay: Replay | None
    error: str | None = None


def file_sha256(path: Path) -> str:
    """The sha256 of a file's bytes, in hex."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def now_iso() -> str:
    """The local time with its UTC offset, to the second (the replay's ``created``)."""
    return datetime.now().astimezone().isoformat(timespec="seconds")


def replay_from_episode(
    episode: Episode,
    driver: str,
    qtable: QTable | None = None,
    *,
    epsilon: float | None = None,
    agent_seed: int | None = None,
    created: str | None = None,
) -> Replay:
    """Make a replay of ``episode`` as it stands (finished or not).

    Args:
        episode: the episode, with its history.
        driver: "human", "random", "q" or "epsilon".
        qtable: the Q-agent's table; its file name and sha256 are recorded when it has a path.
        epsilon: the epsilon-greedy agent's epsilon.
        agent_seed: the seed of the agent's own generator, for the record.
        created: the creation time (ISO 8601); now when None.

    Raises:
        ReplayError: for an unknown driver or a Q-table file that cannot be read.
    """
    if driver not in DRIVERS:
        raise ReplayError(f"unknown driver {driver!r} (use {', '.join(DRIVERS)})")
    name = digest = None
    if qtable is not None and qtable.path is not None:
        try:
            name, digest = qtable.path.name, file_sha256(qtable.path)
        except OSError as exc:
            raise ReplayError(f"cannot read the Q-table {qtable.path}: {exc.strerror or exc}") from None
    # The episode's own limit is the one it ran under (the tutorial's unbounded run has none).
    env = EnvConfig(episode.config.id, dict(episode.config.kwargs), episode.limit)
    steps = tuple(ReplayStep(r.action, r.reward, r.next_state, r.terminated, r.truncated) for r in episode.history)
    tally = episode.tally
    return Replay(
        env=env,
        seed=episode.seed,
        start_state=episode.start_state,
        driver=Driver(driver, epsilon, agent_seed, name, digest),
        steps=steps,
        summary=ReplaySummary(tally.timesteps, tally.penalties, tally.total_reward, reached_goal(env, episode.last)),
        created=created or now_iso(),
        start_forced=episode.start_forced,
    )


def replay_to_json(replay: Replay) -> dict[str, Any]:
    """The replay as the JSON object written to its file."""
    d, s = replay.driver, replay.summary
    return {
        "format": REPLAY_FORMAT,
        "format_version": REPLAY_VERSION,
        "created": replay.created,
        "taxi_tui_version": replay.taxi_tui_version,
        # Written here, not by EnvConfig.to_json, so the file format changes only with its version;
        # max_steps is the limit the episode ran under (0: none).
        "env": {"id": replay.env.id, "kwargs": dict(replay.env.kwargs), "max_steps": replay.env.time_limit()},
        "seed": replay.seed,
        "start_state": replay.start_state,
        "start_forced": replay.start_forced,
        "driver": {
            "kind": d.kind,
            "epsilon": d.epsilon,
            "agent_seed": d.agent_seed,
            "qtable": d.qtable,
            "qtable_sha256": d.qtable_sha256,
        },
        "steps": [
            {"action": x.action, "reward": x.reward, "next_state": x.next_state,
             "terminated": x.terminated, "truncated": x.truncated}
            for x in replay.steps
        ],
        "summary": {
            "timesteps": s.timesteps,
            "penalties": s.penalties,
            "total_reward": s.total_reward,
            "delivered": s.delivered,
        },
    }


def dumps_replay(replay: Replay) -> str:
    """The file's text: the header indented, one step per line so long episodes stay readable."""
    data = replay_to_json(replay)
    steps = ",\n".join("    " + json.dumps(x) for x in data["steps"])
    data["steps"] = STEPS_PLACEHOLDER
    text = json.dumps(data, indent=2)
    return text.replace(json.dumps(STEPS_PLACEHOLDER), f"[\n{steps}\n  ]" if steps else "[]") + "\n"


def replay_filename(replay: Replay) -> str:
    """A readable name: env (with its arguments), driver, creation time and seed."""
    try:
        stamp = datetime.fromisoformat(replay.created).strftime("%Y%m%d-%H%M%S")
    except ValueError:
        stamp = slug(replay.created) or "undated"
    env = "-".join([replay.env.id, *(f"{k}-{v}" for k, v in sorted(replay.env.kwargs.items()))])
    return f"replay-{slug(env)}-{replay.driver.kind}-{stamp}-seed{replay.seed}{REPLAY_SUFFIX}"


def save_replay(replay: Replay, folder: Path | str) -> Path:
    """Write ``replay`` atomically into ``folder`` under a new, unique name; returns the path."""
    folder = Path(folder)
    base = replay_filename(replay)
    text = dumps_replay(replay)
    path, n = folder / base, 2
    while True:
        try:
            # Two saves of one seed within a second (``r`` then ``ctrl+s``, or two recorders) must
            # not overwrite each other: the name is taken only if it is still free.
            return write_text_atomic(path, text, overwrite=False)
        except NameTaken:
            path = folder / f"{base.removesuffix(REPLAY_SUFFIX)}-{n}{REPLAY_SUFFIX}"
            n += 1
        except OSError as exc:
            raise ReplayError(f"cannot write {path}: {exc.strerror or exc}") from None


class _Reader:
    """Typed access to a parsed replay object; every problem becomes a ReplayError naming the field."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def fail(self, problem: str) -> ReplayError:
        # One line, whatever a third-party message holds.
        return ReplayError(f"{self.path}: {' '.join(problem.split())}")

    def get(self, obj: dict[str, Any], key: str, where: str = "") -> Any:
        if key not in obj:
            raise self.fail(f"missing field '{where}{key}'")
        return obj[key]

    def as_obj(self, value: Any, name: str) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(f"{name} must be an object, got {_kind(value)}")
        return value

    def as_int(self, value: Any, name: str, lo: int = 0, hi: int | None = None) -> int:
        # bool is an int subclass in Python, but true is not a state number.
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.fail(f"{name} must be a whole number, got {_kind(value)}")
        if value < lo or (hi is not None and value > hi):
            raise self.fail(f"{name} = {_short(value)} is out of range {lo}..{hi if hi is not None else ''}")
        return value

    def as_num(self, value: Any, name: str) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(f"{name} must be a number, got {_kind(value)}")
        if not math.isfinite(value):
            raise self.fail(f"{name} must be finite, got {value}")
        return float(value)

    def as_bool(self, value: Any, name: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(f"{name} must be true or false, got {_kind(value)}")
        return value

    def as_str(self, value: Any, name: str) -> str:
        if not isinstance(value, str):
            raise self.fail(f"{name} must be a string, got {_kind(value)}")
        return value


def _kind(value: Any) -> str:
    if value is None:
        return "null"
    names = {bool: "a boolean", int: "a whole number", float: "a number", str: "a string",
             list: "a list", dict: "an object"}
    return names.get(type(value), type(value).__name__)


def _short(value: Any, limit: int = 40) -> str:
    """``repr(value)`` cut to ``limit`` characters, so a message stays one readable line."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _parse(path: Path) -> Any:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise ReplayError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if not raw.strip():
        raise ReplayError(f"{path}: empty file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ReplayError(f"{path}: not a text file (not UTF-8), so not a replay") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        # JSON strings cannot span lines, so an unterminated one ran into the end of the file.
        if exc.pos >= len(text.rstrip()) or exc.msg.startswith("Unterminated string"):
            raise ReplayError(f"{path}: truncated file (the JSON stops before its end)") from None
        raise ReplayError(f"{path}: not JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})") from None
    except (ValueError, RecursionError) as exc:
        # Python refuses integers of more than 4,300 digits and nesting deeper than its stack.
        raise ReplayError(f"{path}: not a usable JSON file ({type(exc).__name__})") from None


@functools.lru_cache(maxsize=64)
def _space_sizes(env_id: str, kwargs_json: str) -> tuple[int, int]:
    """(states, actions) of an env; cached, so listing a folder of replays makes each env once."""
    env = make_env(EnvConfig(env_id, json.loads(kwargs_json)))
    try:
        return int(env.observation_space.n), int(env.action_space.n)
    finally:
        env.close()


def _read_env(rd: _Reader, data: dict[str, Any]) -> tuple[EnvConfig, int, int]:
    """The env config of the file and its numbers of states and actions."""
    env_obj = rd.as_obj(rd.get(data, "env"), "env")
    env_id = rd.as_str(rd.get(env_obj, "id", "env."), "env.id")
    kwargs = env_obj.get("kwargs")
    kwargs = {} if kwargs is None else rd.as_obj(kwargs, "env.kwargs")
    max_steps = env_obj.get("max_steps")
    if max_steps is not None:
        max_steps = rd.as_int(max_steps, "env.max_steps")
    try:
        n_states, n_actions = _space_sizes(env_id, json.dumps(kwargs, sort_keys=True))
    except TaxiTuiError as exc:
        raise rd.fail(str(exc)) from None
    except Exception as exc:  # noqa: BLE001 - kwargs from a file reach gymnasium's constructors as they are
        problem = f"{type(exc).__name__}: {_short(str(exc), 120)}"
        raise rd.fail(f"cannot make {_short(env_id)} with {_short(kwargs)}: {problem}") from None
    return EnvConfig(env_id, dict(kwargs), max_steps), n_states, n_actions


def _read_driver(rd: _Reader, data: dict[str, Any]) -> Driver:
    obj = rd.as_obj(rd.get(data, "driver"), "driver")
    kind = rd.as_str(rd.get(obj, "kind", "driver."), "driver.kind")
    if kind not in DRIVERS:
        raise rd.fail(f"driver.kind {_short(kind)} is not one of {', '.join(DRIVERS)}")
    eps = obj.get("epsilon")
    eps = None if eps is None else rd.as_num(eps, "driver.epsilon")
    seed = obj.get("agent_seed")
    seed = None if seed is None else rd.as_int(seed, "driver.agent_seed", 0, MAX_SEED)
    name, digest = obj.get("qtable"), obj.get("qtable_sha256")
    if name is not None:
        name = rd.as_str(name, "driver.qtable")
        # A bare file name only: a replay must not point the loader at other folders.
        if not name or Path(name).name != name or name in (".", ".."):
            raise rd.fail(f"driver.qtable {_short(name)} must be a plain file name")
    if digest is not None:
        digest = rd.as_str(digest, "driver.qtable_sha256")
        if len(digest) != 64 or any(c not in "0123456789abcdef" for c in digest):
            raise rd.fail("driver.qtable_sha256 is not a sha256 in hex")
    return Driver(kind, eps, seed, name, digest)


def _read_steps(rd: _Reader, data: dict[str, Any], n_states: int, n_actions: int) -> tuple[ReplayStep, ...]:
    raw = rd.get(data, "steps")
    if not isinstance(raw, list):
        raise rd.fail(f"steps must be a list, got {_kind(raw)}")
    steps = []
    for i, item in enumerate(raw):
        w = f"steps[{i}]"
        item = rd.as_obj(item, w)
        action = rd.get(item, "action", f"{w}.")
        step = ReplayStep(
            action=rd.as_int(action, f"{w}.action", 0, n_actions - 1),
            reward=rd.as_num(rd.get(item, "reward", f"{w}."), f"{w}.reward"),
            next_state=rd.as_int(rd.get(item, "next_state", f"{w}."), f"{w}.next_state", 0, n_states - 1),
            terminated=rd.as_bool(rd.get(item, "terminated", f"{w}."), f"{w}.terminated"),
            truncated=rd.as_bool(rd.get(item, "truncated", f"{w}."), f"{w}.truncated"),
        )
        if (step.terminated or step.truncated) and i != len(raw) - 1:
            raise rd.fail(f"{w} ends the episode but more steps follow it")
        steps.append(step)
    return tuple(steps)


def _read_summary(rd: _Reader, data: dict[str, Any], config: EnvConfig, steps: tuple[ReplayStep, ...]) -> ReplaySummary:
    obj = rd.as_obj(rd.get(data, "summary"), "summary")
    summary = ReplaySummary(
        timesteps=rd.as_int(rd.get(obj, "timesteps", "summary."), "summary.timesteps"),
        penalties=rd.as_int(rd.get(obj, "penalties", "summary."), "summary.penalties"),
        total_reward=rd.as_num(rd.get(obj, "total_reward", "summary."), "summary.total_reward"),
        delivered=rd.as_bool(rd.get(obj, "delivered", "summary."), "summary.delivered"),
    )
    penalty = penalty_reward(config.id)
    # The summary is derived from the steps; a disagreement means the file was edited or damaged.
    if summary.timesteps != len(steps):
        raise rd.fail(f"summary says {summary.timesteps} timesteps but the file holds {len(steps)} steps")
    penalties = sum(s.reward == penalty for s in steps)
    if summary.penalties != penalties:
        raise rd.fail(f"summary says {summary.penalties} penalties but the steps hold {penalties}")
    total = math.fsum(s.reward for s in steps)
    if not math.isclose(summary.total_reward, total, rel_tol=1e-9, abs_tol=1e-9):
        raise rd.fail(f"summary says total reward {summary.total_reward:g} but the steps add up to {total:g}")
    if summary.delivered != reached_goal(config, steps[-1] if steps else None):
        said = "delivered" if summary.delivered else "not delivered"
        raise rd.fail(f"summary says {said} but the last step says otherwise")
    return summary


def _find_qtable(rd: _Reader, driver: Driver, saves: Path | str | None) -> Path | None:
    """The driver's Q-table beside the replay or in the saves folder; its hash must match."""
    if driver.qtable is None:
        return None
    for folder in (rd.path.parent, saves_dir(saves)):
        candidate = Path(folder) / driver.qtable
        if candidate.is_file():
            if driver.qtable_sha256 is None:
                return candidate
            try:
                digest = file_sha256(candidate)
            except OSError:
                continue
            if digest != driver.qtable_sha256:
                raise rd.fail(
                    f"the Q-table {candidate} does not match the one recorded (sha256 differs): "
                    "it was changed or replaced after recording"
                )
            return candidate
    return None


def load_replay(path: Path | str, saves: Path | str | None = None) -> Replay:
    """Load and validate a replay file.

    The driver's Q-table, when it is found beside the file or in the saves folder (``saves``, else
    ``$TAXI_TUI_SAVES`` or ``./saves``), must have the recorded sha256.

    Raises:
        ReplayError: naming the file and the problem (not JSON, empty or truncated, wrong format or
            version, unknown env, bad types, actions or states out of range, a Q-table that changed).
    """
    rd = _Reader(Path(path))
    data = rd.as_obj(_parse(rd.path), "the file's top level")
    if data.get("format") != REPLAY_FORMAT:
        raise rd.fail(f"not a taxi-tui replay (format {_short(data.get('format'))}, expected {REPLAY_FORMAT!r})")
    version = data.get("format_version")
    if version != REPLAY_VERSION or isinstance(version, bool):
        raise rd.fail(f"replay format version {_short(version)} is not supported (expected {REPLAY_VERSION})")
    config, n_states, n_actions = _read_env(rd, data)
    seed = rd.as_int(rd.get(data, "seed"), "seed", 0, MAX_SEED)
    start = rd.as_int(rd.get(data, "start_state"), "start_state", 0, n_states - 1)
    forced = rd.as_bool(rd.get(data, "start_forced"), "start_forced")
    driver = _read_driver(rd, data)
    steps = _read_steps(rd, data, n_states, n_actions)
    summary = _read_summary(rd, data, config, steps)
    created = rd.as_str(rd.get(data, "created"), "created")
    version_text = data.get("taxi_tui_version")
    return Replay(
        env=config,
        seed=seed,
        start_state=start,
        driver=driver,
        steps=steps,
        summary=summary,
        created=created,
        taxi_tui_version=version_text if isinstance(version_text, str) else "unknown",
        path=rd.path,
        qtable_path=_find_qtable(rd, driver, saves),
        start_forced=forced,
    )


def resimulate(replay: Replay) -> ReplayCheck:
    """Play the replay's actions again from its seed and start state and compare every step.

    Raises:
        ReplayError: if the env cannot be made or reset as the file says.
    """
    try:
        episode = Episode(replay.env, replay.seed, replay.start_state)
        first, reason = _replay_actions(replay, episode)
        if not replay.start_forced and episode.start_forced:
            # The file says reset(seed) drew its start state: the seed must give that state.
            drawn = Episode(replay.env, replay.seed).start_state
            first, reason = 0, (f"the start: reset(seed={replay.seed}) gives state {drawn}, "
                                f"the file starts in {replay.start_state}")
    except TaxiTuiError as exc:
        raise ReplayError(f"cannot re-simulate: {exc}") from None
    except Exception as exc:  # noqa: BLE001 - env kwargs from a file can fail inside gymnasium's reset/step
        raise ReplayError(f"cannot re-simulate: {type(exc).__name__}: {_short(str(exc), 120)}") from None
    states = (episode.start_state, *(r.next_state for r in episode.history))
    rewards = tuple(r.reward for r in episode.history)
    return ReplayCheck(first is None, first, reason, states, rewards, tuple(episode.history))


def _replay_actions(replay: Replay, episode: Episode) -> tuple[int | None, str]:
    """Step ``episode`` through the replay's actions; return the first differing index and why."""
    first, reason = None, ""
    for i, step in enumerate(replay.steps):
        if episode.done:
            return (i, f"step {i + 1}: the re-simulated episode had already ended") if first is None else (first, reason)
        diff = _difference(step, episode.step(step.action))
        if diff and first is None:
            # Keep going after a difference: the viewer shows what the env makes of the rest.
            first, reason = i, f"step {i + 1}: {diff}"
    return first, reason


def _difference(step: ReplayStep, rec: StepRecord) -> str:
    for name in ("next_state", "reward", "terminated", "truncated"):
        want, got = getattr(step, name), getattr(rec, name)
        if want != got:
            return f"{name.replace('_', ' ')} {want} in the file, {got} re-simulated"
    return ""


def list_replays(folder: Path | str) -> list[ReplayListing]:
    """The replay files in ``folder``, newest first, each loaded or with the reason it cannot be."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    paths = sorted(folder.glob(f"*{REPLAY_SUFFIX}"), key=lambda p: p.stat().st_mtime, reverse=True)
    out = []
    for path in paths:
        try:
            out.append(ReplayListing(path, load_replay(path, saves=folder)))
        except ReplayError as exc:
            out.append(ReplayListing(path, None, str(exc).removeprefix(f"{path}: ")))
    return out
