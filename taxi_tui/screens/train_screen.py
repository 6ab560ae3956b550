"""The Train screen (``ctrl+t`` on the drive screen): train a Q-table or grid-search, from the app.

Both runs go in thread workers (like Textual's ``guide/workers/weather05.py``) that call the engine
with plain callables: progress arrives about ten times a second through ``call_from_thread`` and a
cancelled worker stops the engine through ``should_stop``. The engine's trainer imports numba only
when a bulk run starts, so opening this screen stays fast.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from rich.table import Table
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, VerticalScroll
from textual.screen import Screen
from textual.widgets import Button, Footer, Header, ProgressBar, Static, TabbedContent, TabPane
from textual.worker import Worker, get_current_worker

from taxi_tui.engine.envs import EnvConfig
from taxi_tui.engine.errors import TaxiTuiError
from taxi_tui.engine.qlearning import DEFAULT_PRESET, Progress, TrainConfig, TrainResult, preset
from taxi_tui.engine.storage import QTable
from taxi_tui.screens.search_panel import SearchPanel
from taxi_tui.screens.search_runner import RunsGridSearch
from taxi_tui.screens.train_form import FormError, TrainForm
from taxi_tui.widgets.learning_curve import Curves, LearningCurve

TRAIN_TAB, SEARCH_TAB = "train-tab", "search-tab"
TRAIN_ONLY, SEARCH_ONLY = {"start", "drive"}, {"search"}
_SUMMARY_ROW = re.compile(r"^\s+(\S.*?)\s{2,}(.*)$")


def summary_table(lines: list[str]) -> Table:
    """``summary_lines`` as a two-column table (the title on top), so long values wrap under their column."""
    table = Table(box=None, show_header=False, pad_edge=False, expand=True, title=lines[0] if lines else None,
                  title_justify="left", title_style="bold")
    table.add_column(style="bold", no_wrap=True)
    table.add_column(ratio=1)
    for line in lines[1:]:
        match = _SUMMARY_ROW.match(line)
        table.add_row(*(match.groups() if match else ("", line.strip())))
    return table


def per_second(rate: float) -> str:
    """A rate such as ``14.7 million`` or ``52,310``, for the live line."""
    return f"{rate / 1e6:.1f} million" if rate >= 1e6 else f"{rate:,.0f}"


class TrainScreen(RunsGridSearch, Screen[QTable | None]):
    """Train a Q-table for the drive screen's env, or grid-search its hyperparameters.

    Dismissed with the trained :class:`QTable` ("Drive with it") or with None (escape).
    """

    BINDINGS = [
        Binding("escape", "close", "Close", tooltip="Close the Train screen (a run still going is cancelled)."),
        Binding("ctrl+r", "start", "Start", tooltip="Train with the form's settings; progress shows live."),
        Binding("ctrl+x", "cancel", "Cancel", priority=True,
                tooltip="Stop the run that is going (a cancelled training is still shown and saved)."),
        Binding("ctrl+d", "drive", "Drive with it", priority=True,
                tooltip="Close this screen and drive with the table just trained."),
        Binding("ctrl+g", "search", "Search", tooltip="Run the grid search (rows ranked by reward per step)."),
        Binding("f2", "show_tab('train-tab')", "Train tab", tooltip="Show the Train tab."),
        Binding("f3", "show_tab('search-tab')", "Search tab", tooltip="Show the Grid search tab."),
    ]

    DEFAULT_CSS = """
    TrainScreen {
        background: $background;
        TabbedContent { height: 1fr; }
        TabPane { padding: 0 1; }
        #train-body { height: 1fr; }
        #train-left { width: 58; height: 1fr; }
        TrainForm, SearchPanel #search-grid { height: auto; }
        #form-grid, #search-grid {
            layout: grid; grid-size: 4; grid-columns: 10 14 10 1fr; grid-rows: 3; height: auto;
        }
        #search-grid { grid-columns: 19 1fr 19 1fr; }
        Label { height: 3; content-align: left middle; color: $text-muted; }
        #form-problem { color: $text-error; height: auto; }
        #form-hint, #search-status, .curve-title { color: $text-muted; }
        .buttons { height: auto; margin: 1 0 0 0; }
        .buttons Button { margin-right: 1; }
        #train-right { width: 1fr; height: 1fr; padding: 0 0 0 2; }
        ProgressBar { margin: 1 0 0 0; }
        #train-summary { margin: 1 0; height: auto; }
        #train-saved { color: $text-success; margin-bottom: 1; }
        #search-table { height: 1fr; margin-top: 1; }
    }
    """

    def __init__(self, env: EnvConfig, saves: Path, *, workers: int | None = None) -> None:
        super().__init__()
        self.env = env
        self.saves = Path(saves)
        self.workers_default = workers
        self.result: TrainResult | None = None
        self.qtable: QTable | None = None
        self._train_worker: Worker | None = None
        self._search_worker: Worker | None = None
        self._runs = {"train": 0, "search": 0}

    def compose(self) -> ComposeResult:
        yield Header()
        with TabbedContent(initial=TRAIN_TAB):
            with TabPane("Train", id=TRAIN_TAB), Horizontal(id="train-body"):
                with VerticalScroll(id="train-left"):
                    yield TrainForm(self.env, preset(DEFAULT_PRESET, env=self.env), id="train-form")
                    with Horizontal(classes="buttons"):
                        yield Button("Start", id="train-start", variant="primary")
                        yield Button("Cancel", id="train-cancel", disabled=True)
                        yield Button("Drive with it", id="train-drive", variant="success", disabled=True)
                with VerticalScroll(id="train-right"):
                    yield ProgressBar(total=1, id="train-progress", show_eta=False)
                    yield Static("Press Start (ctrl+r) to train.", id="train-live")
                    yield Static("", id="train-summary")
                    yield LearningCurve(id="train-curve")
                    yield Static("", id="train-saved")
            with TabPane("Grid search", id=SEARCH_TAB):
                yield SearchPanel(self.env, id="search-panel")
        yield Footer(compact=True)

    def on_mount(self) -> None:
        self.title = "taxi-tui: train"
        self.sub_title = self.env.id
        if self.workers_default is not None:
            self.query_one(SearchPanel).set_values(workers=str(self.workers_default))
        self.query_one("#preset").focus()

    @property
    def training(self) -> bool:
        return self._train_worker is not None and self._train_worker.is_running

    @property
    def searching(self) -> bool:
        return self._search_worker is not None and self._search_worker.is_running

    def _tab(self) -> str:
        return self.query_one(TabbedContent).active

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if not self.is_mounted:
            return True
        if action in TRAIN_ONLY and self._tab() != TRAIN_TAB or action in SEARCH_ONLY and self._tab() != SEARCH_TAB:
            return False
        if action == "cancel" and not (self.training or self.searching):
            return None
        if action == "drive" and self.qtable is None:
            return None
        return True

    def binding_context(self, action: str) -> str:
        """When a binding applies, for the help screen."""
        name = action.split("(")[0]
        return {"start": "on the Train tab", "drive": "after a run", "search": "on the Grid search tab",
                "cancel": "while a run goes on"}.get(name, "")

    def _sync(self) -> None:
        """Buttons and footer after a run starts or stops."""
        self.query_one("#train-start", Button).disabled = self.training
        self.query_one("#train-cancel", Button).disabled = not self.training
        self.query_one("#train-drive", Button).disabled = self.qtable is None or self.training
        self.query_one("#search-run", Button).disabled = self.searching
        self.query_one("#search-cancel", Button).disabled = not self.searching
        self.refresh_bindings()

    def action_close(self) -> None:
        self.workers.cancel_node(self)
        self.dismiss(None)

    def action_show_tab(self, tab: str) -> None:
        """Show a tab and focus its first field.

        Focus moves first: a focused widget inside the old pane would switch the tabs back.
        """
        self.set_focus(None)
        self.query_one(TabbedContent).active = tab
        first = "#preset" if tab == TRAIN_TAB else "#s-alpha"
        self.call_after_refresh(self.query_one(first).focus)

    def action_drive(self) -> None:
        """Hand the trained table to the drive screen."""
        if self.qtable is not None:
            self.workers.cancel_node(self)
            self.dismiss(self.qtable)

    def action_cancel(self) -> None:
        for worker in (self._train_worker, self._search_worker):
            if worker is not None and worker.is_running:
                worker.cancel()

    def action_start(self) -> None:
        """Read the form and train in a thread."""
        if self.training:
            return
        form = self.query_one(TrainForm)
        try:
            config = form.read().with_seed()
        except FormError as exc:
            self.notify(str(exc), title="Cannot train", severity="error")
            return
        self._runs["train"] += 1
        self.result = self.qtable = None
        self.query_one("#train-progress", ProgressBar).update(total=config.episodes, progress=0)
        self.query_one("#train-live", Static).update(
            f"Training {config.episodes:,} episodes (seed {config.seed}, {form.trainer} trainer)…"
        )
        self.query_one("#train-summary", Static).update("")
        self.query_one("#train-saved", Static).update("")
        self.query_one(LearningCurve).curves = None
        self._train_worker = self._train(config, form.trainer, self._runs["train"])
        self._sync()

    @work(thread=True, exclusive=True, group="train-screen", exit_on_error=False)
    def _train(self, config: TrainConfig, trainer: str, run: int) -> None:
        from taxi_tui.engine.storage import load_qtable
        from taxi_tui.engine.summary import save_training, summarise, training_meta
        from taxi_tui.engine.training import train

        worker = get_current_worker()
        try:
            result = train(config, trainer, on_progress=lambda p: self._from_thread(self._progress, "train", run, p),
                           should_stop=lambda: worker.is_cancelled)
            summary = summarise(result)
        except TaxiTuiError as exc:
            self._from_thread(self._failed, "train", run, str(exc))
            return
        try:
            path, problem = save_training(result, self.saves, summary), None
            qtable = load_qtable(path)
        except (TaxiTuiError, OSError) as exc:
            problem, qtable = str(exc), QTable(result.q, training_meta(result, summary))
        self._from_thread(self._trained, "train", run, result, summary, qtable, problem)

    def _from_thread(self, callback, kind: str, run: int, *args: Any) -> None:
        """Run ``callback`` on the UI thread unless a newer run of ``kind`` started or the screen has gone."""

        def deliver() -> None:
            if run == self._runs[kind] and self.is_attached:
                callback(*args)

        try:
            self.app.call_from_thread(deliver)
        except RuntimeError:
            pass  # the app is shutting down

    def _progress(self, p: Progress) -> None:
        self.query_one("#train-progress", ProgressBar).update(progress=p.episodes_done)
        rate = per_second(p.env_steps / p.seconds) if p.seconds > 0 else "-"
        self.query_one("#train-live", Static).update(
            f"{p.episodes_done:,} / {p.episodes_total:,} episodes · {p.env_steps:,} env steps · {rate} steps/s"
        )

    def _failed(self, message: str) -> None:
        self.query_one("#train-live", Static).update(f"Training failed: {message}")
        self.notify(message, title="Training failed", severity="error")

    def _trained(self, result: TrainResult, summary: dict, qtable: QTable, problem: str | None) -> None:
        from taxi_tui.engine.report import summary_lines

        self.result, self.qtable = result, qtable
        lines = summary_lines(result, summary)
        self.query_one("#train-progress", ProgressBar).update(progress=result.episodes_done)
        self.query_one("#train-summary", Static).update(summary_table([x for x in lines if "seconds " not in x]))
        state = "Cancelled" if result.cancelled else "Done"
        self.query_one("#train-live", Static).update(
            f"{state}: {result.episodes_done:,} episodes · {result.env_steps:,} env steps in {result.seconds:.2f} s"
            f" · {per_second(result.steps_per_second)} steps/s"
        )
        self.query_one(LearningCurve).curves = Curves(result.returns, result.steps, result.penalties)
        saved = self.query_one("#train-saved", Static)
        if problem:
            saved.update(f"Not saved: {problem}")
            self.notify(problem, title="Not saved", severity="error")
        else:
            saved.update(f"Saved to {qtable.path}. Drive with it: ctrl+d.")

    @on(SearchPanel.ConfigChosen)
    def _config_chosen(self, event: SearchPanel.ConfigChosen) -> None:
        self.query_one(TrainForm).fill(event.config)
        self.action_show_tab(TRAIN_TAB)
        c = event.config
        self.notify(f"alpha {c.alpha.describe()}, gamma {c.gamma.describe()}, epsilon {c.epsilon.describe()}, "
                    f"Q starts at {c.q_init:g}", title="Copied into the Train tab", timeout=4)

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        self._sync()

    @on(TabbedContent.TabActivated)
    def _tab_activated(self) -> None:
        self.refresh_bindings()

    @on(Button.Pressed, "#train-start")
    def _start_pressed(self) -> None:
        self.action_start()

    @on(Button.Pressed, "#train-cancel, #search-cancel")
    def _cancel_pressed(self) -> None:
        self.action_cancel()

    @on(Button.Pressed, "#train-drive")
    def _drive_pressed(self) -> None:
        self.action_drive()

    @on(Button.Pressed, "#search-run")
    def _search_pressed(self) -> None:
        self.action_search()
