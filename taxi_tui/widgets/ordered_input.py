"""An Input whose keys act in the order they were typed, however many wait.

Textual's Input inserts a letter as its key reaches the field, but runs a bound key (backspace,
end, enter, the arrows) only once that key has bubbled back up to the app, behind every key that
waited there. With keys queued (a served tab whose app is busy), the letters typed after a
backspace were inserted before it ran, and it deleted them: a student's name typed as the tab
joined was lost, and enter kept an empty field (Textual issue #6605). This field runs its own
bindings as each key reaches it, in turn with the letters.
"""

from __future__ import annotations

from textual import events
from textual.binding import BindingsMap
from textual.widgets import Input


class OrderedInput(Input):
    """An :class:`~textual.widgets.Input` that runs its bindings where it inserts its letters."""

    #: Input's own keys (the field's bindings, not its ancestors'): the ones it must run in turn.
    OWN_KEYS = BindingsMap(Input.BINDINGS)

    async def on_key(self, event: events.Key) -> None:
        for binding in self.OWN_KEYS.key_to_bindings.get(event.key, ()):
            if not binding.priority and await self.app.run_action(binding.action, self):
                # Handled here, so not again by the app's binding check once the key bubbles up.
                event.stop()
                event.prevent_default()
                return
