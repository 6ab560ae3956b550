"""Textual's Footer, changed in place when the keys it shows change.

The Footer recomposes (unmounts and mounts a widget per key) each time the screen's bindings are
refreshed. A screen refreshes them whenever what can act may have changed: on a start, on every key
that changes state, on the map and the editor. A rebuild costs more than the step it follows (a
560-key burst once spent a third of its time rebuilding the footer), and skipping the refreshes that
show the same keys was not enough: ``v`` and ``e`` change which keys act on every press (the map's
keys come and go, the editor hides the env's), and each press rebuilt the footer.

This one keeps the keys it has built: a key that stops acting is hidden, one that acts again is
shown, and one that is dimmed or lit is put back as a new key (it reads whether it is dimmed, for a
click, only from how it was made). A key it has not built is added in its place; it is rebuilt only
for keys in a new order or a group of keys it lacks: on the drive screen, once, the first time the
map's keys appear (with them it holds every key the map and the editor show). What it draws is
what Textual's Footer draws for the keys shown: Textual builds the widgets, and hidden ones take
no room.

It also shows its keys from the start in an app without focus (a browser tab that loads unfocused),
and builds its keys compact from the start (Textual's gain the class once mounted, which styled every
key twice per rebuild).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass
from itertools import groupby
from weakref import WeakSet

from textual.app import ComposeResult
from textual.binding import Binding
from textual.reactive import Reactive
from textual.screen import Screen
from textual.timer import Timer
from textual.widget import Widget
from textual.widgets import Footer


@dataclass(frozen=True)
class KeySpec:
    """One key as the footer draws it: what it is (``ident``), and what may change in place."""

    ident: tuple
    enabled: bool = True
    tooltip: str = ""


def key_ident(key: str, display: str, description: str, action: str, classes: str) -> tuple:
    return key, display, description, action, classes


def footer_items(footer: Footer, screen: Screen) -> list[tuple[KeySpec, ...]]:
    """The keys Textual's ``Footer.compose`` builds for ``screen``'s bindings now, item by item (a
    key, or a group of keys): one key per action, consecutive actions of a group together when
    there are more than one, then the command palette's key."""
    app = footer.app
    active = screen.active_bindings
    by_action: defaultdict[str, list[tuple[Binding, bool, str]]] = defaultdict(list)
    for _, binding, enabled, tooltip in active.values():
        if binding.show:
            by_action[binding.action].append((binding, enabled, tooltip))
    items = []
    for group, runs in groupby(by_action.values(), lambda run: run[0][0].group):
        firsts = [run[0] for run in runs]
        if group is not None and len(firsts) > 1:
            items.append(tuple(KeySpec(key_ident(b.key, app.get_key_display(b), "", b.action, "-grouped"), enabled,
                                       tooltip or b.description) for b, enabled, tooltip in firsts))
        else:
            items += [(KeySpec(key_ident(b.key, app.get_key_display(b), b.description, b.action, ""), enabled,
                               tooltip),) for b, enabled, tooltip in firsts]
    if footer.show_command_palette and app.ENABLE_COMMAND_PALETTE:
        found = active.get(app.COMMAND_PALETTE_BINDING)
        if found is not None:
            _, b, enabled, _ = found
            items.append((KeySpec(key_ident(b.key, app.get_key_display(b), b.description, b.action,
                                            "-command-palette"), enabled, b.tooltip or b.description),))
    return items


def built_items(footer: Footer, leaving: WeakSet[Widget]) -> list[tuple[list[Widget], list[Widget]]]:
    """The footer's children item by item: (the item's widgets, its keys): a key alone, or a
    group of keys followed by its label; keys ``leaving`` (put back lit or dimmed) left out."""
    items: list[tuple[list[Widget], list[Widget]]] = []
    children = list(footer.children)
    for key in footer.query("FooterKey"):
        if key in leaving:
            continue
        parent = key.parent
        if parent is footer:
            items.append(([key], [key]))
        elif items and items[-1][0][0] is parent:
            items[-1][1].append(key)
        else:
            at = children.index(parent)
            items.append((children[at:at + 2], [key]))  # the group, and the label after it
    return items


def placed(built: list[tuple[list[Widget], list[Widget]]], items: list[tuple[KeySpec, ...]]
           ) -> list[tuple[tuple[KeySpec, ...], int | None, int]]:
    """Each of ``items`` with where it stands among the ``built`` ones, taken in order: (the item,
    the index of the built one that shows it or None, the index of the built one it comes before)."""
    idents = [tuple(ident_of(key) for key in keys) for _, keys in built]
    found, at = [], 0
    for item in items:
        ident = tuple(spec.ident for spec in item)
        try:
            index = idents.index(ident, at)
        except ValueError:
            found.append((item, None, at))
            continue
        found.append((item, index, index))
        at = index + 1
    return found


def made_like(model: Widget, key: str, display: str, description: str, action: str, spec: KeySpec,
              classes: str) -> Widget:
    """A key of ``model``'s kind, lit or dimmed as ``spec`` says (a key reads whether it is dimmed,
    for a click, only from how it was made)."""
    new = type(model)(key, display, description, action, disabled=not spec.enabled,
                      tooltip=spec.tooltip or None, classes=classes)
    # The footer's compactness is set once, when a screen makes it: the new key takes it as it is.
    new.set_reactive(type(model).compact, model.compact)
    return new


