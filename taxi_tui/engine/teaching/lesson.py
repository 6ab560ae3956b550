"""The guided lesson's pages: Markdown files with a short header saying what the live board does.

A page is a file ``NN-name.md`` (pages are in file-name order)::

    ---
    title: The problem
    live: drive
    state: 328
    ---
    Some Markdown, in the teacher's own words.

``live`` is one of :data:`PAGE_KINDS`; ``env`` (a gymnasium id), ``state``, ``speed``, ``map``
(true/false) and ``algorithm`` (a learn page then learns with it and the book's settings, as the
side-by-side run does: :mod:`taxi_tui.engine.teaching.race`) are optional. ``lake: FILE`` names a
FrozenLake map file beside the page (rows of S, F, H and G, see :mod:`taxi_tui.engine.rl.lake_maps`),
and ``slippery`` (true/false) says whether its ice slips: a teacher's lesson ships its worlds. The
lesson in the package is one such folder; ``--pages DIR`` loads a teacher's own, and a broken file is
refused with one line naming it and what is wrong.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np
from importlib import resources
from pathlib import Path

from taxi_tui.engine.rl.algorithms import ALGORITHMS
from taxi_tui.engine.teaching.comparison import compare
from taxi_tui.engine.teaching.race import race_config
from taxi_tui.engine.rl.envs import DEFAULT_ENV_ID, EnvConfig, penalty_reward
from taxi_tui.engine.errors import TaxiTuiError, printable
from taxi_tui.engine.rl.evaluate import Optimum, optimum, random_expectation
from taxi_tui.engine.rl.lake_maps import MapError, read_map
from taxi_tui.engine.rl.model import env_model
from taxi_tui.engine.files.reading import FileProblem, read_bounded
from taxi_tui.engine.rl.learning import LearnSession
from taxi_tui.engine.jobs import in_a_process
from taxi_tui.engine.rl.qlearning import TrainResult, default_config, learning_config, preset
from taxi_tui.engine.files.saves import list_files
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.session import DriveSession
from taxi_tui.engine.files.storage import QTable, TableMeta
from taxi_tui.engine.training import GREEDY_POINTS, train, training_meta

#: What a page's live board can do: drive it, edit its state, watch an agent, learn, train ...
LIVE_KINDS = ("drive", "editor", "reward", "random", "learn", "train", "map", "compare", "hyper", "optimum",
              "next")
#: ... the tutorial's lesson shows each of those; the cliff lesson adds two learners side by side (their
#: averaged figures, ``x`` opens the two boards).
RACE_KIND = "race"
PAGE_KINDS = (*LIVE_KINDS, RACE_KIND)
#: The kinds whose board is a drive session (a human or an agent at the wheel) ...
DRIVE_KINDS = ("drive", "editor", "reward", "random", "train", "optimum", "next")
#: ... where a human drives ...
HUMAN_KINDS = ("drive", "editor", "reward")
#: ... and where a learner learns (``map``: a whole episode per step, the map drawn).
LEARN_KINDS = ("learn", "map")
#: The kinds that need the tutorial's table (trained when the lesson opens).
TABLE_KINDS = ("train", "compare")
#: The package's lessons: the tutorial's (the pages in ``lessons/``) and chapter 6's cliff (``lessons/cliff/``).
LESSONS = ("tutorial", "cliff")
#: A page is a short text; a lesson a handful of them.
MAX_PAGE_BYTES = 64 * 1024
MAX_PAGES = 100
#: What a page's text may hold: each Markdown block is a widget (a table's cell too), and a page of
#: 6,000 headings took 33 s to draw, one of a 3,000-column table 54 s and 890 MB. The package's
#: pages hold at most 8 blocks and no table.
MAX_BLOCKS = 80
MAX_TABLE_COLUMNS = 8
MAX_TABLE_ROWS = 40
#: How deep a page's blocks may nest (each level is a widget in the one around it).
MAX_DEPTH = 12
TOO_MANY_BLOCKS = f"more than {MAX_BLOCKS} blocks (headings, paragraphs, list items, table rows): split it into pages"


#: The fields a page's header may have.
HEADER_FIELDS = ("title", "live", "env", "state", "speed", "map", "algorithm", "lake", "slippery")
#: The env of a page that names a lake file and no env.
LAKE_ENV_ID = "FrozenLake-v1"


class LessonError(TaxiTuiError):
    """A lesson folder or page that cannot be used (one line)."""


@dataclass(frozen=True)
class Page:
    """One page: its title, its Markdown text, and what the live board beside it does."""

    title: str
    text: str
    live: str
    env: str = DEFAULT_ENV_ID
    state: int | None = None
    speed: float = 10.0
    map: bool = False
    name: str = ""
    algorithm: str | None = None
    #: The map of the lake file the page names (empty: the env's own map).
    desc: tuple[str, ...] = ()
    #: Whether the ice slips (None: the env's default).
    slippery: bool | None = None


def parse_page(raw: str, name: str = "page", folder: Path | None = None) -> Page:
    """A page from its file's text; ``folder``: where it lies (a ``lake:`` file is read there).

    Raises:
        LessonError: naming the page and what is wrong.
    """
    def fail(problem: str) -> LessonError:
        return LessonError(f"{printable(name)}: {problem}")

    lines = raw.replace("\r\n", "\n").split("\n")
    if not lines or lines[0].strip() != "---" or "---" not in (line.strip() for line in lines[1:]):
        raise fail("a page starts with a header between two '---' lines (title: and live:)")
    end = next(i for i in range(1, len(lines)) if lines[i].strip() == "---")
    header: dict[str, str] = {}
    for line in lines[1:end]:
        if not line.strip():
            continue
        key, sep, value = line.partition(":")
        if not sep:
            raise fail(f"header line {printable(line.strip())[:40]!r} is not 'key: value'")
        header[key.strip().lower()] = value.strip()
    unknown = sorted(set(header) - set(HEADER_FIELDS))
    if unknown:
        raise fail(f"unknown header field(s) {', '.join(unknown)} (use {', '.join(HEADER_FIELDS)})")
    algorithm = header.get("algorithm") or None
    if algorithm is not None and algorithm not in ALGORITHMS:
        raise fail(f"algorithm: {printable(algorithm)[:20]!r} is not one of {', '.join(ALGORITHMS)}")
    title = header.get("title", "")
    if not title:
        raise fail("the header has no title")
    live = header.get("live", "")
    if live not in PAGE_KINDS:
        raise fail(f"live: {printable(live)[:20]!r} is not one of {', '.join(PAGE_KINDS)}")
    text = "\n".join(lines[end + 1:]).strip()
    problem = text_too_big(text)
    if problem:
        raise fail(problem)
    desc = _lake(header.get("lake", ""), folder, fail)
    env = header.get("env") or (LAKE_ENV_ID if desc else DEFAULT_ENV_ID)
    if desc and not env.split("/")[-1].lower().startswith("frozenlake"):
        raise fail(f"lake: a map is for FrozenLake, not {printable(env)[:40]}")
    slippery = header.get("slippery")
    return Page(title=title[:80], text=text, live=live, env=env, state=_number(header, "state", int, fail),
                speed=_number(header, "speed", float, fail) or 10.0,
                map=_flag(header.get("map", "false")), name=name, algorithm=algorithm, desc=desc,
                slippery=None if slippery is None else _flag(slippery))


def _flag(text: str) -> bool:
    return text.lower() in ("true", "yes", "on", "1")


def _lake(file_name: str, folder: Path | None, fail) -> tuple[str, ...]:
    """The map of the lake file ``file_name`` beside the page (nothing when none is named)."""
    if not file_name:
        return ()
    if folder is None:
        raise fail("lake: a map file is read beside a page in a folder of pages (--pages DIR)")
    if Path(file_name).name != file_name or file_name.startswith("."):
        raise fail(f"lake: {printable(file_name)[:40]!r} must be a file beside the page (a name, no folders)")
    try:
        return read_map(folder / file_name)
    except MapError as exc:
        raise fail(str(exc)) from None


_BLOCK_START = re.compile(r"(#{1,6}\s|[-*+]\s|\d{1,9}[.)]\s|>)")


def text_too_big(text: str) -> str | None:
    """What a page's Markdown holds beyond :data:`MAX_BLOCKS` blocks or a table of more than
    :data:`MAX_TABLE_COLUMNS` columns or :data:`MAX_TABLE_ROWS` rows (None when it fits). Counted
    as Markdown draws them: a heading, a list item, a quote, a table row, a paragraph, a fenced code
    block (whole) each start a block."""
    blocks = rows = 0
    after_blank, fenced = True, False
    for line in text.split("\n"):
        stripped = line.strip()
        if stripped.startswith(("```", "~~~")):
            fenced = not fenced
            blocks += fenced
            after_blank = False
            continue
        if fenced:
            continue
        if not stripped:
            after_blank, rows = True, 0
            continue
        if stripped.startswith("|"):
            rows += 1
            columns = stripped.strip("|").count("|") + 1
            if columns > MAX_TABLE_COLUMNS:
                return f"a table of {columns} columns, more than a page may hold ({MAX_TABLE_COLUMNS})"
            if rows > MAX_TABLE_ROWS:
                return f"a table of more than {MAX_TABLE_ROWS} rows, more than a page may hold"
        blocks += after_blank or bool(_BLOCK_START.match(stripped)) or stripped.startswith("|")
        after_blank = False
        if blocks > MAX_BLOCKS:
            return TOO_MANY_BLOCKS
    return parsed_too_big(text)


#: The blocks the parser opens that Markdown draws as a widget each (a fence, a code block, a rule
#: and HTML are whole blocks of their own).
_DRAWN_BLOCKS = ("paragraph_open", "heading_open", "list_item_open", "blockquote_open", "tr_open", "fence",
                 "code_block", "hr", "html_block")


@lru_cache(maxsize=4 * MAX_PAGES)
def parsed_too_big(text: str) -> str | None:
    """The same bounds counted as the parser reads the page (the lines above are a first look,
    which a fence the parser does not take for one got around: 16,000 headings after it took 39 s
    and 1.1 GB to draw), and blocks nested at most :data:`MAX_DEPTH` deep. Kept by text: the
    classroom's fork server reads the lesson once, and each tab's app has the answers from it (the
    parse of the eleven pages is 7 ms of each tab's start)."""
    from markdown_it import MarkdownIt

    blocks = 0
    for token in MarkdownIt("gfm-like").parse(text):
        if token.level > MAX_DEPTH:
            return f"blocks nested more than {MAX_DEPTH} deep (lists in lists, quotes in quotes)"
        blocks += token.type in _DRAWN_BLOCKS
        if blocks > MAX_BLOCKS:
            return TOO_MANY_BLOCKS
    return None


def _number(header: dict[str, str], key: str, kind, fail):
    if key not in header:
        return None
    try:
        value = kind(header[key])
    except ValueError:
        raise fail(f"{key}: {printable(header[key])[:20]!r} is not a number") from None
    if not 0 <= value <= (1000 if key == "speed" else 10**6):
        raise fail(f"{key}: {value} is out of range")
    return value


def load_pages(folder: Path | None = None, lesson: str = LESSONS[0]) -> list[Page]:
    """The pages of ``folder`` (with None, the package's own ``lesson``: one of :data:`LESSONS`), in
    file-name order.

    Raises:
        LessonError: for a folder without pages, or the first page that cannot be used.
    """
    if folder is None:
        if lesson not in LESSONS:
            raise LessonError(f"no lesson {printable(lesson)[:20]!r} in the package (there are {', '.join(LESSONS)})")
        root = resources.files("taxi_tui") / "lessons"
        root = root if lesson == LESSONS[0] else root / lesson
        files = sorted((p for p in root.iterdir() if p.name.endswith(".md")), key=lambda p: p.name)
        return [parse_page(p.read_text(encoding="utf-8"), p.name) for p in files]
    folder = Path(folder)
    if not folder.is_dir():
        raise LessonError(f"{printable(folder)}: not a folder of lesson pages")
    paths = sorted(list_files(folder, ".md"), key=lambda p: p.name)
    if not paths:
        raise LessonError(f"{printable(folder)}: no pages (.md files) in it")
    if len(paths) > MAX_PAGES:
        raise LessonError(f"{printable(folder)}: {len(paths)} pages, more than a lesson may have ({MAX_PAGES})")
    pages = []
    for path in paths:
        try:
            raw = read_bounded(path, MAX_PAGE_BYTES)
        except FileProblem as exc:
            raise LessonError(f"{printable(path)}: {exc}") from None
        try:
            # An editor's byte-order mark (Notepad writes one) is no part of the page.
            text = raw.decode("utf-8-sig")
        except UnicodeDecodeError:
            raise LessonError(f"{printable(path)}: not UTF-8 text") from None
        pages.append(parse_page(text, str(path), folder))
    return pages


#: The three runs the hyperparameter page compares (same length, same seed), by label.
HYPER_RUNS = {
    "alpha 0.1 (the tutorial's)": {"alpha": 0.1, "gamma": 0.6, "epsilon": 0.1},
    "alpha 1": {"alpha": 1.0, "gamma": 0.6, "epsilon": 0.1},
    "alpha 1, epsilon 1 -> 0.05": {"alpha": 1.0, "gamma": 0.6, "epsilon": 1.0, "decay": "linear:0.05"},
}
HYPER_EPISODES = 3_000


def tutorial_table(config: EnvConfig | None = None, seed: int = 0) -> QTable:
    """The tutorial's table (alpha 0.1, gamma 0.6, epsilon 0.1, 100,000 episodes), trained in memory
    with its curves: what the training, evaluation and map pages show."""
    config = config or EnvConfig()
    result = train(preset("tutorial", env=config, seed=seed), greedy_points=GREEDY_POINTS)
    return QTable(result.q, training_meta(result, None), None, result.curves)


def hyper_runs(config: EnvConfig | None = None, seed: int = 0) -> list[tuple[str, TrainResult]]:
    """The hyperparameter page's runs: the same episodes and seed, three settings."""
    config = config or EnvConfig()
    runs = []
    for label, values in HYPER_RUNS.items():
        base = preset("tutorial", env=config, seed=seed, episodes=HYPER_EPISODES)
        run = replace(base, alpha=Schedule(values["alpha"]), gamma=Schedule(values["gamma"]),
                      epsilon=Schedule.parse(values["epsilon"], values.get("decay")), preset=None)
        runs.append((label, train(run, greedy_points=60)))
    return runs


def page_config(page: Page) -> EnvConfig:
    """The env a page's board runs (on the page's lake, where it names one)."""
    kwargs: dict = {}
    if page.desc:
        kwargs["desc"] = list(page.desc)
    if page.slippery is not None:
        kwargs["is_slippery"] = page.slippery
    return EnvConfig(id=page.env, kwargs=kwargs)


@lru_cache(maxsize=16)
def optimum_table(config: EnvConfig) -> tuple[QTable, Optimum]:
    """The exact optimum (:func:`~taxi_tui.engine.rl.evaluate.optimum`) as a table an agent can
    follow (one per env: several pages show it)."""
    best = optimum(config)
    return QTable(best.q, TableMeta(env=config)), best


def optimum_text(config: EnvConfig) -> str:
    """What the optimum page says beside its board: the exact optimum against gymnasium's threshold."""
    import gymnasium as gym

    _, optimum = optimum_table(config)
    threshold = gym.spec(config.id).reward_threshold
    steps = "" if optimum.mean_steps is None else f", {optimum.mean_steps:.2f} steps"
    return (f"Exact optimum of {config.id}: mean return {optimum.mean_return:.2f}{steps} over its start "
            f"states. gymnasium's reward threshold: {threshold}. The taxi drives the optimal policy.")


#: The random agent's means over the tutorial's own 100 episodes (steps, penalties), as it printed them.
TUTORIAL_RANDOM = (2848, 920)


def random_text(figures: dict) -> str:
    """Why the random agent's figures in a comparison (``Comparison.to_json()``) are not the
    tutorial's: each is a sample; the exact expectation, beside them."""
    config = EnvConfig.from_json(figures["env"])
    exact = random_expectation(env_model(config), penalty_reward(config))
    sample = figures["random_unbounded"]
    return (f"The random agent's {sample['mean_timesteps']:,.0f} steps and {sample['mean_penalties']:,.0f} "
            f"penalties per trip are a sample of {figures['episodes']} episodes (the tutorial's were "
            f"{TUTORIAL_RANDOM[0]:,} and {TUTORIAL_RANDOM[1]:,}): the exact expectation is {exact.steps:,.0f} steps and {exact.penalties:,.0f} penalties.")


def page_session(page: Page, table: QTable | None = None, config: EnvConfig | None = None,
                 seed: int = 0) -> DriveSession | LearnSession | None:
    """The engine object behind a page's board: a drive session (the agent's table ``table``, or
    the exact optimum on the optimum page), a learner, or None for the pages of figures. It runs
    on the page's env and seed 0 unless given ``config`` and ``seed`` (the presenter's, in a class).

    Raises:
        TaxiTuiError: for an env that cannot be made.
    """
    config = page_config(page) if config is None else config
    # Seed 0 unless told: the lesson runs the same every time, as the teacher prepared it.
    if page.live == "learn" and page.algorithm is not None:
        return LearnSession(race_config(config, page.algorithm, seed))
    if page.live == "learn":
        return LearnSession(learning_config(config, seed=seed))
    if page.live == "map":
        return LearnSession(default_config(config, seed=seed))
    if page.live not in DRIVE_KINDS:
        return None
    if page.live == "optimum":
        table = optimum_table(config)[0]
    driver = {"random": "random", "next": "random", "train": "q", "optimum": "q"}.get(page.live, "human")
    return DriveSession(config, seed, start_state=page.state, max_steps=0 if page.live == "random" else None,
                        driver=driver, qtable=table if driver == "q" else None)


@dataclass
class Materials:
    """What the lesson computes once, in the background, for its pages: the tutorial's table, the
    tutorial's comparison with it, and the hyperparameter page's runs (None until ready)."""

    table: QTable | None = None
    #: ``Comparison.to_json()`` of the tutorial's table.
    comparison: dict | None = None
    hyper: list[tuple[str, TrainResult]] | None = None

    def ready_for(self, kind: str) -> bool:
        """Whether a page of ``kind`` has what it shows."""
        return {"train": self.table, "compare": self.comparison, "hyper": self.hyper}.get(kind, True) is not None


def prepare(materials: Materials, config: EnvConfig | None = None, on_ready=None, should_stop=lambda: False,
            cache=None) -> None:
    """Fill what ``materials`` lacks, in page order (the table first, it takes a second), calling
    ``on_ready(name)`` after each; stop early when ``should_stop()``. With ``cache`` (a
    :class:`~taxi_tui.engine.teaching.materials_cache.MaterialsCache`), what it holds is read
    instead of computed, and what is computed is kept there."""
    config = config or EnvConfig()
    steps = (("table", lambda: tutorial_table(config)),
             ("comparison", lambda: compare_elsewhere(config, materials.table, should_stop)),
             ("hyper", lambda: hyper_runs(config)))
    for name, make in steps:
        if getattr(materials, name) is not None:
            continue
        if should_stop():
            return
        value = None if cache is None else cache.load(name)
        if value is None:
            value = make()
            if value is None:
                return
            if cache is not None:
                cache.store(name, value)
        setattr(materials, name, value)
        if on_ready is not None:
            on_ready(name)


#: The evaluation page's episodes (the tutorial's 100).
COMPARE_EPISODES = 100


def _comparison_json(job: tuple[dict, list, int, int]) -> dict:
    env, q, episodes, seed = job
    config = EnvConfig.from_json(env)
    return compare(config, QTable(np.asarray(q, dtype=np.float64), TableMeta(env=config)), episodes, seed).to_json()


def compare_elsewhere(config: EnvConfig, table: QTable, should_stop=None, episodes: int = COMPARE_EPISODES,
                      seed: int = 0) -> dict | None:
    """``compare(...).to_json()`` in a process of its own (the random agent's quarter of a million
    ``env.step`` calls would hold the GIL and slow the app); None when stopped first."""
    job = (config.to_json(), table.q.tolist(), episodes, seed)
    return in_a_process(_comparison_json, job, should_stop)
