"""Contact FMU round trip: the C kernel gives the outputs of components.contact.model for a new
and a grooved wheel over inputs of a moving crane, and refuses bad parameters and NaN inputs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException

from components.contact.model import ContactModel, output_names
from components.variables import MAX_STRIPS, TREAD_POINTS
from fmus.build import build_fmu
from support import logged_slave

INPUTS = ("N", "V", "dy", "yaw", "Fx", "eta")
H = 0.005


@pytest.fixture(scope="module")
def contact_fmu(tmp_path_factory):
    fmu = build_fmu("contact", tmp_path_factory.mktemp("contact"))
    md = read_model_description(str(fmu))
    return md, extract(str(fmu), unzipdir=str(tmp_path_factory.mktemp("contact_unzipped")))


def grooved_profile(depth=3e-4, half_width=0.012):
    """A worn tread: a parabolic groove of the given depth (m) around the tread centre."""
    y = np.linspace(0.0, 0.060, TREAD_POINTS)
    return np.where(np.abs(y - 0.030) < half_width, depth * (1.0 - ((y - 0.030) / half_width) ** 2), 0.0)


class Slave:
    """One contact instance driven through fmpy's thin FMI layer, its log kept."""

    def __init__(self, contact_fmu, reals=None, integers=None):
        md, unzipped = contact_fmu
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.messages: list[str] = []
        self.fmu, self.callbacks = logged_slave(md, unzipped, "contact_front", self.messages)
        self.fmu.setupExperiment(startTime=0.0)
        for name, value in (reals or {}).items():
            self.fmu.setReal([self.vr[name]], [float(value)])
        for name, value in (integers or {}).items():
            self.fmu.setInteger([self.vr[name]], [int(value)])
        self.time = 0.0
        self.outputs = output_names()

    def set_inputs(self, inp):
        self.fmu.setReal([self.vr[n] for n in INPUTS], [float(inp[n]) for n in INPUTS])

    def initialize(self, inp):
        self.fmu.enterInitializationMode()
        self.set_inputs(inp)
        self.fmu.exitInitializationMode()

    def step(self, inp):
        self.set_inputs(inp)
        self.fmu.doStep(self.time, H)
        self.time += H

    def read(self):
        out = {}
        for name in self.outputs:
            if self.types[name] == "Boolean":
                out[name] = bool(self.fmu.getBoolean([self.vr[name]])[0])
            else:
                out[name] = self.fmu.getReal([self.vr[name]])[0]
        return out

    def close(self):
        try:
            self.fmu.terminate()
        except FMICallException:
            pass
        self.fmu.freeInstance()


