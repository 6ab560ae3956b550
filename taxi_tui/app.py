"""The terminal app: one drive screen, the help screen, bindings, command palette and themes."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.screen import Screen

from taxi_tui.engine.envs import EnvConfig
from taxi_tui.engine.storage import QTable
from taxi_tui.screens.drive import DriveScreen
from taxi_tui.screens.help import HelpScreen
from taxi_tui.screens.session import DriveSession

LIGHT_THEME, DARK_THEME = "textual-light", "textual-dark"


@dataclass(frozen=True)
class PlaySettings:
    """How ``taxi-tui play`` / ``watch`` start the app (the CLI fills it from its options)."""

    env: EnvConfig = EnvConfig()
    seed: int = 0
    start_state: int | None = None
    driver: str = "human"
    qtable: QTable | None = None
    saves: Path = Path("saves")
    speed: float = 5.0
    autoplay: bool = False
    record: bool = False
    max_steps: int | None = None
    epsilon: float = 0.1
    train_if_missing: bool = True


class TaxiApp(App[int]):
    """taxi-tui: drive the taxi, or watch an agent drive it, one step at a time."""

    # Absolute, so subclasses defined elsewhere (tests, benchmarks) still find it; ships in the wheel.
    CSS_PATH = Path(__file__).with_name("app.tcss")
    TITLE = "taxi-tui"
    BINDINGS = [
        Binding("q", "quit", "Quit", tooltip="Quit taxi-tui."),
        Binding("question_mark", "help", "Help", key_display="?", tooltip="Show every key and the grid's legend."),
        Binding("t", "toggle_theme", "Theme", tooltip="Switch between the dark and the light theme."),
        Binding("o", "open", "Open", tooltip="Open a replay or a Q-table from the saves folder."),
    ]

    def __init__(self, settings: PlaySettings | None = None) -> None:
        super().__init__()
        self.settings = settings or PlaySettings()

    def get_default_screen(self) -> Screen:
        s = self.settings
        session = DriveSession(
            s.env, s.seed, start_state=s.start_state, max_steps=s.max_steps,
            driver=s.driver, qtable=s.qtable, epsilon=s.epsilon,
        )
        return DriveScreen(
            session, saves=s.saves, speed=s.speed, autoplay=s.autoplay, record=s.record,
            train_if_missing=s.train_if_missing,
        )

    def action_help(self) -> None:
        """Show the help screen (once)."""
        if isinstance(self.screen, HelpScreen):
            return
        context = getattr(self.screen, "binding_context", lambda action: "")
        bindings = [(b, context(b.action)) for b in _bindings(self.screen)] + [(b, "") for b in _bindings(self)]
        family = getattr(getattr(self.screen, "session", None), "config", EnvConfig()).family
        self.push_screen(HelpScreen(bindings, family))

    def action_open(self) -> None:
        """List the replays and Q-tables in the saves folder and open the chosen one."""
        from taxi_tui.screens.open_dialog import OpenDialog, show_open_dialog

        if not isinstance(self.screen, OpenDialog):
            show_open_dialog(self, self.settings.saves)

    def action_toggle_theme(self) -> None:
        self.theme = LIGHT_THEME if self.current_theme.dark else DARK_THEME

    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        """Textual's own commands, then one per key binding of the app and of the current screen."""
        yield from super().get_system_commands(screen)
        for node in (screen, self):
            for binding in _bindings(node):
                name = binding.action.split("(")[0]
                params = _parameters(binding.action)
                if node.check_action(name, params) is not True:
                    continue
                key = binding.key_display or self.get_key_display(binding)
                yield SystemCommand(
                    f"{binding.description} ({key})", binding.tooltip or binding.description,
                    partial(node.run_action, binding.action),
                )


def _bindings(node) -> list[Binding]:
    """The node's own bindings (its BINDINGS), one per action, in order."""
    seen: set[str] = set()
    found = []
    for binding in Binding.make_bindings(getattr(type(node), "BINDINGS", [])):
        if binding.action not in seen:
            seen.add(binding.action)
            found.append(binding)
    return found


def _parameters(action: str) -> tuple[object, ...]:
    """The literal parameters of an action string such as ``take(4)`` or ``move('south')``."""
    from textual.actions import parse

    return parse(action)[2]
