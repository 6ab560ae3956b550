"""Textual's Footer, rebuilt only when the keys it shows change.

The Footer recomposes (unmounts and mounts a widget per key) each time the screen's bindings are
refreshed. A screen refreshes them whenever what can act may have changed: on a start, on every key
that changes state, on the map and the editor. Most of those refreshes show the same keys, and a
rebuild costs more than the step it follows (a 560-key burst spent a third of its time rebuilding the
footer). This one compares what it would show with what it shows, and keeps its widgets when equal.
It also shows its keys from the start in an app without focus (a browser tab that loads unfocused),
and builds its keys compact from the start (Textual's gain the class once mounted, which styled every
key twice per rebuild).
"""

from __future__ import annotations

from textual.app import ComposeResult
from textual.reactive import Reactive
from textual.screen import Screen
from textual.widgets import Footer


class KeyFooter(Footer):
    """A Footer that skips a rebuild that would show the same keys."""

    _shown: tuple | None = None

    def _keys_shown(self, screen: Screen) -> tuple:
        return tuple(
            (binding.key, binding.action, binding.description, enabled, tooltip, binding.group)
            for _, binding, enabled, tooltip in screen.active_bindings.values()
            if binding.show
        )

    def compose(self) -> ComposeResult:
        for widget in super().compose():
            # A key's compact watcher adds the class on mount, restyling a key just styled; given
            # the class now, the watcher finds it there and nothing is styled again.
            if self.compact and isinstance(getattr(type(widget), "compact", None), Reactive):
                widget.add_class("-compact", update=False)
            yield widget

    def bindings_changed(self, screen: Screen) -> None:
        if not (self.is_attached and screen is self.screen):
            return
        if not screen.app.app_focus and self._shown is not None:
            return  # as Textual's: an app without focus keeps the keys it shows
        shown = self._keys_shown(screen)
        if shown == self._shown:
            return
        self._shown = shown
        super().bindings_changed(screen)
        if not screen.app.app_focus:
            # Textual's Footer waits for the app to have focus before its first keys: a browser tab
            # that loads without focus showed an empty footer until its first key.
            self.call_after_refresh(self.recompose)
