"""The lesson's materials kept in a folder, so the tabs of one class compute them once.

Every tab of ``taxi-tui serve lesson`` is an app of its own, and each would train the tutorial's
table, run the comparison's quarter of a million steps and train the three runs of the
hyperparameter page: the same seeded work, sixty times over, on the machine that also serves the
class. Kept beside the class file, what the first tab (the presenter's, opened before the class)
computed is read by every later one. The files are the project's own formats (a Q-table's ``.npz``
with its curves, JSON), read as checked as any other: nothing in them is code.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.files.atomic import write_text_atomic
from taxi_tui.engine.files.reading import FileProblem, read_bounded
from taxi_tui.engine.files.storage import QTable, load_qtable, save_qtable
from taxi_tui.engine.rl.envs import EnvConfig

#: The largest comparison file read (its JSON is a few kilobytes).
MAX_JSON_BYTES = 1_000_000


class MaterialsCache:
    """The materials of ``config``'s lesson in ``folder`` (made when first written)."""

    def __init__(self, folder: Path, config: EnvConfig | None = None) -> None:
        self.config = config or EnvConfig()
        key = hashlib.sha256(json.dumps(self.config.to_json(), sort_keys=True).encode()).hexdigest()[:12]
        self.folder = Path(folder) / f"lesson-materials-{key}"

    def load(self, name: str):
        """The kept ``name`` (``table``, ``comparison`` or ``hyper``), or None when not there or unusable."""
        try:
            if name == "table":
                return self._table("table")
            if name == "comparison":
                return json.loads(read_bounded(self.folder / "comparison.json", MAX_JSON_BYTES))
            if name == "hyper":
                labels = json.loads(read_bounded(self.folder / "hyper.json", MAX_JSON_BYTES))
                return [(str(label), self._table(f"hyper-{n}")) for n, label in enumerate(labels)]
        except (FileProblem, TaxiTuiError, ValueError, OSError):
            return None
        return None

    def _table(self, stem: str) -> QTable:
        return load_qtable(self.folder / f"{stem}.npz", expect_env=self.config)

    def store(self, name: str, value) -> None:
        """Keep ``value`` for the next tabs (a folder that cannot be written only means they compute it too)."""
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            if name == "table":
                save_qtable(self.folder / "table.npz", value.q, value.meta, curves=value.curves)
            elif name == "comparison":
                write_text_atomic(self.folder / "comparison.json", json.dumps(value))
            elif name == "hyper":
                for n, (_, run) in enumerate(value):
                    save_qtable(self.folder / f"hyper-{n}.npz", run.q, {"env": self.config.to_json(), "train": None},
                                curves=run.curves)
                # The index last: a tab that finds it finds every run's file.
                write_text_atomic(self.folder / "hyper.json", json.dumps([label for label, _ in value]))
        except (TaxiTuiError, OSError):
            pass
