"""Each physics default is written once (DESIGN 8), and the results writer does not import the
runner that calls it."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: (literal, the one module that may write it): Jendel's coefficients and hardness, Braghin's
#: limit, the reference load, the wheel's geometry and material (DESIGN 8.4).
DEFAULTS = [
    (r"35e-4", "components/wear/archard.py"),
    (r"350e-4", "components/wear/archard.py"),
    (r"2\.55e9", "components/wear/archard.py"),
    (r"UPDATE_LIMIT = ", "components/wear/profile.py"),
    (r"68(?:\.0)?e3|68000", "components/contact/geometry.py"),
    (r"2\.1e11", "components/crane_params.py"),
    (r"\b0\.060\b", "components/crane_params.py"),
]


def _python_sources():
    for package in ("components", "orchestrator", "fmus"):
        yield from sorted((ROOT / package).rglob("*.py"))


@pytest.mark.parametrize("literal, home", DEFAULTS)
def test_a_default_is_written_in_one_module(literal, home):
    code = re.compile(literal)
    found = []
    for path in _python_sources():
        for number, line in enumerate(path.read_text().splitlines(), 1):
            text = line.split("#", 1)[0]
            if code.search(text) and '"""' not in text and "description=" not in text:
                found.append(f"{path.relative_to(ROOT)}:{number}")
    assert found and all(f.startswith(home + ":") for f in found), found


def test_the_wear_kernel_reads_braghins_limit_from_the_generated_header():
    c = (ROOT / "components" / "native" / "wear.c").read_text()
    assert re.search(r"#define UPDATE_LIMIT CW_CONST_UPDATE_LIMIT\b", c)
    from components.wear import C_CONSTANTS
    from components.wear.profile import UPDATE_LIMIT
    from fmus.registry import spec

    from components.variables import EVENT_TOLERANCE

    assert spec("wear").constants() == {"UPDATE_LIMIT": UPDATE_LIMIT, "EVENT_TOLERANCE": EVENT_TOLERANCE} == C_CONSTANTS


def test_motion_and_wear_kernels_read_the_one_event_tolerance():
    """Phase starts and the end of the warm-up compare with the tolerance of components.variables."""
    from components.variables import EVENT_TOLERANCE
    from fmus.registry import spec

    for name in ("motion", "wear"):
        assert spec(name).constants()["EVENT_TOLERANCE"] == EVENT_TOLERANCE
        assert "CW_CONST_EVENT_TOLERANCE" in (ROOT / "components" / "native" / f"{name}.c").read_text()


def test_the_results_writer_does_not_import_the_runner():
    code = "import sys, orchestrator.results; sys.exit('orchestrator.runner' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code], cwd=ROOT).returncode == 0


def _imports(path: Path, package: str) -> set[str]:
    """The orchestrator modules a file imports, at module level or inside functions (not under
    ``if TYPE_CHECKING``), as dotted names."""
    import ast

    tree = ast.parse(path.read_text())
    typing_only = {id(n) for node in ast.walk(tree) if isinstance(node, ast.If)
                   and getattr(node.test, "id", getattr(node.test, "attr", "")) == "TYPE_CHECKING"
                   for n in ast.walk(node)}
    here = package.split(".")  # the package the file's relative imports start from
    found = set()
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.ImportFrom):
            base = here[: len(here) - (node.level - 1)] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            names = [mod] if node.module else [f"{mod}.{a.name}" for a in node.names]
            found.update(n for n in names if n.startswith("orchestrator"))
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("orchestrator"))
    return found


def _graph() -> dict[str, set[str]]:
    graph = {}
    for path in (ROOT / "orchestrator").rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("")
        name = ".".join(rel.parts[:-1] if rel.name == "__init__" else rel.parts)
        package = name if rel.name == "__init__" else name.rsplit(".", 1)[0]
        graph[name] = _imports(path, package)
    return graph


def test_the_engine_imports_nothing_of_the_wear_study():
    """orchestrator.engine (master, system, SSP, recorder, native loop) serves any FMU: none of
    its modules imports an orchestrator module outside it (issue 20)."""
    graph = _graph()
    for name, deps in graph.items():
        if name.startswith("orchestrator.engine"):
            outside = {d for d in deps if not d.startswith("orchestrator.engine")}
            assert not outside, f"{name} imports {sorted(outside)}"


def test_orchestrator_imports_have_no_cycle():
    """No import circle among orchestrator's modules, lazy imports inside functions counted."""
    graph = _graph()
    modules = set(graph)

    def resolve(dep: str) -> str | None:
        while dep and dep not in modules:
            dep = dep.rpartition(".")[0]
        return dep or None

    edges = {m: {r for d in deps if (r := resolve(d)) and r != m and not m.startswith(r + ".")} for m, deps in graph.items()}
    state: dict[str, int] = {}

    def visit(m: str, path: list[str]) -> None:
        state[m] = 1
        for d in sorted(edges.get(m, ())):
            if state.get(d) == 1:
                raise AssertionError("import cycle: " + " -> ".join(path[path.index(d):] + [m, d]) if d in path
                                     else f"import cycle through {m} -> {d}")
            if d not in state:
                visit(d, path + [m])
        state[m] = 2

    for m in sorted(edges):
        if m not in state:
            visit(m, [])
