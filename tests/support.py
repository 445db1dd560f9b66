"""Helpers shared by several test files (on the test path through pytest's ``pythonpath``)."""

from __future__ import annotations

import importlib.util
import math
import subprocess
import sys
from pathlib import Path
from typing import Callable

import numpy as np
from fmpy.fmi2 import (FMU2Slave, calloc, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, free)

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


def rolling_inputs(t, v_max=4.0, t_ramp=1.0, a=6e-3, b=4e-3, normal_force=3e4, yc=0.0305, creep=0.003, n_strips=12):
    """Wear inputs of a wheel accelerating smoothly to v_max over t_ramp, then rolling on, under
    a constant Hertz patch; strips carry p_j |s| pi a_j / 2 (elliptic pressure, uniform creep)."""
    if t < t_ramp:
        s = v_max * (t / 2 - t_ramp * math.sin(math.pi * t / t_ramp) / (2 * math.pi))
        v = v_max * (1 - math.cos(math.pi * t / t_ramp)) / 2
    else:
        s, v = v_max * t_ramp / 2 + v_max * (t - t_ramp), v_max
    inp = zero_inputs()
    p0 = 3 * normal_force / (2 * math.pi * a * b)
    inp.update(s_roll=s, V=v, N=normal_force, yc=yc, a=a, b=b, p0=p0, v_slide=creep * v)
    eta = (np.arange(n_strips) + 0.5) / n_strips * 2 - 1
    pj = p0 * np.sqrt(1 - eta ** 2)
    inp["strip_y"][:n_strips] = yc + eta * b
    inp["strip_p"][:n_strips] = pj
    inp["strip_work"][:n_strips] = pj * creep * math.pi * a * np.sqrt(1 - eta ** 2) / 2
    inp["strip_vs"][:n_strips] = creep * v
    return inp


def cranewear(*args, cwd, timeout: float = 600) -> subprocess.CompletedProcess:
    """The ``cranewear`` command of this environment, run in ``cwd``, output captured."""
    exe = Path(sys.executable).with_name("cranewear")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "orchestrator.cli"]
    return subprocess.run([*cmd, *args], capture_output=True, text=True, cwd=cwd, timeout=timeout)
