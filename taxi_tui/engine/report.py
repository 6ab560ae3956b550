"""Plain-text summaries of results, shared by the command line and the app."""

from __future__ import annotations

from typing import TYPE_CHECKING

from taxi_tui.engine.qlearning import TrainResult

if TYPE_CHECKING:  # the search module (process pools) is not needed to format its rows
    from taxi_tui.engine.search import SearchRow

#: Columns of a ranked search row: (title, width, right-aligned).
SEARCH_COLUMNS = (("rank", 4, True), ("alpha", 22, False), ("gamma", 8, False), ("epsilon", 26, False),
                  ("q0", 5, True), ("reward/step", 12, True), ("penalties", 10, True), ("steps", 8, True),
                  ("optimal", 9, True), ("all-opt", 8, True))


def search_row_cells(rank: int, row: SearchRow) -> tuple[str, ...]:
    """One ranked search row as text cells, in the order of ``SEARCH_COLUMNS``."""
    lab = row.label()
    share = "-" if row.optimal_share is None else f"{row.optimal_share:.1%}"
    allopt = "-" if row.all_optimal_seeds is None else f"{row.all_optimal_seeds}/{row.seeds}"
    return (str(rank), lab["alpha"], lab["gamma"], lab["epsilon"], f"{lab['q_init']:g}",
            f"{row.reward_per_move:.4f}", f"{row.mean_penalties:.2f}", f"{row.mean_timesteps:.2f}", share, allopt)


def summary_lines(result: TrainResult, summary: dict) -> list[str]:
    """The lines ``taxi-tui train`` prints: the run, its speed, its greedy evaluation and optimality."""
    cfg = result.config
    lines = [
        f"trained {cfg.env.id}{' ' + str(cfg.env.kwargs) if cfg.env.kwargs else ''} "
        f"({'preset ' + cfg.preset if cfg.preset else 'custom'}, {result.trainer} trainer, seed {cfg.seed})",
        f"  hyperparameters  alpha {cfg.alpha.describe()}; gamma {cfg.gamma.describe()}; "
        f"epsilon {cfg.epsilon.describe()}; Q starts at {cfg.q_init:g}",
        f"  episodes         {result.episodes_done:,}" + (" (cancelled)" if result.cancelled else ""),
        f"  env steps        {result.env_steps:,}",
        f"  seconds          {result.seconds:.3f} ({result.steps_per_second / 1e6:.2f} million steps/s)",
    ]
    greedy = summary.get("greedy")
    if greedy:
        lines.append(
            f"  greedy eval      {greedy['episodes']} episodes: {greedy['mean_timesteps']:.2f} steps, "
            f"{greedy['mean_penalties']:.2f} penalties, return {greedy['mean_return']:.2f} "
            f"+- {greedy['std_return']:.2f}, success {greedy['success_rate']:.0%}"
        )
    opt, best = summary.get("optimality"), summary.get("optimum")
    if opt:
        lines.append(
            f"  optimality       {opt['optimal_starts']}/{opt['total_starts']} start states optimal "
            f"(mean return {opt['mean_return']:.2f}, optimum {opt['optimum_return']:.2f})"
        )
    elif best:
        lines.append(f"  optimum          mean return {best['mean_return']:.3f} (stochastic env: sampled eval above)")
    return lines
