"""The classroom's log: one short line per event, at most a few a second, never the join code.

textual-serve logs through rich with tracebacks and their locals: each malformed request cost
~52 lines and enough CPU that a few clients sending garbage slowed every page of the class. Here
an error is its type and first line, lines beyond ``PER_SECOND`` in a second are counted and the
count said once, and the code is cut out of every address before it is written.
"""

from __future__ import annotations

import contextlib
import logging
import re
import sys
import time
from collections.abc import Callable, Iterator
from typing import TextIO

from aiohttp.abc import AbstractAccessLogger
from aiohttp.web import BaseRequest, StreamResponse

from taxi_tui.engine.errors import printable

#: Lines a second the log writes before it only counts.
PER_SECOND = 20
#: Characters of a line beyond which it is cut (an error's text can hold a whole request).
LONGEST = 200
#: ``code=...`` in an address (the page's own and the Referer of everything it loads).
#: The key a handler sets on a request whose line it has written itself.
SAID = "taxi_tui_logged"
CODE_IN_URL = re.compile(r"(\b(?:code|teacher)=)[^&\s\"#;]*")


def redact(text: str) -> str:
    """``text`` with every ``code=`` and ``teacher=`` value in it replaced (a wrong guess may be
    near the right one)."""
    return CODE_IN_URL.sub(r"\1<hidden>", text)


class OneLine(logging.Formatter):
    """A record as one line: the time, the message, and for an error its type and first line (no
    traceback: it says nothing a teacher can act on, and writing it cost the class its server)."""

    def __init__(self) -> None:
        super().__init__("%(asctime)s %(message)s", datefmt="%H:%M:%S")

    def format(self, record: logging.LogRecord) -> str:
        text = redact(printable(record.getMessage()))
        if record.exc_info and record.exc_info[1] is not None:
            error = record.exc_info[1]
            # aiohttp's protocol errors keep their words in .message (str() starts "400, message:").
            said = str(getattr(error, "message", "") or error).strip().splitlines()
            first = said[0].strip() if said else ""
            text += f" ({type(error).__name__}{': ' + printable(first) if first else ''})"
        line = f"{self.formatTime(record, self.datefmt)} {text}"
        return line if len(line) <= LONGEST else line[:LONGEST - 1] + "…"


class RateLimited(logging.StreamHandler):
    """Writes at most ``per_second`` lines a second; the rest are counted, and the count is written
    when the second is over (by :meth:`tick`, which the server calls every second, or the next line).
    """

    def __init__(self, stream: TextIO | None = None, per_second: int = PER_SECOND,
                 clock: Callable[[], float] = time.monotonic) -> None:
        super().__init__(stream if stream is not None else sys.stderr)
        self.setFormatter(OneLine())
        self.per_second = per_second
        self.clock = clock
        self.second = clock()
        self.written = 0
        self.left_out = 0

    def emit(self, record: logging.LogRecord) -> None:
        self._new_second()
        if self.written >= self.per_second:
            self.left_out += 1
            return
        self.written += 1
        super().emit(record)

    def tick(self) -> None:
        """Write the count of the lines left out, once their second is over."""
        with self.lock:  # type: ignore[union-attr] - a StreamHandler always has its lock
            self._new_second()

    def close(self) -> None:
        with self.lock:  # type: ignore[union-attr]
            self._say_left_out()
        super().close()

    def _new_second(self) -> None:
        now = self.clock()
        if now - self.second >= 1.0:
            self._say_left_out()
            self.second, self.written = now, 0

    def _say_left_out(self) -> None:
        if self.left_out:
            super().emit(logging.LogRecord("taxi-tui-serve", logging.WARNING, __file__, 0,
                                           "... and %d more lines like these, left out", (self.left_out,), None))
            self.left_out = 0


class AccessLog(AbstractAccessLogger):
    """One line per request: who, what (the code cut out), the answer and how long it took."""

    def log(self, request: BaseRequest, response: StreamResponse, time: float) -> None:
        # A request refused by the guard, or one that did not parse (aiohttp's own line says why),
        # has had its line.
        if request.method == "UNKNOWN" or request.get(SAID):
            return
        self.logger.info('%s "%s %s" %s %.0f ms', request.remote, request.method,
                         redact(request.path_qs), response.status, 1000 * time)


#: The loggers the server writes through: aiohttp's (its access log and its protocol errors),
#: textual-serve's and this package's.
LOGGERS = ("aiohttp", "textual-serve", "taxi-tui-serve")


@contextlib.contextmanager
def classroom_log(stream: TextIO | None = None) -> Iterator[RateLimited]:
    """Send the server's loggers through one rate-limited handler while the server runs (and give
    them back as they were after: the command can run inside another program, such as the tests)."""
    handler = RateLimited(stream)
    kept = [(logger, logger.handlers[:], logger.propagate, logger.level)
            for logger in map(logging.getLogger, LOGGERS)]
    for logger, *_ in kept:
        logger.handlers, logger.propagate = [handler], False
        logger.setLevel(logging.INFO)
    try:
        yield handler
    finally:
        handler.close()
        for logger, handlers, propagate, level in kept:
            logger.handlers, logger.propagate = handlers, propagate
            logger.setLevel(level)
