"""One work cycle's wear on a given wheel profile, the evaluation w(p) of the wear evolution
(DESIGN 10): co-simulated with the cycle jump, or replayed from recorded contact kinematics.

*Co-simulated* (``cosimulate``): the six instances of DESIGN 2.1 run a warm-up cycle from rest
(uncounted) and then ``probe`` cycles.  Two wear instances listen to each contact: one counts
the last two cycles, the other only the last, so the last cycle's wear and the one before it are
both known; with the FEM 9.851 placement they repeat (DESIGN 10.2), and their measured
difference says how well.  The crane's kinematics of each wheel in the last cycle (N, V, omega,
dy, yaw, eta, s_roll: what the contact and the wear receive from the crane) are recorded every
``stride`` communication steps.

*Replayed* (``replay``): a contact and a wear instance per wheel, initialised on the profile to
evaluate, step through the recorded kinematics with a step of ``stride`` H (the rectangle rule in
time; the wear is stamped along the arc the wheel rolled in that step, as in the co-simulation).
Samples where the crane stands (|V| below ``V_STANDSTILL`` on both wheels, about a quarter of a
double cycle) are skipped.  The crane is not re-simulated: this is the fast rate of the multi-rate scheme, valid while the
kinematics the crane produces on the worn profile stay what they were when recorded; the
evolution measures that (the co-simulated wear against the replayed one at every
re-simulation).
"""

from __future__ import annotations

import ctypes
import math
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from components.variables import MAX_PATCHES, MAX_STRIPS

from .crane_system import CONTACT_TO_WEAR, CRANE_TO_CONTACT, PATCH_ARRAYS, STRIP_ARRAYS, WHEELS, crane_system
from .engine.errors import SimulationError
from .study import Study

#: What the crane gives each wheel's contact and wear (crane_system): the recorded kinematics.
KINEMATICS = (*CRANE_TO_CONTACT, "s_roll")
#: Travel speed below which a replay skips the sample, m/s: the crane stands (handling, the
#: mast swinging out), the wheels roll less than 0.1 mm per second and wear nothing measurable
#: (tests/integration/test_cycles.py: the replay's volume within 2e-3 of the co-simulation's).
V_STANDSTILL = 1e-4
#: Wear FMU outputs that sum over the counted cycles (the others are means or extremes).
PER_CYCLE_STATS = ("volume", "volume_archard", "gross_slip_time", "volume_gross_slip", *(f"volume_region[{k}]" for k in range(4)))
#: Wear FMU outputs of an evaluation (orchestrator.runner.WEAR_OUTPUTS, less the totals).
STAT_OUTPUTS = ("volume", "volume_archard", "depth_max_cell", "p0_max", "p0_mean", "a_mean", "b_mean",
                "multi_patch_share", "yc_mean", "yc_std", "gross_slip_time", "volume_gross_slip",
                *(f"volume_region[{k}]" for k in range(4)))


@dataclass
class Kinematics:
    """The crane's kinematics of each wheel over recorded cycles, sampled every ``stride`` H."""

    h: float                                  # replay step, s (stride x H)
    cycles: int                               # work cycles the samples cover
    signals: dict[str, dict[str, np.ndarray]]  # wheel -> KINEMATICS name -> samples


@dataclass
class CycleWear:
    """The wear of one work cycle on each wheel (a mean cycle where several were counted)."""

    grid: dict[str, np.ndarray]        # wheel -> the cycle's wear on the tread grid, m
    stats: dict[str, dict[str, float]]  # wheel -> the wear FMU's contact statistics of the cycle
    roll: dict[str, float]             # wheel -> the distance it rolled in the cycle, m (s_roll advance)
    path: str                          # "cosim" or "replay"
    difference: float = math.nan       # largest |last cycle - the one before| / the last's largest depth
    kinematics: Kinematics | None = None
    wall: float = 0.0
    simulated: int = 0                 # co-simulated cycles, the warm-up included
    sim_time: float = 0.0              # co-simulated time, s

    def depth(self, wheel: str) -> np.ndarray:
        """The cycle's circumferential-mean wear over the tread columns, m."""
        return self.grid[wheel].mean(axis=0)


def _wear_params(study: Study, profile, path: Path, wear_from: float) -> dict:
    """A wear instance that counts unamplified wear from ``wear_from`` (the evolution amplifies)."""
    p = study.wear_parameters(profile, seed=0, output_path=str(path), wear_from=wear_from)
    p.update(amplification=0, N_amp=1, sigma=0.0, sigma_measured=False)
    return p


