"""Helpers shared by several test files (on the test path through pytest's ``pythonpath``)."""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

from components.variables import STRIPS_PER_PATCH, TREAD_POINTS
from components.wear.model import zero_inputs

THIRD_PARTY = Path(__file__).resolve().parent / "fmu" / "third_party"
_spec = importlib.util.spec_from_file_location("third_party_build", THIRD_PARTY / "build.py")
#: tests/fmu/third_party/build.py: the hand-written vendor FMUs (``VENDOR_FMUS``, ``build_vendor_fmu``)
vendor_build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(vendor_build)


def logging_callbacks(sink: Callable[[int, str], None]) -> fmi2CallbackFunctions:
    """FMI 2 callbacks whose logger hands (status, message) of every log call to ``sink``."""

    def logger(env, name, status, category, message):
        sink(status, message.decode())

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)  # the struct keeps the function alive
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    return callbacks


def logged_slave(md, unzipped: str, instance_name: str, messages: list[str]) -> tuple[FMU2Slave, fmi2CallbackFunctions]:
    """An instantiated FMU2Slave whose log messages are appended to ``messages``; keep the
    returned callbacks as long as the slave lives."""
    callbacks = logging_callbacks(lambda status, message: messages.append(message))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=instance_name)
    fmu.instantiate(callbacks=callbacks)
    return fmu, callbacks


@dataclass(frozen=True)
class Patch:
    """A constant Hertz patch for the wear inputs: centre yc on the tread, semi-axes a, b (m),
    load (N), longitudinal creep; n_strips strips of equal width, or, with ``graded``, narrower
    towards the lateral edges (edges at b sin(pi u / 2), u evenly spaced in -1..1)."""

    yc: float = 0.0305
    a: float = 6e-3
    b: float = 4e-3
    normal_force: float = 3e4
    creep: float = 0.003
    n_strips: int = 12
    graded: bool = False

    @property
    def p0(self) -> float:
        return 3 * self.normal_force / (2 * math.pi * self.a * self.b)

    def strips(self) -> tuple[np.ndarray, np.ndarray]:
        """Centres (m, on the tread) and widths (m) of the strips; they tile yc - b .. yc + b."""
        u = np.linspace(-1.0, 1.0, self.n_strips + 1)
        edges = self.b * (np.sin(0.5 * math.pi * u) if self.graded else u)
        return self.yc + 0.5 * (edges[1:] + edges[:-1]), np.diff(edges)


def rolled(t, v_max=4.0, t_ramp=1.0) -> tuple[float, float]:
    """Rolled distance (m) and speed (m/s) of a wheel accelerating smoothly to v_max over t_ramp."""
    if t < t_ramp:
        s = v_max * (t / 2 - t_ramp * math.sin(math.pi * t / t_ramp) / (2 * math.pi))
        v = v_max * (1 - math.cos(math.pi * t / t_ramp)) / 2
        return s, v
    return v_max * t_ramp / 2 + v_max * (t - t_ramp), v_max


def patch_inputs(t, patches, v_max=4.0, t_ramp=1.0):
    """Wear inputs of the rolling wheel of :func:`rolled` under constant Hertz patches (patch i in
    slot i, its strips in slots i STRIPS_PER_PATCH ..); strips carry p_j |s| pi a_j / 2
    (elliptic pressure, uniform creep)."""
    s, v = rolled(t, v_max, t_ramp)
    inp = zero_inputs()
    inp.update(s_roll=s, V=v)
    for i, patch in enumerate(patches):
        for name, value in (("patch_N", patch.normal_force), ("patch_yc", patch.yc), ("patch_a", patch.a),
                            ("patch_b", patch.b), ("patch_p0", patch.p0), ("patch_v_slide", patch.creep * v)):
            inp[name][i] = value
        y, w = patch.strips()
        eta = (y - patch.yc) / patch.b
        pj = patch.p0 * np.sqrt(1 - eta ** 2)
        slots = slice(i * STRIPS_PER_PATCH, i * STRIPS_PER_PATCH + patch.n_strips)
        inp["strip_y"][slots] = y
        inp["strip_w"][slots] = w
        inp["strip_p"][slots] = pj
        inp["strip_work"][slots] = pj * patch.creep * math.pi * patch.a * np.sqrt(1 - eta ** 2) / 2
        inp["strip_vs"][slots] = patch.creep * v
    return inp


