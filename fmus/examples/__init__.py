"""Small FMUs for the master's own tests and benchmarks (not physics of the crane).

``lag``: a first-order lag y' = (u - y) / tau, stepped exactly (zero-order-hold input), the
trivial native FMU of the master-overhead benchmark.
"""

from __future__ import annotations

from pathlib import Path

from components.variables import Variable, table

from ..registry import NativeSpec

HERE = Path(__file__).resolve().parent

LAG_VARIABLES = table(
    Variable("tau", "parameter", unit="s", start=0.1, description="time constant"),
    Variable("y0", "parameter", start=0.0, description="initial output"),
    Variable("u", "input", start=0.0, description="input"),
    Variable("y", "output", depends_on=(), description="lagged output"),
)

LAG = NativeSpec("lag", "First-order lag (exact step), for master tests and benchmarks", "fmus.examples", (str(HERE / "lag.c"),))
VARIABLES = LAG_VARIABLES
