"""``taxi-tui bench``: the tutorial's own training loop against the compiled trainer, in one run."""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

from taxi_tui.cli.common import bounded_int, float_in, path_arg
from taxi_tui.cli.output import print_json
from taxi_tui.cli.train import add_algorithm_option
from taxi_tui.engine.rl.qlearning import MAX_EPISODES

#: The kernel's families, each compiled by its own entry point: (label, the algorithm compiled).
COMPILE_FAMILIES = (("model-free", "q-learning"), ("dyna-q", "dyna-q"),
                    ("prioritized sweeping", "prioritized-sweeping"))

# One process compiles the families one after the other, as a user's runs would: each figure is
# what that family adds, its shared helpers (the episode loop's) being compiled by the first.
_COMPILE_PROBE = """
import json, sys, time
t0 = time.perf_counter()
import numba
t1 = time.perf_counter()
from taxi_tui.engine.rl.bulk import warm_up
print(json.dumps({"import_numba": t1 - t0, **{name: warm_up(name) for name in sys.argv[1:]}}))
"""


def add_arguments(parser: argparse.ArgumentParser, name: str) -> None:
    parser.add_argument("--seconds", type=float_in(0.05, 3600, "seconds"), default=3.0, metavar="S",
                        help="time budget for the tutorial's loop (default 3; whole episodes are run)")
    parser.add_argument("--episodes", type=bounded_int(1, MAX_EPISODES, "episodes"), default=100_000, metavar="N",
                        help="episodes for the compiled trainer (default 100000, as the tutorial)")
    add_algorithm_option(parser)
    parser.add_argument("--ui", action="store_true", help="also measure the app: start-up, key latency, playback")
    parser.add_argument("--serve", action="store_true",
                        help="also measure the classroom: 1, 10 and 30 browser tabs on taxi-tui serve, then a "
                             "rebinding attempt and a flood of malformed requests while a tab plays (needs "
                             "taxi-tui[serve]; about two minutes)")
    parser.add_argument("--class-students", type=bounded_int(1, 200, "students"), action="append", metavar="N",
                        help="with --serve: the class sizes the presenter's pages are timed on, repeatable "
                             "(default 10 and 30; 60 takes about two minutes)")
    parser.add_argument("--class-pace", type=float_in(1, 120, "seconds"), default=None, metavar="S",
                        help="with --serve: the seconds the presenter stays on each page (default 8; a tab "
                             "builds the next page meanwhile)")
    parser.add_argument("--presets", action="store_true",
                        help="also search each env family's default preset and check it on 100 held-out seeds "
                             "(greedy policy against the exact optimum; the README's table; minutes)")
    parser.add_argument("--planning", action="store_true",
                        help="also measure env steps to optimal: Q-learning, Dyna-Q, prioritized sweeping over "
                             "held-out seeds, and the planning preset's own check (minutes)")
    parser.add_argument("--planning-seeds", type=bounded_int(1, 10_000, "seeds"), default=100, metavar="N",
                        help="seeds for --planning (default 100, from seed 1000)")
    parser.add_argument("--planning-env", action="append", metavar="ID",
                        help="env for --planning, repeatable (default Taxi-v4; also FrozenLake-v1, CliffWalking-v1)")
    parser.add_argument("--svg", type=path_arg, metavar="OUT",
                        help="with --planning: draw env steps to optimal as an SVG (the share of seeds optimal by "
                             "each env step, one line per learner, as Sutton & Barto's figure 8.2)")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    parser.epilog = "example: taxi-tui bench --ui"


