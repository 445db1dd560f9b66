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
