"""A served session's share of the shared saves folder: how many files and bytes it may write.

``taxi-tui serve`` runs every tab's app with ``TAXI_TUI_SAVES_QUOTA`` set (``FILES BYTES``); each
write of this process (:func:`taxi_tui.engine.files.atomic.write_atomic`) is counted against it, so
one tab holding ``ctrl+s`` cannot fill the folder the whole class shares. Without the variable
(every command run by a person) nothing is counted.
"""

from __future__ import annotations

import errno
import os
import threading
from dataclasses import dataclass, field
from pathlib import Path

QUOTA_ENV_VAR = "TAXI_TUI_SAVES_QUOTA"


class QuotaReached(OSError):
    """This session has written its share; an OSError, so every save says it in its one line."""


@dataclass
class Quota:
    """At most ``files`` files and ``bytes`` bytes, counted over what this process has written (a
    file written again counts once, at its last size)."""

    files: int
    bytes: int
    written: dict[str, int] = field(default_factory=dict)
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False, compare=False)

    def check(self, path: Path, size: int) -> None:
        """Raise QuotaReached if writing ``size`` bytes to ``path`` would go beyond the share."""
        key = str(path)
        with self.lock:
            files = len(self.written) + (key not in self.written)
            total = sum(self.written.values()) - self.written.get(key, 0) + size
        if files > self.files or total > self.bytes:
            raise QuotaReached(errno.EDQUOT, f"this session has used its share of the classroom's saves folder "
                                             f"({self.files:,} file{'s' * (self.files != 1)}, {self.bytes / 1e6:g} MB); nothing more is "
                                             "saved in this tab", key)

    def record(self, path: Path, size: int) -> None:
        """Count ``path`` as written with ``size`` bytes."""
        with self.lock:
            self.written[str(path)] = size

    def environment(self) -> dict[str, str]:
        """The variable that gives a process this quota."""
        return {QUOTA_ENV_VAR: f"{self.files} {self.bytes}"}

    @classmethod
    def parse(cls, text: str) -> Quota:
        """``"FILES BYTES"`` (two whole numbers >= 0)."""
        try:
            files, size = (int(part) for part in text.split())
        except ValueError:
            raise ValueError(f"{QUOTA_ENV_VAR} is FILES BYTES (two whole numbers), not {text!r}") from None
        if files < 0 or size < 0:
            raise ValueError(f"{QUOTA_ENV_VAR}: numbers >= 0, not {text!r}")
        return cls(files, size)


_quota: list[Quota | None] = []


def session_quota() -> Quota | None:
    """This process's quota (from the environment, read once), or None: no bound."""
    if not _quota:
        text = os.environ.get(QUOTA_ENV_VAR)
        # A malformed value counts as a share of nothing: a served app must never write unbounded.
        try:
            _quota.append(Quota.parse(text) if text is not None else None)
        except ValueError:
            _quota.append(Quota(0, 0))
    return _quota[0]


def forget_session_quota() -> None:
    """Read the environment again at the next write (tests that set the variable)."""
    _quota.clear()
