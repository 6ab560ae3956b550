"""numba's cache needs a writable folder: the package's own, or the user's cache when read-only."""

import os
import subprocess
import sys

PROBE = """
import os
real_access = os.access
os.access = lambda path, mode, **kw: False if str(path).endswith(("engine", "rl")) else real_access(path, mode, **kw)
import taxi_tui.engine.rl.kernel
print(os.environ["NUMBA_CACHE_DIR"])
"""


def test_read_only_package_caches_in_the_users_cache(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == str(tmp_path / "taxi-tui" / "numba")


def test_an_explicit_cache_dir_is_respected(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "mine")}
    out = subprocess.run([sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == str(tmp_path / "mine")
