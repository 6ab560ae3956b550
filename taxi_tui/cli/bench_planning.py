"""``taxi-tui bench --planning``: env steps to optimal for Q-learning, Dyna-Q and prioritized sweeping."""

from __future__ import annotations

from taxi_tui.engine.rl.algorithms import ALGORITHM_LABELS, PLANNERS

#: Held out: the planning preset was chosen on seeds 0-19.
FIRST_SEED = 1_000


def measure_planning(env_ids: list[str], seeds: int, first_seed: int = FIRST_SEED) -> dict:
    """The comparison on each env, and the planning preset's own check on Taxi, as JSON-ready figures."""
    from taxi_tui.engine.rl.efficiency import check_planning_preset, compare
    from taxi_tui.engine.rl.envs import EnvConfig

    chosen = range(first_seed, first_seed + seeds)
    data: dict = {"seeds": [chosen.start, chosen.stop - 1], "envs": {}}
    for env_id in env_ids:
        rows = []
        for eff in compare(EnvConfig(env_id), chosen):
            cfg = eff.config
            # Each seed's env steps to optimal (None: not within the run), for the figure.
            rows.append({"algorithm": cfg.algorithm, "preset": cfg.preset, "share": eff.share,
                         "steps": [r.env_steps for r in eff.runs],
                         "median": eff.quantile(0.5), "worst": eff.quantile(1.0), "seconds": eff.seconds,
                         "planning_updates_median": _median([r.planning_updates for r in eff.runs])
                         if cfg.algorithm in PLANNERS else None})
        data["envs"][env_id] = rows
    check = check_planning_preset(chosen)
    data["preset"] = {"optimal": check.optimal, "seeds": check.seeds, "median_seconds": check.median_seconds,
                      "max_seconds": check.max_seconds, "max_env_steps": check.max_env_steps}
    return data


def _median(values: list[int | None]) -> int | None:
    got = sorted(v for v in values if v is not None)
    return got[len(got) // 2] if got else None


def format_planning(data: dict) -> list[str]:
    """The figures as lines: one table per env, then the preset's check."""
    first, last = data["seeds"]
    lines = [(f"env steps until the greedy policy is optimal, seeds {first}-{last} (inf: not within the run); "
              "seconds: the slowest seed's training until then; planned: median planning updates")]
    for env_id, rows in data["envs"].items():
        lines.append(f"  {env_id:<22}{'preset':<10}{'optimal':>8}{'median':>10}{'worst':>10}{'seconds':>9}"
                     f"{'planned':>10}")
        for r in rows:
            planned = "-" if r["planning_updates_median"] is None else f"{r['planning_updates_median']:,}"
            lines.append(f"  {ALGORITHM_LABELS[r['algorithm']]:<22}{r['preset']:<10}{r['share']:>8.0%}"
                         f"{_steps(r['median']):>10}{_steps(r['worst']):>10}{r['seconds']:>9.3f}{planned:>10}")
    p = data["preset"]
    lines.append(f"preset planning on Taxi-v4: optimal from all start states on {p['optimal']}/{p['seeds']} seeds "
                 f"after at most {p['max_env_steps']:,} env steps; compute {p['median_seconds']:.3f} s median, "
                 f"{p['max_seconds']:.3f} s worst")
    return lines


def _steps(value: float | None) -> str:
    return "-" if value is None else "inf" if value == float("inf") else f"{value:,.0f}"