def rolling_inputs(t, v_max=4.0, t_ramp=1.0, a=6e-3, b=4e-3, normal_force=3e4, yc=0.0305, creep=0.003, n_strips=12):
    """Wear inputs of :func:`patch_inputs` under one patch of n_strips equal strips."""
    return patch_inputs(t, [Patch(yc, a, b, normal_force, creep, n_strips)], v_max, t_ramp)


@dataclass(frozen=True)
class Strip:
    """One strip of a :class:`RegionPatch`: centre y and width w (m), friction work (N/m),
    pressure p (Pa), sliding velocity vs (m/s), and the Jendel region the default map gives it."""

    y: float
    w: float
    work: float
    p: float
    vs: float
    region: int


@dataclass(frozen=True)
class RegionPatch:
    """A patch whose Jendel region (default map: H = 2.55 GPa, region 4 from p >= 0.8 H =
    2.04 GPa, else regions 1 | 2 | 3 split at v_s = 0.2 | 0.7 m/s) is stated, not computed."""

    normal_force: float
    yc: float
    a: float
    b: float
    p0: float
    v_slide: float
    region: int
    strips: tuple[Strip, ...] = ()


@dataclass(frozen=True)
class Phase:
    """``steps`` communication steps at rolling speed ``speed`` (m/s) under ``patches`` (patch i
    in slot i, its strips in slots i STRIPS_PER_PATCH ..), the contact in gross slip or not."""

    steps: int
    speed: float
    patches: tuple[RegionPatch, ...]
    gross_slip: bool = False


P_LIMIT = 0.8 * 2.55e9  # Pa, the default map's region 4 boundary


def _strips(y0, regions_p_vs, w=1e-3, work=1.5e4):
    return tuple(Strip(y0 + k * w, w, work * (1 + 0.1 * k), p, vs, r) for k, (p, vs, r) in enumerate(regions_p_vs))


#: A run through all four Jendel regions, both methods: a warm-up (before wear_from = 0.05 s at
#: h = 0.01 s) at a pressure no later step reaches, three patches in regions 1, 2, 4 (their
#: strips in regions 1, 2, 1 and 4, boundary values included), a standstill with a high-pressure
#: patch (no wear: no sliding, no rolling), one patch in region 3 (one strip in region 2), and a
#: two-patch contact whose second patch is loaded but does not slide.  The contact is in gross
#: slip in the warm-up (not counted), the standstill (counted, wearing nothing) and region 3.
JENDEL_RUN = (
    Phase(5, 4.0, (RegionPatch(3e4, 0.02, 6e-3, 4e-3, 3.0e9, 0.05, 4,
                               _strips(0.017, [(3.0e9, 0.05, 4)] * 4)),), gross_slip=True),
    Phase(10, 4.0, (RegionPatch(3e4, 0.02, 6e-3, 4e-3, 0.6e9, 0.012, 1,
                                _strips(0.016, [(0.6e9, 0.012, 1)] * 8)),
                    RegionPatch(2e4, 0.035, 4e-3, 3e-3, 0.9e9, 0.4, 2,
                                _strips(0.032, [(0.9e9, 0.4, 2)] * 5 + [(0.9e9, 0.2, 2)])),
                    RegionPatch(2.5e4, 0.05, 3e-3, 2e-3, 2.2e9, 0.05, 4,
                                _strips(0.048, [(1.9e9, 0.05, 1), (2.2e9, 0.05, 4), (2.2e9, 0.05, 4),
                                                (P_LIMIT, 0.05, 4)])))),
    Phase(5, 0.0, (RegionPatch(3e4, 0.02, 6e-3, 4e-3, 2.8e9, 0.0, 4, _strips(0.017, [(2.8e9, 0.0, 4)] * 4)),),
          gross_slip=True),
    Phase(10, 2.0, (RegionPatch(4e4, 0.03, 7e-3, 5e-3, 0.5e9, 1.0, 3,
                                _strips(0.026, [(0.5e9, 1.0, 3)] * 6 + [(0.5e9, 0.7, 3), (0.5e9, 0.5, 2)])),),
          gross_slip=True),
    Phase(5, 4.0, (RegionPatch(3e4, 0.02, 6e-3, 4e-3, 0.6e9, 0.012, 1, _strips(0.016, [(0.6e9, 0.012, 1)] * 6)),
                   RegionPatch(1e4, 0.045, 3e-3, 2e-3, 1.0e9, 0.0, 2))),
)
JENDEL_RUN_H = 0.01
JENDEL_RUN_WEAR_FROM = 0.05


