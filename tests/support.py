"""Helpers shared by several test files (on the test path through pytest's ``pythonpath``)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

from components.variables import STRIPS_PER_PATCH
from components.wear.model import zero_inputs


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
