"""What the app does until its first frame: the garbage collector waits, and the keys typed are kept.

Starting makes tens of thousands of objects that live on: Textual's and the first screen's modules,
the stylesheet, the first screen's widgets. Python's young collections scanned them again and again,
some 30 ms of a start that a minimal Textual app makes in about 300 ms. Importing this module pauses
collecting (``taxi_tui.app`` imports it first, and resumes once its imports are frozen); an app
pauses it again from its load until its first frame (:class:`FirstFrame`). The objects made
meanwhile are then looked at once.
"""

from __future__ import annotations

import gc
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from textual.screen import Screen

    from taxi_tui.key_filter import KeyStormFilter

_paused = False


def pause() -> None:
    """Stop collecting until :func:`resume` (unless collecting was off already)."""
    global _paused
    if gc.isenabled():
        gc.disable()
        _paused = True


def resume() -> None:
    """Collect again, if :func:`pause` stopped it."""
    global _paused
    if _paused:
        _paused = False
        gc.enable()


class FirstFrame:
    """From an app's load (before its driver reads a key) to its first screen's first frame:
    collecting paused, and the keys typed kept by ``key_filter``. They waited through the imports
    and the first screen's composing, the next behind, and all but the last were dropped as a
    storm's (a later screen's opening kept them: see ``TaxiApp.push_screen``)."""

    def __init__(self, key_filter: KeyStormFilter) -> None:
        self._release = key_filter.hold()
        pause()

    def of(self, screen: Screen) -> Screen:
        """``screen``, the first, ending this once it has drawn its first frame."""
        if not screen.call_after_refresh(self.drawn):
            self.drawn()
        return screen

    def drawn(self) -> None:
        """End it (again, harmlessly: an app that ends before its first frame ends it too)."""
        self._release()
        resume()


pause()
