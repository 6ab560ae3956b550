"""The grid-search half of the Train screen: run the grid in a thread worker, show the ranked rows."""

from __future__ import annotations

from textual import work
from textual.widgets import ProgressBar, Static
from textual.worker import get_current_worker

from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.screens.search_panel import SearchPanel, build_space


class RunsGridSearch:
    """A mixin for the Train screen, which provides ``env``, ``searching``, ``_runs``,
    ``_from_thread(callback, kind, run, *args)`` and ``_sync()``."""

    def action_search(self) -> None:
        """Read the search fields and run the grid in a thread (it starts its own processes)."""
        if self.searching:
            return
        panel = self.query_one(SearchPanel)
        try:
            space, workers = build_space(self.env, panel.values())
        except TaxiTuiError as exc:
            panel.query_one("#search-status", Static).update(str(exc))
            self.notify(str(exc), title="Cannot search", severity="error")
            return
        total = len(space.configs()) * space.seeds
        panel.query_one("#search-progress", ProgressBar).update(total=total, progress=0)
        panel.query_one("#search-status", Static).update(f"Searching: 0/{total} runs…")
        self._runs["search"] += 1
        self._search_worker = self._search(space, workers, self._runs["search"])
        self._sync()

    @work(thread=True, exclusive=True, group="search-screen", exit_on_error=False)
    def _search(self, space, workers: int | None, run: int) -> None:
        from taxi_tui.engine.search import run_search

        worker = get_current_worker()
        try:
            rows = run_search(space, workers, on_progress=lambda d, t: self._from_thread(self._searched, "search", run, d, t),
                              should_stop=lambda: worker.is_cancelled)
        except (TaxiTuiError, OSError, RuntimeError) as exc:
            self._from_thread(self._search_failed, "search", run, str(exc))
            return
        self._from_thread(self._search_done, "search", run, rows, worker.is_cancelled)

    def _searched(self, done: int, total: int) -> None:
        self.query_one("#search-progress", ProgressBar).update(progress=done)
        self.query_one("#search-status", Static).update(f"Searching: {done}/{total} runs…")

    def _search_failed(self, message: str) -> None:
        self.query_one("#search-status", Static).update(f"Search failed: {message}")
        self.notify(message, title="Search failed", severity="error")

    def _search_done(self, rows: list, cancelled: bool) -> None:
        panel = self.query_one(SearchPanel)
        panel.show_rows(rows)
        panel.query_one("#search-status", Static).update(
            f"{'Cancelled: ' if cancelled else ''}{len(rows)} configurations ranked by reward per step. "
            "Select a row (enter) to copy it into the Train tab."
        )