def ident_of(key: Widget) -> tuple:
    classes = next((c for c in ("-grouped", "-command-palette") if key.has_class(c)), "")
    return key_ident(key.key, key.key_display, key.description, key.action, classes)


class KeyFooter(Footer):
    """A Footer that shows, hides, dims and lights the keys it has built instead of rebuilding."""

    #: Whether keys have been shown (an app without focus keeps them, as Textual's Footer does).
    _shown = False
    #: Whether a rebuild is on its way (it reads the bindings as they are then).
    _rebuilding = False

    def __init__(self, *args, rebuild_after: float | None = None, **kwargs) -> None:
        """``rebuild_after``: seconds a rebuild waits, the keys it lacks left out meanwhile (None: at
        once). A student's tab in a class: the class turns to a page with keys no footer holds yet,
        and sixty footers rebuilt at once doubled what the turn cost each tab (a second layout),
        holding the page back from the last tabs by seconds."""
        super().__init__(*args, **kwargs)
        #: Keys removed for a lit or dimmed one, until they are gone.
        self._leaving: WeakSet[Widget] = WeakSet()
        self.rebuild_after = rebuild_after
        self._later: Timer | None = None

    def compose(self) -> ComposeResult:
        self._rebuilding = False
        for widget in super().compose():
            # A key's compact watcher adds the class on mount, restyling a key just styled; given
            # the class now, the watcher finds it there and nothing is styled again.
            if self.compact and isinstance(getattr(type(widget), "compact", None), Reactive):
                widget.add_class("-compact", update=False)
            yield widget

    def _show_in_place(self, items: list[tuple[KeySpec, ...]], partial: bool = False) -> bool:
        """Show ``items`` with the widgets built, if these hold them all, in order; else False (or,
        ``partial``, show those they hold, in order, and True)."""
        built = built_items(self, self._leaving)
        found = placed(built, items)
        if not partial and any(at is None for _, at, _ in found):
            return False
        places = {at: item for item, at, _ in found if at is not None}
        for i, (widgets, keys) in enumerate(built):
            for widget in widgets:
                if widget.display != (i in places):
                    widget.display = i in places
            for key, spec in zip(keys, places.get(i, ())):
                if key.has_class("-disabled") == spec.enabled:
                    self._relight(key, spec)
                elif (key.tooltip or "") != spec.tooltip:
                    key.tooltip = spec.tooltip or None
        return True

    def _grow(self, items: list[tuple[KeySpec, ...]]) -> bool:
        """Add the keys of ``items`` the footer has not built, each in its place, when every item it
        has built comes in their order and every one it lacks is a key alone; whether it did. A
        rebuild for a lesson's page with two new keys mounted and styled all twenty again."""
        built = built_items(self, self._leaving)
        missing = [(before, item) for item, at, before in placed(built, items) if at is None]
        if not built or not missing or any(len(item) != 1 or item[0].ident[4] for _, item in missing):
            return False  # nothing to add, or a group of keys: a rebuild
        model = built[0][1][0]  # the kind of key Textual makes, as compact as the footer's
        after = None
        for before, (spec,) in missing:
            key, display, description, action, _ = spec.ident
            new = made_like(model, key, display, description, action, spec,
                            "-compact" if model.has_class("-compact") else "")
            if before < len(built):
                self.mount(new, before=built[before][0][0])
            else:
                self.mount(new, after=after or built[-1][0][-1])
                after = new
        return True

    def _rebuild_later(self) -> None:
        self._later = None
        self.bindings_changed(self.screen, now=True)

    def _relight(self, key: Widget, spec: KeySpec) -> None:
        """Put a key dimmed or lit as ``spec`` says in place of ``key``: a key is told whether it is
        dimmed only when it is made (a click reads it: the bell for a dimmed key), so a new one."""
        classes = " ".join(name for name in key.classes if name != "-disabled")
        lit = made_like(key, key.key, key.key_display, key.description, key.action, spec, classes)
        key.parent.mount(lit, after=key)
        self._leaving.add(key)
        key.remove()

    def bindings_changed(self, screen: Screen, now: bool = False) -> None:
        if not (self.is_attached and screen is self.screen):
            return
        if not screen.app.app_focus and self._shown:
            return  # as Textual's: an app without focus keeps the keys it shows
        if self._rebuilding:
            return  # a second rebuild would only replace the keys the first one builds
        if self._shown:
            items = footer_items(self, screen)
            if self._show_in_place(items):
                return
            if self.rebuild_after is not None and not now:
                self._show_in_place(items, partial=True)
                if self._later is None:
                    self._later = self.set_timer(self.rebuild_after, self._rebuild_later)
                return
            if self._grow(items) and self._show_in_place(items):
                return
        self._shown = self._rebuilding = True
        super().bindings_changed(screen)
        if not screen.app.app_focus:
            # Textual's Footer waits for the app to have focus before its first keys: a browser tab
            # that loads without focus showed an empty footer until its first key.
            self.call_after_refresh(self.recompose)
