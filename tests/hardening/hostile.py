"""What the hardening tests share: hostile strings, files written as a hostile sender would, and
the CLI run in this process (its exit code, stdout and stderr; a traceback fails the test by
itself). (Not in conftest.py: two test folders' ``from conftest import`` would meet in one module.)"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from taxi_tui.__main__ import main

#: Text a file or a name might carry to do more than be shown: Textual and Rich markup (an action
#: on click, a lone closing tag that crashed the parser), terminal escapes (retitle, clear, a C1
#: CSI), a right-to-left override, a newline.
HOSTILE = {
    "click": "[@click=app.screenshot('x.svg','/tmp')]CLICKME[/]",
    "close-tag": "[/]",
    "bold": "[b]bold[/b]",
    "link": "[link=file:///etc/passwd]x[/link]",
    "retitle": "\x1b]0;pwned\x07",
    "clear": "\x1b[2J\x1b[H",
    "c1-csi": "\x9b31m",
    "rtl": "\u202eevil",
    "newline": "one\ntwo",
}


def packed(names: list[str], limit: int = 64) -> dict[str, str]:
    """The hostile texts of ``names`` joined, in order, into as few texts of at most ``limit``
    characters as they fit in (a file's text fields hold 64), each named by its parts
    (``"click+close-tag"``): one app then checks several at once, and a screen of each costs once."""
    groups: list[list[str]] = []
    for name in names:
        if groups and len("".join(HOSTILE[n] for n in groups[-1])) + len(HOSTILE[name]) <= limit:
            groups[-1].append(name)
        else:
            groups.append([name])
    return {"+".join(group): "".join(HOSTILE[n] for n in group) for group in groups}


#: A control character: C0 but newline and tab, DEL and C1, and the right-to-left override.
CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f\u202e]")


def no_control(text: str) -> bool:
    """Whether ``text`` holds no control character (what reaches a terminal must not); a regular
    expression, as a screen's whole SVG is searched (a loop over its characters took 0.4 s)."""
    return CONTROL.search(text) is None


def run_cli(capsys, *args: str) -> tuple[int, str, str]:
    """``taxi-tui ARGS`` in this process: (exit code, stdout, stderr)."""
    try:
        code = main([str(a) for a in args])
    except SystemExit as exc:  # argparse's errors
        code = exc.code
    out = capsys.readouterr()
    return code, out.out, out.err


def one_line_error(code: int, err: str) -> bool:
    """The CLI's promise for bad input: exit 2, one line on stderr, no traceback."""
    lines = [line for line in err.splitlines() if line.strip()]
    return code == 2 and len(lines) == 1 and "Traceback" not in err and no_control(err)


def write_replay(path: Path, data: dict) -> Path:
    path.write_text(json.dumps(data), encoding="utf-8")
    return path


def write_table(path: Path, q: np.ndarray, meta: dict | str) -> Path:
    """A Q-table file written by hand (``meta`` as it is, or its JSON text; not checked), as a
    hostile sender would."""
    with open(path, "wb") as f:
        np.savez(f, q=q, meta=np.array(meta if isinstance(meta, str) else json.dumps(meta)))
    return path
