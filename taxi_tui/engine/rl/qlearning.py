"""Q-learning as the tutorial writes it, with its two fixes, and the step-wise learner.

``Q(s,a) <- (1 - alpha) Q(s,a) + alpha (r + gamma max_a' Q(s',a'))``, except that a *terminated*
step does not bootstrap (a truncated one still does), and ties among equal values are broken at
random while training.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any, Callable

import gymnasium as gym
import numpy as np

from taxi_tui.engine.rl.agents import agent_rng, choose_action
from taxi_tui.engine.rl.algorithms import (
    ALGORITHMS, DEFAULT_ALGORITHM, PLANNERS, check_algorithm, double_q_update, expected_sarsa_update, sarsa_update,
)
from taxi_tui.engine.rl.envs import (
    ENV_SPEC, MAX_SEED, EnvConfig, fresh_seed, is_exact_table, make_env, penalty_reward, shape_of,
)
from taxi_tui.engine.rl.evaluate import greedy_return
from taxi_tui.engine.rl.model import Model, compile_model
from taxi_tui.engine.rl.planning import LearnedModel, Planned, PlanningStats, plan, planning_stats, real_update
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.rl.schedules import SCHEDULE_SPEC, Schedule
from taxi_tui.engine.files.schema import Fields, Int, Maybe, Num, SchemaError, Str

#: The longest run a config may ask for (20 times the tutorial's): its curves and schedules stay
#: within about 100 MB.
MAX_EPISODES = 2_000_000
#: Initial Q-values beyond this are no start values these envs can use, and cannot be shown sanely.
MAX_Q_INIT = 1e6
#: The most env steps a run may be limited to, and the most planning updates per real step.
MAX_ENV_STEPS = 10**9
MAX_PLAN_STEPS = 100_000


@dataclass(frozen=True)
class TrainConfig:
    """Everything that determines a training run (with a seed, the result is reproducible)."""

    env: EnvConfig = field(default_factory=EnvConfig)
    episodes: int = 100_000
    alpha: Schedule = Schedule(0.1)
    gamma: Schedule = Schedule(0.6)
    epsilon: Schedule = Schedule(0.1)
    q_init: float = 0.0
    seed: int | None = None
    preset: str | None = None
    #: One of :data:`~taxi_tui.engine.rl.algorithms.ALGORITHMS`; a preset names the hyperparameters only.
    algorithm: str = DEFAULT_ALGORITHM
    #: Stop after this many real env steps (the episode under way ends there); None: no limit.
    env_steps: int | None = None
    #: The planners' updates per real step (prioritized sweeping: at most that many).
    plan_steps: int = 5
    #: Prioritized sweeping queues a pair whose target differs from its value by more than this.
    threshold: float = 1e-4
    #: The planners' value of a pair not tried yet (R-max-like optimism); None: untried pairs start at q_init.
    optimism: float | None = None

    def __post_init__(self) -> None:
        check_algorithm(self.algorithm)
        if not 1 <= self.episodes <= MAX_EPISODES:
            raise TaxiTuiError(f"episodes must be within 1..{MAX_EPISODES:,}, got {self.episodes:,}")
        if self.env_steps is not None and not 1 <= self.env_steps <= MAX_ENV_STEPS:
            raise TaxiTuiError(f"env steps must be within 1..{MAX_ENV_STEPS:,}, got {self.env_steps:,}")
        if not 0 <= self.plan_steps <= MAX_PLAN_STEPS:
            raise TaxiTuiError(f"planning steps must be within 0..{MAX_PLAN_STEPS:,}, got {self.plan_steps:,}")
        if not (math.isfinite(self.threshold) and 0.0 <= self.threshold <= MAX_Q_INIT):
            raise TaxiTuiError(f"the priority threshold must be a number within 0..{MAX_Q_INIT:g}, got {self.threshold:g}")
        if self.optimism is not None and not (math.isfinite(self.optimism) and abs(self.optimism) <= MAX_Q_INIT):
            raise TaxiTuiError(f"optimism must be a number within +-{MAX_Q_INIT:g}, got {self.optimism:g}")
        for name in ("alpha", "gamma", "epsilon"):
            sched: Schedule = getattr(self, name)
            for value in (sched.start, sched.end):
                if not 0.0 <= value <= 1.0:
                    raise TaxiTuiError(f"{name} must be within [0, 1], got {value}")
        if not (math.isfinite(self.q_init) and abs(self.q_init) <= MAX_Q_INIT):
            raise TaxiTuiError(f"q-init must be a number within +-{MAX_Q_INIT:g}, got {self.q_init:g}")
        if self.seed is not None and not 0 <= self.seed <= MAX_SEED:
            raise TaxiTuiError(f"seed must be within 0..{MAX_SEED}, got {self.seed}")

    def with_seed(self) -> TrainConfig:
        """This config with a concrete seed (a fresh random one when it has none).

        The trainers apply it (so a result's config always has its seed); a caller applies it first
        only to show the seed before the run starts.
        """
        if self.seed is not None:
            return self
        return replace(self, seed=fresh_seed())

    @property
    def start_value(self) -> float:
        """What every Q-value starts at: the planners' optimism where it is set, else ``q_init``."""
        return self.optimism if self.optimism is not None and self.algorithm in PLANNERS else self.q_init

    def fresh_value(self) -> float:
        """Where a planner's first real update of a pair starts: ``q_init`` once untried pairs hold
        the optimism, else NaN (from the table's own value)."""
        return self.q_init if self.start_value != self.q_init else math.nan

    def schedule_arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(alphas, gammas, epsilons), one value per episode, shared by both trainers."""
        n = self.episodes
        return self.alpha.values(n), self.gamma.values(n), self.epsilon.values(n)

    def to_json(self) -> dict[str, Any]:
        return {
            "env": self.env.to_json(),
            "episodes": self.episodes,
            "alpha": self.alpha.to_json(),
            "gamma": self.gamma.to_json(),
            "epsilon": self.epsilon.to_json(),
            "q_init": self.q_init,
            "seed": self.seed,
            "preset": self.preset,
            "algorithm": self.algorithm,
            "env_steps": self.env_steps,
            "plan_steps": self.plan_steps,
            "threshold": self.threshold,
            "optimism": self.optimism,
        }

    @classmethod
    def from_json(cls, data: Any, where: str = "train") -> TrainConfig:
        """Read a run's config from a file (or a worker's job).

        Raises:
            SchemaError: naming the field that does not fit.
        """
        return TRAIN_SPEC.read(data, where)


def _build_config(f: dict[str, Any]) -> TrainConfig:
    try:
        return TrainConfig(**f)
    except TaxiTuiError as exc:
        raise SchemaError(str(exc)) from None


TRAIN_SPEC = Fields(
    required={"env": ENV_SPEC, "episodes": Int(1, MAX_EPISODES), "alpha": SCHEDULE_SPEC, "gamma": SCHEDULE_SPEC,
              "epsilon": SCHEDULE_SPEC},
    optional={"q_init": (Num(-MAX_Q_INIT, MAX_Q_INIT), 0.0), "seed": (Maybe(Int(0, MAX_SEED)), None),
              "preset": (Maybe(Str(64)), None),
              # Files written before there were four algorithms hold Q-learning tables.
              "algorithm": (Str(32, ALGORITHMS), DEFAULT_ALGORITHM),
              "env_steps": (Maybe(Int(1, MAX_ENV_STEPS)), None), "plan_steps": (Int(0, MAX_PLAN_STEPS), 5),
              "threshold": (Num(0.0, MAX_Q_INIT), 1e-4), "optimism": (Maybe(Num(-MAX_Q_INIT, MAX_Q_INIT)), None)},
    build=_build_config,
)


#: Named starting points. ``fast`` is the default on Taxi: its greedy policy is optimal from all
#: 300 start states for 1,000 of 1,000 held-out seeds (2,000,000-2,000,999) after 1,000 episodes;
#: it was chosen on seeds 0-19,999 (see the README). It explores at random 95% of the time the
#: whole run: Q-learning learns the greedy policy whatever the agent does (it is off-policy), and
#: random moves cover the map, while the other 5% follow what is already learned. So its training
#: returns stay low while its greedy policy becomes optimal. The tutorial's own settings need
#: about 50,000 episodes.
#:
#: Where moves slip, ``fast`` fails (alpha 1 keeps only the last outcome seen), so each slippery
#: family has its own default, found by ``taxi-tui bench --presets`` (a grid search on seeds 0-9,
#: then 100 held-out seeds; the README's table): alpha falls linearly so the values average over
#: the outcomes, and gamma stays below 1 (at 1, FrozenLake's moves that never fall in a hole are
#: all worth 1, and the first of them may walk in circles until the time runs out). On the 8x8
#: lake a few states' best and second-best moves differ by a few thousandths, and a wrong move in
#: one of them (or in two) costs more than 5% of the optimum: gamma 0.9825 keeps the smallest such gap
#: widest (0.0025; at 0.99 it is 0.0013), and alpha ends at 0.0001 after 400,000 episodes, for the
#: noise of the last updates to stay below it. The slippery cliff explores 30% of the time
#: (exploring 10%, the worst of 40 tuning seeds reached 0.956 of the optimum; 30%, 0.981), and runs
#: 60,000 episodes (30,000 left one held-out seed in a hundred at 0.946).
PRESETS: dict[str, TrainConfig] = {
    "tutorial": TrainConfig(
        episodes=100_000, alpha=Schedule(0.1), gamma=Schedule(0.6), epsilon=Schedule(0.1), preset="tutorial"
    ),
    "fast": TrainConfig(
        episodes=1_000,
        alpha=Schedule(1.0),
        gamma=Schedule(0.99),
        epsilon=Schedule(0.95),
        q_init=0.0,
        preset="fast",
    ),
    "frozenlake": TrainConfig(
        episodes=20_000, alpha=Schedule(0.5, "linear", end=0.01), gamma=Schedule(0.99),
        epsilon=Schedule(1.0, "linear", end=0.1), preset="frozenlake",
    ),
    "frozenlake-8x8": TrainConfig(
        episodes=400_000, alpha=Schedule(0.1, "linear", end=0.0001), gamma=Schedule(0.9825),
        epsilon=Schedule(1.0, "linear", end=0.3), preset="frozenlake-8x8",
    ),
    "cliffwalking-slippery": TrainConfig(
        episodes=60_000, alpha=Schedule(0.5, "linear", end=0.0002), gamma=Schedule(0.99),
        epsilon=Schedule(0.3), preset="cliffwalking-slippery",
    ),
    "taxi-rainy": TrainConfig(
        episodes=20_000, alpha=Schedule(0.5, "linear", end=0.01), gamma=Schedule(0.99),
        epsilon=Schedule(0.95), preset="taxi-rainy",
    ),
    "planning": TrainConfig(
        episodes=1_000,
        alpha=Schedule(1.0),
        gamma=Schedule(0.99),
        epsilon=Schedule(0.0),
        q_init=0.0,
        algorithm="prioritized-sweeping",
        env_steps=5_000,
        plan_steps=100,
        threshold=1e-4,
        optimism=20.0,
        preset="planning",
    ),
}
DEFAULT_PRESET = "fast"
#: A FrozenLake map larger than the 4x4 one learns with the 8x8 map's preset.
SMALL_LAKE_CELLS = 16


def preset(name: str, **changes: Any) -> TrainConfig:
    """A preset by name, with fields replaced by ``changes``."""
    try:
        base = PRESETS[name]
    except KeyError:
        raise TaxiTuiError(f"unknown preset {name!r} (known: {', '.join(PRESETS)})") from None
    return replace(base, **changes)


def default_preset(env: EnvConfig) -> str:
    """The preset a table of ``env`` trains with when none is named: ``fast`` where no move slips,
    else the slippery family's own (see :data:`PRESETS`). A lake larger than 4x4 takes the 8x8
    one even without ice: 1,000 episodes of random moves rarely find its goal."""
    kwargs = env.kwargs
    if env.family == "frozenlake":
        desc = kwargs.get("desc")
        rows = [desc] if isinstance(desc, str) else desc if isinstance(desc, (list, tuple)) else None
        cells = (sum(len(row) for row in rows) if rows
                 else 64 if kwargs.get("map_name") == "8x8" else SMALL_LAKE_CELLS)
        if cells > SMALL_LAKE_CELLS:
            return "frozenlake-8x8"
        return "frozenlake" if kwargs.get("is_slippery", True) else DEFAULT_PRESET
    if env.family == "cliffwalking" and kwargs.get("is_slippery", False):
        return "cliffwalking-slippery"
    if env.family == "taxi" and kwargs.get("is_rainy", False):
        return "taxi-rainy"
    return DEFAULT_PRESET


def learning_preset(env: EnvConfig) -> str:
    """The preset the Learn screen starts from when none is named: the tutorial's own on plain Taxi
    (the lesson it follows), else the env's default (the tutorial's gamma 0.6 fails a slippery lake)."""
    name = default_preset(env)
    return "tutorial" if name == DEFAULT_PRESET and env.family == "taxi" else name


def default_config(env: EnvConfig, **changes: Any) -> TrainConfig:
    """``env``'s default preset (:func:`default_preset`) for ``env``, with ``changes``."""
    return preset(default_preset(env), env=env, **changes)


