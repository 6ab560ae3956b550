"""The project's own errors: one line each, shown to the user as they are."""


import signal

def ending_signals() -> tuple[int, ...]:
    """Signals that end a program as Ctrl-C does: a kill, and the terminal going away (unless it is
    ignored, as under ``nohup``: then it stays ignored)."""
    return tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP")
                 if hasattr(signal, name) and signal.getsignal(getattr(signal, name)) is not signal.SIG_IGN)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP (the terminal closed), raised where the program is, so every ``finally``
    runs as for Ctrl-C (the command line prints one line and exits 128 + the signal: 143, 129)."""

    def __init__(self, signum: int = 15) -> None:
        super().__init__(signum)
        self.signum = signum


class TaxiTuiError(Exception):
    """Base of every error meant for the user: its message is one readable line."""


class EnvError(TaxiTuiError):
    """An environment id or argument that cannot be used."""


class SaveError(TaxiTuiError):
    """A Q-table file that cannot be read or does not fit."""


class ReplayError(TaxiTuiError):
    """A replay file that cannot be read or does not fit."""


def printable(text: object) -> str:
    """``text`` on one line with control characters escaped (``\\x1b``, ``\\n``), so a file name or a
    field from a file can never move the cursor, retitle the terminal or start a new line."""
    return "".join(c if c.isprintable() or c == " " else _escape(c) for c in str(text))


def _escape(char: str) -> str:
    return repr(char)[1:-1] if char not in "'\"" else char
