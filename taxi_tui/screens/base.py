"""The base of every full screen: merged bindings for help and palette, and keys that explain
themselves when they cannot act."""

from __future__ import annotations

from textual import events
from textual.actions import parse
from textual.binding import Binding
from textual.screen import Screen


#: Textual's own bindings on every screen and app (focus moves, copy, ctrl+c): not ours to list.
FRAMEWORK_ACTIONS = {"app.focus_next", "app.focus_previous", "screen.copy_text", "help_quit"}


def merged_bindings(node) -> list[Binding]:
    """The node's bindings merged along its class hierarchy (and any it added), one per action.

    Where a subclass binds an action its base binds too (the app's ``q`` for quit), the subclass's
    binding is the one listed, in the place of the first.
    """
    found: dict[str, Binding] = {}
    for _key, binding in node._bindings:
        if not binding.system and binding.action not in FRAMEWORK_ACTIONS:
            found[binding.action] = binding
    return list(found.values())


class TaxiScreen(Screen):
    """A screen whose help and palette list every binding it has, inherited ones included, and
    whose disabled keys say why they do nothing (see :meth:`why_not`)."""

    def help_bindings(self) -> list[tuple[Binding, str]]:
        """(binding, when it applies) for every key the help screen lists for this screen."""
        return [(b, self.binding_context(b.action)) for b in merged_bindings(self)]

    def binding_context(self, action: str) -> str:
        """When a binding applies, for the help screen ("" when always)."""
        return ""

    def help_text(self) -> str:
        """What the help screen says about this screen, beside its keys ("" for nothing)."""
        return ""

    def why_not(self, action: str, parameters: tuple[object, ...]) -> str | None:
        """Why ``action`` cannot run now, in a few words (None: say nothing)."""
        return None

    def on_key(self, event: events.Key) -> None:
        # Bindings are checked after the key has bubbled up to the app: here the screen can tell
        # that the key's action is switched off, and say why instead of doing nothing.
        # A key may have several bindings (escape leaves the editor, else closes): only when none
        # of them can act does the first say why.
        reasons = []
        for binding in self._bindings.key_to_bindings.get(event.key, ()):
            _, name, params = parse(binding.action)
            if self.check_action(name, params) is True:
                return
            reasons.append(self.why_not(name, params))
        if reasons and reasons[0]:
            self.notify(reasons[0], timeout=2)
