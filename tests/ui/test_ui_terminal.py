"""The real ``taxi-tui`` command in a terminal (tmux, else a bare pseudo-terminal).

``run_test`` cannot catch packaging mistakes (a missing console script, a stylesheet left out of the
package): this starts the installed command and reads what it draws.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from helpers import Pty

ANSI = re.compile(rb"\x1b\[[0-9;?<>=]*[ -/]*[@-~]|\x1b[()][A-Za-z0-9]|\x1b[=>]|\x1b\][^\x07]*\x07")


def taxi_tui_command() -> str:
    script = Path(sys.executable).with_name("taxi-tui")
    found = str(script) if script.exists() else shutil.which("taxi-tui")
    if not found:
        pytest.fail("the taxi-tui console script is not installed (pip install -e . or pip install .)")
    return found


def wait_until(read, condition, timeout: float = 15.0) -> str:
    deadline = time.monotonic() + timeout
    text = read()
    while not condition(text):
        assert time.monotonic() < deadline, f"timed out; the terminal shows:\n{text}"
        time.sleep(0.1)
        text = read()
    return text


@pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed")
def test_command_in_tmux_draws_the_grid_and_panels(tmp_path):
    command = taxi_tui_command()
    socket = f"taxi-tui-test-{os.getpid()}"
    tmux = ["tmux", "-L", socket]
    # COLUMNS and LINES (set by some test runners) would override the terminal's real size.
    line = (f"env -u COLUMNS -u LINES TERM=xterm-256color TAXI_TUI_SAVES={shlex.quote(str(tmp_path))} "
            f"{shlex.quote(command)} play --state 328 --seed 0; echo EXITED $?; sleep 5")
    subprocess.run([*tmux, "new-session", "-d", "-x", "120", "-y", "40", "-s", "t", line], check=True)
    try:
        def screen() -> str:
            return subprocess.run([*tmux, "capture-pane", "-p", "-t", "t"], capture_output=True, text=True).stdout

        text = wait_until(screen, lambda s: "State 328" in s and "Timesteps" in s and "Move" in s)
        for label in ("Timesteps", "Penalties", "Reward (total)", "Reward per move", "Wall bumps", "Last action",
                      "Q-values", "P[328]", "Driver", "Move"):
            assert label in text, label
        assert "┏" in text and "┃" in text and "┛" in text  # the frame and the walls
        for pad in ("R", "G", "Y", "B"):
            assert re.search(rf"[┃┆]{pad}\s", text), pad  # a pad letter at the corner of its cell
        assert "taxi" in text and "●" in text and "★" in text
        subprocess.run([*tmux, "send-keys", "-t", "t", "Down"], check=True)
        text = wait_until(screen, lambda s: "State 428" in s)
        assert re.search(r"Timesteps\s+1\b", text)
        subprocess.run([*tmux, "send-keys", "-t", "t", "q"], check=True)
        wait_until(screen, lambda s: "EXITED 0" in s)
    finally:
        subprocess.run([*tmux, "kill-server"], capture_output=True)


@pytest.mark.skipif(not hasattr(os, "openpty"), reason="no pseudo-terminals here")
def test_command_in_a_pty_draws_and_quits(tmp_path):
    with Pty([taxi_tui_command(), "play", "--state", "328", "--seed", "0"], tmp_path) as pty:
        def read() -> str:
            return ANSI.sub(b"", pty.read(0.05)).decode("utf-8", "replace")

        text = wait_until(read, lambda s: "Timesteps" in s and "State 328" in s and "┏" in s)
        assert "Penalties" in text and "P[328]" in text
        os.write(pty.master, b"q")
        pty.wait(timeout=15)
        assert pty.proc.returncode == 0
