"""Replay files: one episode per versioned JSON file, and the proof that it re-simulates.

A replay holds what is needed to play the episode again (env id and kwargs, seed, start state,
the actions) and what the episode gave (rewards, next states, flags), so :func:`resimulate` can
check the second against the first. The drivers' own randomness never came from the env's
generator (see :mod:`taxi_tui.engine.rl.agents`), so the env's seed alone reproduces every step.

Version 2 records who drove each step (you, the random agent, a Q-agent ...); version 1 files,
which name one driver for the whole episode, still load.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import Any, Sequence

from taxi_tui import __version__
from taxi_tui.engine.rl.agents import DRIVERS, QTABLE_DRIVERS
from taxi_tui.engine.files.atomic import NameTaken, write_text_atomic
from taxi_tui.engine.rl.envs import ENV_SPEC, MAX_SEED, EnvConfig, penalty_reward, space_sizes
from taxi_tui.engine.rl.episode import MAX_STEPS as MAX_EPISODE_STEPS
from taxi_tui.engine.rl.episode import Episode, Rules, StepRecord, Tally, next_record
from taxi_tui.engine.errors import ReplayError, TaxiTuiError, printable
from taxi_tui.engine.rl.evaluate import MAX_FIGURE, reached_goal
from taxi_tui.engine.files.reading import FileProblem, is_regular_file, read_bounded
from taxi_tui.engine.files.saves import (
    env_header, env_slug, list_files, maybe, number, saves_dir, slug, valid_header,
)
from taxi_tui.engine.files.saves_index import Reader
from taxi_tui.engine.files.schema import Bool, Fields, Int, ListOf, Maybe, Num, SchemaError, Str, kind
from taxi_tui.engine.files.storage import MAX_FILE_BYTES as MAX_QTABLE_BYTES
from taxi_tui.engine.files.storage import QTable

REPLAY_FORMAT = "taxi-tui-replay"
REPLAY_VERSION = 2
READABLE_VERSIONS = (1, 2)
REPLAY_SUFFIX = ".json"

#: The longest episode a replay may hold: far beyond real ones (a random Taxi trip averages about
#: 2,800 steps), and where an episode without a time limit stops.
MAX_STEPS = MAX_EPISODE_STEPS
#: The file size that fits ``MAX_STEPS`` steps with room to spare; larger files are refused unread.
MAX_REPLAY_BYTES = 16 * 2**20
#: Q-table files are hashed in chunks of this size, never read whole.
HASH_CHUNK = 1 << 20

#: Stands for the steps while the header is indented, so each step can take one line.
STEPS_PLACEHOLDER = "\u0000steps\u0000"


@dataclass(frozen=True)
class ReplayStep:
    """One recorded step: the action taken, what the env answered, and who drove it."""

    action: int
    reward: float
    next_state: int
    terminated: bool
    truncated: bool
    driver: str = "human"


@dataclass(frozen=True)
class Driver:
    """One driver of the episode: ``kind`` is one of ``DRIVERS``; Q-agents name their table and its sha256."""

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

    ``path`` is where it was loaded from or saved to; ``qtable_path`` is the Q-agents' table when
    it was found beside the replay (or in the saves folder) and its hash matched.
    """

    env: EnvConfig
    seed: int
    start_state: int
    drivers: tuple[Driver, ...]
    steps: tuple[ReplayStep, ...]
    summary: ReplaySummary
    created: str
    taxi_tui_version: str = __version__
    #: True when the start state was set by hand (``--state``); otherwise ``reset(seed)`` drew it.
    start_forced: bool = False
    path: Path | None = field(default=None, compare=False)
    qtable_path: Path | None = field(default=None, compare=False)

    @property
    def driver(self) -> Driver:
        """The driver of most steps (the first one listed on a tie or an empty episode)."""
        counts = {d.kind: 0 for d in self.drivers}
        for step in self.steps:
            counts[step.driver] = counts.get(step.driver, 0) + 1
        kind = max(counts, key=lambda k: counts[k])
        return next(d for d in self.drivers if d.kind == kind)

    @property
    def qtable_driver(self) -> Driver | None:
        """The driver that followed a Q-table, if any did."""
        return next((d for d in self.drivers if d.qtable is not None), None)

    @property
    def states(self) -> tuple[int, ...]:
        """The start state, then the state after each step."""
        return (self.start_state, *(s.next_state for s in self.steps))

    def records(self) -> tuple[StepRecord, ...]:
        """The file's steps as the game's step records, with running counters."""
        rules = Rules.of(self.env)
        out: list[StepRecord] = []
        tally, state = Tally(), self.start_state
        for s in self.steps:
            rec = next_record(tally, state, s.action, s.reward, s.next_state, s.terminated, s.truncated, rules)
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
    """The sha256 of a regular file's bytes, in hex, read in chunks (never the whole file at once).

    Raises:
        OSError: when the file cannot be read (FileProblem for one that is not a regular file).
    """
    if not is_regular_file(path):
        raise FileProblem("not a regular file")
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        while chunk := handle.read(HASH_CHUNK):
            digest.update(chunk)
    return digest.hexdigest()


