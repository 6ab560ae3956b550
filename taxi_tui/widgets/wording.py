"""Words chosen for the room they have: a line says the longest of its wordings that fits."""

from __future__ import annotations

from rich.cells import cell_len


def fitting(width: int, *wordings: str) -> str:
    """The longest of ``wordings`` (given longest first) that fits in ``width`` cells: the last if
    none does, the first before the layout (``width`` 0)."""
    return next((w for w in wordings if not width or cell_len(w) <= width), wordings[-1])
