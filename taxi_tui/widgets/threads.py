"""Handing results from a thread worker back to the UI thread, for widgets that run work."""

from __future__ import annotations

from typing import Any, Callable

from textual.widget import Widget


def deliver(widget: Widget, current: Callable[[], bool], callback: Callable[..., Any], *args: Any) -> None:
    """Run ``callback(*args)`` on the UI thread, unless the run it belongs to is no longer
    ``current()`` (a newer one started) or the widget has left the screen. Safe to call while the
    app shuts down."""

    def run() -> None:
        if current() and widget.is_attached:
            callback(*args)

    try:
        widget.app.call_from_thread(run)
    except RuntimeError:
        pass  # the app is shutting down
