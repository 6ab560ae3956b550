"""The tutorial's metrics for any agent, and the exact optimum by value iteration.

Sampled evaluation goes through gymnasium's own ``env.step``; the optimum and the optimality
sweep use the compiled model, which equals ``P``.
"""

from __future__ import annotations

import json
import threading
from collections import OrderedDict
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable

import numpy as np

from taxi_tui.engine.rl.agents import GreedyAgent
from taxi_tui.engine.rl.envs import EnvConfig, is_exact_table, make_env, penalty_reward
from taxi_tui.engine.rl.model import Model, env_model
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.files.schema import Fields, Int, Maybe, Num, SchemaError

#: The seed of the greedy evaluation every trained table gets (apart from the training seeds).
SUMMARY_SEED = 10_000

#: A safety net for unbounded runs: an agent that never ends its episode stops here.
UNBOUNDED_CAP = 1_000_000

AgentFactory = Callable[[int], Any]


@dataclass(frozen=True, eq=False)
class EvalResult:
    """Per-episode numbers of an agent, and the tutorial's three metrics over them."""

    agent: str
    episodes: int
    seed: int
    unbounded: bool
    steps: np.ndarray
    returns: np.ndarray
    penalties: np.ndarray
    successes: np.ndarray

    @property
    def reward_per_move(self) -> float:
        """Average rewards per move: total reward over total timesteps (the tutorial's first row)."""
        return float(self.returns.sum() / max(self.steps.sum(), 1))

    @property
    def mean_penalties(self) -> float:
        return float(self.penalties.mean())

    @property
    def mean_steps(self) -> float:
        return float(self.steps.mean())

    @property
    def mean_return(self) -> float:
        return float(self.returns.mean())

    @property
    def std_return(self) -> float:
        return float(self.returns.std())

    @property
    def success_rate(self) -> float:
        return float(self.successes.mean())

    def to_json(self) -> dict[str, Any]:
        return {
            "agent": self.agent,
            "episodes": self.episodes,
            "seed": self.seed,
            "time_limit": not self.unbounded,
            "reward_per_move": self.reward_per_move,
            "mean_penalties": self.mean_penalties,
            "mean_timesteps": self.mean_steps,
            "mean_return": self.mean_return,
            "std_return": self.std_return,
            "success_rate": self.success_rate,
        }


def evaluate(
    config: EnvConfig,
    make_agent: AgentFactory,
    episodes: int = 100,
    seed: int = 0,
    unbounded: bool = False,
    name: str = "agent",
    env: Any = None,
) -> EvalResult:
    """Run ``episodes`` episodes of ``make_agent(seed)`` through ``env.step``.

    An episode succeeds when it ends at the goal (see :func:`goal_states`) within the limit.

    Episode ``k`` resets with seed ``seed + k``. With ``unbounded`` the env has no time limit
    (``env.unwrapped``, as the tutorial's ``.env``), capped at ``UNBOUNDED_CAP`` steps. ``env`` is
    an env already made by ``make_env(config, unbounded=unbounded)`` to use (the caller closes it).
    """
    own = env is None
    env = make_env(config, unbounded=unbounded) if own else env
    # No limit (``unbounded``, or a config whose limit is 0) still stops at the cap.
    limit = (0 if unbounded else config.time_limit()) or UNBOUNDED_CAP
    penalty = penalty_reward(config)
    goals = goal_states(config)
    agent = make_agent(seed)
    steps = np.zeros(episodes, dtype=np.int64)
    returns = np.zeros(episodes, dtype=np.float64)
    penalties = np.zeros(episodes, dtype=np.int64)
    successes = np.zeros(episodes, dtype=bool)
    for k in range(episodes):
        state, _ = env.reset(seed=seed + k)
        total, pen, t, terminated = 0.0, 0, 0, False
        while t < limit:
            state, reward, terminated, truncated, _ = env.step(agent.act(int(state)))
            t += 1
            total += reward
            pen += reward == penalty
            if terminated or truncated:
                break
        steps[k], returns[k], penalties[k] = t, total, pen
        successes[k] = bool(terminated) and (goals is None or int(state) in goals)
    if own:
        env.close()
    return EvalResult(name, episodes, seed, unbounded, steps, returns, penalties, successes)