def _outputs(master, name: str) -> dict[str, float]:
    return {k: float(master.get(f"{name}.{k}")) for k in STAT_OUTPUTS}


def _difference(counted: dict[str, np.ndarray], last: dict[str, np.ndarray], cycles: int = 2) -> float:
    """Largest difference of any wheel's circumferential-mean wear in the last cycle from the
    mean of the cycles before it, over the cycle's largest depth on any wheel (``counted`` sums
    the last ``cycles`` cycles; with two, the last against the one before)."""
    top = max(float(np.max(np.abs(v))) for v in last.values())
    change = max(float(np.max(np.abs(last[w] - (counted[w] - last[w]) / (cycles - 1)))) for w in last)
    return change / top if top > 0.0 else 0.0


def cosimulate(study: Study, profiles: dict[str, np.ndarray], stride: int = 10, probe: int = 2,
               first_cycle: int = 0, scratch: Path | None = None, mean: int = 1) -> CycleWear:
    """Co-simulate a warm-up cycle and ``probe`` >= 2 cycles on ``profiles`` (wheel -> radius
    loss at the profile points); the wear of the last cycle, or the mean of the last ``mean``
    cycles, its spread and its kinematics (module docstring).  An FMU failing raises its
    SimulationError."""
    from components.motion import schedule
    from components.wear.grid import read_grid

    from fmus.build import DEFAULT_OUT

    from .engine.master import Master

    if probe < 2:
        raise ValueError(f"probe = {probe}: the cycle jump compares two cycles at least")
    if not 1 <= mean <= probe:
        raise ValueError(f"mean = {mean}: between 1 and probe = {probe} cycles")
    t0 = time.perf_counter()
    h = study.study.step
    motion = study.motion_parameters(first_cycle, probe + 1)
    plan = schedule(**motion)
    counted = max(mean, 2)  # the wear instance that counts more than the last cycle
    first = probe + 1 - counted
    stop = math.ceil(plan.duration / h - 1e-9) * h
    recorded = [math.ceil(float(plan.cycle_starts[c]) / h - 1e-9) * h for c in range(probe + 1 - mean, probe + 1)]  # on the step grid
    tmp = Path(tempfile.mkdtemp(prefix="cycle-", dir=scratch))
    wear = {w: _wear_params(study, profiles[w], tmp / f"wear_{w}.npy", float(plan.cycle_starts[first])) for w in WHEELS}
    last = {f"wear_{w}_last": _wear_params(study, profiles[w], tmp / f"wear_{w}_last.npy", float(plan.cycle_starts[probe]))
            for w in WHEELS}
    record = [f"crane.{k}_{w}" for w in WHEELS for k in KINEMATICS]
    system = crane_system(motion, study.crane_parameters(), {w: study.contact_parameters(profiles[w]) for w in WHEELS},
                          wear, stop=stop, step=h, scheme=study.study.scheme, extra_wear=last, record=record,
                          every=stride, fmu_dir=str(DEFAULT_OUT))
    master = Master(system)
    try:
        master.initialize()
        master.run(stop=recorded[0])
        cycles = []  # per recorded cycle: its s_roll at the start and its samples (a run records its start only at t = 0)
        for end in [*recorded[1:], stop]:
            start_roll = {w: float(master.get(f"crane.s_roll_{w}")) for w in WHEELS}
            rows = master.run(stop=end).frame()
            cycles.append((start_roll, {w: {k: rows[f"crane.{k}_{w}"].to_numpy(float) for k in KINEMATICS} for w in WHEELS}))
        stats = {w: _outputs(master, f"wear_{w}" if mean > 1 else f"wear_{w}_last") for w in WHEELS}
        master.terminate()
        counted_grids = {w: read_grid(tmp / f"wear_{w}.npy") for w in WHEELS}
        last_grids = {w: read_grid(tmp / f"wear_{w}_last.npy") for w in WHEELS}
    finally:
        master.free()
        shutil.rmtree(tmp, ignore_errors=True)
    diff = _difference({w: g.mean(axis=0) for w, g in counted_grids.items()},
                       {w: g.mean(axis=0) for w, g in last_grids.items()}, counted)
    if mean > 1:
        grids = {w: g / mean for w, g in counted_grids.items()}
        for st in stats.values():
            for k in PER_CYCLE_STATS:
                st[k] /= mean
    else:
        grids = last_grids
    s_start = cycles[0][0]
    roll = {w: (float(cycles[-1][1][w]["s_roll"][-1]) - s_start[w]) / mean for w in WHEELS}  # as the replay counts it
    kin = Kinematics(stride * h, 1, {w: {**_mixture([(r[w], sig[w]) for r, sig in cycles], s_start[w]),
                                         "s_start": np.array([s_start[w]])} for w in WHEELS})
    return CycleWear(grids, stats, roll, "cosim", diff, kin, time.perf_counter() - t0, probe + 1, stop)


