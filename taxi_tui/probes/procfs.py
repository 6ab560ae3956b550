"""What Linux's /proc says of processes: their children, whether they live, their memory.

For ``bench --serve`` and for the tests that check nothing is left behind (sessions, pool workers):
no dependency, and nothing outside /proc is read.
"""

from __future__ import annotations

import os
from pathlib import Path


def _stat(pid: int | str) -> list[str]:
    """The fields of ``/proc/PID/stat`` after the command name (state first, then the parent).

    Raises:
        OSError: when there is no such process.
    """
    return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()


def alive(pid: int) -> bool:
    """Whether ``pid`` is a live process (a zombie is not)."""
    try:
        return _stat(pid)[0] != "Z"
    except OSError:
        return False


def children_of(pid: int) -> list[int]:
    """The live processes whose parent is ``pid``."""
    found = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                fields = _stat(entry)
            except OSError:
                continue
            if int(fields[1]) == pid and fields[0] != "Z":
                found.append(int(entry))
    return found


def served_apps(server: int) -> list[int]:
    """The tab apps of the classroom server ``server``: those its fork server made, and any it
    started itself (the fork server is not one)."""
    apps = []
    for pid in children_of(server):
        if is_zygote(pid):
            apps += children_of(pid)
        else:
            apps.append(pid)
    return apps


def is_zygote(pid: int) -> bool:
    """Whether ``pid`` is a classroom's fork server (:mod:`taxi_tui.classroom.zygote`)."""
    try:
        return b"taxi_tui.classroom.zygote" in Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
    except OSError:
        return False


def cpu_seconds(pid: int) -> float:
    """The CPU ``pid`` has used (user and system), in seconds; 0 when there is no such process."""
    try:
        fields = _stat(pid)
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def memory_kb(pid: int) -> tuple[int, int]:
    """(RSS, PSS) of ``pid`` in kB; PSS is 0 where the kernel does not say."""
    rss = pss = 0
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1])
        for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
            if line.startswith("Pss:"):
                pss = int(line.split()[1])
    except OSError:
        pass
    return rss, pss
