"""``taxi-tui bench --presets``: each env family's default preset, found by the grid search and
checked on seeds it was not tuned on.

For every family the search runs a small grid (around the ranges that learn at all there) on the
tuning seeds and ranks it by the worst seed's share of the exact optimum; then the preset the app
ships as that env's default trains on the held-out seeds, and its greedy policy is scored exactly
(policy evaluation over ``P`` within the time limit) against the exact optimum. The README's table
of defaults is this bench's output.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from typing import Any

from taxi_tui.engine.rl.envs import EnvConfig, describe_env
from taxi_tui.engine.rl.qlearning import default_config, default_preset
from taxi_tui.engine.rl.search import SearchRow, SearchSpace, run_configs

#: Seeds the grids are ranked on, and the first of the held-out seeds the defaults are checked on.
TUNING_SEEDS = 10
HELD_OUT_FIRST = 2_000
HELD_OUT = 100


@dataclass(frozen=True)
class Family:
    """One env family, the grid searched for it, and the episode counts tried."""

    env: EnvConfig
    episodes: tuple[int, ...]
    grid: dict[str, tuple]


_LINEAR = ("linear:0.01",)
FAMILIES = (
    Family(EnvConfig("Taxi-v4"), (1_000,), {"alphas": (0.5, 1.0), "gammas": (0.9, 0.99), "epsilons": (0.95,)}),
    Family(EnvConfig("Taxi-v4", {"is_rainy": True}), (5_000, 20_000),
           {"alphas": (0.5, 1.0), "alpha_decays": _LINEAR, "gammas": (0.99,), "epsilons": (0.95, 1.0),
            "epsilon_decays": ("constant", "linear:0.1")}),
    Family(EnvConfig("FrozenLake-v1"), (5_000, 20_000),
           {"alphas": (0.2, 0.5), "alpha_decays": _LINEAR, "gammas": (0.99, 1.0), "epsilons": (1.0,),
            "epsilon_decays": ("constant", "linear:0.1")}),
    # The 8x8 lake's best and second-best moves differ by a few thousandths in some states: alpha
    # ends low, so the noise of the last episodes stays below that (see PRESETS).
    Family(EnvConfig("FrozenLake-v1", {"map_name": "8x8"}), (200_000, 400_000),
           {"alphas": (0.1,), "alpha_decays": ("linear:0.0001", "linear:0.0002"), "gammas": (0.98, 0.9825, 0.985),
            "epsilons": (1.0,), "epsilon_decays": ("linear:0.3",)}),
    Family(EnvConfig("CliffWalking-v1"), (1_000,), {"alphas": (0.5, 1.0), "gammas": (0.9, 0.99), "epsilons": (0.95,)}),
    Family(EnvConfig("CliffWalking-v1", {"is_slippery": True}), (30_000, 60_000),
           {"alphas": (0.5,), "alpha_decays": ("linear:0.001", "linear:0.0002"), "gammas": (0.99,),
            "epsilons": (0.1, 0.3)}),
)


def preset_rank(row: SearchRow) -> tuple:
    """Best first: the worst seed's share of the optimum, then the mean share (each to 0.1%, so
    noise does not decide), then the most episodes (ten tuning seeds cannot see a failure one seed
    in a hundred has; a longer run has fewer), then the fewest seconds."""
    return (-round(row.attained_worst or 0.0, 3), -round(row.attained or 0.0, 3), -row.config.episodes,
            row.train_seconds / max(row.seeds, 1))


def search_family(family: Family, workers: int | None) -> list[SearchRow]:
    """The family's grid on the tuning seeds, best first (:func:`preset_rank`)."""
    configs = [c for n in family.episodes for c in SearchSpace(env=family.env, episodes=n, **family.grid).configs()]
    return sorted(run_configs(configs, range(TUNING_SEEDS), workers), key=preset_rank)


def held_out_row(env: EnvConfig, workers: int | None, seeds: int = HELD_OUT) -> SearchRow:
    """The env's default preset trained on the held-out seeds, scored exactly."""
    return run_configs([default_config(env)], range(HELD_OUT_FIRST, HELD_OUT_FIRST + seeds), workers)[0]


def _hyper(row: SearchRow) -> str:
    c = row.config
    return (f"{c.episodes:,} episodes, alpha {c.alpha.describe()}, gamma {c.gamma.describe()}, "
            f"epsilon {c.epsilon.describe()}")


def measure_presets(workers: int | None = None, search: bool = True, seeds: int = HELD_OUT,
                    say=lambda *a: None) -> list[dict[str, Any]]:
    """One entry per family: the search's best grid point (when ``search``) and the shipped
    default's held-out figures."""
    out = []
    for family in FAMILIES:
        name = describe_env(family.env)
        entry: dict[str, Any] = {"env": name, "preset": default_preset(family.env)}
        if search:
            t0 = time.perf_counter()
            rows = search_family(family, workers)
            best = rows[0]
            shipped = replace(default_config(family.env), preset=None)
            place = next((i for i, r in enumerate(rows) if r.config == shipped), None)
            # Ranked on the worst and the mean share: a default that ties the best on both is as good.
            ties = place is not None and preset_rank(rows[place])[:2] == preset_rank(best)[:2]
            say(f"  {name}: search's best of {len(rows)}: {_hyper(best)}: worst seed {best.attained_worst:.3f}; "
                f"the default ranks {'-' if place is None else place + 1}{' (tied with the best)' if ties else ''} "
                f"({time.perf_counter() - t0:.0f} s)")
            entry["search"] = {"best": {**best.to_json(), "summary": _hyper(best)}, "points": len(rows),
                               "default_rank": None if place is None else place + 1, "default_ties_best": ties}
        row = held_out_row(family.env, workers, seeds)
        entry.update({"episodes": row.config.episodes, "hyperparameters": _hyper(row),
                      "seconds": row.train_seconds / row.seeds, "held_out_seeds": row.seeds,
                      "attained": row.attained, "attained_worst": row.attained_worst,
                      "greedy_return": row.greedy_return})
        say(f"  {name}: preset {entry['preset']} on {row.seeds} held-out seeds: greedy/optimum "
            f"{row.attained:.3f} (worst {row.attained_worst:.3f}), {entry['seconds']:.2f} s a run")
        out.append(entry)
    return out


def format_presets(rows: list[dict[str, Any]]) -> list[str]:
    """The README's table (Markdown)."""
    lines = [f"| env | preset | episodes | seconds | greedy/optimum, {HELD_OUT_FIRST}+ held-out (mean, worst) |",
             "|---|---|---:|---:|---:|"]
    for r in rows:
        lines.append(f"| {r['env']} | `{r['preset']}` | {r['episodes']:,} | {r['seconds']:.2f} | "
                     f"{r['attained']:.3f}, {r['attained_worst']:.3f} ({r['held_out_seeds']} seeds) |")
    return lines