def _mixture(cycles: list[tuple[float, dict[str, np.ndarray]]], s_start: float) -> dict[str, np.ndarray]:
    """One cycle's record made of several cycles' (start s_roll, samples every stride H from the
    cycle's start): sample k from cycle k mod M, so that a replay of one cycle's length samples
    all M (each cycle every M strides, the cycles interleaved); s_roll taken relative to its own
    cycle's start and put after ``s_start``, so each sample's arc is its own cycle's.  One cycle
    is its own record."""
    if len(cycles) == 1:
        return cycles[0][1]
    m = len(cycles)
    n = min(len(sig["N"]) for _, sig in cycles)
    pick = np.arange(n) % m
    out = {k: np.array([cycles[c][1][k][i] for i, c in enumerate(pick)]) for k in KINEMATICS}
    out["s_roll"] = s_start + np.array([cycles[c][1]["s_roll"][i] - cycles[c][0] for i, c in enumerate(pick)])
    return out


#: Contact outputs the wear reads (crane_system.wear_connections), in the order they are copied.
_TO_WEAR = [f"{a}[{i}]" for a in PATCH_ARRAYS for i in range(MAX_PATCHES)] + \
           [f"{a}[{j}]" for a in STRIP_ARRAYS for j in range(MAX_STRIPS)]


class _Wheel:
    """One wheel's contact and wear instance, stepped by raw FMI 2 calls on preallocated arrays."""

    def __init__(self, master, wheel: str):
        c, w = master.instances[f"contact_{wheel}"], master.instances[f"wear_{wheel}"]
        self.c, self.w = c, w
        n = len(_TO_WEAR)
        self.kin_vr = (ctypes.c_uint * len(CRANE_TO_CONTACT))(*[c.vr(k) for k in CRANE_TO_CONTACT])
        self.kin = (ctypes.c_double * len(CRANE_TO_CONTACT))()
        self.src_vr = (ctypes.c_uint * n)(*[c.vr(k) for k in _TO_WEAR])
        self.dst_vr = (ctypes.c_uint * n)(*[w.vr(k) for k in _TO_WEAR])
        self.buf = (ctypes.c_double * n)()
        self.n = n
        self.slip_src = (ctypes.c_uint * 1)(c.vr(CONTACT_TO_WEAR[0]))
        self.slip_dst = (ctypes.c_uint * 1)(w.vr(CONTACT_TO_WEAR[0]))
        self.slip = (ctypes.c_int * 1)()
        self.roll_vr = (ctypes.c_uint * 2)(w.vr("s_roll"), w.vr("V"))
        self.roll = (ctypes.c_double * 2)()

    def step(self, t: float, h: float, kin: np.ndarray, s_roll: float) -> None:
        """One replay step of the contact, then the wear; the first call that fails raises at
        once (nothing more is called on an instance in error)."""
        c, w = self.c, self.w
        self.kin[:] = kin
        self.roll[0], self.roll[1] = s_roll, kin[1]
        _ok(c, t, "fmi2SetReal", c.c_set_real(c.component, self.kin_vr, len(kin), self.kin))
        _ok(c, t, "fmi2DoStep", c.c_do_step(c.component, t, h, 1))
        _ok(c, t, "fmi2GetReal", c.c_get_real(c.component, self.src_vr, self.n, self.buf))
        _ok(c, t, "fmi2GetBoolean", c.c_get_boolean(c.component, self.slip_src, 1, self.slip))
        _ok(w, t, "fmi2SetReal", w.c_set_real(w.component, self.dst_vr, self.n, self.buf))
        _ok(w, t, "fmi2SetBoolean", w.c_set_boolean(w.component, self.slip_dst, 1, self.slip))
        _ok(w, t, "fmi2SetReal", w.c_set_real(w.component, self.roll_vr, 2, self.roll))
        _ok(w, t, "fmi2DoStep", w.c_do_step(w.component, t, h, 1))


