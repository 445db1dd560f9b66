"""One work cycle's wear on a given wheel profile, the evaluation w(p) of the wear evolution
(DESIGN 10): co-simulated with the cycle jump, or replayed from recorded contact kinematics.

*Co-simulated* (``cosimulate``, ``CraneRun``): the six instances of DESIGN 2.1 run a warm-up
cycle from rest (uncounted) and then ``probe`` cycles.  Two wear instances listen to each
contact: one counts the last two cycles, the other only the last, so the last cycle's wear and
the one before it are both known; with the FEM 9.851 placement they repeat (DESIGN 10.2), and
their measured difference says how well.  A ``CraneRun`` keeps the crane running from one
evaluation to the next: each later evaluation re-initialises only the contact and wear
instances on the new profile and co-simulates ``warm_probe`` cycles from the crane's state at
the end of the one before (its periodic state), without the warm-up.  The crane's kinematics of
each wheel in the last cycle (N, V, omega, dy, yaw, eta, s_roll: what the contact and the wear
receive from the crane) and what the contact made of them (the primary patch's rolling radius
and tread position) are recorded every ``stride`` communication steps.

*Replayed* (``replay``): a contact and a wear instance per wheel, initialised on the profile to
evaluate, step through the recorded kinematics with a step of ``stride`` H (the rectangle rule in
time; the wear is stamped along the arc the wheel rolled in that step, as in the co-simulation).
Samples where the crane stands (|V| below ``V_STANDSTILL`` on both wheels, about a quarter of a
double cycle) are skipped.  The wheel speed is rescaled so that each sample keeps the recorded
creepage, omega' = omega r_rec / r_now with r_now = r_rec + p_rec(yc) - p_now(yc): the crane's
drive holds the travel and the idle wheel's torque balance holds its creepage, so a smaller
rolling radius turns the wheel faster, not slip more (held, omega would move the creepage by
dr / R, 8e-5 for 20 um, more than the idle wheel's whole creepage).  The crane is not
re-simulated: this is the fast rate of the multi-rate scheme, valid while the kinematics the
crane produces on the worn profile stay what they were when recorded; the evolution measures
that (the co-simulated wear against the replayed one at every re-simulation).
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
#: What the contact made of them on the recorded profile: the primary patch's rolling radius and
#: tread position, from which a replay on another profile keeps the recorded creepage.
CONTACT_RECORD = ("r_roll", "yc")
RECORDED = (*KINEMATICS, *CONTACT_RECORD)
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
    signals: dict[str, dict[str, np.ndarray]]  # wheel -> RECORDED name -> samples
    profile: dict[str, np.ndarray] | None = None  # wheel -> the radius loss the record was made on, m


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
    run = CraneRun(study, stride=stride, probe=probe, scratch=scratch, mean=mean, first_cycle=first_cycle,
                   plan_cycles=probe + 1)
    try:
        return run(profiles)
    finally:
        run.close()


#: Work cycles the motion plan of a kept crane run covers before it starts again from rest.
PLAN_CYCLES = 4000


class CraneRun:
    """Co-simulated evaluations one after the other on one crane that keeps running (DESIGN
    10.2): the first from rest (a warm-up cycle, uncounted, then ``probe`` cycles); each later
    one goes on from the crane's state at the end of the one before, its periodic state on the
    profile before, with the contact and wear instances re-initialised on the new profile
    (``Master.reinitialize``) and ``warm_probe`` >= 2 cycles co-simulated, the last
    ``mean`` counted.  ``warm_probe = 0``: every evaluation from rest, as ``cosimulate``.
    Once the motion plan's ``plan_cycles`` are used up the next evaluation starts from rest."""

    def __init__(self, study: Study, *, stride: int = 10, probe: int = 2, warm_probe: int = 0, mean: int = 1,
                 scratch: Path | None = None, first_cycle: int = 0, plan_cycles: int = PLAN_CYCLES):
        if probe < 2 or (warm_probe and warm_probe < 2):
            raise ValueError(f"probe = {probe}, warm_probe = {warm_probe}: the cycle jump compares two cycles at least")
        if not 1 <= mean <= min(probe, warm_probe or probe):
            raise ValueError(f"mean = {mean}: between 1 and probe = {probe} (warm_probe = {warm_probe}) cycles")
        self.study, self.stride, self.probe, self.warm_probe, self.mean = study, stride, probe, warm_probe, mean
        self.scratch, self.first_cycle, self.plan_cycles = scratch, first_cycle, plan_cycles
        self.master = None
        self.plan = None
        self.next_cycle = 0  # the plan's next cycle to co-simulate
        self.tmp: Path | None = None

    def _start(self, profiles: dict[str, np.ndarray], probe: int) -> None:
        """A new run from rest on ``profiles``: the system with the plan, initialised."""
        from components.motion import schedule

        from fmus.build import DEFAULT_OUT

        from .engine.master import Master

        self.close()
        study, h = self.study, self.study.study.step
        motion = study.motion_parameters(self.first_cycle, self.plan_cycles)
        self.plan = schedule(**motion)
        self.tmp = Path(tempfile.mkdtemp(prefix="cycle-", dir=self.scratch))
        wear, last = self._wear(profiles, 1, probe)
        record = [f"crane.{k}_{w}" for w in WHEELS for k in KINEMATICS] + \
                 [f"contact_{w}.{k}" for w in WHEELS for k in CONTACT_RECORD]
        system = crane_system(motion, study.crane_parameters(),
                              {w: study.contact_parameters(profiles[w]) for w in WHEELS},
                              {w: wear[f"wear_{w}"] for w in WHEELS}, stop=self._at(self.plan_cycles), step=h,
                              scheme=study.study.scheme, extra_wear=last, record=record, every=self.stride,
                              fmu_dir=str(DEFAULT_OUT))
        self.master = Master(system)
        self.master.initialize()
        self.next_cycle = 1  # cycle 0 is the warm-up

    def _at(self, cycle: int) -> float:
        """The start of the plan's ``cycle`` (its end for the last) on the step grid."""
        h = self.study.study.step
        t = self.plan.duration if cycle >= self.plan_cycles else float(self.plan.cycle_starts[cycle])
        return math.ceil(t / h - 1e-9) * h

    def _wear(self, profiles: dict[str, np.ndarray], first: int, probe: int) -> tuple[dict, dict]:
        """The parameters of the two wear instances per wheel for cycles first .. first +
        probe - 1: one counts the last max(mean, 2) of them, the other only the last."""
        counted = max(self.mean, 2)
        start = self.plan.cycle_starts
        wear = {f"wear_{w}": _wear_params(self.study, profiles[w], self.tmp / f"wear_{w}.npy",
                                          float(start[first + probe - counted])) for w in WHEELS}
        last = {f"wear_{w}_last": _wear_params(self.study, profiles[w], self.tmp / f"wear_{w}_last.npy",
                                               float(start[first + probe - 1])) for w in WHEELS}
        return wear, last

    def __call__(self, profiles: dict[str, np.ndarray]) -> CycleWear:
        """One evaluation on ``profiles``; an FMU failing raises its SimulationError (and the
        next evaluation starts from rest)."""
        t0 = time.perf_counter()
        probe = self.warm_probe if self.master is not None and self.warm_probe else 0
        if not probe or self.next_cycle + probe > self.plan_cycles:
            probe = self.probe
            self._start(profiles, probe)
            warm = 1
        else:
            wear, last = self._wear(profiles, self.next_cycle, probe)
            self.master.reinitialize({**{f"contact_{w}": self.study.contact_parameters(profiles[w]) for w in WHEELS},
                                      **wear, **last})
            warm = 0
        t_start = self.master.time
        try:
            cw = self._cycles(profiles, self.next_cycle, probe)
        except BaseException:
            self.close()
            raise
        self.next_cycle += probe
        cw.simulated, cw.sim_time = probe + warm, self.master.time - t_start
        cw.wall = time.perf_counter() - t0
        return cw

    def _cycles(self, profiles: dict[str, np.ndarray], first: int, probe: int) -> CycleWear:
        from components.wear.grid import read_grid

        master, mean = self.master, self.mean
        counted = max(mean, 2)
        recorded = [self._at(c) for c in range(first + probe - mean, first + probe)]
        master.run(stop=recorded[0])
        cycles = []  # per recorded cycle: its s_roll at the start and its samples (a run records its start only at t = 0)
        for end in [*recorded[1:], self._at(first + probe)]:
            start_roll = {w: float(master.get(f"crane.s_roll_{w}")) for w in WHEELS}
            rows = master.run(stop=end).frame()
            cycles.append((start_roll, {w: {**{k: rows[f"crane.{k}_{w}"].to_numpy(float) for k in KINEMATICS},
                                            **{k: rows[f"contact_{w}.{k}"].to_numpy(float) for k in CONTACT_RECORD}}
                                        for w in WHEELS}))
        stats = {w: _outputs(master, f"wear_{w}" if mean > 1 else f"wear_{w}_last") for w in WHEELS}
        master.terminate([f"wear_{w}{s}" for w in WHEELS for s in ("", "_last")])  # writes the grids
        counted_grids = {w: read_grid(self.tmp / f"wear_{w}.npy") for w in WHEELS}
        last_grids = {w: read_grid(self.tmp / f"wear_{w}_last.npy") for w in WHEELS}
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
        kin = Kinematics(self.stride * self.study.study.step, 1,
                         {w: {**_mixture([(r[w], sig[w]) for r, sig in cycles], s_start[w]),
                              "s_start": np.array([s_start[w]])} for w in WHEELS},
                         {w: np.array(profiles[w], dtype=float) for w in WHEELS})
        return CycleWear(grids, stats, roll, "cosim", diff, kin)

    def close(self) -> None:
        if self.master is not None:
            self.master.free()
            self.master = None
        if self.tmp is not None:
            shutil.rmtree(self.tmp, ignore_errors=True)
            self.tmp = None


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
    out = {k: np.array([cycles[c][1][k][i] for i, c in enumerate(pick)]) for k in RECORDED}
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

    def _inputs(self, kin: Kinematics, wheel: str, profile: np.ndarray) -> np.ndarray:
        """The contact's inputs at each sample (columns CRANE_TO_CONTACT), the wheel speed
        rescaled so that the primary patch keeps the recorded creepage: omega' = omega r_rec /
        r_now, r_now = r_rec + p_rec(yc) - p_now(yc) at the recorded patch position (module
        docstring)."""
        sig = kin.signals[wheel]
        columns = np.column_stack([sig[k] for k in CRANE_TO_CONTACT])
        if kin.profile is None:
            return columns
        from components.wear.grid import profile_positions

        y = profile_positions(self.study.wheel.tread_width)
        yc = np.clip(sig["yc"], y[0], y[-1])
        r_rec = sig["r_roll"]
        r_now = r_rec + np.interp(yc, y, kin.profile[wheel]) - np.interp(yc, y, profile)
        columns[:, CRANE_TO_CONTACT.index("omega")] *= r_rec / r_now
        return columns

    def _parameters(self, profiles: dict[str, np.ndarray], kin: Kinematics) -> dict[str, dict]:
        params = {}
        for w in WHEELS:
            sig = kin.signals[w]
            contact = self.study.contact_parameters(profiles[w])
            contact.update(dict(zip(CRANE_TO_CONTACT, map(float, self._inputs(kin, w, profiles[w])[0]))))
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
        columns = {w: self._inputs(kin, w, profiles[w]) for w in WHEELS}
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


__all__ = ["CycleWear", "CraneRun", "Kinematics", "Replayer", "cosimulate", "replay", "KINEMATICS"]
