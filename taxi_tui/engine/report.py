"""Plain-text summaries of results, shared by the command line and the app."""

from __future__ import annotations

from taxi_tui.engine.qlearning import TrainResult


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
