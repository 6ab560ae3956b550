"""The tutorial's comparison played side by side: the random agent and the Q-agent drive two grids
through the same seeded episodes, while the tutorial's table fills in below as episodes finish.

When every episode is done the figures are ``taxi-tui eval --json``'s for the same seed, episodes
and table (the same agents, the same draws). The random agent's long episodes are fast-forwarded
past a few hundred shown steps, and the screen says so.

Each side is a :class:`~taxi_tui.widgets.board.Board`; the random agent's Board owns the one timer
and plays both sides together (its source steps the pair), the Q-agent's only shows its side.
"""

from __future__ import annotations

from rich.table import Table
from rich.text import Text
from textual import on, work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal
from textual.widgets import Header, Static
from textual.worker import Worker, WorkerState

from taxi_tui.engine.files.storage import QTable
from taxi_tui.engine.rl.envs import decode_state, penalty_names
from taxi_tui.engine.rl.evaluate import optimum
from taxi_tui.engine.rl.grid_map import GridMap
from taxi_tui.engine.tables import comparison_rows
from taxi_tui.engine.teaching.comparison import SideBySide
from taxi_tui.screens.base import TaxiScreen
from taxi_tui.widgets.board import Board
from taxi_tui.widgets.board_sources import SideSource
from taxi_tui.widgets.key_bar import KeyBar
from taxi_tui.widgets.panel import counted, signed
from taxi_tui.widgets.taxi_grid import TaxiGrid
from taxi_tui.widgets.wording import fitting

#: Steps of a random episode shown before the rest of it is fast-forwarded.
SHOWN_STEPS = 300