def learning_config(env: EnvConfig, **changes: Any) -> TrainConfig:
    """The Learn screen's starting preset (:func:`learning_preset`) for ``env``, with ``changes``."""
    return preset(learning_preset(env), env=env, **changes)


def q_update(
    q: np.ndarray, s: int, a: int, r: float, s2: int, terminated: bool, alpha: float, gamma: float
) -> tuple[float, float, float]:
    """Apply one update in place; return (old Q(s,a), max Q(s') used, new Q(s,a))."""
    old = q[s, a]
    next_max = 0.0 if terminated else q[s2].max()
    new = (1.0 - alpha) * old + alpha * (r + gamma * next_max)
    q[s, a] = new
    return float(old), float(next_max), float(new)


@dataclass(frozen=True)
class Update:
    """One learning step, as the teaching screens show it."""

    episode: int
    t: int
    state: int
    action: int
    reward: float
    next_state: int
    terminated: bool
    truncated: bool
    explored: bool
    alpha: float
    gamma: float
    epsilon: float
    old_q: float
    #: The value of s' the target bootstraps on: max Q(s') for Q-learning, see ``algorithm`` (0 when terminated).
    next_max: float
    new_q: float
    #: The uniform draw that chose the action: below epsilon it explored.
    draw: float = 0.0
    algorithm: str = DEFAULT_ALGORITHM
    #: SARSA: the next action a', already drawn (the agent takes it next); Double Q: a* = argmax of
    #: the updated table at s'. -1 when there is none (terminated).
    next_action: int = -1
    #: SARSA: the draw that chose a', and whether it explored.
    next_draw: float = 0.0
    next_explored: bool = False
    #: Expected SARSA: mean Q(s') and max Q(s'), the expectation's two terms.
    next_mean: float = 0.0
    next_best: float = 0.0
    #: Double Q: which table was updated (0: A, evaluated by B; 1: B, evaluated by A), and the coin drawn.
    table: int = -1
    coin: float = 0.0
    #: The actions tied for the best value that a greedy choice drew among (empty: no tie, or explored).
    tied: tuple[int, ...] = ()
    #: The planners: the planning this step triggered (None for the others).
    planned: Planned | None = None
    #: The planners with optimism: this was the pair's first try, so it started from q_init, not from the optimism.
    first_try: bool = False


