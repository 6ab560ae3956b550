"""What keys that change which keys act cost, each in a frame of its own: ``e v d b`` on the drive
screen (the editor hides the env's keys, the map's keys come and go, a step lights Back and going
back dims it), 24 presses after the map has been shown once.

Each tree given runs in a fresh interpreter (``PYTHONPATH``), in turn, round after round; printed:
the CPU seconds of the 24 presses, and the layouts and footer rebuilds they cost (the median of the
rounds for each tree; a tree whose footer is one widget rebuilds none)::

    git worktree add --detach /tmp/burst-base main
    python scripts/footer_bench.py --rounds 5 /tmp/burst-base .
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

from ab_args import trees_and_rounds

KEYS = "evevdbevevdb" * 2

CHILD = """
import asyncio, json, tempfile, time
from taxi_tui.app import TaxiApp
from taxi_tui.settings import PlaySettings

counts = {"layouts": 0, "rebuilds": 0}
try:  # a tree from before the footer was one widget (KeyBar), which has nothing to rebuild
    from taxi_tui.widgets.key_footer import KeyFooter
except ImportError:
    pass
else:
    recompose = KeyFooter.recompose

    async def counted(self):
        counts["rebuilds"] += 1
        return await recompose(self)

    KeyFooter.recompose = counted

async def main():
    app = TaxiApp(PlaySettings(seed=0, start_state=328, saves=tempfile.mkdtemp()))
    async with app.run_test(size=(120, 40)) as pilot:
        for key in "vv":  # the map drawn once: its optimum is computed, its legend mounted
            await pilot.press(key)
            await pilot.pause()
        app.screen.screen_layout_refresh_signal.subscribe(app, lambda _: counts.__setitem__("layouts", counts["layouts"] + 1))
        counts.update(layouts=0, rebuilds=0)
        start = time.process_time()
        for key in KEYS:
            await pilot.press(key)
            await pilot.pause()
        print(json.dumps({"cpu": time.process_time() - start, **counts}))

KEYS = %r
asyncio.run(main())
"""


def one_run(tree: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", CHILD % KEYS], capture_output=True, text=True, check=True,
                         cwd=tree, env={**os.environ, "PYTHONPATH": str(tree)})
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    trees, rounds = trees_and_rounds(__doc__.splitlines()[0], argv)
    runs: dict[Path, list[dict]] = {tree: [] for tree in trees}
    for _ in range(rounds):
        for tree in trees:
            runs[tree].append(one_run(tree))
    for tree, results in runs.items():
        cpu = [r["cpu"] for r in results]
        print(f"{tree}: {len(KEYS)} presses, CPU median {statistics.median(cpu):.2f} s "
              f"({', '.join(f'{c:.2f}' for c in cpu)}); layouts {statistics.median(r['layouts'] for r in results):g}, "
              f"footer rebuilds {statistics.median(r['rebuilds'] for r in results):g}")
    print(f"load {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
