"""Cost of one doStep of each FMU, inside the co-simulation of the paper crane's double cycle.

The master's native loop times every doStep (clock_gettime around the FMU's own fmi2DoStep,
so master overhead is excluded) at H = 5 ms over one FEM 9.851 double cycle of the paper
crane with all six instances.  Medians: over all steps for motion and crane, over the steps in
which the crane moves for wear (wear stamping included; at standstill it does almost nothing).
Prints one line per FMU, ``doStep <fmu>: X us``, and ``doStep wear fine: Y us`` for cells of
0.5 x 0.5 mm; and ``double cycle: S s``, the whole double cycle end to end (the system built,
the six instances instantiated and initialised, every step, freed; one process, one core;
median of three, FMUs already extracted).

The contact lines (``python benchmarks/components.py contact`` prints only them) drive the
contact FMU alone, through ctypes calls of its fmi2DoStep timed one by one (the call overhead,
printed, is included), with the inputs of both wheels over the double cycle: N, V, omega, dy,
yaw, eta recorded from motion + crane (the crane's creep law at its start values).  Each step is
one strip-exact tangential solution per patch, with its Jacobian carried along (DESIGN 6.5).  ``doStep contact: X us`` (new wheels) and ``doStep contact worn: Z us`` with both
wheels on the worn profile that the paper study (studies/paper.toml, N = 100 with profile
update) hands to its second iteration, kept in ``benchmarks/data/worn_profile_iteration2.csv``:
medians over the moving steps; the normal-contact table's nodes, solved when first needed, are
in the mean, printed beside it.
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
from orchestrator.engine.master import Master  # noqa: E402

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


def double_cycle_seconds(repeats: int = 3) -> float:
    """Wall time (s) of one double cycle end to end, six instances at H = 5 ms, strip wear
    method: crane_system, Master, initialize, run, free; the median of ``repeats``."""
    import time

    stop = np.ceil(schedule(n_cycles=1).duration / H) * H
    walls = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        system = crane_system({"n_cycles": 1}, crane_parameters(), {"front": {}, "rear": {}},
                              {"front": {"method": 1}, "rear": {"method": 1}}, stop=stop, step=H, record=[], every=1)
        m = Master(system)
        m.initialize()
        m.run()
        m.free()
        walls.append(time.perf_counter() - t0)
    return float(np.median(walls))


#: The contact's inputs, as the crane gives them (orchestrator.crane_system.CRANE_TO_CONTACT).
CONTACT_INPUTS = ("N", "V", "omega", "dy", "yaw", "eta")


def wheel_inputs() -> list[np.ndarray]:
    """Per wheel, rows of the contact inputs (CONTACT_INPUTS) over one double cycle of motion and
    crane (the crane's creep law at its start values: a new wheel)."""
    stop = np.ceil(schedule(n_cycles=1).duration / H) * H
    names = [f"crane.{s}_{w}" for w in ("front", "rear") for s in CONTACT_INPUTS]
    system = crane_system({"n_cycles": 1}, crane_parameters(), {"front": {}, "rear": {}}, {"front": {}, "rear": {}},
                          stop=stop, step=H, record=names, every=1)
    system["instances"] = {k: v for k, v in system["instances"].items() if k in ("motion", "crane")}
    system["connections"] = [c for c in system["connections"]
                             if c["src"].split(".")[0] in system["instances"] and c["dst"].split(".")[0] in system["instances"]]
    m = Master(system)
    m.initialize()
    r = m.run()
    m.free()
    n = len(CONTACT_INPUTS)
    return [r.data[1:, 1 + n * w: 1 + n * (w + 1)] for w in range(2)]


def contact_step_times(inputs: list[np.ndarray], parameters: dict | None = None) -> tuple[np.ndarray, float]:
    """Wall time (s) of each doStep of one contact instance per wheel over its input rows, and
    the median cost of a ctypes call that does nothing (fmi2GetReal of no variable)."""
    import ctypes
    import time

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    fmu = str(Path(__file__).resolve().parent.parent / "fmus" / "build" / "contact.fmu")
    md = read_model_description(fmu)
    unzipped = extract(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    times, overhead = [], []
    for rows in inputs:
        slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                          instanceName="contact")
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        for name, value in (parameters or {}).items():
            slave.setReal([vr[name]], [float(value)])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        do_step = slave.dll.fmi2DoStep
        do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        get_real = slave.dll.fmi2GetReal
        refs = (ctypes.c_uint * 6)(*[vr[n] for n in CONTACT_INPUTS])
        values = (ctypes.c_double * 6)()
        nothing = (ctypes.c_double * 1)()
        component = slave.component
        for k, row in enumerate(rows):
            values[:] = [float(v) for v in row]
            slave.dll.fmi2SetReal(component, refs, 6, values)
            t0 = time.perf_counter_ns()
            status = do_step(component, k * H, H, 1)
            t1 = time.perf_counter_ns()
            get_real(component, refs, 0, nothing)
            t2 = time.perf_counter_ns()
            if status != 0:
                raise RuntimeError(f"contact doStep at t = {k * H:g} s: status {status}")
            times.append((t1 - t0) * 1e-9)
            overhead.append((t2 - t1) * 1e-9)
        slave.terminate()
        slave.freeInstance()
    return np.array(times), float(np.median(overhead))


def contact_lines() -> None:
    inputs = wheel_inputs()
    moving = np.concatenate([np.abs(rows[:, 1]) > 1e-6 for rows in inputs])
    contact_step_times(inputs)  # warm up: extraction, library load
    times, call = contact_step_times(inputs)
    worn, _ = contact_step_times(inputs, worn_profile())
    us = 1e6
    print(f"contact alone: {len(moving)} steps of two wheels, {moving.mean() * 100:.0f} % moving; "
          f"ctypes call overhead {call * us:.2f} us (included)")
    print(f"doStep contact: {float(np.median(times[moving])) * us:.2f} us")
    print(f"doStep contact worn: {float(np.median(worn[moving])) * us:.2f} us")
    print(f"mean doStep contact, table nodes included: {float(np.mean(times[moving])) * us:.2f} us new, "
          f"{float(np.mean(worn[moving])) * us:.2f} us worn")


def main() -> None:
    build_all()
    contact_lines()
    if sys.argv[1:] == ["contact"]:
        return
    double_cycle({"method": 1})  # warm up: extraction, library loads, caches
    times, moving, wall = double_cycle({"method": 1})
    fine, moving_f, _ = double_cycle({"method": 1, "cell": 5e-4})
    paper, moving_p, _ = double_cycle({"method": 0})
    _, _, wall_mc = double_cycle({"method": 1}, instances={"motion", "crane"})
    whole = double_cycle_seconds()
    us = 1e6

    def med(t, mask=None):
        return float(np.median(t if mask is None else t[mask])) * us

    wear = np.concatenate([times["wear_front"][moving], times["wear_rear"][moving]])
    wear_fine = np.concatenate([fine["wear_front"][moving_f], fine["wear_rear"][moving_f]])
    wear_paper = np.concatenate([paper["wear_front"][moving_p], paper["wear_rear"][moving_p]])
    steps = len(moving)
    print(f"double cycle: {whole:.3f} s (six instances, H = {H * 1e3:g} ms, one core, all included, median of 3)")
    print(f"paper crane double cycle: {steps} steps of {H * 1e3:g} ms, {moving.mean() * 100:.0f} % of them moving")
    print(f"six instances: {wall:.3f} s wall per double cycle ({wall / steps * us:.1f} us per step, all included)")
    print(f"motion + crane only: {wall_mc:.3f} s wall per double cycle")
    print(f"doStep wear paper method: {float(np.median(wear_paper)) * us:.2f} us")
    print(f"doStep motion: {med(times['motion']):.2f} us")
    print(f"doStep crane: {med(times['crane']):.2f} us")
    print(f"doStep wear: {float(np.median(wear)) * us:.2f} us")
    print(f"doStep wear fine: {float(np.median(wear_fine)) * us:.2f} us")


if __name__ == "__main__":
    main()
