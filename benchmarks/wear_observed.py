"""Cost of observing the wear FMU's outputs every step, as other masters' observers do.

One double cycle of the paper crane (six instances, H = 5 ms, strip method) run twice by the
native loop: recording one crane signal, and recording besides every wear output of both
wheels each step (depth_profile, wheel_dr_new, depth_max_cell, volume_lost,
out_of_roundness), then each output alone.  The wear FMU computes them once per step when
first asked, whatever the number of reads: the profile update and volume_lost from the
column sums (cheap), depth_max_cell and out_of_roundness by passes over the worn columns of
the grid.  Prints ``wear outputs observed every step: X times the wall time`` last.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from components.crane import crane_parameters  # noqa: E402
from components.motion import schedule  # noqa: E402
from components.variables import TREAD_POINTS  # noqa: E402
from fmus.build import build_all  # noqa: E402
from orchestrator.crane_system import crane_system  # noqa: E402
from orchestrator.engine.master import simulate  # noqa: E402

H = 0.005
WEAR_SCALARS = ("depth_max_cell", "volume_lost", "out_of_roundness")
WEAR_ARRAYS = ("depth_profile", "wheel_dr_new")


def wear_signals(wheel: str, outputs=WEAR_SCALARS + WEAR_ARRAYS) -> list[str]:
    name = f"wear_{wheel}"
    return ([f"{name}.{v}" for v in outputs if v in WEAR_SCALARS]
            + [f"{name}.{a}[{k}]" for a in outputs if a in WEAR_ARRAYS for k in range(TREAD_POINTS)])


def wall_time(record: list[str]) -> float:
    stop = np.ceil(schedule(n_cycles=1).duration / H) * H
    system = crane_system({"n_cycles": 1}, crane_parameters(), {"front": {}, "rear": {}},
                          {"front": {"method": 1}, "rear": {"method": 1}}, stop=stop, step=H, record=record)
    return min(simulate(system).wall_time for _ in range(3))


def main() -> None:
    build_all()
    plain = ["crane.V_front"]
    observed = plain + wear_signals("front") + wear_signals("rear")
    wall_time(plain)  # warm up: extraction, library loads
    t_plain, t_observed = wall_time(plain), wall_time(observed)
    print(f"double cycle: {t_plain:.3f} s recording 1 signal, {t_observed:.3f} s recording {len(observed)}")
    for output in WEAR_SCALARS + WEAR_ARRAYS:
        alone = wall_time(plain + wear_signals("front", (output,)) + wear_signals("rear", (output,)))
        print(f"  {output} observed every step: {alone / t_plain:.2f} times")
    print(f"wear outputs observed every step: {t_observed / t_plain:.2f} times the wall time")


if __name__ == "__main__":
    main()
