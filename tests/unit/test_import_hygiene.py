"""The engine never pulls in the UI, and numba only when the bulk trainer runs."""

import subprocess
import sys
from pathlib import Path

import pytest

ENGINE = Path(__file__).resolve().parents[2] / "taxi_tui" / "engine"


def imported_after(code: str) -> set[str]:
    out = subprocess.run(
        [sys.executable, "-c", f"{code}\nimport sys\nprint(' '.join(sorted(sys.modules)))"],
        capture_output=True, text=True, check=True,
    )
    return set(out.stdout.split())


#: Every engine module but those that exist to run numba (the planners' kernel gets numba from ``kernel``).
PURE = sorted(
    ".".join(p.relative_to(ENGINE).with_suffix("").parts)
    for p in ENGINE.rglob("*.py") if p.stem not in ("__init__", "kernel", "planning_kernel", "bulk")
)


@pytest.mark.parametrize(
    "code",
    ["import taxi_tui.engine", "import " + ", ".join(f"taxi_tui.engine.{name}" for name in PURE)],
    ids=["package", "every-module"],
)
def test_engine_imports_neither_ui_nor_numba(code):
    modules = imported_after(code)
    assert "textual" not in modules
    assert "rich" not in modules
    assert "numba" not in modules


def test_no_engine_source_imports_textual_or_rich():
    for path in ENGINE.rglob("*.py"):
        for line in path.read_text().splitlines():
            stripped = line.strip()
            assert not stripped.startswith(("import textual", "from textual", "import rich", "from rich")), path


def test_only_the_kernel_imports_numba():
    users = [p.name for p in ENGINE.rglob("*.py") if "import numba" in p.read_text()]
    assert users == ["kernel.py"]


def test_cli_help_does_not_import_numba_or_textual():
    modules = imported_after("from taxi_tui.cli.parser import build_parser\nbuild_parser()")
    assert "numba" not in modules
    assert "textual" not in modules


def test_play_reads_its_options_without_numpy_or_gymnasium(tmp_path):
    # The default Taxi with no table to pick: the app's first frame comes before either is loaded.
    modules = imported_after(
        "from taxi_tui.cli.parser import build_parser\nfrom taxi_tui.cli.play import settings_from_args\n"
        f"settings_from_args(build_parser('play').parse_args(['play', '--state', '328', '--saves', {str(tmp_path)!r}]))"
    )
    assert "numpy" not in modules
    assert "gymnasium" not in modules
