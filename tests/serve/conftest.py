"""The ``classroom`` fixture: a ``taxi-tui serve`` per test, stopped at the end, leaving no app."""

from __future__ import annotations

import os
import socket
import subprocess
import sys

import pytest
from served import CODE, Classroom, alive, free_port, wait_until


@pytest.fixture
def classroom(tmp_path):
    """Start a classroom: ``classroom(*serve_args, command=[...])``; every one is stopped at the end,
    and none may leave an app process behind."""
    started: list[Classroom] = []

    def start(*options: str, command: tuple[str, ...] = ("play",), code: str | None = CODE,
              env: dict[str, str] | None = None) -> Classroom:
        port = free_port()
        saves, cwd = tmp_path / "saves", tmp_path / "cwd"
        cwd.mkdir(exist_ok=True)
        argv = [sys.executable, "-m", "taxi_tui", "serve", "--port", str(port), "--saves", str(saves), *options]
        if code:
            argv += ["--code", code]
        env = {**os.environ, "PYTHONUNBUFFERED": "1", **(env or {})}
        process = subprocess.Popen([*argv, *command], cwd=cwd, env=env, stdout=subprocess.PIPE,
                                   stderr=subprocess.PIPE, text=True)
        room = Classroom(process, port, code, saves, cwd)
        started.append(room)

        def listening() -> bool:
            if process.poll() is not None:
                raise AssertionError(f"serve ended: {process.stderr.read()}")
            with socket.socket() as probe:
                return probe.connect_ex(("127.0.0.1", port)) == 0

        wait_until(listening, 30, "the server to listen")
        # Three lines, four with a code; the last says how to stop it.
        while not room.banner or "stops the server" not in room.banner[-1]:
            line = process.stdout.readline()
            if not line:
                raise AssertionError(f"serve ended: {process.stderr.read()}")
            room.banner.append(line.strip())
        return room

    yield start
    for room in started:
        kids = room.app_processes() if room.process.poll() is None else []
        room.stop()
        wait_until(lambda: not any(map(alive, kids)), 15, "the app processes to end with the server")
