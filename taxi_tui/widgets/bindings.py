"""Reading key bindings through Textual's public API only: the ``BINDINGS`` each class declares
(along its class hierarchy, as Textual merges them) and the nodes a key travels through (the focused
widget up to the app). Help, the palette and the "why does this key do nothing" notes use these.
"""

from __future__ import annotations

from dataclasses import replace
from functools import cache

from textual.actions import parse
from textual.binding import Binding
from textual.dom import DOMNode

#: Textual's own bindings on every screen and app (focus moves, copy, ctrl+c): not ours to list.
FRAMEWORK_ACTIONS = {"app.focus_next", "app.focus_previous", "screen.copy_text", "help_quit"}


@cache
def declared_bindings(cls: type[DOMNode]) -> tuple[Binding, ...]:
    """The bindings ``cls`` and its bases declare, one per action (a subclass's wins, in its base's
    place), without Textual's framework keys. A binding of several keys (``plus,equals_sign``) keeps
    them all in its ``key``: Textual splits it in one binding per key, and the last alone would say
    that ``=`` is the only key."""
    found: dict[str, Binding] = {}
    for base in reversed(cls.__mro__):
        own: dict[str, Binding] = {}
        for binding in Binding.make_bindings(base.__dict__.get("BINDINGS", [])):
            if not binding.system and binding.action not in FRAMEWORK_ACTIONS:
                first = own.get(binding.action)
                own[binding.action] = binding if first is None else replace(first, key=f"{first.key},{binding.key}")
        found.update(own)
    return tuple(found.values())


@cache
def bindings_of_key(cls: type[DOMNode], key: str) -> tuple[Binding, ...]:
    """The bindings of ``cls`` that ``key`` (one key, e.g. ``plus``) runs."""
    return tuple(b for b in declared_bindings(cls) if key in (k.strip() for k in b.key.split(",")))


def can_run(node: DOMNode, binding: Binding) -> bool:
    """Whether ``binding`` on ``node`` would run now (its ``check_action`` says True)."""
    _, name, params = parse(binding.action)
    return node.check_action(name, params) is True


def key_reason(node: DOMNode, key: str, start: DOMNode | None = None) -> str | None:
    """Why ``key`` does nothing, when ``node`` binds it and nothing on the key's way up from
    ``start`` (the focused widget; default ``node``) can act on it (``node.why_not`` says why; None:
    it acts, or there is nothing to say)."""
    own = bindings_of_key(type(node), key)
    if not own:
        return None
    for up in (start or node).ancestors_with_self:
        if any(can_run(up, binding) for binding in bindings_of_key(type(up), key)):
            return None
    why_not = getattr(node, "why_not", None)
    if why_not is None:
        return None
    for binding in own:
        _, name, params = parse(binding.action)
        reason = why_not(name, params)
        if reason:
            return reason
    return None