def tutorial_loop(seconds: float, alpha: float = 0.1, gamma: float = 0.6, epsilon: float = 0.1) -> dict:
    """The tutorial's training loop as it writes it, ported to gymnasium's five-value ``step``.

    It runs on ``gym.make("Taxi-v4")`` with its 200-step limit, the same env the compiled trainer
    simulates, so both count the same kind of steps.
    """
    import random

    import gymnasium as gym
    import numpy as np

    env = gym.make("Taxi-v4")
    q_table = np.zeros([env.observation_space.n, env.action_space.n])
    random.seed(0)
    env.reset(seed=0)
    episodes = steps = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        state, _ = env.reset()
        epochs, penalties, reward = 0, 0, 0
        done = False
        while not done:
            if random.uniform(0, 1) < epsilon:
                action = env.action_space.sample()
            else:
                action = np.argmax(q_table[state])
            next_state, reward, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            old_value = q_table[state, action]
            next_max = np.max(q_table[next_state])
            new_value = (1 - alpha) * old_value + alpha * (reward + gamma * next_max)
            q_table[state, action] = new_value
            if reward == -10:
                penalties += 1
            state = next_state
            epochs += 1
        steps += epochs
        episodes += 1
    elapsed = time.perf_counter() - start
    return {"episodes": episodes, "env_steps": steps, "seconds": elapsed, "steps_per_second": steps / elapsed}


