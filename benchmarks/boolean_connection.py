"""Cost of the contact's Boolean ``gross_slip`` connection to the wear FMUs.

The study's chunk system (orchestrator.runner.chunk_specs: six instances, the paper crane's
double cycle at H = 5 ms) run with and without its two ``contact_w.gross_slip -> wear_w.gross_slip``
connections in the master's native loop (which carries FMI 2 Booleans through a C int buffer),
and, for scale, the first seconds of crane time on fmpy's general loop, where any Boolean
connection used to send the whole system.  Prints ``double cycle native: X s with gross_slip,
Y s without`` (medians of 5) and ``general loop: Z s per double cycle (extrapolated)``.
"""

from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from fmus.build import build_all  # noqa: E402
from orchestrator.engine.master import Master  # noqa: E402
from orchestrator.runner import WheelState, chunk_specs  # noqa: E402
from orchestrator.study import parse_study  # noqa: E402

GENERAL_SECONDS = 2.0  # crane time on the general loop


def _system() -> dict:
    study = parse_study({"study": {"iterations": 1, "cycles_per_iteration": 1, "chunks": 1, "workers": 0},
                         "motion": {"mode": "double"}, "wear": {"method": "strip"}})
    states = {w: WheelState(np.zeros(61), np.zeros(61)) for w in ("front", "rear")}
    system = chunk_specs(study, "update", 0, states, Path(tempfile.mkdtemp(prefix="cranewear-bench-")), False)[0].system
    for inst in system["instances"].values():
        inst["parameters"].pop("output_path", None)
    return system


def _run(system: dict, general: bool = False, stop: float | None = None) -> float:
    m = Master(system)
    if general:
        m._fast_path_ok = lambda: False
    try:
        m.initialize()
        t0 = time.perf_counter()
        m.run(stop=stop)
        return time.perf_counter() - t0
    finally:
        m.free()


def main() -> None:
    build_all()
    system = _system()
    without = {**system, "connections": [c for c in system["connections"] if not c["src"].endswith(".gross_slip")]}
    assert len(without["connections"]) == len(system["connections"]) - 2
    with_b = statistics.median(_run(system) for _ in range(5))
    without_b = statistics.median(_run(without) for _ in range(5))
    print(f"double cycle native: {with_b:.3f} s with gross_slip, {without_b:.3f} s without")
    stop = round(GENERAL_SECONDS / system["step"]) * system["step"]
    general = _run(system, general=True, stop=stop) * system["stop"] / stop
    print(f"general loop: {general:.1f} s per double cycle (extrapolated from {stop:g} s of crane time)")


if __name__ == "__main__":
    main()