def _ok(inst, t: float, what: str, status: int) -> None:
    """An FMI 2 call's status: Error or Fatal (above Warning) is a SimulationError naming the
    instance, the time and the call."""
    if status > 1:
        raise SimulationError(inst.name, t, status, inst.log, what=what)


class Replayer:
    """A contact and a wear instance per wheel, kept for one replay after the other: each
    replay resets them (fmi2Reset) and initialises them on its profile, so the FMUs are loaded
    once, not at every evaluation."""

    def __init__(self, study: Study, scratch: Path | None = None):
        self.study = study
        self.tmp = Path(tempfile.mkdtemp(prefix="replay-", dir=scratch))
        self.master = None
        self.wheels: dict[str, _Wheel] = {}

    def _parameters(self, profiles: dict[str, np.ndarray], kin: Kinematics) -> dict[str, dict]:
        params = {}
        for w in WHEELS:
            sig = kin.signals[w]
            contact = self.study.contact_parameters(profiles[w])
            contact.update({k: float(sig[k][0]) for k in CRANE_TO_CONTACT})
            wear = _wear_params(self.study, profiles[w], self.tmp / f"wear_{w}.npy", 0.0)
            wear.update(s_roll=float(sig["s_start"][0]), V=float(sig["V"][0]))
            params[f"contact_{w}"], params[f"wear_{w}"] = contact, wear
        return params

    def __call__(self, profiles: dict[str, np.ndarray], kin: Kinematics) -> CycleWear:
        """The wear of the recorded cycles on ``profiles``, per cycle (module docstring)."""
        from components.wear.grid import read_grid

        from fmus.build import DEFAULT_OUT

        from .engine.master import Master

        t0 = time.perf_counter()
        params = self._parameters(profiles, kin)
        if self.master is None:
            fmu = {"contact": f"{DEFAULT_OUT}/contact.fmu", "wear": f"{DEFAULT_OUT}/wear.fmu"}
            system = {"instances": {name: {"fmu": fmu[name.split("_")[0]], "parameters": p} for name, p in params.items()},
                      "connections": [], "step": kin.h, "stop": 1e9}
            self.master = Master(system)
            self.master.initialize()
            self.wheels = {w: _Wheel(self.master, w) for w in WHEELS}
        else:
            self.master.reset()
            self.master.initialize(parameters=params)
        master = self.master
        n = len(kin.signals[WHEELS[0]]["N"])
        columns = {w: np.column_stack([kin.signals[w][k] for k in CRANE_TO_CONTACT]) for w in WHEELS}
        moving = np.zeros(n, dtype=bool)
        for w in WHEELS:
            moving |= np.abs(kin.signals[w]["V"]) > V_STANDSTILL
        for m, j in enumerate(np.flatnonzero(moving)):
            t = m * kin.h  # the instances' own clock: one step after the other
            for w in WHEELS:
                self.wheels[w].step(t, kin.h, columns[w][j], float(kin.signals[w]["s_roll"][j]))
        stats = {w: _outputs(master, f"wear_{w}") for w in WHEELS}
        master.terminate()  # writes the grids
        grids = {w: read_grid(self.tmp / f"wear_{w}.npy") / kin.cycles for w in WHEELS}
        for s in stats.values():
            for k in PER_CYCLE_STATS:
                s[k] /= kin.cycles
        roll = {w: (float(kin.signals[w]["s_roll"][-1]) - float(kin.signals[w]["s_start"][0])) / kin.cycles
                for w in WHEELS}
        return CycleWear(grids, stats, roll, "replay", math.nan, None, time.perf_counter() - t0, 0)

    def close(self) -> None:
        if self.master is not None:
            self.master.free()
            self.master = None
        shutil.rmtree(self.tmp, ignore_errors=True)


def replay(study: Study, profiles: dict[str, np.ndarray], kin: Kinematics, scratch: Path | None = None) -> CycleWear:
    """The wear of the recorded cycles on ``profiles``, per cycle, by a Replayer of its own."""
    replayer = Replayer(study, scratch)
    try:
        return replayer(profiles, kin)
    finally:
        replayer.close()


__all__ = ["CycleWear", "Kinematics", "Replayer", "cosimulate", "replay", "KINEMATICS"]
