"""The shape the code keeps: no import cycles (function-local imports included), short functions,
and no colour written into a screen or a widget (colours come from the theme)."""

from __future__ import annotations

import ast
import re
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "taxi_tui"
#: The compiled inner loop is one function on purpose: numba compiles it as a whole.
LONG_ALLOWED = {("engine/rl/kernel.py", "run_episodes")}
MAX_FUNCTION_LINES = 60


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path) -> set[str]:
    """The package's own modules that ``path`` imports anywhere in it (TYPE_CHECKING blocks aside)."""
    tree = ast.parse(path.read_text())
    skipped = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
               for child in node.body for n in ast.walk(child)}
    found = set()
    for node in ast.walk(tree):
        if id(node) in skipped:
            continue
        if isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            found.add(node.module)
            found |= {f"{node.module}.{alias.name}" for alias in node.names}
    return {name for name in found if name.startswith("taxi_tui")}


def graph() -> dict[str, set[str]]:
    modules = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    return {name: {m for m in imports_of(path) if m in modules and m != name} for name, path in modules.items()}


def test_no_import_cycles():
    edges = graph()
    # Importing a module imports its package first: a package's __init__ counts as its parent.
    for name in list(edges):
        parent = name.rpartition(".")[0]
        if parent in edges and parent != "taxi_tui":
            edges[name].add(parent)
    state: dict[str, int] = {}
    path: list[str] = []

    def visit(node: str) -> None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(edges[node]):
            if state.get(nxt) == 1:
                cycle = path[path.index(nxt):] + [nxt]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if nxt not in state:
                visit(nxt)
        path.pop()
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node)


def test_no_function_is_longer_than_sixty_lines():
    long = []
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                length = node.end_lineno - node.lineno + 1
                if length > MAX_FUNCTION_LINES and (rel, node.name) not in LONG_ALLOWED:
                    long.append(f"{rel}:{node.lineno} {node.name} ({length} lines)")
    assert not long, long


def test_screens_and_widgets_hold_no_hex_colours():
    found = []
    for folder in ("screens", "widgets"):
        for path in (PACKAGE / folder).rglob("*.py"):
            for number, line in enumerate(path.read_text().splitlines(), 1):
                if re.search(r"#[0-9a-fA-F]{6}\b|#[0-9a-fA-F]{3}\b", line):
                    found.append(f"{path.relative_to(PACKAGE)}:{number}")
    assert not found, found


def test_the_engine_top_level_holds_at_most_a_dozen_modules():
    top = [p.name for p in (PACKAGE / "engine").glob("*.py") if p.name != "__init__.py"]
    assert len(top) <= 12, sorted(top)


def test_the_engine_holds_no_process_probes_and_test_helpers_import_no_cli_module():
    """The benchmark's /proc and websocket probes live in taxi_tui.probes, which the tests' helpers share."""
    assert not (PACKAGE / "engine" / "procfs.py").exists()
    helpers = [p for p in (PACKAGE.parent / "tests").rglob("*.py") if not p.name.startswith("test_")]
    users = [p.name for p in helpers if re.search(r"^\s*(from|import) taxi_tui\.cli", p.read_text(), re.M)]
    assert not users, users


MAX_SCREEN_LINES = 400
MAX_CLASS_LINES = 300


def test_nothing_uses_textuals_private_api():
    found = []
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        for number, line in enumerate(path.read_text().splitlines(), 1):
            if "._bindings" in line or re.search(r"\bfrom textual\._|\bimport textual\._", line):
                found.append(f"{rel}:{number}")
    assert not found, found


def test_no_screen_module_is_over_400_lines_and_no_class_over_300():
    long = []
    for path in PACKAGE.rglob("*.py"):
        rel = path.relative_to(PACKAGE).as_posix()
        text = path.read_text()
        if rel.startswith("screens/") and len(text.splitlines()) > MAX_SCREEN_LINES:
            long.append(f"{rel} ({len(text.splitlines())} lines)")
        for node in ast.walk(ast.parse(text)):
            if isinstance(node, ast.ClassDef) and node.end_lineno - node.lineno + 1 > MAX_CLASS_LINES:
                long.append(f"{rel}:{node.lineno} class {node.name} ({node.end_lineno - node.lineno + 1} lines)")
    assert not long, long
