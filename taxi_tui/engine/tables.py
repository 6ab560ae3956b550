"""Results as rows of text cells, shared by the command line (plain or rich tables) and the app.

Nothing here prints: each function returns the cells, and the caller lays them out.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS
from taxi_tui.engine.rl.envs import describe_env, penalty_names
from taxi_tui.engine.rl.evaluate import Summary

if TYPE_CHECKING:  # the search module (process pools) and the pipeline are not needed to format them
    from taxi_tui.engine.files.storage import TableMeta
    from taxi_tui.engine.rl.planning import PlanningStats
    from taxi_tui.engine.rl.qlearning import TrainConfig
    from taxi_tui.engine.rl.search import SearchRow
    from taxi_tui.engine.training import TrainedTable

#: Columns of a ranked search row: (title, width, right-aligned).
SEARCH_COLUMNS = (("rank", 4, True), ("alpha", 22, False), ("gamma", 8, False), ("epsilon", 26, False),
                  ("q0", 5, True), ("reward/step", 12, True), ("penalties", 10, True), ("steps", 8, True),
                  ("optimal", 9, True), ("all-opt", 8, True))


def search_row_cells(rank: int, row: SearchRow) -> tuple[str, ...]:
    """One ranked search row as text cells, in the order of ``SEARCH_COLUMNS``."""
    c = row.config
    share = "-" if row.optimal_share is None else f"{row.optimal_share:.1%}"
    allopt = "-" if row.all_optimal_seeds is None else f"{row.all_optimal_seeds}/{row.seeds}"
    return (str(rank), c.alpha.describe(), c.gamma.describe(), c.epsilon.describe(), f"{c.q_init:g}",
            f"{row.reward_per_move:.4f}", f"{row.mean_penalties:.2f}", f"{row.mean_timesteps:.2f}", share, allopt)


def summary_title(trained: TrainedTable) -> str:
    """``trained Taxi-v4 (preset fast, bulk trainer, seed 0)``."""
    result, cfg = trained.result, trained.result.config
    how = f"preset {cfg.preset}" if cfg.preset else "custom"
    return f"trained {describe_env(cfg.env)} ({how}, {result.trainer} trainer, seed {cfg.seed})"


def summary_rows(trained: TrainedTable, *, timing: bool = True) -> list[tuple[str, str]]:
    """(label, value) rows of a training run: hyperparameters, work done, evaluation, optimality."""
    result, cfg = trained.result, trained.result.config
    rows = [
        ("algorithm", ALGORITHM_LABELS[cfg.algorithm]),
        ("hyperparameters", f"alpha {cfg.alpha.describe()}; gamma {cfg.gamma.describe()}; "
                            f"epsilon {cfg.epsilon.describe()}; Q starts at {cfg.q_init:g}"),
        ("episodes", f"{result.episodes_done:,}" + (f" of {cfg.episodes:,} (cancelled)" if result.cancelled else "")),
        ("env steps", f"{result.env_steps:,}" + ("" if cfg.env_steps is None else f" (limit {cfg.env_steps:,})")),
    ]
    if result.planning is not None:
        rows += planning_rows(cfg, result.planning)
    if timing:
        rows.append(("seconds", f"{result.seconds:.3f} ({result.steps_per_second / 1e6:.2f} million steps/s)"))
    return rows + evaluation_rows(trained.summary)


def planning_rows(cfg: TrainConfig, planning: PlanningStats) -> list[tuple[str, str]]:
    """(label, value) rows of a planner's run: its options, its planning updates, what its model is."""
    queue = f"; priority threshold {cfg.threshold:g}" if cfg.algorithm == "prioritized-sweeping" else ""
    optimism = "" if cfg.optimism is None else f"; untried pairs valued {cfg.optimism:g}"
    model = (f"{planning.pairs_seen:,} pairs tried; up to {planning.most_outcomes} outcomes a pair, so the model "
             f"is an estimate from their counts" if planning.estimated else
             f"{planning.pairs_seen:,} pairs tried, each with one outcome: the model is what was seen")
    updates = f"{planning.updates:,} planning updates (up to {cfg.plan_steps} a real step{queue}{optimism})"
    return [("planning", updates), ("model", model)]


def count_cell(count: int | None) -> str:
    """A count of the file's, blank where it does not say (an older file, a model-free run's planning)."""
    return "" if count is None else f"{count:,}"


def work_text(meta: TableMeta) -> str:
    """What the run cost in env steps, a planner's planning updates apart: ``3,812 env steps +
    95,000 planning updates`` (blank where the file does not say)."""
    if meta.env_steps is None:
        return ""
    planned = "" if meta.planning_updates is None else f" + {meta.planning_updates:,} planning updates"
    return f"{meta.env_steps:,} env steps{planned}"