class CompareScreen(TaxiScreen):
    """Random agent against Q-agent, side by side, over ``episodes`` seeded episodes."""

    AUTO_FOCUS = "#board-random"

    DEFAULT_CSS = """
    CompareScreen {
        layout: vertical;
        background: $background;
        #boards { height: 1fr; }
        .side { width: 1fr; height: 1fr; }
        /* Two lines each, the same on both sides (the grids stay level): who drives, then what with. */
        .side-title { height: 2; text-style: bold; color: $text-accent; padding: 0 1; }
        .side-stats { height: 1; color: $text; padding: 0 1; }
        /* The least a grid can be drawn in (one-line cells, no lines between rows): at 80x24 the
           table and the note leave the grids 7 lines, and the grid's own 11 cut them off. */
        .side TaxiGrid { min-height: 7; }
        #compare-table { height: auto; padding: 0 1; }
        #compare-note { height: auto; color: $text-warning; padding: 0 1; }
    }
    """

    BINDINGS = [
        Binding("n", "next_episode", "Next episode", tooltip="Finish this episode at once (both agents) and go on."),
        Binding("f", "finish", "Finish all", tooltip="Play every remaining episode at once: the final table."),
        Binding("escape", "close", "Close", tooltip="Close the comparison and go back."),
    ]

    def __init__(self, side: SideBySide, *, speed: float = 30.0, clock=None) -> None:
        super().__init__()
        self.side = side
        self.sources = {"random": SideSource(side, "random", SHOWN_STEPS), "q": SideSource(side, "q")}
        self._speed, self._clock = speed, clock
        env = side.env
        self.optimum = optimum(side.config)
        self.grid_map = GridMap.from_env(env)
        self.note = ""
        #: Whether every remaining episode is being played (``f``, in a thread: a few seconds).
        self.finishing = False

    @classmethod
    def of(cls, config, qtable: QTable, episodes: int = 100, seed: int = 0, speed: float = 30.0) -> CompareScreen:
        return cls(SideBySide(config, qtable, episodes, seed), speed=speed)

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="boards"):
            for key, title in (("random", "Random agent\n(no time limit, as the tutorial ran it)"),
                               ("q", f"Q-agent (greedy)\n{self.side.qtable.name}")):
                board = Board(self.sources[key], speed=self._speed, clock=self._clock, id=f"board-{key}",
                              classes="side")
                board.can_focus = key == "random"  # the one that plays both: its keys are the pair's
                with board:
                    yield Static(Text(title), classes="side-title")
                    yield TaxiGrid(self.grid_map, id=f"grid-{key}")
                    yield Static(id=f"stats-{key}", classes="side-stats", markup=False)
        yield Static(id="compare-table")
        yield Static(id="compare-note", markup=False)
        yield KeyBar()

    def on_mount(self) -> None:
        self.title = "taxi-tui: the tutorial's comparison"
        self.sub_title = f"{self.side.config.id}, {self.side.episodes} episodes from seed {self.side.seed}"
        self._show()
        self.board.playing = True

    def on_resize(self) -> None:
        # The table's labels and the lines under the grids are the short ones on a narrow screen:
        # a resize writes them again.
        self.call_after_refresh(self._show)

    @property
    def board(self) -> Board:
        """The random agent's Board: it plays both sides."""
        return self.query_one("#board-random", Board)

    @on(Board.Stepped)
    def _stepped(self) -> None:
        source = self.sources["random"]
        if source.note:
            self.note, source.note = source.note, ""
        self._show()

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        # While the remaining episodes are played, the episodes are the worker's.
        if self.finishing and action in ("next_episode", "finish"):
            return False
        return super().check_action(action, parameters)

    def action_next_episode(self) -> None:
        """Both agents finish the current episode at once."""
        if self.side.done or self.finishing:
            return
        skipped = self.side.finish_episode()
        self.side.next_episode()
        self.note = (f"Episode {self.side.index} finished at once (n): the random agent's last {skipped:,} steps "
                     "were fast-forwarded, every one counted.")
        self._show()

    def action_finish(self) -> None:
        """Every remaining episode, at once (in a thread: the random agent's take a few seconds, and
        the screen says so meanwhile)."""
        if self.side.done or self.finishing:
            return
        self.board.playing = False
        self.finishing = True
        self.note = (f"Playing the {self.side.episodes - self.side.index} remaining episodes at once (f): the "
                     "random agent's take a few seconds…")
        self._show()
        self.refresh_bindings()
        self._finish(self.side.fast_forwarded)

    @work(thread=True, exclusive=True, group="finish", exit_on_error=False)
    def _finish(self, before: int) -> int:
        self.side.run_to_end()
        return before

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        if event.worker.group != "finish" or event.state not in (WorkerState.SUCCESS, WorkerState.ERROR):
            return
        self.finishing = False
        self.refresh_bindings()
        if event.state == WorkerState.ERROR:
            self.note = f"The remaining episodes could not be played: {event.worker.error}"
        else:
            results = self.side.results()
            played = sum(results[0].steps) if results else 0
            now = self.side.fast_forwarded - event.worker.result
            self.note = (f"Every remaining episode played at once (f): {now:,} of the random agent's steps "
                         f"fast-forwarded now, {self.side.fast_forwarded:,} in all, of the {played:,} it took; "
                         "every one counted.")
        self._show()

    def action_close(self) -> None:
        self.board.playing = False
        self.workers.cancel_group(self, "finish")
        self.leave()

    def _show(self) -> None:
        side = self.side
        for key, episode in (("random", side.random_episode), ("q", side.q_episode)):
            grid = self.query_one(f"#grid-{key}", TaxiGrid)
            grid.position = decode_state(side.env, episode.state)
            grid.done = episode.done
            grid.penalty = bool(episode.last is not None and episode.last.penalty)
            t, names = episode.tally, penalty_names(side.config.family)
            counts = ", ".join([counted(t.timesteps, ("step", "steps"))] + ([counted(t.penalties, names)] if names else []))
            stats = self.query_one(f"#stats-{key}", Static)
            # The longest that fits (at 80 columns a side has 38): the reward was cut off first.
            stats.update(fitting(stats.content_size.width,
                                 f"episode {min(side.index + 1, side.episodes)}: {counts}, reward {signed(t.total_reward)}",
                                 f"{counts}, reward {signed(t.total_reward)}", f"{counts}, {signed(t.total_reward)}"))
        self.query_one("#compare-table", Static).update(self._table())
        done = "" if not side.done else (f"Done: {side.episodes} episodes. These are `taxi-tui eval --json --seed "
                                         f"{side.seed} --episodes {side.episodes}`'s figures for this table.")
        self.query_one("#compare-note", Static).update(" ".join(x for x in (self.note, done) if x))

    def _table(self) -> Table:
        side, results = self.side, self.side.results()
        table = Table(title=f"The tutorial's table after {len(results[0].steps) if results else 0} of "
                            f"{side.episodes} episodes", title_justify="left", expand=True)
        for head in ("measure", "random agent", "Q-agent", "optimum"):
            table.add_column(head, justify="left" if head == "measure" else "right")
        if results is None:
            table.add_row("(the first episode is being played)", "", "", "")
            return table
        rows = comparison_rows([r.to_json() for r in results], self.optimum.to_json(), short=self.size.width < 100,
                               family=side.config.family)
        for row in rows:
            table.add_row(*row)
        return table