def crane_inputs(n_steps, seed=3):
    """Inputs of a moving crane: accelerating, cruising, braking at +-0.5 m/s^2, reversing, a
    standstill; N about 68 kN with mast sway, dy within +-2 mm, small lateral creepage; one
    lift-off (N = 0), one demand above mu N, one step centred on the groove (two points)."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(n_steps):
        t = k * 0.09
        phase = k % 40
        V = 4.0 * math.sin(2 * math.pi * phase / 40) if phase < 36 else 0.0
        accel = 4.0 * 2 * math.pi / 40 / 0.09 * math.cos(2 * math.pi * phase / 40) * 0.02
        out.append(dict(N=68000 + 4000 * math.sin(1.3 * t) + 200 * rng.standard_normal(), V=V,
                        dy=0.002 * math.sin(0.7 * t), yaw=1e-4 * math.sin(0.5 * t),
                        Fx=float(np.clip(19000 * accel + 300 * math.copysign(1, V), -10000, 10000)),
                        eta=2e-4 * math.sin(2.1 * t)))
    out.insert(7, dict(N=0.0, V=2.0, dy=0.0, yaw=0.0, Fx=500.0, eta=0.0))
    out.insert(11, dict(N=68000.0, V=3.0, dy=0.0, yaw=0.0, Fx=25000.0, eta=0.0))
    out.insert(15, dict(N=68000.0, V=2.5, dy=0.0, yaw=0.0, Fx=3000.0, eta=1e-4))
    return out


def assert_outputs_match(fmu_out, oracle, context):
    for name, expected in oracle.items():
        got = fmu_out[name]
        if isinstance(expected, bool):
            assert got == expected, (name, context)
        else:
            assert math.isfinite(got), (name, context)
            assert got == pytest.approx(expected, rel=1e-6, abs=1e-9 * (1.0 + abs(expected))), (name, context)


#: A tread of the paper study after a few profile updates: a 0.44 mm groove whose sharp shoulder
#: at 19-20 mm carries the contact (equivalent curvature over the patch, not the local one).
WORN = np.concatenate([np.zeros(15), 1e-3 * np.array([0.0, 0.0, 0.01, 0.02, 0.03, 0.09, 0.19, 0.3, 0.39, 0.42, 0.44, 0.44,
                                                      0.42, 0.37, 0.32, 0.29, 0.29, 0.29, 0.29, 0.29, 0.28, 0.25, 0.22,
                                                      0.19, 0.17, 0.15, 0.12, 0.08, 0.04, 0.01, 0.0]), np.zeros(15)])


@pytest.mark.parametrize("profile, N_ref", [("new", None), ("grooved", None), ("worn", None), ("worn", 0.0),
                                            ("worn", 40000.0)])
def test_fmu_gives_the_outputs_of_the_python_model(contact_fmu, profile, N_ref):
    wheel_dr = {"new": np.zeros(TREAD_POINTS), "grooved": grooved_profile(), "worn": WORN}[profile]
    reals = {f"wheel_dr[{k}]": wheel_dr[k] for k in range(TREAD_POINTS)}
    params = {"wheel_dr": wheel_dr}
    if N_ref is not None:
        reals["N_ref"] = params["N_ref"] = N_ref
    model = ContactModel(params)
    slave = Slave(contact_fmu, reals)
    steps = crane_inputs(60)
    try:
        slave.initialize(steps[0])
        assert_outputs_match(slave.read(), model.evaluate(**steps[0]), "initialization")
        for k, inp in enumerate(steps):
            slave.step(inp)
            assert_outputs_match(slave.read(), model.step(**inp), (k, inp))
    finally:
        slave.close()


def test_fmu_grid_parameters_and_unused_strips(contact_fmu):
    slave = Slave(contact_fmu, {"mu": 0.3}, {"n_strips": 7, "n_elem": 20})
    model = ContactModel({"mu": 0.3, "n_strips": 7, "n_elem": 20})
    inp = dict(N=50000.0, V=-1.5, dy=-0.001, yaw=0.0, Fx=-4000.0, eta=3e-4)
    try:
        slave.initialize(inp)
        slave.step(inp)
        out = slave.read()
        assert_outputs_match(out, model.step(**inp), inp)
        assert all(out[f"strip_y[{j}]"] == 0.0 for j in range(7, 20))
    finally:
        slave.close()


def test_nan_input_makes_do_step_fail_with_a_message(contact_fmu):
    slave = Slave(contact_fmu)
    try:
        slave.initialize(dict(N=68000.0, V=1.0, dy=0.0, yaw=0.0, Fx=100.0, eta=0.0))
        with pytest.raises(FMICallException):
            slave.step(dict(N=68000.0, V=1.0, dy=math.nan, yaw=0.0, Fx=100.0, eta=0.0))
        assert any("dy" in m and "not finite" in m for m in slave.messages)
    finally:
        slave.close()


@pytest.mark.parametrize("reals, integers, field", [
    ({"mu": -0.1}, {}, "mu"),
    ({"nu": 0.7}, {}, "nu"),
    ({"rail_offset": 0.08}, {}, "rail_offset"),
    ({"wheel_dr[5]": math.nan}, {}, "wheel_dr[5]"),
    ({"N_ref": -1.0}, {}, "N_ref"),
    ({"N_ref": math.inf}, {}, "N_ref"),
    ({}, {"n_strips": MAX_STRIPS + 1}, "n_strips"),
    ({}, {"n_elem": 1}, "n_elem"),
])
def test_bad_parameters_are_refused_naming_the_field(contact_fmu, reals, integers, field):
    slave = Slave(contact_fmu, reals, integers)
    try:
        with pytest.raises(FMICallException):
            slave.initialize(dict(N=68000.0, V=1.0, dy=0.0, yaw=0.0, Fx=100.0, eta=0.0))
        assert any(m.startswith(field) or f"{field}:" in m for m in slave.messages), slave.messages
    finally:
        slave.close()