def evaluation_rows(summary: Summary | None) -> list[tuple[str, str]]:
    """(label, value) rows of a table's summary (none when it has none)."""
    if summary is None:
        return []
    rows = [("greedy eval", f"{summary.eval_episodes} episodes: {summary.mean_timesteps:.2f} steps, "
                            f"{summary.mean_penalties:.2f} penalties, return {summary.mean_return:.2f} "
                            f"+- {summary.std_return:.2f}, success {summary.success_rate:.0%}")]
    if summary.optimal_starts is not None:
        verdict = "optimal" if summary.optimal else "NOT optimal"
        rows.append(("optimality", f"{summary.optimal_starts}/{summary.total_starts} start states optimal: "
                                   f"{verdict} (mean return {summary.sweep_return:.2f}, "
                                   f"optimum {summary.optimum_return:.2f})"))
    elif summary.greedy_value is not None:
        rows.append(("optimum", (f"greedy policy {summary.greedy_value:.3f} of optimum {summary.optimum_return:.3f} "
                                 f"({attained_text(summary.attained)}; exact expected returns within "
                                 f"{summary.horizon} steps)")))
    else:
        rows.append(("optimum", (f"mean return {summary.optimum_return:.3f} (the greedy policy's value is "
                                 "not exact here: sampled eval above)")))
    return rows


#: The tutorial's comparison: (measure, key in an evaluation's JSON, format). ``{many}`` is what the
#: env's penalty counter counts (CliffWalking's falls); an env that counts nothing has no such row.
COMPARISON_ROWS = (
    ("average rewards per move", "reward_per_move", "{:,.4f}"),
    ("average number of {many} per episode", "mean_penalties", "{:,.2f}"),
    ("average number of timesteps per trip", "mean_timesteps", "{:,.2f}"),
    ("mean return +- std", None, None),
    ("success rate (terminated in time)", "success_rate", "{:.0%}"),
)
#: The same measures, named for a narrow table: one line each, however narrow (the lesson at 80x24).
SHORT_LABELS = ("reward/move", "{many}/ep", "steps/trip", "return ± std", "success")
#: The label of the spread's own row, where the return and its spread take a row each (the lesson's
#: table, 44 columns at 80x24: "-9,469.86 ± 8,774.22" in one cell wrapped).
SHORT_SPREAD = ("return", "  ± std")


def optimum_cells(optimum: dict[str, Any]) -> dict[str | None, str]:
    """The optimum's column of the comparison, by row key."""
    steps = optimum.get("mean_timesteps")
    return {
        "reward_per_move": f"{optimum['mean_return'] / steps:.4f}" if steps else "-",
        "mean_penalties": "0.00",
        "mean_timesteps": f"{steps:,.2f}" if steps else "-",
        None: f"{optimum['mean_return']:,.2f}",
        "success_rate": "-",
    }


def comparison_rows(columns: list[dict[str, Any]], optimum: dict[str, Any] | None,
                    short: bool = False, family: str = "taxi", spread_row: bool = False) -> list[list[str]]:
    """The comparison table's rows: a measure, one cell per agent (evaluation JSON), the optimum;
    ``short``: the measures' short names; ``family``: the env's, which names what its penalties are;
    ``spread_row``: the return's spread in a row of its own (short names only)."""
    best = optimum_cells(optimum) if optimum else None
    names = penalty_names(family)
    rows = []
    for (label, key, fmt), short_label in zip(COMPARISON_ROWS, SHORT_LABELS):
        if key == "mean_penalties" and names is None:
            continue
        label = (short_label if short else label).format(many=names[1] if names else "")
        if key is None and short and spread_row:
            rows.append([SHORT_SPREAD[0], *(f"{r['mean_return']:,.2f}" for r in columns), *([best[key]] if best else [])])
            rows.append([SHORT_SPREAD[1], *(f"{r['std_return']:,.2f}" for r in columns), *(["-"] if best else [])])
            continue
        if key is None:
            plus = "±" if short else "+-"
            cells = [f"{r['mean_return']:,.2f} {plus} {r['std_return']:,.2f}" for r in columns]
        else:
            cells = [fmt.format(r[key]) for r in columns]
        rows.append([label, *cells, *([best[key]] if best else [])])
    return rows


def attained_text(attained: float) -> str:
    """A share of the optimum as a percentage; a policy that loses where the optimum gains has no
    share worth a number (-4976% says nothing to a class)."""
    return f"{attained:.0%}" if attained >= 0 else "it loses where the optimum gains"
