"""What the tests share: the standard terminal size, bounded waiting, a fake clock, the command line
run in this process, and a command in a pseudo-terminal.

Imported as ``from helpers import ...`` (pytest puts ``tests/`` on the path for its conftest).
"""

from __future__ import annotations

import os
import select
import subprocess
import time
from pathlib import Path
from typing import Callable

#: The terminal size of the Pilot tests and snapshots (the app's comfortable size).
SIZE = (120, 40)


async def wait_for(pilot, condition: Callable[[], bool], what: str, timeout: float = 10.0) -> None:
    """Return once ``condition()`` holds; fail, saying ``what`` was awaited, after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, f"timed out after {timeout:g} s waiting for {what}"
        await pilot.pause(0.02)


class FakeClock:
    """A clock the tests move by hand: give it to a playback screen, then ``advance`` and ``tick``."""

    def __init__(self, now: float = 1000.0) -> None:
        self.now = now

    def __call__(self) -> float:
        return self.now

    def advance(self, seconds: float) -> None:
        self.now += seconds


def viewer_app(replay, check, saves, speed: float = 5.0):
    """The app with the replay viewer as its first screen, as ``taxi-tui replay PATH`` starts it."""
    from taxi_tui.app import TaxiApp
    from taxi_tui.settings import ReplaySettings

    return TaxiApp(ReplaySettings(saves=saves, replay=replay, check=check, speed=speed))


def wait_for_handler(pid: int, signum: int, timeout: float = 60.0) -> None:
    """Return once process ``pid`` handles ``signum`` itself (``SigCgt`` in /proc: the command
    line sets its handlers just before the command runs), so a signal sent next meets the program,
    not an interpreter still starting; where there is no /proc, after two seconds."""
    status = Path(f"/proc/{pid}/status")
    if not status.exists():
        time.sleep(2)
        return
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            caught = next(line for line in status.read_text().splitlines() if line.startswith("SigCgt:"))
        except (OSError, StopIteration):
            return  # it has ended: what the caller checks next says how
        if int(caught.split()[1], 16) >> (signum - 1) & 1:
            return
        time.sleep(0.05)
    raise AssertionError(f"process {pid} did not handle signal {signum} within {timeout:g} s")


def run_cli(capsys, *args) -> subprocess.CompletedProcess:
    """``taxi-tui ARGS`` in this process, as ``python -m taxi_tui`` runs it (``sys.exit(main())``):
    its exit code, stdout and stderr. A new interpreter costs a second or more; tests of what only
    a real process shows (its own exit status, a pipe, a signal) start one instead."""
    from taxi_tui.__main__ import main

    argv = [str(a) for a in args]
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse's errors and --help
        code = exc.code
    out = capsys.readouterr()
    return subprocess.CompletedProcess(["taxi-tui", *argv], code, out.out, out.err)


class Pty:
    """``argv`` in a pseudo-terminal of ``size`` (columns, rows), as a terminal runs it, in a session
    of its own; :meth:`read` gathers what it has written so far. Close it (or use ``with``).

    Args:
        saves: the saves folder it gets (``TAXI_TUI_SAVES``).
    """

    def __init__(self, argv: list[str], saves: Path, size: tuple[int, int] = SIZE) -> None:
        import fcntl
        import struct
        import termios

        self.master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", size[1], size[0], 0, 0))
        # COLUMNS and LINES (set by some test runners) would override the terminal's real size.
        env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
        env.update(TERM="xterm-256color", TAXI_TUI_SAVES=str(saves))
        self.proc = subprocess.Popen(argv, stdin=slave, stdout=slave, stderr=slave, env=env, start_new_session=True)
        os.close(slave)
        self.seen = bytearray()

    def read(self, wait: float = 0.1) -> bytes:
        """Everything written so far, after reading what comes within ``wait`` seconds of each chunk."""
        while select.select([self.master], [], [], wait)[0]:
            try:
                chunk = os.read(self.master, 65536)
            except OSError:
                break
            if not chunk:
                break
            self.seen.extend(chunk)
        return bytes(self.seen)

    def wait(self, timeout: float) -> int:
        """The exit code, once the command ends within ``timeout`` seconds, reading what it writes
        meanwhile: a terminal nobody reads fills up, and a program writing to it then blocks."""
        deadline = time.monotonic() + timeout
        while self.proc.poll() is None:
            if time.monotonic() > deadline:
                raise subprocess.TimeoutExpired(self.proc.args, timeout)
            self.read(0.05)
        return self.proc.returncode

    def hang_up(self) -> None:
        """Close the terminal's end, as a closed window or a dropped ssh connection does."""
        if self.master >= 0:
            os.close(self.master)
            self.master = -1

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.hang_up()

    def __enter__(self) -> "Pty":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
