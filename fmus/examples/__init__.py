"""Small FMUs for the master's own tests and benchmarks (not physics of the crane).

``lag``: a first-order lag y' = (u - y) / tau, stepped exactly (zero-order-hold input), the
trivial native FMU of the master-overhead benchmark; it can fail or turn NaN on purpose at a
set time, for the master's failure tests.  ``oscillator``: the two-mass oscillator of the
accuracy test.
"""

from __future__ import annotations

from pathlib import Path

from components.variables import Variable, table

from ..registry import NativeSpec

HERE = Path(__file__).resolve().parent

LAG_VARIABLES = table(
    Variable("tau", "parameter", unit="s", start=0.1, description="time constant"),
    Variable("y0", "parameter", start=0.0, description="initial output"),
    Variable("fail_at", "parameter", unit="s", start=-1.0, description="doStep returns Error from this time on (< 0: never)"),
    Variable("nan_at", "parameter", unit="s", start=-1.0, description="the output is NaN from this time on (< 0: never)"),
    Variable("u", "input", start=0.0, description="input"),
    Variable("y", "output", depends_on=(), description="lagged output"),
)

LAG = NativeSpec("lag", "First-order lag (exact step), for master tests and benchmarks", "fmus.examples", (str(HERE / "lag.c"),))
VARIABLES = LAG_VARIABLES