def jendel_run_inputs(phases=JENDEL_RUN, h=JENDEL_RUN_H):
    """(inputs at t = 0, [(phase, inputs at the end of each step)]) of the run ``phases``."""
    s = 0.0
    start = zero_inputs()
    steps = []
    for phase in phases:
        for _ in range(phase.steps):
            s += phase.speed * h
            inp = zero_inputs()
            inp.update(s_roll=s, V=phase.speed, gross_slip=phase.gross_slip)
            for i, patch in enumerate(phase.patches):
                for name, value in (("patch_N", patch.normal_force), ("patch_yc", patch.yc), ("patch_a", patch.a),
                                    ("patch_b", patch.b), ("patch_p0", patch.p0), ("patch_v_slide", patch.v_slide)):
                    inp[name][i] = value
                for k, strip in enumerate(patch.strips):
                    j = i * STRIPS_PER_PATCH + k
                    for name, value in (("strip_y", strip.y), ("strip_w", strip.w), ("strip_work", strip.work),
                                        ("strip_p", strip.p), ("strip_vs", strip.vs)):
                        inp[name][j] = value
            steps.append((phase, inp))
    return start, steps


def cranewear(*args, cwd, timeout: float = 600) -> subprocess.CompletedProcess:
    """The ``cranewear`` command of this environment, run in ``cwd``, output captured."""
    exe = Path(sys.executable).with_name("cranewear")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "orchestrator.cli"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout)


def synthetic_results(folder, depths: dict, cycles, name: str = "synthetic", amplification: str = "normal",
                      n_amp=100, cycles_per_iteration: int = 100):
    """A study results folder (orchestrator.results.write_tables) whose accumulated maximum depth
    after iteration k is ``depths[variant][k]`` (m) at ``cycles[k]`` real cycles (k = 0: 0, 0),
    the same for both wheels; ``n_amp`` the N of every iteration (a number or one per iteration)."""
    from orchestrator import results as results_io
    from orchestrator.study import parse_study

    n_it = len(cycles) - 1
    study = parse_study({"study": {"name": name, "output": str(folder), "iterations": n_it,
                                   "cycles_per_iteration": cycles_per_iteration,
                                   "profile_update": "both" if len(depths) == 2 else "update" in depths},
                         "wear": {"amplification": amplification, "N_amp": int(np.max(n_amp))}})
    n_amp = np.broadcast_to(n_amp, (n_it,))
    y = np.linspace(0.0, study.wheel.tread_width, TREAD_POINTS)
    rows, profiles = [], []
    for variant, depth in depths.items():
        for wheel in ("front", "rear"):
            for it in range(1, n_it + 1):
                rise = depth[it] - depth[it - 1]
                rows.append({"variant": variant, "iteration": it, "wheel": wheel, "real_cycles": int(cycles[it]),
                             "simulated_cycles": cycles_per_iteration * it, "amplification": int(n_amp[it - 1]),
                             "depth_max": depth[it], "depth_max_mm": depth[it] * 1e3, "depth_max_y": 0.03,
                             "depth_increment_max": rise,
                             "wear_rate_mm_per_1e4": rise * 1e7 / (cycles[it] - cycles[it - 1]), "volume": 1e-9,
                             "volume_unamplified": 1e-11, "volume_archard": 1e-11, "volume_lost": 0.0,
                             "out_of_roundness": 0.0, "update_exceeds_0_1mm": False})
            for it in range(0, n_it + 1):
                profiles += [{"variant": variant, "iteration": it, "wheel": wheel, "real_cycles": int(cycles[it]),
                              "y": float(yk), "wheel_dr": 0.0, "wear": depth[it]} for yk in y]
    results_io.write_tables(study, rows, profiles, complete=True, error="", run_id=name)
    return folder
