"""The Train screen (``ctrl+t`` on the drive screen): train a Q-table or grid-search, from the app.

The screen composes two widgets that own their work: :class:`TrainPanel` (the one training
pipeline in a thread) and :class:`SearchPanel` (the grid search on all cores). It answers their
messages and dismisses with the trained table when asked to drive with it.
"""

from __future__ import annotations

from textual import on
from textual.app import ComposeResult
from textual.binding import Binding
from textual.widgets import Header, TabbedContent, TabPane

from taxi_tui.engine.files.storage import QTable
from taxi_tui.engine.rl.envs import EnvConfig
from taxi_tui.screens.base import TaxiScreen
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.search_panel import SearchPanel
from taxi_tui.widgets.train_panel import TrainPanel

TRAIN_TAB, SEARCH_TAB = "train-tab", "search-tab"
TRAIN_ONLY, SEARCH_ONLY = {"start", "drive"}, {"search"}


class TrainScreen(TaxiScreen):
    """Train a Q-table for the drive screen's env, or grid-search its hyperparameters.

    Dismissed with the trained :class:`QTable` ("Drive with it") or with None (escape).
    """

    BINDINGS = [
        Binding("escape", "close", "Close", tooltip="Close the Train screen (a run still going is cancelled)."),
        Binding("ctrl+r", "start", "Start", tooltip="Train with the form's settings; progress shows live."),
        Binding("ctrl+x", "cancel", "Cancel", priority=True,
                tooltip="Stop the run that is going (a cancelled training is still shown and saved, marked so)."),
        Binding("ctrl+d", "drive", "Drive with it", priority=True,
                tooltip="Close this screen and let the Q-agent drive with the table just trained."),
        Binding("ctrl+g", "search", "Search", tooltip="Run the grid search (rows ranked by reward per step)."),
        Binding("f2", "show_tab('train-tab')", "Train tab", tooltip="Show the Train tab."),
        Binding("f3", "show_tab('search-tab')", "Search tab", tooltip="Show the Grid search tab."),
    ]

    DEFAULT_CSS = """
    TrainScreen {
        background: $background;
        TabbedContent { height: 1fr; }
        TabPane { padding: 0 1; }
        TrainPanel { height: 1fr; }
        #train-left { width: 58; height: 1fr; }
        TrainForm, SearchPanel #search-grid { height: auto; }
        #form-grid, #search-grid {
            layout: grid; grid-size: 4; grid-columns: 10 16 10 1fr; grid-rows: 3; height: auto;
        }
        #search-grid { grid-columns: 19 1fr 19 1fr; }
        Label { height: 3; content-align: left middle; color: $text-muted; }
        #rewards { column-span: 3; }
        #form-problem { color: $text-error; height: auto; }
        #form-hint, #search-status, .curve-title { color: $text-muted; }
        .buttons { height: auto; margin: 1 0 0 0; }
        .buttons Button { margin-right: 1; }
        #train-right { width: 1fr; height: 1fr; padding: 0 0 0 2; }
        ProgressBar { margin: 1 0 0 0; }
        #train-summary { margin: 1 0; height: auto; }
        .train-plot { height: 12; }
        #train-saved { color: $text-success; margin-bottom: 1; }
        #train-saved.-warning { color: $text-warning; }
        #search-table { height: 1fr; min-height: 6; margin-top: 1; }
        /* Narrow terminals: the run goes below the form, and the whole tab scrolls. */
        TrainPanel.-narrow { layout: vertical; overflow-y: auto; }
        TrainPanel.-narrow #train-left { width: 1fr; height: auto; }
        TrainPanel.-narrow #train-right { width: 1fr; height: auto; padding: 0; }
        /* Short terminals: one line per field and button (the train tab's and the search's). */
        .-short #form-grid, .-short #search-grid { grid-rows: 1; grid-gutter: 0 1; }
        .-short Input { height: 1; border: none; padding: 0 1; }
        .-short Select { height: 1; }
        .-short Select > SelectCurrent { height: 1; border: none; padding: 0 1; }
        .-short Label { height: 1; }
        .-short .buttons { margin: 0; }
        .-short .buttons Button { height: 1; border: none; min-width: 12; }
        .-short ProgressBar { margin: 0; }
        .-short #search-table { margin-top: 0; }
    }
    """

    def __init__(self, env: EnvConfig, *, workers: int | None = None, preset_name: str | None = None) -> None:
        """``preset_name``: the preset the Train tab starts on (None: the env's default)."""
        super().__init__()
        self.env = env
        self.workers_default = workers
        self.preset_name = preset_name

    def compose(self) -> ComposeResult:
        yield Header()
        with TabbedContent(initial=TRAIN_TAB):
            with TabPane("Train", id=TRAIN_TAB):
                yield TrainPanel(self.env, self.app.saves, preset_name=self.preset_name, id="train-panel")
            # The search tab is filled when first shown: most visits only train, and its form
            # and table were a third of what the screen cost to open.
            yield TabPane("Grid search", id=SEARCH_TAB)
        yield KeyBar()

    def on_mount(self) -> None:
        self.title = "taxi-tui: train"
        self.sub_title = self.env.id
        self.query_one(TrainPanel).focus_first()

    @property
    def training(self) -> bool:
        return self.query_one(TrainPanel).running

    @property
    def searching(self) -> bool:
        search = self._search()
        return search is not None and search.running

    def _search(self) -> SearchPanel | None:
        """The search tab's panel, once the tab has been shown."""
        found = self.query(SearchPanel)
        return found.first() if found else None

    async def _open_search(self) -> SearchPanel:
        search = self._search()
        if search is None:
            search = SearchPanel(self.env, workers=self.workers_default, id="search-panel")
            await self.query_one(f"#{SEARCH_TAB}", TabPane).mount(search)
        return search

    def _cancel_search(self) -> None:
        search = self._search()
        if search is not None:
            search.cancel()

    @property
    def qtable(self) -> QTable | None:
        trained = self.query_one(TrainPanel).trained
        return None if trained is None else trained.table

    def _tab(self) -> str:
        return self.query_one(TabbedContent).active

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        if not self.is_mounted:
            return True
        if action in TRAIN_ONLY and self._tab() != TRAIN_TAB or action in SEARCH_ONLY and self._tab() != SEARCH_TAB:
            return False
        if action == "cancel" and not (self.training or self.searching):
            return None
        if action == "drive" and (self.qtable is None or self.training):
            return None
        return super().check_action(action, parameters)

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        if action == "drive":
            return "Train a table first (ctrl+r): then ctrl+d drives with it."
        if action == "cancel":
            return "Nothing is running."
        return None

    def binding_context(self, action: str) -> str:
        name = action.split("(")[0]
        return {"start": "on the Train tab", "drive": "after a run", "search": "on the Grid search tab",
                "cancel": "while a run goes on"}.get(name, "")

    def action_close(self) -> None:
        self.query_one(TrainPanel).cancel()
        self._cancel_search()
        self.dismiss(None)

    async def action_show_tab(self, tab: str) -> None:
        """Show a tab and focus its first field.

        Focus moves first: a focused widget inside the old pane would switch the tabs back.
        """
        self.set_focus(None)
        panel = self.query_one(TrainPanel) if tab == TRAIN_TAB else await self._open_search()
        self.query_one(TabbedContent).active = tab
        self.call_after_refresh(panel.focus_first)

    def action_start(self) -> None:
        """Train with the form's settings."""
        self.query_one(TrainPanel).start()
        self.refresh_bindings()

    async def action_search(self) -> None:
        """Run the grid search with the search tab's lists."""
        (await self._open_search()).start()
        self.refresh_bindings()

    def action_cancel(self) -> None:
        self.query_one(TrainPanel).cancel()
        self._cancel_search()

    def action_drive(self) -> None:
        """Hand the trained table to the screen below, for the Q-agent to drive with."""
        if self.qtable is not None:
            self._cancel_search()
            self.dismiss(self.qtable)

    @on(TrainPanel.Trained)
    @on(TrainPanel.Failed)
    @on(SearchPanel.Finished)
    def _run_ended(self) -> None:
        self.refresh_bindings()

    @on(SearchPanel.ConfigChosen)
    async def _config_chosen(self, event: SearchPanel.ConfigChosen) -> None:
        self.query_one(TrainPanel).fill(event.config)
        await self.action_show_tab(TRAIN_TAB)
        c = event.config
        self.notify(f"alpha {c.alpha.describe()}, gamma {c.gamma.describe()}, epsilon {c.epsilon.describe()}, "
                    f"Q starts at {c.q_init:g}", title="Copied into the Train tab", timeout=4)

    @on(TabbedContent.TabActivated)
    async def _tab_activated(self, event: TabbedContent.TabActivated) -> None:
        if event.pane.id == SEARCH_TAB:  # a click on the tab, not f3
            await self._open_search()
        self.refresh_bindings()
