"""An app served to a browser tab whose server has gone (killed, or its machine's network gone):
Textual's web driver reads on to the end of the pipe the server wrote the tab's keys into and the
app stayed for ever (issue 17). Its end of that pipe hanging up is its terminal going: the app ends
within a second (as on a terminal's hang-up, its worker processes with it: see
test_signals_and_storms.py's every-screen test, which covers that path)."""

from __future__ import annotations

import os
import subprocess
import sys
import time


def test_a_served_app_ends_when_its_server_goes(tmp_path):
    environment = {**os.environ, "TEXTUAL_DRIVER": "textual.drivers.web_driver:WebDriver",
                   "COLUMNS": "120", "ROWS": "40"}
    app = subprocess.Popen([sys.executable, "-m", "taxi_tui", "play", "--saves", str(tmp_path)],
                           stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                           env=environment, start_new_session=True)
    try:
        frame = b""
        deadline = time.monotonic() + 60
        while b"\x1b[?1049h" not in frame and time.monotonic() < deadline:  # the app is up
            read = os.read(app.stdout.fileno(), 65536)
            assert read, "the app ended before its first frame"
            frame += read
        app.stdin.close()  # all the server's end of the pipe does as the server goes
        app.stdout.close()
        gone = time.monotonic()
        while time.monotonic() - gone < 1.0 and app.poll() is None:
            time.sleep(0.02)
        assert app.poll() is not None, "the app still runs 1 s after its server went"
    finally:
        if app.poll() is None:
            os.killpg(app.pid, 9)
        app.wait()
