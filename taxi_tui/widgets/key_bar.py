"""The screen's keys in one line, drawn by one widget: what Textual's compact Footer shows, cell for
cell, without its widget per key.

Textual's Footer mounts a widget per key (seventeen on a lesson page) and rebuilds them all
whenever the bindings change. Laying out and drawing those widgets was a sixth of what a
student's tab spent on each page the class turned to, and a rebuild after every key that changes
what can act cost more than the step it followed. This bar keeps the keys as data
(:func:`bar_items`), draws them as one line of text, and finds the key under the mouse from where
it drew each one: a click presses it (a dimmed key's press says why it cannot act), and the
tooltip is the key's.

A key that does not fit is not drawn: the line ends with ``…`` so that a cut footer says so, and
``?`` (always first, see ``TaxiScreen.FOOTER_FIRST``) lists them all.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import groupby

from textual import events
from textual.content import Content
from textual.screen import Screen
from textual.style import Style
from textual.widget import Widget

#: What ends a line of keys that did not all fit.
MORE = "…"


@dataclass(frozen=True)
class BarKey:
    """One key as the bar draws it."""

    key: str
    action: str
    display: str
    description: str
    enabled: bool
    tooltip: str


@dataclass(frozen=True)
class BarItem:
    """A key alone (``label`` None), or a group of keys and the label after them (``compact``: the
    keys side by side, not a cell apart)."""

    keys: tuple[BarKey, ...]
    label: str | None = None
    compact: bool = False


def bar_items(screen: Screen, palette: bool) -> tuple[tuple[BarItem, ...], BarKey | None]:
    """The keys Textual's Footer shows for ``screen``'s bindings now, and the command palette's key
    (``palette``, where the app has it): one key per action, consecutive actions of a group
    together when there are more than one."""
    app = screen.app
    active = screen.active_bindings
    by_action: dict[str, list] = {}
    for _, binding, enabled, tooltip in active.values():
        if binding.show:
            by_action.setdefault(binding.action, []).append((binding, enabled, tooltip))
    items: list[BarItem] = []
    for group, runs in groupby(by_action.values(), lambda run: run[0][0].group):
        firsts = [run[0] for run in runs]
        if group is not None and len(firsts) > 1:
            keys = tuple(BarKey(b.key, b.action, app.get_key_display(b), "", enabled, tooltip or b.description)
                         for b, enabled, tooltip in firsts)
            items.append(BarItem(keys, group.description, group.compact))
        else:
            items += [BarItem((BarKey(b.key, b.action, app.get_key_display(b), b.description, enabled, tooltip),))
                      for b, enabled, tooltip in firsts]
    palette_key = None
    if palette and app.ENABLE_COMMAND_PALETTE:
        found = active.get(app.COMMAND_PALETTE_BINDING)
        if found is not None:
            _, b, enabled, _ = found
            palette_key = BarKey(b.key, b.action, app.get_key_display(b), b.description, enabled,
                                 b.tooltip or b.description)
    return tuple(items), palette_key


@dataclass(frozen=True)
class Spot:
    """Where a key was drawn: columns ``start`` to ``end`` (not included)."""

    start: int
    end: int
    key: BarKey


class KeyBar(Widget):
    """A compact footer in one widget. ``show_command_palette``: the palette's key, on the right."""

    ALLOW_SELECT = False
    COMPONENT_CLASSES = {"key-bar--item", "key-bar--key", "key-bar--description", "key-bar--label",
                         "key-bar--hover", "key-bar--edge"}

    DEFAULT_CSS = """
    KeyBar {
        dock: bottom;
        height: 1;
        color: $footer-foreground;
        background: $footer-background;
        & > .key-bar--item { background: $footer-item-background; }
        & > .key-bar--key { color: $footer-key-foreground; background: $footer-key-background; text-style: bold; }
        & > .key-bar--description, & > .key-bar--label {
            color: $footer-description-foreground; background: $footer-description-background;
        }
        & > .key-bar--hover { color: $footer-key-foreground; background: $block-hover-background; }
        & > .key-bar--edge { color: $foreground 20%; }
    }
    """

    def __init__(self, *, show_command_palette: bool = True, id: str | None = None) -> None:
        super().__init__(id=id)
        self.show_command_palette = show_command_palette
        self._items: tuple[tuple[BarItem, ...], BarKey | None] = ((), None)
        self._spots: list[Spot] = []
        self._hover: BarKey | None = None
        #: The column the mouse is over (None: not over the bar), to find the key under it again
        #: when the keys change beneath a mouse that does not move.
        self._mouse_x: int | None = None

    @property
    def keys(self) -> list[BarKey]:
        """The keys the bar holds now, drawn or not, in order (the palette's last)."""
        items, palette = self._items
        return [key for item in items for key in item.keys] + ([palette] if palette else [])

    @property
    def drawn(self) -> list[BarKey]:
        """The keys the last frame showed, in order."""
        return [spot.key for spot in self._spots]

    def on_mount(self) -> None:
        self.screen.bindings_updated_signal.subscribe(self, self.bindings_changed)
        self.bindings_changed(self.screen)

    def on_unmount(self) -> None:
        self.screen.bindings_updated_signal.unsubscribe(self)

    def bindings_changed(self, screen: Screen) -> None:
        if screen is not self.screen:
            return
        if not screen.app.app_focus and self._items[0]:
            return  # as Textual's Footer: an app without focus keeps the keys it shows
        items = bar_items(screen, self.show_command_palette)
        if items != self._items:
            self._items = items
            self.refresh()

    # Drawing.
    def render(self) -> Content:
        """The keys that fit; where each was drawn is kept for the mouse (it depends on the width)."""
        width = self.size.width
        items, palette = self._items
        right = self._palette_part(palette) if palette is not None else None
        first = self._item_part(items[0], 0)[0].cell_length if items else 0
        if right is not None and width - right[0].cell_length < first:
            right = palette = None  # no room for the first key (help) beside the palette's: help first
        room = width - (right[0].cell_length if right else 0)
        parts, spots, starts, x = [], [], [], 0
        cut = False
        for item in items:
            content, placed = self._item_part(item, x)
            if x + content.cell_length - 1 > room:  # the cell after the last key may be cut
                cut = True
                break
            parts.append(content)
            starts.append((x, len(spots)))
            spots += placed
            x += content.cell_length
        if cut and parts and x >= room:  # no cell for the mark: the last key goes too
            parts.pop()
            x, kept = starts.pop()
            del spots[kept:]
        if x > room and parts:
            parts[-1], x = parts[-1][:-1], room
        if cut:  # say that keys were left out
            parts.append(Content.styled(MORE, self._style("key-bar--label")))
            x += 1
        if right is not None:
            parts.append(Content(" " * max(0, room - x)))
            parts.append(right[0])
            spots.append(Spot(width - right[1], width, palette))
        self._spots = spots
        under = self._spot_at(self._mouse_x) if self._mouse_x is not None else None
        if under != self._hover:  # the keys changed under the mouse: light the one there now
            self.call_later(self._hover_on, under)
        return Content.assemble(*parts)

    def _style(self, component: str) -> Style:
        return self.get_visual_style(component, partial=True)

    def _key_part(self, key: BarKey, description: bool) -> Content:
        """A key as Textual's compact FooterKey draws it: its key, a space and its words."""
        base = self._style("key-bar--hover" if key == self._hover else "key-bar--item")
        text = Content.styled(key.display, self._style("key-bar--key"))
        if description and key.description:
            text = Content.assemble(text, Content.styled(" " + key.description, self._style("key-bar--description")))
        text = text.stylize_before(base)
        return text if key.enabled else text.stylize(Style(dim=True))

    def _item_part(self, item: BarItem, x: int) -> tuple[Content, list[Spot]]:
        """An item and where its keys are, from column ``x``, each followed by a cell: a key; or a
        group's keys, a cell apart (side by side, ``compact``) after a cell, and its label."""
        if item.label is None:
            key = item.keys[0]
            part = self._key_part(key, True)
            return Content.assemble(part, " "), [Spot(x, x + part.cell_length, key)]
        parts, spots = [], []
        gap = "" if item.compact else " "
        for key in item.keys:
            part = self._key_part(key, False)
            parts += [Content(gap if parts else " "), part]
            x += parts[-2].cell_length
            spots.append(Spot(x, x + part.cell_length, key))
            x += part.cell_length
        parts += [Content(" "), Content.styled(item.label, self._style("key-bar--label")), Content(" ")]
        return Content.assemble(*parts), spots

    def _palette_part(self, key: BarKey) -> tuple[Content, int]:
        """The palette's key, after a thin line (as Textual's, docked right), and its own width."""
        part = self._key_part(key, True)
        return Content.assemble(Content.styled("▏", self._style("key-bar--edge")), part, " "), part.cell_length + 1

    # The mouse.
    def _spot_at(self, x: int | None) -> BarKey | None:
        return next((spot.key for spot in self._spots if spot.start <= x < spot.end), None)

    def _hover_on(self, key: BarKey | None) -> None:
        if key != self._hover:
            self._hover = key
            self.tooltip = (key.tooltip or None) if key else None
            self.refresh()

    def on_mouse_move(self, event: events.MouseMove) -> None:
        self._mouse_x = event.x
        self._hover_on(self._spot_at(event.x))

    def on_leave(self) -> None:
        self._mouse_x = None
        self._hover_on(None)

    def on_mouse_down(self, event: events.MouseDown) -> None:
        key = self._spot_at(event.x)
        if key is not None:
            # A dimmed key too: the screen says why it cannot act, as for a key pressed.
            self.app.simulate_key(key.key)