def now_iso() -> str:
    """The local time with its UTC offset, to the second (the replay's ``created``)."""
    return datetime.now().astimezone().isoformat(timespec="seconds")


def replay_from_episode(
    episode: Episode,
    driver: str,
    qtable: QTable | None = None,
    *,
    drivers: Sequence[str] | None = None,
    epsilon: float | None = None,
    agent_seed: int | None = None,
    created: str | None = None,
) -> Replay:
    """Make a replay of ``episode`` as it stands (finished or not).

    Args:
        episode: the episode, with its history.
        driver: who drove (one of ``DRIVERS``), when one driver took every step.
        qtable: the Q-agents' table; its file name and sha256 are recorded when it has a path.
        drivers: who took each step, in order (default: ``driver`` for all of them).
        epsilon: the epsilon-greedy agent's epsilon.
        agent_seed: the seed of the agents' own generators, for the record.
        created: the creation time (ISO 8601); now when None.

    Raises:
        ReplayError: for an unknown driver, a seed out of range or a Q-table file that cannot be read.
    """
    per_step = tuple(drivers) if drivers is not None else (driver,) * len(episode.history)
    if len(per_step) != len(episode.history):
        raise ReplayError(f"{len(per_step)} drivers for {len(episode.history)} steps")
    kinds = tuple(dict.fromkeys(per_step or (driver,)))
    for who in kinds:
        if who not in DRIVERS:
            raise ReplayError(f"unknown driver {printable(who)!r} (use {', '.join(DRIVERS)})")
    if not 0 <= episode.seed <= MAX_SEED or (agent_seed is not None and not 0 <= agent_seed <= MAX_SEED):
        raise ReplayError(f"seeds must be within 0..{MAX_SEED}")
    if len(episode.history) > MAX_STEPS:
        raise ReplayError(f"the episode has {len(episode.history):,} steps, more than a replay holds ({MAX_STEPS:,})")
    name = digest = None
    if qtable is not None and qtable.path is not None and any(k in QTABLE_DRIVERS for k in kinds):
        try:
            name, digest = qtable.path.name, file_sha256(qtable.path)
        except OSError as exc:
            raise ReplayError(f"cannot read the Q-table {printable(qtable.path)}: {exc.strerror or exc}") from None
    # The episode's own limit is the one it ran under (the tutorial's unbounded run has none).
    env = EnvConfig(episode.config.id, dict(episode.config.kwargs), episode.limit, dict(episode.config.rewards))
    steps = tuple(ReplayStep(r.action, r.reward, r.next_state, r.terminated, r.truncated, who)
                  for r, who in zip(episode.history, per_step))
    tally = episode.tally
    return Replay(
        env=env,
        seed=episode.seed,
        start_state=episode.start_state,
        drivers=tuple(
            Driver(who, epsilon if who == "epsilon" else None, None if who == "human" else agent_seed,
                   *((name, digest) if who in QTABLE_DRIVERS else (None, None)))
            for who in kinds
        ),
        steps=steps,
        summary=ReplaySummary(tally.timesteps, tally.penalties, tally.total_reward, reached_goal(env, episode.last)),
        created=created or now_iso(),
        start_forced=episode.start_forced,
    )


