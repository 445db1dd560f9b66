"""Wear FMU round trip: the C kernel gives the outputs of components.wear.model for both methods
and every amplification, writes its grid as .npy and refuses bad parameters and NaN inputs."""

from __future__ import annotations


import numpy as np
import pytest
from fmpy import extract, read_model_description

from components.variables import MAX_STRIPS, TREAD_POINTS
from components.wear.grid import read_grid
from components.wear.model import PAPER, STRIP, WearModel, WearParameters, zero_inputs
from fmus.build import build_fmu
from support import logged_slave, rolling_inputs as _rolling_inputs

SCALARS = ("s_roll", "V", "N", "yc", "a", "b", "p0", "v_slide")
STRIPS = ("strip_y", "strip_work", "strip_p", "strip_vs")
REALS = ("volume_archard", "volume", "volume_lost", "depth_max", "depth_max_y", "depth_max_cell", "out_of_roundness")
PROFILES = ("depth_profile", "depth_profile_max", "wheel_dr_new")
INTEGERS = ("method", "amplification", "N_amp", "seed")


def rolling_inputs(t, **kw):
    """The shared rolling wheel, ramping up in 0.5 s."""
    return _rolling_inputs(t, **{"t_ramp": 0.5, **kw})


@pytest.fixture(scope="module")
def wear_fmu(tmp_path_factory):
    fmu = build_fmu("wear", tmp_path_factory.mktemp("wear"))
    md = read_model_description(str(fmu))
    return md, extract(str(fmu), unzipdir=str(tmp_path_factory.mktemp("wear_unzipped")))


class Slave:
    """One wear instance driven through fmpy's thin FMI layer, its log kept."""

    def __init__(self, wear_fmu, params: WearParameters, s_roll0: float = 0.0):
        md, unzipped = wear_fmu
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.messages: list[str] = []
        self.fmu, self.callbacks = logged_slave(md, unzipped, "wear_front", self.messages)
        self.fmu.setupExperiment(startTime=0.0)
        for name in WearParameters.names():
            value = getattr(params, name)
            if name == "wheel_dr":
                self.fmu.setReal([self.vr[f"wheel_dr[{k}]"] for k in range(TREAD_POINTS)], list(value))
            elif name == "output_path":
                self.fmu.setString([self.vr[name]], [value])
            elif name == "volume_conserving":
                self.fmu.setBoolean([self.vr[name]], [bool(value)])
            elif name in INTEGERS:
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])
        self.inputs = [self.vr[n] for n in SCALARS] + [self.vr[f"{a}[{j}]"] for a in STRIPS for j in range(MAX_STRIPS)]
        self.time = 0.0

    def set_inputs(self, inp):
        values = [float(inp[n]) for n in SCALARS] + [float(x) for a in STRIPS for x in inp[a]]
        self.fmu.setReal(self.inputs, values)

    def initialize(self, inp):
        self.fmu.enterInitializationMode()
        self.set_inputs(inp)
        self.fmu.exitInitializationMode()

    def step(self, inp, h):
        self.set_inputs(inp)
        self.fmu.doStep(self.time, h)
        self.time += h

    def outputs(self):
        out = {n: self.fmu.getReal([self.vr[n]])[0] for n in REALS}
        for base in PROFILES:
            out[base] = np.array(self.fmu.getReal([self.vr[f"{base}[{k}]"] for k in range(TREAD_POINTS)]))
        out["update_exceeds_limit"] = bool(self.fmu.getBoolean([self.vr["update_exceeds_limit"]])[0])
        return out

    def close(self):
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


def run_both(wear_fmu, params, h=0.01, t_end=1.0):
    model = WearModel(params, s_roll=rolling_inputs(0.0)["s_roll"])
    slave = Slave(wear_fmu, params)
    slave.initialize(rolling_inputs(0.0))
    for k in range(1, int(round(t_end / h)) + 1):
        inp = rolling_inputs(k * h)
        model.step(inp, h)
        slave.step(inp, h)
    return model, slave


def assert_same(fmu_out, py_out):
    for name in REALS + PROFILES:
        scale = np.max(np.abs(py_out[name])) or 1.0
        assert np.max(np.abs(np.asarray(fmu_out[name]) - py_out[name])) <= 1e-12 * scale, name
    assert fmu_out["update_exceeds_limit"] == py_out["update_exceeds_limit"]


@pytest.mark.parametrize("method", [PAPER, STRIP])
@pytest.mark.parametrize("amplification", [0, 1, 2, 3])
def test_fmu_equals_python(wear_fmu, method, amplification):
    params = WearParameters(method=method, amplification=amplification, seed=7, smoothing=3e-3,
                            wheel_dr=tuple(np.linspace(0.0, 2e-6, TREAD_POINTS)))
    model, slave = run_both(wear_fmu, params)
    try:
        fmu_out, py_out = slave.outputs(), model.outputs()
        assert py_out["volume"] > 0.0
        assert_same(fmu_out, py_out)
    finally:
        slave.close()


