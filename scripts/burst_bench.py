"""The 560-key burst, timed in a real terminal: how long after a storm of keys the app answers.

Runs ``taxi-tui play`` in a tmux session at 120x40 (a Q-table trained first into a scratch saves
folder, so the map has a learned table to show), sends a 560-key mixed burst (the state editor's
keys, the map's ``v , . V``, ``b n space``, arrows) with one ``tmux send-keys``, then ``?``, and
times until the help screen shows in ``tmux capture-pane``; then ``q``, timed until the app has
ended. Each tree given is run in turn, round after round (alternating, so load swings hit every
tree alike), and the medians are printed with the load average.

Needs tmux (not a dependency of the package, hence a script and not part of ``taxi-tui bench``)::

    git worktree add --detach /tmp/burst-base main
    python scripts/burst_bench.py --rounds 5 /tmp/burst-base .
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from ab_args import trees_and_rounds

#: One round of the burst: 14 keys, 40 times over (560). No q, escape or ? (never dropped, or the help).
PATTERN = ["e", "Up", "Left", "p", "d", "Enter", "v", ",", ".", "V", "b", "n", "Space", "Right"]
BURST = PATTERN * 40
SIZE = ("120", "40")
HELP_SHOWN = "closes this help"
READY = "prob next"  # the P[s] panel: the env is made, keys are no longer held for the start


def tmux(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    return subprocess.run(["tmux", *args], capture_output=True, text=True, check=check)


def pane(session: str) -> str:
    return tmux("capture-pane", "-p", "-t", session, check=False).stdout


def wait_until(test, timeout: float, every: float = 0.01) -> float | None:
    """Seconds until ``test()`` holds, polled every ``every`` s; None past ``timeout``."""
    start = time.perf_counter()
    while time.perf_counter() - start < timeout:
        if test():
            return time.perf_counter() - start
        time.sleep(every)
    return None


def alive(session: str) -> bool:
    return tmux("has-session", "-t", session, check=False).returncode == 0


def one_run(tree: Path, saves: Path, session: str) -> tuple[float | None, float | None]:
    """(seconds from the burst's send until the help shows, seconds from q until the app ended)."""
    # Not a word of stderr redirected: Textual draws on it.
    command = f"env PYTHONPATH={tree} {sys.executable} -m taxi_tui play --saves {saves} --seed 0"
    tmux("new-session", "-d", "-s", session, "-x", SIZE[0], "-y", SIZE[1], command)
    try:
        if wait_until(lambda: READY in pane(session), 30) is None:
            raise RuntimeError(f"{tree}: the app did not start: {pane(session)!r}")
        time.sleep(1.0)  # past the start: what follows is the storm's alone
        start = time.perf_counter()
        tmux("send-keys", "-t", session, *BURST)
        tmux("send-keys", "-t", session, "?")
        shown = wait_until(lambda: HELP_SHOWN in pane(session), 60)
        answered = None if shown is None else time.perf_counter() - start
        tmux("send-keys", "-t", session, "Escape")
        time.sleep(0.5)
        start = time.perf_counter()
        tmux("send-keys", "-t", session, "q")
        quit_in = wait_until(lambda: not alive(session), 20)
        return answered, quit_in
    finally:
        tmux("kill-session", "-t", session, check=False)


def load() -> str:
    return " ".join(f"{x:.1f}" for x in os.getloadavg())


def main(argv: list[str] | None = None) -> int:
    trees, rounds = trees_and_rounds(__doc__.splitlines()[0], argv)
    with tempfile.TemporaryDirectory(prefix="burst-bench-") as folder:
        saves = Path(folder)
        subprocess.run([sys.executable, "-m", "taxi_tui", "train", "--preset", "fast", "--seed", "0",
                        "--saves", str(saves), "--quiet"], check=True, env={**os.environ, "PYTHONPATH": str(trees[0])},
                       stdout=subprocess.DEVNULL)
        results: dict[Path, list[tuple[float | None, float | None]]] = {tree: [] for tree in trees}
        for round_ in range(rounds):
            for i, tree in enumerate(trees):
                before = load()
                answered, quit_in = one_run(tree, saves, f"burst-bench-{os.getpid()}-{i}")
                results[tree].append((answered, quit_in))
                print(f"round {round_ + 1} {tree}: help after {answered}, q quit in {quit_in} (load {before})",
                      flush=True)
    for tree, runs in results.items():
        answers = [a for a, _ in runs if a is not None]
        quits = [q for _, q in runs if q is not None]
        print(f"{tree}: help median {statistics.median(answers):.2f} s (of {len(answers)}: "
              f"{', '.join(f'{a:.2f}' for a in answers)}); q median {statistics.median(quits):.2f} s")
    print(f"load now {load()}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