def replay_to_json(replay: Replay) -> dict[str, Any]:
    """The replay as the JSON object written to its file (the current version)."""
    s = replay.summary
    return {
        "format": REPLAY_FORMAT,
        "format_version": REPLAY_VERSION,
        "created": replay.created,
        "taxi_tui_version": replay.taxi_tui_version,
        # Written here, not by EnvConfig.to_json, so the file format changes only with its version;
        # max_steps is the limit the episode ran under (0: none).
        "env": {"id": replay.env.id, "kwargs": dict(replay.env.kwargs), "max_steps": replay.env.time_limit(),
                **({"rewards": dict(replay.env.rewards)} if replay.env.rewards else {})},
        "seed": replay.seed,
        "start_state": replay.start_state,
        "start_forced": replay.start_forced,
        "drivers": [
            {"kind": d.kind, "epsilon": d.epsilon, "agent_seed": d.agent_seed, "qtable": d.qtable,
             "qtable_sha256": d.qtable_sha256}
            for d in replay.drivers
        ],
        "steps": [
            {"action": x.action, "reward": x.reward, "next_state": x.next_state,
             "terminated": x.terminated, "truncated": x.truncated, "driver": x.driver}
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
        stamp = slug(replay.created)[:40] or "undated"
    kinds = "+".join(d.kind for d in replay.drivers) if len(replay.drivers) > 1 else replay.driver.kind
    return f"replay-{env_slug(replay.env)}-{kinds}-{stamp}-seed{replay.seed}{REPLAY_SUFFIX}"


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
            raise ReplayError(f"cannot write {printable(path)}: {exc.strerror or exc}") from None


def _parse(path: Path) -> Any:
    try:
        raw = read_bounded(path, MAX_REPLAY_BYTES)
    except FileProblem as exc:
        raise ReplayError(f"{printable(path)}: cannot read: {exc}") from None
    if not raw.strip():
        raise ReplayError(f"{printable(path)}: empty file")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise ReplayError(f"{printable(path)}: not a text file (not UTF-8), so not a replay") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        # JSON strings cannot span lines, so an unterminated one ran into the end of the file.
        if exc.pos >= len(text.rstrip()) or exc.msg.startswith("Unterminated string"):
            raise ReplayError(f"{printable(path)}: truncated file (the JSON stops before its end)") from None
        raise ReplayError(
            f"{printable(path)}: not JSON ({exc.msg} at line {exc.lineno}, column {exc.colno})") from None
    except (ValueError, RecursionError) as exc:
        # Python refuses integers of more than 4,300 digits and nesting deeper than its stack.
        raise ReplayError(f"{printable(path)}: not a usable JSON file ({type(exc).__name__})") from None


def _build_driver(f: dict[str, Any]) -> Driver:
    name = f["qtable"]
    # A bare file name only: a replay must not point the loader at other folders.
    if name is not None and (not name or Path(name).name != name or name in (".", "..") or "\\" in name):
        raise SchemaError(f"driver.qtable {printable(repr(name))[:40]} must be a plain file name")
    digest = f["qtable_sha256"]
    if digest is not None and (len(digest) != 64 or any(c not in "0123456789abcdef" for c in digest)):
        raise SchemaError("driver.qtable_sha256 is not a sha256 in hex")
    return Driver(f["kind"], f["epsilon"], f["agent_seed"], name, digest)


DRIVER_SPEC = Fields(
    required={"kind": Str(16, DRIVERS)},
    optional={"epsilon": (Maybe(Num(0, 1)), None), "agent_seed": (Maybe(Int(0, MAX_SEED)), None),
              "qtable": (Maybe(Str(255)), None), "qtable_sha256": (Maybe(Str(64)), None)},
    build=_build_driver,
)
SUMMARY_SPEC = Fields(
    required={"timesteps": Int(0, MAX_STEPS), "penalties": Int(0, MAX_STEPS),
              "total_reward": Num(-MAX_FIGURE, MAX_FIGURE), "delivered": Bool()},
    build=lambda f: ReplaySummary(**f),
)
HEADER_SPEC = Fields(
    required={"env": ENV_SPEC, "seed": Int(0, MAX_SEED), "start_state": Int(0), "start_forced": Bool(),
              "summary": SUMMARY_SPEC, "created": Str(64)},
    optional={"taxi_tui_version": (Str(64), "unknown"), "driver": (Maybe(DRIVER_SPEC), None),
              "drivers": (Maybe(ListOf(DRIVER_SPEC, len(DRIVERS))), None)},
)


class _Steps:
    """Reads the steps list: a tight loop with the same messages as the specs, since a long episode
    holds 100,000 of them."""

    def __init__(self, n_states: int, n_actions: int, kinds: tuple[str, ...], default: str | None) -> None:
        self.action, self.state = Int(0, n_actions - 1), Int(0, n_states - 1)
        self.reward, self.flag = Num(-MAX_FIGURE, MAX_FIGURE), Bool()
        self.kinds, self.default = kinds, default

    def read(self, raw: Any) -> tuple[ReplayStep, ...]:
        if not isinstance(raw, list):
            raise SchemaError(f"steps must be a list, got {kind(raw)}")
        if len(raw) > MAX_STEPS:
            raise SchemaError(f"steps holds {len(raw):,} steps, more than a replay may ({MAX_STEPS:,})")
        out = []
        last = len(raw) - 1
        for i, item in enumerate(raw):
            w = f"steps[{i}]"
            if not isinstance(item, dict):
                raise SchemaError(f"{w} must be an object, got {kind(item)}")
            for key in ("action", "reward", "next_state", "terminated", "truncated"):
                if key not in item:
                    raise SchemaError(f"missing field '{w}.{key}'")
            step = ReplayStep(
                self.action.read(item["action"], f"{w}.action"), self.reward.read(item["reward"], f"{w}.reward"),
                self.state.read(item["next_state"], f"{w}.next_state"),
                self.flag.read(item["terminated"], f"{w}.terminated"),
                self.flag.read(item["truncated"], f"{w}.truncated"), self._driver(item, w),
            )
            if (step.terminated or step.truncated) and i != last:
                raise SchemaError(f"{w} ends the episode but more steps follow it")
            out.append(step)
        return tuple(out)

    def _driver(self, item: dict[str, Any], where: str) -> str:
        if self.default is not None:
            return self.default  # version 1: one driver for every step
        if "driver" not in item:
            raise SchemaError(f"missing field '{where}.driver'")
        who = item["driver"]
        if who not in self.kinds:
            raise SchemaError(f"{where}.driver {printable(repr(who))[:40]} is not one of the file's drivers "
                              f"({', '.join(self.kinds)})")
        return who


def _check_summary(config: EnvConfig, summary: ReplaySummary, steps: tuple[ReplayStep, ...]) -> None:
    """The summary is derived from the steps; a disagreement means the file was edited or damaged."""
    if summary.timesteps != len(steps):
        raise SchemaError(f"summary says {summary.timesteps} timesteps but the file holds {len(steps)} steps")
    penalties = sum(s.reward == penalty_reward(config) for s in steps)
    if summary.penalties != penalties:
        raise SchemaError(f"summary says {summary.penalties} penalties but the steps hold {penalties}")
    total = math.fsum(s.reward for s in steps)
    if not math.isclose(summary.total_reward, total, rel_tol=1e-9, abs_tol=1e-9):
        raise SchemaError(f"summary says total reward {summary.total_reward:g} but the steps add up to {total:g}")
    if summary.delivered != reached_goal(config, steps[-1] if steps else None):
        said = "delivered" if summary.delivered else "not delivered"
        raise SchemaError(f"summary says {said} but the last step says otherwise")


def _find_qtable(path: Path, driver: Driver | None, saves: Path | str | None) -> Path | None:
    """The Q-agents' table beside the replay or in the saves folder; its hash must match."""
    if driver is None or driver.qtable is None:
        return None
    for folder in (path.parent, saves_dir(saves)):
        candidate = Path(folder) / driver.qtable
        if not is_regular_file(candidate):
            continue
        if driver.qtable_sha256 is None:
            return candidate
        try:
            if candidate.stat().st_size > MAX_QTABLE_BYTES:
                # No Q-table loads past this size, so it cannot be the recorded one: refused unread.
                raise SchemaError(f"the Q-table {printable(candidate)} is over {MAX_QTABLE_BYTES:,} bytes, the "
                                  "limit of a Q-table: it is not the one recorded")
            digest = file_sha256(candidate)
        except OSError:
            continue
        if digest != driver.qtable_sha256:
            raise SchemaError(f"the Q-table {printable(candidate)} does not match the one recorded "
                              "(sha256 differs): it was changed or replaced after recording")
        return candidate
    return None


def _read(path: Path, data: Any, saves: Path | str | None) -> Replay:
    if not isinstance(data, dict):
        raise SchemaError(f"the file's top level must be an object, got {kind(data)}")
    if data.get("format") != REPLAY_FORMAT:
        got = printable(repr(data.get("format")))[:40]
        raise SchemaError(f"not a taxi-tui replay (format {got}, expected {REPLAY_FORMAT!r})")
    version = data.get("format_version")
    if isinstance(version, bool) or version not in READABLE_VERSIONS:
        raise SchemaError(f"replay format version {printable(repr(version))[:20]} is not supported "
                          f"(this taxi-tui reads {', '.join(map(str, READABLE_VERSIONS))})")
    head = HEADER_SPEC.read(data, "the file's top level")
    drivers = _drivers(version, head)
    config = head["env"]
    try:
        n_states, n_actions = space_sizes(config)
    except TaxiTuiError as exc:
        raise SchemaError(str(exc)) from None
    Int(0, n_states - 1).read(head["start_state"], "start_state")
    kinds = tuple(d.kind for d in drivers)
    if "steps" not in data:
        _missing("steps")
    steps = _Steps(n_states, n_actions, kinds, kinds[0] if version == 1 else None).read(data["steps"])
    _check_summary(config, head["summary"], steps)
    qdriver = next((d for d in drivers if d.qtable is not None), None)
    return Replay(
        env=config, seed=head["seed"], start_state=head["start_state"], drivers=drivers, steps=steps,
        summary=head["summary"], created=head["created"], taxi_tui_version=head["taxi_tui_version"],
        path=path, qtable_path=_find_qtable(path, qdriver, saves), start_forced=head["start_forced"],
    )


def _missing(name: str) -> None:
    raise SchemaError(f"missing field '{name}'")


def _drivers(version: int, head: dict[str, Any]) -> tuple[Driver, ...]:
    if version == 1:
        if head["driver"] is None:
            _missing("driver")
        return (head["driver"],)
    drivers = head["drivers"]
    if not drivers:
        _missing("drivers")
    kinds = [d.kind for d in drivers]
    if len(set(kinds)) != len(kinds):
        raise SchemaError("drivers names a driver twice")
    return tuple(drivers)


def load_replay(path: Path | str, saves: Path | str | None = None) -> Replay:
    """Load and validate a replay file (version 1 or 2).

    The Q-agents' table, when it is found beside the file or in the saves folder (``saves``, else
    ``$TAXI_TUI_SAVES`` or ``./saves``), must have the recorded sha256.

    Raises:
        ReplayError: naming the file and the problem (not a regular file or too large, not JSON,
            empty or truncated, wrong format or version, unknown env, bad types, actions or states
            out of range, a Q-table that changed).
    """
    path = Path(path)
    data = _parse(path)
    try:
        return _read(path, data, saves)
    except SchemaError as exc:
        # One line, whatever a third-party message holds.
        raise ReplayError(f"{printable(path)}: {printable(' '.join(str(exc).split()))}") from None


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
        raise ReplayError(f"cannot re-simulate: {type(exc).__name__}: {printable(exc)[:120]}") from None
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


def replay_reader(saves: Path | str) -> Reader:
    """How the saves folder's index summarises a replay of ``saves``: its env, drivers and totals,
    or ``error``: why it cannot be loaded (its Q-agents' tables are looked for in ``saves``)."""

    def read(path: Path) -> dict:
        try:
            replay = load_replay(path, saves=saves)
        except ReplayError as exc:
            return {"error": str(exc).removeprefix(f"{printable(path)}: ")}
        s = replay.summary
        return {"env": env_header(replay.env), "drivers": [d.kind for d in replay.drivers], "timesteps": s.timesteps,
                "delivered": s.delivered, "penalties": s.penalties, "total_reward": s.total_reward,
                "created": replay.created}

    def valid(h: dict) -> bool:
        drivers = h.get("drivers")
        return (isinstance(drivers, list) and all(isinstance(d, str) for d in drivers)
                and type(h.get("timesteps")) is int and isinstance(h.get("delivered"), bool)
                and type(h.get("penalties")) is int and number(h.get("total_reward")) and maybe(h.get("created"), str))

    return Reader(read, lambda h: valid_header(h, valid))


def list_replays(folder: Path | str) -> list[ReplayListing]:
    """The replay files in ``folder``, newest first, each loaded or with the reason it cannot be."""
    out = []
    for path in list_files(Path(folder), REPLAY_SUFFIX):
        try:
            out.append(ReplayListing(path, load_replay(path, saves=folder)))
        except ReplayError as exc:
            out.append(ReplayListing(path, None, str(exc).removeprefix(f"{printable(path)}: ")))
    return out