@pytest.mark.parametrize("method", [PAPER, STRIP])
def test_outputs_read_every_step_follow_every_step(wear_fmu, method):
    """An observer reading every output after every step (twice) sees the Python model's values
    of that step: what the FMU computes when first asked is kept only until the next doStep."""
    params = WearParameters(method=method, amplification=2, N_amp=200, seed=3, smoothing=2e-3)
    model = WearModel(params, s_roll=rolling_inputs(0.0)["s_roll"])
    slave = Slave(wear_fmu, params)
    try:
        slave.initialize(rolling_inputs(0.0))
        for k in range(1, 31):
            inp = rolling_inputs(k * 0.02)
            model.step(inp, 0.02)
            slave.step(inp, 0.02)
            first = slave.outputs()
            assert_same(first, model.outputs())
            again = slave.outputs()
            assert all(np.array_equal(first[n], again[n]) for n in first)
        assert model.outputs()["volume"] > 0.0
    finally:
        slave.close()


def test_fmu_equals_python_on_a_fine_grid_with_volume_conserving_stamps(wear_fmu):
    for method in (PAPER, STRIP):
        params = WearParameters(method=method, cell=0.5e-3, volume_conserving=True, amplification=2, N_amp=50)
        model, slave = run_both(wear_fmu, params, h=0.02, t_end=0.6)
        try:
            assert_same(slave.outputs(), model.outputs())
        finally:
            slave.close()


def test_fmu_strip_volume_and_step_independence(wear_fmu):
    volumes = []
    for h in (0.0025, 0.005, 0.01):
        model, slave = run_both(wear_fmu, WearParameters(method=STRIP, amplification=0), h=h, t_end=0.5)
        out = slave.outputs()
        slave.close()
        assert out["volume"] == pytest.approx(out["volume_archard"], rel=1e-12)
        volumes.append((out["volume"], out["depth_max"]))
    for v, d in volumes[1:]:
        assert v == pytest.approx(volumes[0][0], rel=1e-12)
        assert d == pytest.approx(volumes[0][1], rel=0.02)


def test_fmu_writes_its_grid_as_npy(wear_fmu, tmp_path):
    path = tmp_path / "wear_front.npy"
    params = WearParameters(method=STRIP, output_path=str(path))
    model, slave = run_both(wear_fmu, params, h=0.01, t_end=0.5)
    slave.close()
    grid = read_grid(path, model.grid)
    assert np.max(np.abs(grid - model.depth)) <= 1e-12 * model.depth.max()
    assert model.grid.volume(grid) == pytest.approx(model.volume_archard, rel=1e-12)


def test_large_update_is_flagged_and_logged(wear_fmu):
    params = WearParameters(method=PAPER, amplification=1, N_amp=100000)
    model, slave = run_both(wear_fmu, params, h=0.01, t_end=0.5)
    try:
        out = slave.outputs()
        assert out["update_exceeds_limit"] and model.outputs()["update_exceeds_limit"]
        assert any("0.1 mm" in m for m in slave.messages)
    finally:
        slave.close()


def test_nothing_happens_at_standstill(wear_fmu):
    slave = Slave(wear_fmu, WearParameters(method=STRIP))
    inp = rolling_inputs(0.7)
    slave.initialize(inp)
    for _ in range(10):
        slave.step(inp, 0.005)
    out = slave.outputs()
    slave.close()
    assert out["volume_archard"] == 0.0 and out["depth_max_cell"] == 0.0


def test_bad_parameters_are_refused_by_name(wear_fmu):
    slave = Slave(wear_fmu, WearParameters())
    slave.fmu.setReal([slave.vr["cell"]], [-1e-3])
    slave.fmu.setInteger([slave.vr["amplification"]], [7])
    with pytest.raises(Exception):
        slave.initialize(zero_inputs())
    text = "\n".join(slave.messages)
    assert "cell" in text and "amplification" in text
    slave.fmu.freeInstance()


def test_nan_input_is_an_error_naming_it(wear_fmu):
    slave = Slave(wear_fmu, WearParameters(method=STRIP))
    slave.initialize(rolling_inputs(0.1))
    inp = rolling_inputs(0.2)
    inp["strip_p"][3] = float("nan")
    with pytest.raises(Exception):
        slave.step(inp, 0.005)
    assert any("strip_p[3]" in m for m in slave.messages)
    slave.fmu.freeInstance()