def goal_states(config: EnvConfig) -> frozenset[int] | None:
    """The states that are the goal, where ending the episode is a success (None: every end is).

    A Taxi episode ends only with a delivery, a CliffWalking one only at the goal; a FrozenLake
    episode also ends in a hole, which is no success, whatever the rewards say.
    """
    if config.family != "frozenlake":
        return None
    return _goal_states(json.dumps(config.to_json(), sort_keys=True))


@lru_cache(maxsize=32)
def _goal_states(config_json: str) -> frozenset[int]:
    env = make_env(EnvConfig.from_json(json.loads(config_json)))
    tiles = [ch for row in env.unwrapped.desc for ch in b"".join(row).decode()]
    env.close()
    return frozenset(s for s, tile in enumerate(tiles) if tile == "G")


def reached_goal(config: EnvConfig, last: Any) -> bool:
    """Whether an episode whose last step is ``last`` (a step record, or None) ended at the goal."""
    if last is None or not last.terminated:
        return False
    goals = goal_states(config)
    return goals is None or int(last.next_state) in goals


@dataclass(frozen=True, eq=False)
class Optimum:
    """The best achievable expected (undiscounted) return within the time limit.

    Attributes:
        values: optimal value of each state with the whole horizon left.
        q: optimal action values with the whole horizon left.
        mean_return: ``values`` averaged over the start distribution.
        mean_steps: steps of the optimal policy averaged over start states (deterministic envs).
        horizon: the time limit used.
    """

    values: np.ndarray
    q: np.ndarray
    mean_return: float
    mean_steps: float | None
    horizon: int

    def to_json(self) -> dict[str, Any]:
        return {"mean_return": self.mean_return, "mean_timesteps": self.mean_steps, "horizon": self.horizon}


def _backup(model: Model, values: np.ndarray) -> np.ndarray:
    cont = np.where(model.terminated, 0.0, values[model.next_states])
    return np.sum(model.probs * (model.rewards + cont), axis=2)


def _deterministic_backup(model: Model) -> Callable[[np.ndarray], np.ndarray]:
    """:func:`_backup` for one outcome per action, the same numbers in a third of the time (a
    horizon of 10,000 sweeps is then about half a second on Taxi)."""
    rewards, nxt, ends = model.rewards[:, :, 0], model.next_states[:, :, 0], model.terminated[:, :, 0]
    return lambda values: rewards + np.where(ends, 0.0, values[nxt])


#: The most outcome updates one optimum may cost (sweeps x states x actions x outcomes): Taxi's
#: whole 10,000-step horizon, about half a second. A bigger env whose episodes are that long (a
#: 64 x 64 slippery lake paying +1 a step) plans fewer steps ahead instead of freezing a screen
#: for 13 s; its optimum's ``horizon`` says how far it looked.
MAX_PLANNING_WORK = 30_000_000
#: How many optima :func:`optimum` keeps (a Taxi one is about 30 kB).
OPTIMA_KEPT = 32
_optima: OrderedDict[EnvConfig, Optimum] = OrderedDict()
_optima_lock = threading.Lock()