def bulk_run(episodes: int, repeats: int = 3, algorithm: str = "q-learning") -> dict:
    """The compiled trainer on the tutorial preset with ``algorithm``; the median of ``repeats`` runs (each is short)."""
    from taxi_tui.engine.rl.bulk import train_bulk, warm_up
    from taxi_tui.engine.rl.qlearning import preset

    warm_up()
    runs = sorted((train_bulk(preset("tutorial", episodes=episodes, seed=0, algorithm=algorithm))
                   for _ in range(repeats)),
                  key=lambda r: r.seconds)
    result = runs[len(runs) // 2]
    return {"episodes": result.episodes_done, "env_steps": result.env_steps, "seconds": result.seconds,
            "steps_per_second": result.steps_per_second}


def compile_times() -> dict:
    """First compile of each kernel family (in one fresh process with an empty cache), then their
    cached load (in another). ``first``/``cached`` keep ``compile`` (the model-free kernel's) and
    ``import_numba``; ``families`` holds each family's seconds by label."""
    algorithms = [algorithm for _, algorithm in COMPILE_FAMILIES]
    with tempfile.TemporaryDirectory(prefix="taxi-tui-numba-") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        runs = []
        for _ in range(2):
            out = subprocess.run([sys.executable, "-c", _COMPILE_PROBE, *algorithms], env=env, capture_output=True,
                                 text=True, check=True)
            runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
    first, cached = ({"import_numba": run["import_numba"], "compile": run["q-learning"]} for run in runs)
    families = {label: {"first": runs[0][algorithm], "cached": runs[1][algorithm]}
                for label, algorithm in COMPILE_FAMILIES}
    return {"first": first, "cached": cached, "families": families}


def run(args: argparse.Namespace) -> int:
    say = (lambda *a: None) if args.json else (lambda *a: print(*a, flush=True))
    if args.svg is not None:
        from taxi_tui.engine.errors import TaxiTuiError
        from taxi_tui.export.planning_export import check_out

        if not args.planning:
            raise TaxiTuiError("--svg draws the --planning figures: give --planning too")
        check_out(args.svg)
    say("taxi-tui bench: Taxi-v4, tutorial hyperparameters (alpha 0.1, gamma 0.6, epsilon 0.1)")
    say(f"  tutorial's env.step loop for {args.seconds:g} s ...")
    tutorial = tutorial_loop(args.seconds)
    say(f"  compiled trainer ({args.algorithm}) for {args.episodes:,} episodes ...")
    bulk = bulk_run(args.episodes, algorithm=args.algorithm)
    say("  kernel compile: a fresh cache, then the cached load ...")
    compiled = compile_times()
    ratio = bulk["steps_per_second"] / tutorial["steps_per_second"]
    data = {"tutorial_loop": tutorial, "bulk": {**bulk, "algorithm": args.algorithm}, "ratio": ratio,
            "compile": compiled}
    _measure_sections(args, say, data)
    if args.json:
        print_json(data)
    else:
        _print_report(data)
    return 0


def _measure_sections(args: argparse.Namespace, say, data: dict) -> None:
    """The sections asked for beyond the trainers (the app, the classroom, presets, planning)."""
    if args.ui:
        from taxi_tui.cli.bench_ui import STARTUPS, measure_ui

        say("  the app: start-up, key-to-frame latency, playback at 60 steps/s ...")
        data["ui"] = measure_ui(startups=STARTUPS)
    if args.serve:
        from taxi_tui.cli.bench_serve import FLOOD, measure_serve

        say("  the classroom: 1, 10 and 30 tabs on taxi-tui serve, keys to frames; a rebinding and a flood ...")
        data["serve"] = measure_serve(flood_size=FLOOD)

        from taxi_tui.cli.bench_class import STUDENTS, TURN_GAP, measure_presenter

        sizes = tuple(args.class_students or STUDENTS)
        say(f"  the class: the presenter's pages reaching {' and '.join(map(str, sizes))} students' tabs ...")
        data["serve"]["presenter"] = measure_presenter(sizes, args.class_pace or TURN_GAP)
    if args.presets:
        from taxi_tui.cli.bench_presets import measure_presets

        say("  default presets: a grid per env family on seeds 0-9, then the default on held-out seeds ...")
        data["presets"] = measure_presets(say=say)
    if args.planning:
        from taxi_tui.cli.bench_planning import measure_planning

        say("  env steps to optimal: Q-learning, Dyna-Q, prioritized sweeping ...")
        data["planning"] = measure_planning(args.planning_env or ["Taxi-v4"], args.planning_seeds)
        if args.svg is not None:
            from taxi_tui.export.planning_export import export_planning

            say(f"  {export_planning(data['planning'], args.svg)}")


def _print_report(data: dict) -> None:
    tutorial, bulk, compiled, ratio = data["tutorial_loop"], data["bulk"], data["compile"], data["ratio"]
    print()
    print(f"{'':<26}{'env steps':>12}{'seconds':>10}{'steps/s':>14}")
    for label, row in (("tutorial loop (env.step)", tutorial), ("compiled bulk trainer", bulk)):
        print(f"{label:<26}{row['env_steps']:>12,}{row['seconds']:>10.3f}{row['steps_per_second']:>14,.0f}")
    print(f"ratio: the compiled trainer is {ratio:,.0f} times the tutorial's loop")
    print(f"the tutorial's loop would need {bulk['env_steps'] / tutorial['steps_per_second']:.1f} s "
          f"for the compiled trainer's {bulk['env_steps']:,} steps")
    first, cached = compiled["first"], compiled["cached"]
    print(f"kernel: first compile {first['compile']:.2f} s (+ numba import {first['import_numba']:.2f} s), "
          f"cached load {cached['compile']:.2f} s (+ import {cached['import_numba']:.2f} s)")
    print("kernel: first compile by family, each after the one before (cached load): " + ", ".join(
        f"{label} {row['first']:.2f} s ({row['cached']:.2f} s)" for label, row in compiled["families"].items()))
    if "ui" in data:
        from taxi_tui.cli.bench_ui import format_ui

        for line in format_ui(data["ui"]):
            print(f"app: {line}")
    if "presets" in data:
        from taxi_tui.cli.bench_presets import format_presets

        print("\n".join(format_presets(data["presets"])))
    if "serve" in data:
        from taxi_tui.cli.bench_serve import format_serve

        for line in format_serve(data["serve"]):
            print(f"serve: {line}")
        if "presenter" in data["serve"]:
            from taxi_tui.cli.bench_class import format_presenter

            for line in format_presenter(data["serve"]["presenter"]):
                print(f"class: {line}")
    if "planning" in data:
        from taxi_tui.cli.bench_planning import format_planning

        for line in format_planning(data["planning"]):
            print(f"planning: {line}")
