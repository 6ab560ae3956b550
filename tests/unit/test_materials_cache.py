"""The lesson's materials kept for the class's other tabs: what one tab computed, the next reads
(the same table, comparison and runs), and a folder with nothing usable in it is computed anew."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from taxi_tui.engine.teaching.lesson import Materials, prepare
from taxi_tui.engine.teaching.materials_cache import MaterialsCache


def test_what_one_tab_kept_the_next_reads_instead_of_computing(tmp_path, optimal_qtable):
    cache = MaterialsCache(tmp_path)
    assert cache.load("table") is None and cache.load("hyper") is None
    runs = [("alpha 1", SimpleNamespace(q=optimal_qtable.q, curves=None))]
    comparison = {"episodes": 100, "q": {"mean_timesteps": 13.0}}
    for name, value in (("table", optimal_qtable), ("comparison", comparison), ("hyper", runs)):
        cache.store(name, value)
    again = MaterialsCache(tmp_path)
    assert np.array_equal(again.load("table").q, optimal_qtable.q) and again.load("comparison") == comparison
    ((label, run),) = again.load("hyper")
    assert label == "alpha 1" and np.array_equal(run.q, optimal_qtable.q)

    ready: list[str] = []
    materials = Materials()
    prepare(materials, on_ready=ready.append, cache=again)  # nothing trained: it would take seconds
    assert ready == ["table", "comparison", "hyper"] and materials.comparison == comparison

    (again.folder / "comparison.json").write_text("{not json")
    assert again.load("comparison") is None  # a broken file: computed again, not shown broken
