"""A planner's file keeps its env steps and its planning updates apart; older files still read."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest
from helpers import run_cli

from taxi_tui.engine.files.storage import load_qtable, save_qtable
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.engine.rl.qlearning import TrainConfig
from taxi_tui.engine.rl.schedules import Schedule
from taxi_tui.engine.tables import work_text
from taxi_tui.engine.training import train_and_save

#: The planners' kernels, compiled once by the run's warm-up rather than here, in each worker.
pytestmark = pytest.mark.usefixtures("warm_kernel_cache")


def test_a_planners_file_counts_env_steps_and_planning_updates_apart(tmp_path, capsys):
    config = TrainConfig(env=EnvConfig(max_steps=50), episodes=20, algorithm="dyna-q", plan_steps=5,
                         env_steps=300, epsilon=Schedule(0.2), seed=3)
    trained = train_and_save(config, tmp_path, trainer="bulk", eval_episodes=0)
    saved = load_qtable(trained.path)
    assert saved.meta.env_steps == trained.result.env_steps == 300
    assert saved.meta.planning_updates == trained.result.planning.updates == 300 * 5
    with zipfile.ZipFile(trained.path) as z:
        header = json.loads(np.load(z.open("meta.npy")).item())
    assert (header["env_steps"], header["planning_updates"]) == (300, 1500)
    assert work_text(saved.meta) == "300 env steps + 1,500 planning updates"
    from taxi_tui.screens.curves import columns, run_cells
    from taxi_tui.screens.table_info import header_rows

    # The curves table counts a planner's work in two columns, kept out while no planner is in it.
    cells = dict(zip(columns(True), (c.plain for c in run_cells("run", saved, True))))
    assert (cells["env steps"], cells["planning updates"]) == ("300", "1,500")
    assert len(run_cells("run", saved, False)) == len(columns(False)) and "env steps" not in columns(False)

    assert ("episodes", f"{saved.meta.episodes:,}, 300 env steps + 1,500 planning updates") in header_rows(saved)
    # An older file (no planning updates in its header) still reads, and says only its env steps.
    older = {k: v for k, v in header.items() if k not in ("planning_updates", "format", "format_version")}
    old = load_qtable(save_qtable(tmp_path / "old.npz", saved.q, older, curves=saved.curves))
    assert old.meta.planning_updates is None and work_text(old.meta) == "300 env steps"
    out = tmp_path / "curves.svg"
    assert run_cli(capsys, "curves", trained.path, old.path, "--svg", out).returncode == 0
    assert "300 env steps + 1,500 planning updates" in out.read_text()