@dataclass(frozen=True)
class Progress:
    """What a progress callback receives."""

    episodes_done: int
    episodes_total: int
    env_steps: int
    seconds: float
    #: The curves of the episodes done so far (for plots that grow while a run goes on).
    curves: Curves | None = None
    #: The run's limit on env steps, when it has one.
    env_steps_total: int | None = None

    @property
    def fraction(self) -> float:
        """How far the run is: by episodes, or by env steps where that limit comes first."""
        by_steps = self.env_steps / self.env_steps_total if self.env_steps_total else 0.0
        return max(self.episodes_done / max(self.episodes_total, 1), by_steps)


@dataclass(frozen=True, eq=False)
class Curves:
    """Per-episode learning curves: return, steps and penalties of each training episode.

    Long runs are kept as means over ``per_point`` consecutive episodes (see :meth:`binned`).
    """

    returns: np.ndarray
    steps: np.ndarray
    penalties: np.ndarray
    per_point: int = 1
    #: The greedy policy's expected return (exact) after these episodes, where it was measured.
    greedy_episodes: np.ndarray | None = None
    greedy_returns: np.ndarray | None = None

    @property
    def episodes(self) -> int:
        """How many training episodes the curves cover (about, once binned)."""
        return len(self.returns) * self.per_point

    def binned(self, max_points: int) -> Curves:
        """At most ``max_points`` points: means of ``per_point`` consecutive episodes each."""
        n = len(self.returns)
        if n <= max_points:
            return self
        k = -(-n // max_points)
        cut = n - n % k

        def means(a: np.ndarray) -> np.ndarray:
            head = np.asarray(a[:cut], dtype=np.float64).reshape(-1, k).mean(axis=1)
            tail = np.asarray(a[cut:], dtype=np.float64)
            return np.concatenate([head, [tail.mean()]]) if tail.size else head

        return Curves(means(self.returns), means(self.steps), means(self.penalties), self.per_point * k,
                      self.greedy_episodes, self.greedy_returns)


@dataclass(frozen=True, eq=False)
class TrainResult:
    """A finished (or cancelled) run: the Q-table and per-episode learning curves."""

    q: np.ndarray
    config: TrainConfig
    trainer: str
    episodes_done: int
    env_steps: int
    seconds: float
    steps: np.ndarray
    returns: np.ndarray
    penalties: np.ndarray
    cancelled: bool = False
    #: Seconds spent compiling or loading the compiled kernel, outside ``seconds``.
    compile_seconds: float = 0.0
    #: Where the greedy policy's expected return was measured during training, and what it was.
    greedy_episodes: np.ndarray | None = None
    greedy_returns: np.ndarray | None = None
    #: Double Q's two tables, shape (2, states, actions); ``q`` is their mean (None for the others).
    tables: np.ndarray | None = None
    #: The planners' planning updates and model (None for the others).
    planning: PlanningStats | None = None

    @property
    def steps_per_second(self) -> float:
        return self.env_steps / self.seconds if self.seconds > 0 else float("inf")

    @property
    def curves(self) -> Curves:
        return Curves(self.returns, self.steps, self.penalties, 1, self.greedy_episodes, self.greedy_returns)


ProgressFn = Callable[[Progress], None]
#: The phases of one pass of the learning loop, in order: the episode's reset (at its start), the
#: epsilon-greedy choice, ``env.step``, the update, and the end of the episode (when it ended).
PHASES = ("reset", "choose", "step", "update", "end")
StopFn = Callable[[], bool]

#: Seconds between progress reports (about ten a second).
PROGRESS_INTERVAL = 0.1


def double_tables(q: np.ndarray, tables: np.ndarray | None = None) -> np.ndarray:
    """Double Q's two tables to go on from: ``tables`` when given, else two copies of ``q``."""
    if tables is not None:
        return np.array(tables, dtype=np.float64)
    return np.stack([q, q]).astype(np.float64)


def table_width(env: gym.Env) -> int:
    """The most outcomes any (state, action) has in the env's table ``P``."""
    return max(len(outcomes) for row in env.unwrapped.P.values() for outcomes in row.values())


def _ties(row: np.ndarray, explored: bool) -> tuple[int, ...]:
    """The actions tied for the row's best value (choose_action's own exact test); none when it explored."""
    return () if explored else tuple(int(b) for b in np.flatnonzero(row == row.max()))


class StepLearner:
    """Learns one ``env.step`` at a time and reports each update; works on any discrete env.

    ``q`` is a table to go on from (Double Q: ``tables`` are its two, else both start as ``q``);
    ``env`` an env made from ``config.env`` to learn on (the first reset seeds it afresh).
    """

    def __init__(self, config: TrainConfig, q: np.ndarray | None = None, model: Model | None = None,
                 tables: np.ndarray | None = None, env: gym.Env | None = None) -> None:
        self.config = config.with_seed()
        self.env = make_env(self.config.env) if env is None else env
        n_s, n_a = shape_of(self.env)
        self.q = np.full((n_s, n_a), self.config.start_value, dtype=np.float64) if q is None else q
        self.algorithm = self.config.algorithm
        #: The planners' model of what they have seen (None for the others), and their planning updates so far.
        self.learned = LearnedModel(n_s, n_a, table_width(self.env)) if self.algorithm in PLANNERS else None
        self.planning_updates = 0
        self.fresh = self.config.fresh_value()
        #: Double Q's two tables (``q`` is kept their mean); None for the other algorithms.
        self.tables = double_tables(self.q, tables) if self.algorithm == "double-q" else None
        if self.tables is not None:
            self.q[...] = 0.5 * (self.tables[0] + self.tables[1])
        #: SARSA's next action, drawn at the previous step: (action, explored, draw); None when not drawn yet.
        self.pending: tuple[int, bool, float, tuple[int, ...]] | None = None
        self.alphas, self.gammas, self.epsilons = self.config.schedule_arrays()
        self.rng = agent_rng(self.config.seed)
        self.penalty = penalty_reward(self.config.env)
        self.episode = 0
        self.t = 0
        self.env_steps = 0
        self.state: int | None = None
        self.episode_return = 0.0
        self.episode_penalties = 0
        self.steps: list[int] = []
        self.returns: list[float] = []
        self.penalties: list[int] = []
        self.greedy_episodes: list[int] = []
        self.greedy_returns: list[float] = []
        #: The compiled model the greedy policy is measured on (compiled when first needed).
        self._model = model
        #: The last phase run (see :data:`PHASES`; None before the first), and what the phases of the
        #: update under way found: the choice (action, explored, draw, ties), the env's answer
        #: (next state, reward, terminated, truncated) and the update once made.
        self.phase: str | None = None
        self.choice: tuple[int, bool, float, tuple[int, ...]] = (0, False, 0.0, ())
        self.outcome: tuple[int, float, bool, bool] = (0, 0.0, False, False)
        self.last_update: Update | None = None
        #: Whether the last choice drew its action then (SARSA takes the one its update drew before).
        self.drew = True

    def measure_greedy(self) -> float | None:
        """Record the greedy policy's exact expected return after the episodes so far (None where
        the env's table ``P`` does not hold its dynamics: fickle Taxi)."""
        if not is_exact_table(self.config.env):
            return None
        if self._model is None:
            self._model = compile_model(self.env)
        value = greedy_return(self._model, self.q, self.config.env.horizon())
        if self.greedy_episodes and self.greedy_episodes[-1] == self.episode:
            self.greedy_returns[-1] = value
        else:
            self.greedy_episodes.append(self.episode)
            self.greedy_returns.append(value)
        return value

    @property
    def done(self) -> bool:
        return self.episode >= self.config.episodes or self.out_of_steps

    @property
    def out_of_steps(self) -> bool:
        """Whether the run's limit on env steps is reached."""
        return self.config.env_steps is not None and self.env_steps >= self.config.env_steps

    def _reset(self) -> int:
        seed = self.config.seed if self.episode == 0 else None
        state, _ = self.env.reset(seed=seed)
        self.t, self.episode_return, self.episode_penalties = 0, 0.0, 0
        self.phase = "reset"
        return int(state)

    def next_phase(self) -> str:
        """The phase :meth:`step_phase` runs next (one of :data:`PHASES`)."""
        if self.state is None:
            return "end" if self.phase == "update" else "reset"
        return {"choose": "step", "step": "update"}.get(self.phase or "", "choose")

    def step_phase(self) -> str:
        """Run the next phase of the loop (reset, choose, step, update, end) alone; its name.

        :meth:`step` runs them up to the update, so stepping by phases learns the same table. The
        end only leaves the episode's loop (the update did its bookkeeping): nothing changes.

        Raises:
            TaxiTuiError: once every episode of the run is done.
        """
        phase = self.next_phase()
        if self.done and phase != "end":
            raise TaxiTuiError("training is finished: all episodes have been run")
        if phase == "reset":
            self.state = self._reset()
        elif phase == "choose":
            self._choose()
        elif phase == "step":
            self._env_step()
        elif phase == "update":
            self._update()
        self.phase = phase
        return phase

    def step(self) -> Update:
        """Take one action and learn from it (the phases left up to the update); starts the next
        episode after one ends."""
        if self.done:
            raise TaxiTuiError("training is finished: all episodes have been run")
        # The phases in line, not through step_phase: this is the step-wise trainer's inner loop.
        if self.state is None:
            self.state = self._reset()
        if self.phase not in ("choose", "step"):
            self._choose()
        if self.phase != "step":
            self._env_step()
        return self._update()

    def _env_step(self) -> None:
        s2, r, terminated, truncated, _ = self.env.step(self.choice[0])
        self.outcome = (int(s2), float(r), bool(terminated), bool(truncated))
        self.phase = "step"

    def _choose(self) -> None:
        s, eps = self.state, float(self.epsilons[self.episode])
        self.drew = self.pending is None
        if self.pending is not None:
            self.choice, self.pending = self.pending, None
        else:
            u = float(self.rng.random())
            a, explored = choose_action(self.q[s], eps, u)
            self.choice = (a, explored, u, _ties(self.q[s], explored))
        self.phase = "choose"

    def _update(self) -> Update:
        ep, s = self.episode, self.state
        alpha, gamma, eps = float(self.alphas[ep]), float(self.gammas[ep]), float(self.epsilons[ep])
        a, explored, u, tied = self.choice
        s2, r, terminated, truncated = self.outcome
        extra: dict[str, Any] = {}
        if self.algorithm == "q-learning":
            old, next_max, new = q_update(self.q, s, a, r, s2, terminated, alpha, gamma)
        elif self.algorithm == "sarsa":
            old, next_max, new, extra = self._sarsa(s, a, r, s2, terminated, alpha, gamma, eps)
        elif self.algorithm == "expected-sarsa":
            old, mean, best, next_max, new = expected_sarsa_update(self.q, s, a, r, s2, terminated, alpha, gamma, eps)
            extra = {"next_mean": mean, "next_best": best}
        elif self.learned is not None:
            extra = {"first_try": bool(self.learned.totals[s, a] == 0 and not math.isnan(self.fresh))}
            old, next_max, new = real_update(self.q, self.learned, s, a, r, s2, terminated, alpha, gamma, self.fresh)
            cfg = self.config
            extra["planned"] = plan(self.q, self.learned, self.algorithm, s, a, alpha, gamma, cfg.plan_steps,
                                    cfg.threshold, self.rng)
            self.planning_updates += extra["planned"].count
        else:
            coin = float(self.rng.random())
            which, a_star, old, next_max, new = double_q_update(self.tables, self.q, s, a, r, s2, terminated,
                                                                alpha, gamma, coin)
            extra = {"table": which, "next_action": a_star, "coin": coin}
        self.t += 1
        self.env_steps += 1
        self.episode_return += r
        self.episode_penalties += int(r == self.penalty)
        update = Update(ep, self.t, s, a, r, s2, terminated, truncated, explored,
                        alpha, gamma, eps, old, next_max, new, u, self.algorithm,
                        tied=tied if len(tied) > 1 else (), **extra)
        if terminated or truncated or self.out_of_steps:
            self.pending = None  # a' drawn at a truncated step is never taken: the next episode draws its own
            self.steps.append(self.t)
            self.returns.append(self.episode_return)
            self.penalties.append(self.episode_penalties)
            self.episode += 1
            self.state = None
        else:
            self.state = s2
        self.phase, self.last_update = "update", update
        return update

    def _sarsa(self, s: int, a: int, r: float, s2: int, terminated: bool, alpha: float, gamma: float,
               eps: float) -> tuple[float, float, float, dict[str, Any]]:
        # a' is drawn before Q(s,a) changes (Sutton & Barto's order), and no a' follows a terminal step.
        if terminated:
            old, nxt, new = sarsa_update(self.q, s, a, r, s2, None, True, alpha, gamma)
            return old, nxt, new, {}
        u2 = float(self.rng.random())
        a2, explored2 = choose_action(self.q[s2], eps, u2)
        # The ties of a' are read now, from the row it was drawn from, before the update can change it.
        self.pending = (a2, explored2, u2, _ties(self.q[s2], explored2))
        old, nxt, new = sarsa_update(self.q, s, a, r, s2, a2, False, alpha, gamma)
        return old, nxt, new, {"next_action": a2, "next_draw": u2, "next_explored": explored2}

    def train(self, on_progress: ProgressFn | None = None, should_stop: StopFn | None = None,
              greedy_every: int = 0) -> TrainResult:
        """Run the remaining episodes, reporting progress at most ten times a second (and the greedy
        policy's return every ``greedy_every`` episodes, 0 for never)."""
        start = last = time.perf_counter()
        cancelled, measuring = False, 0.0
        while not self.done:
            self.step()
            if self.state is None:
                if greedy_every and (self.episode % greedy_every == 0 or self.done):
                    t0 = time.perf_counter()
                    self.measure_greedy()
                    measuring += time.perf_counter() - t0
                now = time.perf_counter()
                if now - last >= PROGRESS_INTERVAL:
                    last = now
                    if should_stop is not None and should_stop():
                        cancelled = True
                        break
                    if on_progress is not None:
                        on_progress(Progress(self.episode, self.config.episodes, self.env_steps, now - start,
                                             self.result(0.0).curves, self.config.env_steps))
        seconds = time.perf_counter() - start - measuring  # measuring the greedy policy is not training
        if on_progress is not None and not cancelled:
            on_progress(Progress(self.episode, self.config.episodes, self.env_steps, seconds, self.result(seconds).curves,
                                 self.config.env_steps))
        return self.result(seconds, cancelled)

    def result(self, seconds: float, cancelled: bool = False) -> TrainResult:
        return TrainResult(
            q=self.q.copy(),
            config=self.config,
            trainer="step",
            episodes_done=self.episode,
            env_steps=self.env_steps,
            seconds=seconds,
            steps=np.array(self.steps, dtype=np.int64),
            returns=np.array(self.returns, dtype=np.float64),
            penalties=np.array(self.penalties, dtype=np.int64),
            cancelled=cancelled,
            greedy_episodes=np.array(self.greedy_episodes, dtype=np.int64) if self.greedy_episodes else None,
            greedy_returns=np.array(self.greedy_returns, dtype=np.float64) if self.greedy_episodes else None,
            tables=None if self.tables is None else self.tables.copy(),
            planning=None if self.learned is None else planning_stats(self.learned, self.planning_updates),
        )
