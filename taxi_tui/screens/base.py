"""The base of every full screen: the keys help and the palette list, and keys that explain
themselves when they cannot act. Everything here reads Textual's public API: the screen's
``active_bindings``, the ``BINDINGS`` classes declare, the focused widget's ancestors."""

from __future__ import annotations

from textual import events
from textual.binding import ActiveBinding, Binding
from textual.dom import DOMNode
from textual.reactive import Reactive
from textual.screen import Screen
from textual.widget import Widget

from taxi_tui.widgets.bindings import declared_bindings, key_reason

#: The side-by-side run on the screen's env (Sutton & Barto's cliff, Example 6.6), from the drive and Learn screens.
#: In the help and the palette, not the footer, as the drive screen's other teaching keys: in the
#: footer it pushed Quit out of view at 120 columns.
RACE_KEY = Binding("s", "open_screen('race')", "SARSA vs Q", show=False,
                   tooltip="SARSA and Q-learning learning this env side by side from one seed, each on its own "
                           "board, their online returns on one plot (on CliffWalking: the safe path against the edge).")


def focus_chain(screen: Screen) -> list[DOMNode]:
    """The nodes whose keys act on ``screen`` now, the focused widget first, the screen last."""
    focused = screen.focused
    if focused is None:
        return [screen]
    return [node for node in focused.ancestors_with_self if node is screen or screen in node.ancestors]


def merged_bindings(node: DOMNode) -> list[Binding]:
    """The bindings of ``node``, one per action; for a screen, those of every node its keys reach
    now (the focused Board's and the screen's own), the focused widget's first."""
    nodes = focus_chain(node) if isinstance(node, Screen) else [node]
    return [binding for n in nodes for binding in declared_bindings(type(n))]


def help_bindings(screen: Screen) -> list[tuple[Binding, str]]:
    """(binding, when it applies) for every key the help screen lists: those of every node the
    screen's keys reach now (the focused Board's first, as its ``active_bindings`` has them), then
    the app's, switched-off keys included."""
    listed = []
    for node in [*focus_chain(screen), screen.app]:
        context = getattr(node, "binding_context", None)
        listed += [(b, context(b.action) if context else "") for b in declared_bindings(type(node))]
    return listed


def footer_rank(active: ActiveBinding, first: tuple[str, ...]) -> int:
    """Where a key stands in the footer: its action's place in ``first`` (an action named without
    its arguments or its ``app.``), the rest after these in their own order."""
    action = active.binding.action.partition("(")[0].rpartition(".")[2]
    return first.index(action) if action in first else len(first)


class TaxiScreen(Screen):
    """A screen whose disabled keys say why they do nothing (see :meth:`why_not`)."""

    #: Textual's own, less its repaint of the whole screen at each change of focus: the widgets
    #: whose looks follow the focus are restyled (``:focus`` rules) or redrawn (``has_focus``
    #: watchers) by the change itself. The repaint sent a second, full frame after each page a
    #: follower turned to, sixty tabs of a class at once.
    focused: Reactive[Widget | None] = Reactive(None, repaint=False)

    #: Whether a refresh of the bindings (the footer's keys read again) is due after the next frame.
    _footer_due = False
    #: Whether the screen has been the current one before.
    _resumed = False

    #: The actions the footer starts with, in this order: a footer cut short by a small terminal (the
    #: drive screen's, at 120 columns too) lost the two a newcomer looks for, that lead to all the others.
    FOOTER_FIRST: tuple[str, ...] = ("help", "quit")

    @property
    def active_bindings(self) -> dict[str, ActiveBinding]:
        # The footer shows them in this order.
        bindings = super().active_bindings
        return dict(sorted(bindings.items(), key=lambda item: footer_rank(item[1], self.FOOTER_FIRST)))

    def on_screen_resume(self, event: events.ScreenResume) -> None:
        # Textual restyles every widget of a screen each time it becomes the current one, in case
        # the theme or the CSS changed while it was covered. The first time, its widgets have just
        # been styled as they were mounted: styling them all again cost the first frame 15 ms.
        if not self._resumed:
            self._resumed = True
            event.refresh_styles = False

    def refresh_bindings(self) -> None:
        """Once a frame, however often asked: each refresh reads every binding's ``check_action`` for
        the footer, and a storm of keys that change what can act (m, l, by the thousand) once
        queued a refresh for every key (then a rebuild of the footer's widgets), tens of seconds of
        them behind the keys, q among them."""
        if not self._footer_due:
            self._footer_due = True
            self.call_after_refresh(self._publish_keys)

    def _publish_keys(self) -> None:
        self._footer_due = False
        super().refresh_bindings()

    def binding_context(self, action: str) -> str:
        """When a binding applies, for the help screen ("" when always)."""
        return "over another screen" if action == "close" else ""

    def help_text(self) -> str:
        """What the help screen says about this screen, beside its keys ("" for nothing)."""
        return ""

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        """Why ``action`` cannot run now, in a few words (None: say nothing)."""
        return None

    @property
    def stacked(self) -> bool:
        """Whether this screen was opened over another (escape goes back to it)."""
        stack = self.app.screen_stack
        return bool(stack) and stack[0] is not self

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """Escape (``close``) acts only over another screen, and is not shown on the only one: it
        had quit the app, and a reflexive second escape (the first one cancels the state editor)
        ended a Learn screen's run in front of a class. q quits."""
        if action == "close":
            return self.stacked
        return True

    def leave(self) -> None:
        """Back to the screen below (the only screen stays: q quits)."""
        if self.stacked:
            self.dismiss()

    def on_key(self, event: events.Key) -> None:
        if self.focused is None and self.AUTO_FOCUS:
            # Nothing has focus (the app had none when the screen opened, or the focused widget went):
            # the key still reaches the Board, since bindings are looked up after this handler.
            target = next((w for w in self.query(self.AUTO_FOCUS) if w.focusable), None)
            if target is not None:
                self.set_focus(target, scroll_visible=False)
        # Bindings are checked after the key has bubbled up to the app: here the screen can tell
        # that none of the key's bindings can act, and say why instead of doing nothing. (A Board
        # explains its own keys the same way.)
        reason = key_reason(self, event.key, start=self.focused)
        if reason:
            self.notify(reason, timeout=2)
