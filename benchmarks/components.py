"""Cost of one doStep of each FMU, inside the co-simulation of the paper crane's double cycle.

The master's native loop times every doStep (clock_gettime around the FMU's own fmi2DoStep,
so master overhead is excluded) at H = 5 ms over one FEM 9.851 double cycle of the paper
crane with all six instances.  Medians: over all steps for motion and crane, over the steps in
which the crane moves for contact and wear (inverse creep and wear stamping included; at
standstill they do almost nothing).  Prints one line per FMU, ``doStep <fmu>: X us``, and
``doStep wear fine: Y us`` for cells of 0.5 x 0.5 mm, and ``doStep contact worn: Z us`` with
both wheels on the worn profile that the paper study (studies/paper.toml, N = 100 with profile
update) hands to its second iteration, kept in ``benchmarks/data/worn_profile_iteration2.csv``
(the median again over moving steps; the normal-contact table's nodes, solved when first needed,
are in the mean, printed beside it).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from components.crane import crane_parameters  # noqa: E402
from components.motion import schedule  # noqa: E402
from fmus.build import build_all  # noqa: E402
from orchestrator.crane_system import crane_system  # noqa: E402
from orchestrator.master import Master  # noqa: E402

H = 0.005
WORN_PROFILE = Path(__file__).resolve().parent / "data" / "worn_profile_iteration2.csv"


def worn_profile() -> dict:
    """Contact parameters wheel_dr[k] of the paper study's second-iteration profile (m)."""
    rows = [line.split(",") for line in WORN_PROFILE.read_text().splitlines() if line and line[0] not in "#y"]
    return {f"wheel_dr[{k}]": float(r[1]) for k, r in enumerate(rows)}


def double_cycle(wear_params: dict, instances=None, contact: dict | None = None) -> tuple[dict, np.ndarray, float]:
    stop = np.ceil(schedule(n_cycles=1).duration / H) * H
    contact = contact or {}
    system = crane_system({"n_cycles": 1}, crane_parameters(), {"front": contact, "rear": contact},
                          {"front": wear_params, "rear": wear_params}, stop=stop, step=H,
                          record=["crane.V_front"], every=1)
    if instances is not None:
        system["instances"] = {k: v for k, v in system["instances"].items() if k in instances}
        system["connections"] = [c for c in system["connections"]
                                 if c["src"].split(".")[0] in instances and c["dst"].split(".")[0] in instances]
    m = Master(system)
    m.time_steps = True
    m.initialize()
    r = m.run()
    m.free()
    moving = np.abs(r.data[1:, 1]) > 1e-6
    return r.step_times, moving, r.wall_time


def main() -> None:
    build_all()
    double_cycle({"method": 1})  # warm up: extraction, library loads, caches
    times, moving, wall = double_cycle({"method": 1})
    fine, moving_f, _ = double_cycle({"method": 1, "cell": 5e-4})
    paper, moving_p, _ = double_cycle({"method": 0})
    worn, moving_w, _ = double_cycle({"method": 1}, contact=worn_profile())
    _, _, wall_mc = double_cycle({"method": 1}, instances={"motion", "crane"})
    us = 1e6

    def med(t, mask=None):
        return float(np.median(t if mask is None else t[mask])) * us

    contact = np.concatenate([times["contact_front"][moving], times["contact_rear"][moving]])
    contact_worn = np.concatenate([worn["contact_front"][moving_w], worn["contact_rear"][moving_w]])
    wear = np.concatenate([times["wear_front"][moving], times["wear_rear"][moving]])
    wear_fine = np.concatenate([fine["wear_front"][moving_f], fine["wear_rear"][moving_f]])
    wear_paper = np.concatenate([paper["wear_front"][moving_p], paper["wear_rear"][moving_p]])
    steps = len(moving)
    print(f"paper crane double cycle: {steps} steps of {H * 1e3:g} ms, {moving.mean() * 100:.0f} % of them moving")
    print(f"six instances: {wall:.3f} s wall per double cycle ({wall / steps * us:.1f} us per step, all included)")
    print(f"motion + crane only: {wall_mc:.3f} s wall per double cycle")
    print(f"doStep wear paper method: {float(np.median(wear_paper)) * us:.2f} us")
    print(f"doStep motion: {med(times['motion']):.2f} us")
    print(f"doStep crane: {med(times['crane']):.2f} us")
    print(f"doStep contact: {float(np.median(contact)) * us:.2f} us")
    print(f"doStep contact worn: {float(np.median(contact_worn)) * us:.2f} us")
    print(f"mean doStep contact, table nodes included: {float(np.mean(contact)) * us:.2f} us new, "
          f"{float(np.mean(contact_worn)) * us:.2f} us worn")
    print(f"doStep wear: {float(np.median(wear)) * us:.2f} us")
    print(f"doStep wear fine: {float(np.median(wear_fine)) * us:.2f} us")


if __name__ == "__main__":
    main()