def optimum(config: EnvConfig, model: Model | None = None) -> Optimum:
    """The exact optimum of ``config``'s env over its horizon (:meth:`EnvConfig.horizon`, or fewer
    steps where that would cost more than ``MAX_PLANNING_WORK``): the one place every caller gets
    it from. Computed once per config (the last ``OPTIMA_KEPT`` are kept); its arrays are
    read-only, since every caller shares them.

    Args:
        config: the env.
        model: ``config``'s compiled model, when the caller has it (it is not compiled again then).

    Raises:
        EnvError: for an env that cannot be made.
    """
    with _optima_lock:
        best = _optima.get(config)
        if best is not None:
            _optima.move_to_end(config)
            return best
    # Solved outside the lock: two threads asking at once for a new env both solve it, neither waits.
    model = model or env_model(config)
    best = value_iteration(model, min(config.horizon(), max(1, MAX_PLANNING_WORK // model.next_states.size)))
    best.values.setflags(write=False)
    best.q.setflags(write=False)
    with _optima_lock:
        _optima[config] = best
        while len(_optima) > OPTIMA_KEPT:
            _optima.popitem(last=False)
    return best


def _check_horizon(horizon: int) -> None:
    if horizon < 1:
        raise TaxiTuiError(f"a horizon of {horizon} steps plans nothing: give at least 1 (EnvConfig.horizon)")


def value_iteration(model: Model, horizon: int) -> Optimum:
    """Finite-horizon, undiscounted value iteration: exact for a time limit of ``horizon`` steps.

    Raises:
        TaxiTuiError: for a horizon below 1.
    """
    _check_horizon(horizon)
    values = np.zeros(model.n_states)
    q = np.zeros((model.n_states, model.n_actions))
    backup = _deterministic_backup(model) if model.deterministic else lambda v: _backup(model, v)
    for _ in range(horizon):
        q = backup(values)
        new = q.max(axis=1)
        if np.array_equal(new, values):
            break
        values = new
    mean_steps = None
    if model.deterministic:
        starts = np.flatnonzero(model.initial > 0)
        sweep = greedy_sweep(model, q, horizon, starts=starts)
        # Where steps are free (FrozenLake) the greedy policy of Q* may idle: no step count then.
        if sweep.terminated.all():
            mean_steps = float(np.average(sweep.steps, weights=model.initial[starts]))
    return Optimum(values, q, float(model.initial @ values), mean_steps, horizon)


def greedy_return(model: Model, q: np.ndarray, horizon: int) -> float:
    """The expected return of ``q``'s greedy policy (first best on ties) from the start
    distribution, within ``horizon`` steps: exact, by finite-horizon policy evaluation.

    Cheap enough (a few milliseconds on Taxi) to draw as a learning curve while training runs:
    the curve that shows learning even when the agent's own moves are mostly random.

    Raises:
        TaxiTuiError: for a horizon below 1.
    """
    _check_horizon(horizon)
    states = np.arange(model.n_states)
    policy = np.argmax(q, axis=1)
    nxt, probs = model.next_states[states, policy], model.probs[states, policy]
    rewards, ends = model.rewards[states, policy], model.terminated[states, policy]
    gain = np.sum(probs * rewards, axis=1)
    values = np.zeros(model.n_states)
    for _ in range(horizon):
        new = gain + np.sum(np.where(ends, 0.0, probs * values[nxt]), axis=1)
        if np.array_equal(new, values):
            break
        values = new
    return float(model.initial @ values)


def attainment(value: float, best: float) -> float:
    """How much of the optimum ``best`` a policy's expected return ``value`` reaches: 1 at the
    optimum, lower the worse it does. Where the optimum is a cost (CliffWalking's -13), its share is
    ``best / value``: a policy twice as costly reaches 0.5, one that never pays back (a return of 0
    or more against a negative optimum) cannot be worse than the optimum and counts as 1."""
    if best > 0:
        return value / best
    if best < 0:
        return best / value if value < 0 else 1.0
    return 1.0 if value >= 0 else 0.0


@dataclass(frozen=True, eq=False)
class Sweep:
    """The greedy policy of a Q-table run once from each start state (deterministic envs)."""

    starts: np.ndarray
    steps: np.ndarray
    returns: np.ndarray
    penalties: np.ndarray
    terminated: np.ndarray

    @property
    def reward_per_move(self) -> float:
        return float(self.returns.sum() / max(self.steps.sum(), 1))


def greedy_sweep(
    model: Model, q: np.ndarray, horizon: int, starts: np.ndarray | None = None, penalty: float | None = None
) -> Sweep:
    """Follow ``argmax q`` (first best on ties) from every start state for at most ``horizon`` steps.

    Raises:
        TaxiTuiError: for a horizon below 1.
    """
    _check_horizon(horizon)
    if starts is None:
        starts = np.flatnonzero(model.initial > 0)
    policy = np.argmax(q, axis=1)
    n = len(starts)
    steps = np.zeros(n, dtype=np.int64)
    returns = np.zeros(n)
    penalties = np.zeros(n, dtype=np.int64)
    terminated = np.zeros(n, dtype=bool)
    # Every start steps at once: a policy that never ends its episodes (a crafted table's +1 a step)
    # costs ``horizon`` array steps, not ``horizon`` Python steps per start.
    s = np.asarray(starts, dtype=np.int64).copy()
    alive = np.ones(n, dtype=bool)
    for _ in range(horizon):
        a = policy[s]
        r = model.rewards[s, a, 0]
        returns += np.where(alive, r, 0.0)
        penalties += alive & (r == penalty)
        steps += alive
        done = model.terminated[s, a, 0]
        terminated |= alive & done
        alive &= ~done
        if not alive.any():
            break
        s = model.next_states[s, a, 0]
    return Sweep(np.asarray(starts), steps, returns, penalties, terminated)


@dataclass(frozen=True, eq=False)
class Optimality:
    """How often a Q-table's greedy policy reaches the optimal return, from every start state."""

    optimal_starts: int
    total_starts: int
    mean_return: float
    optimum_return: float
    sweep: Sweep

    @property
    def share(self) -> float:
        return self.optimal_starts / max(self.total_starts, 1)

    def to_json(self) -> dict[str, Any]:
        return {
            "optimal_starts": self.optimal_starts,
            "total_starts": self.total_starts,
            "share": self.share,
            "mean_return": self.mean_return,
            "optimum_return": self.optimum_return,
        }


def optimality(model: Model, q: np.ndarray, optimum: Optimum, penalty: float | None = None) -> Optimality | None:
    """Share of start states where ``q``'s greedy policy is optimal; None for stochastic envs."""
    if not model.deterministic:
        return None
    sweep = greedy_sweep(model, q, optimum.horizon, penalty=penalty)
    best = optimum.values[sweep.starts]
    hits = int(np.sum(sweep.returns >= best - 1e-9))
    weights = model.initial[sweep.starts]
    return Optimality(hits, len(sweep.starts), float(np.average(sweep.returns, weights=weights)),
                      optimum.mean_return, sweep)


#: The largest magnitude a figure read from a file may have: far beyond any return of these envs.
MAX_FIGURE = 1e12


@dataclass(frozen=True)
class Summary:
    """What a Q-table is worth: its greedy evaluation, the exact optimum, and optimality where defined.

    ``optimal_starts`` is None on stochastic envs (no sweep); ``greedy_value`` is the greedy
    policy's exact expected return there and everywhere ``P`` holds the dynamics (None where it
    does not: fickle Taxi, and files written before it was kept).
    """

    eval_episodes: int
    reward_per_move: float
    mean_timesteps: float
    mean_penalties: float
    mean_return: float
    std_return: float
    success_rate: float
    optimum_return: float
    optimum_timesteps: float | None
    horizon: int
    optimal_starts: int | None = None
    total_starts: int | None = None
    sweep_return: float | None = None
    greedy_value: float | None = None

    @property
    def attained(self) -> float | None:
        """The share of the optimum the greedy policy reaches in expectation (see :func:`attainment`)."""
        return None if self.greedy_value is None else attainment(self.greedy_value, self.optimum_return)

    @property
    def optimal(self) -> bool | None:
        """Whether the greedy policy is optimal from every start state (None: not defined)."""
        if self.optimal_starts is None or self.total_starts is None:
            return None
        return self.optimal_starts == self.total_starts

    def to_json(self) -> dict[str, Any]:
        """The ``evaluation`` object of a saved table (the layout of format version 1)."""
        optimality_json = None
        if self.optimal_starts is not None:
            optimality_json = {
                "optimal_starts": self.optimal_starts, "total_starts": self.total_starts,
                "share": self.optimal_starts / max(self.total_starts or 1, 1),
                "mean_return": self.sweep_return, "optimum_return": self.optimum_return,
            }
        return {
            "greedy": {
                "agent": "q", "episodes": self.eval_episodes, "seed": SUMMARY_SEED, "time_limit": True,
                "reward_per_move": self.reward_per_move, "mean_penalties": self.mean_penalties,
                "mean_timesteps": self.mean_timesteps, "mean_return": self.mean_return,
                "std_return": self.std_return, "success_rate": self.success_rate,
            },
            "optimum": {"mean_return": self.optimum_return, "mean_timesteps": self.optimum_timesteps,
                        "horizon": self.horizon, "greedy_return": self.greedy_value},
            "optimality": optimality_json,
        }

    @classmethod
    def from_json(cls, data: Any, where: str = "evaluation") -> Summary:
        """Read a saved ``evaluation`` object.

        Raises:
            SchemaError: naming the field that does not fit.
        """
        return SUMMARY_SPEC.read(data, where)


def _figure() -> Num:
    return Num(-MAX_FIGURE, MAX_FIGURE)


def _build_summary(f: dict[str, Any]) -> Summary:
    greedy, best, opt = f["greedy"], f["optimum"], f["optimality"]
    if opt is not None and opt["optimal_starts"] > opt["total_starts"]:
        raise SchemaError("evaluation.optimality: more optimal start states than start states")
    return Summary(
        eval_episodes=greedy["episodes"], reward_per_move=greedy["reward_per_move"],
        mean_timesteps=greedy["mean_timesteps"], mean_penalties=greedy["mean_penalties"],
        mean_return=greedy["mean_return"], std_return=greedy["std_return"], success_rate=greedy["success_rate"],
        optimum_return=best["mean_return"], optimum_timesteps=best["mean_timesteps"], horizon=best["horizon"],
        optimal_starts=None if opt is None else opt["optimal_starts"],
        total_starts=None if opt is None else opt["total_starts"],
        sweep_return=None if opt is None else opt["mean_return"], greedy_value=best["greedy_return"],
    )


SUMMARY_SPEC = Fields(
    required={
        "greedy": Fields(required={
            "episodes": Int(1), "reward_per_move": _figure(), "mean_timesteps": Num(0, MAX_FIGURE),
            "mean_penalties": Num(0, MAX_FIGURE), "mean_return": _figure(), "std_return": Num(0, MAX_FIGURE),
            "success_rate": Num(0, 1),
        }),
        "optimum": Fields(required={"mean_return": _figure(), "horizon": Int(0)},
                          optional={"mean_timesteps": (Maybe(Num(0, MAX_FIGURE)), None),
                                    "greedy_return": (Maybe(_figure()), None)}),
    },
    optional={"optimality": (Maybe(Fields(required={
        "optimal_starts": Int(0), "total_starts": Int(0), "mean_return": _figure()})), None)},
    build=_build_summary,
)


def summarise(config: EnvConfig, q: np.ndarray, episodes: int = 100, model: Model | None = None,
              env: Any = None) -> Summary:
    """Greedy evaluation of ``q`` over ``episodes`` seeded episodes, the optimum, optimality, and
    the greedy policy's exact value (on ``config``'s ``model`` and made ``env`` when the caller has them)."""
    model = model or env_model(config)
    greedy = evaluate(config, lambda _seed: GreedyAgent(q), episodes, seed=SUMMARY_SEED, name="q", env=env)
    best = optimum(config, model)
    opt = optimality(model, q, best, penalty_reward(config))
    return Summary(
        eval_episodes=episodes, reward_per_move=greedy.reward_per_move, mean_timesteps=greedy.mean_steps,
        mean_penalties=greedy.mean_penalties, mean_return=greedy.mean_return, std_return=greedy.std_return,
        success_rate=greedy.success_rate, optimum_return=best.mean_return,
        optimum_timesteps=best.mean_steps, horizon=best.horizon,
        optimal_starts=None if opt is None else opt.optimal_starts,
        total_starts=None if opt is None else opt.total_starts,
        sweep_return=None if opt is None else opt.mean_return,
        greedy_value=greedy_return(model, q, best.horizon) if is_exact_table(config) else None,
    )


@dataclass(frozen=True)
class RandomExpectation:
    """What the uniformly random agent takes per episode with no time limit, in expectation over
    the start distribution and every draw: the figures a sample of episodes scatters around."""

    steps: float
    penalties: float


def random_expectation(model: Model, penalty: float | None = None) -> RandomExpectation:
    """The random agent's expected steps and penalties (rewards equal to ``penalty``) per episode
    with no time limit: exact, by solving ``x = c + P x`` over the states, P the random policy's
    transitions among them (an episode's end leads nowhere).

    Raises:
        TaxiTuiError: where the random agent may never end an episode (the system is singular).
    """
    n, actions = model.n_states, model.n_actions
    flow = np.where(model.terminated, 0.0, model.probs) / actions
    transitions = np.zeros((n, n))
    rows = np.broadcast_to(np.arange(n)[:, None, None], model.next_states.shape)
    np.add.at(transitions, (rows.ravel(), model.next_states.ravel()), flow.ravel())
    costs = np.ones(n)
    pens = np.zeros(n) if penalty is None else np.sum(model.probs * (model.rewards == penalty), axis=(1, 2)) / actions
    system = np.eye(n) - transitions
    try:
        steps, penalties = np.linalg.solve(system, np.stack([costs, pens], axis=1)).T
    except np.linalg.LinAlgError:
        raise TaxiTuiError("the random agent may never end an episode here: no expectation") from None
    return RandomExpectation(float(model.initial @ steps), float(model.initial @ penalties))
