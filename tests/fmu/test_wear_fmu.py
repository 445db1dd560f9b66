"""Wear FMU round trip: the C kernel gives the outputs of components.wear.model for both methods
and every amplification (the contact statistics of the wearing steps included), writes its grid
as .npy and refuses bad parameters and NaN inputs."""

from __future__ import annotations


import numpy as np
import pytest
from fmpy import extract, read_model_description

from components.variables import MAX_PATCHES, MAX_STRIPS, STRIPS_PER_PATCH, TREAD_POINTS
from components.wear.analysis import profile_centroid
from components.wear.grid import read_grid
from components.wear.model import (PAPER, PATCH_INPUTS, SCALAR_INPUTS, STRIP, STRIP_INPUTS, WearModel, WearParameters,
                                   zero_inputs)
from fmus.build import build_fmu
from components.wear.contact_stats import JENDEL_REGIONS
from support import (JENDEL_RUN_H, JENDEL_RUN_WEAR_FROM, Patch, jendel_run_inputs, logged_slave, patch_inputs,
                     rolling_inputs as _rolling_inputs)

REALS = ("volume_archard", "volume", "volume_lost", "depth_max", "depth_max_y", "depth_max_cell", "out_of_roundness",
         "p0_max", "p0_mean", "a_mean", "b_mean", "multi_patch_share", "yc_mean", "yc_std", "gross_slip_time",
         "volume_gross_slip")
PROFILES = ("depth_profile", "depth_profile_max", "wheel_dr_new")
ARRAYS = {"volume_region": JENDEL_REGIONS, **{name: TREAD_POINTS for name in PROFILES}}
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
            elif name in ("volume_conserving", "sigma_measured"):
                self.fmu.setBoolean([self.vr[name]], [bool(value)])
            elif name in INTEGERS:
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setReal([self.vr[name]], [float(value)])
        self.inputs = ([self.vr[n] for n in SCALAR_INPUTS]
                       + [self.vr[f"{a}[{i}]"] for a in PATCH_INPUTS for i in range(MAX_PATCHES)]
                       + [self.vr[f"{a}[{j}]"] for a in STRIP_INPUTS for j in range(MAX_STRIPS)])
        self.time = 0.0

    def set_inputs(self, inp):
        values = [float(inp[n]) for n in SCALAR_INPUTS] + [float(x) for a in PATCH_INPUTS + STRIP_INPUTS for x in inp[a]]
        self.fmu.setReal(self.inputs, values)
        self.fmu.setBoolean([self.vr["gross_slip"]], [bool(inp.get("gross_slip", False))])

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
        for base, n in ARRAYS.items():
            out[base] = np.array(self.fmu.getReal([self.vr[f"{base}[{k}]"] for k in range(n)]))
        out["update_exceeds_limit"] = bool(self.fmu.getBoolean([self.vr["update_exceeds_limit"]])[0])
        return out

    def close(self):
        try:
            self.fmu.terminate()
        finally:
            self.fmu.freeInstance()


def run_both(wear_fmu, params, h=0.01, t_end=1.0, inputs=rolling_inputs):
    model = WearModel(params, s_roll=inputs(0.0)["s_roll"])
    slave = Slave(wear_fmu, params)
    slave.initialize(inputs(0.0))
    for k in range(1, int(round(t_end / h)) + 1):
        inp = inputs(k * h)
        model.step(inp, h)
        slave.step(inp, h)
    return model, slave


#: Three patches in all strip slots: different places, sizes, loads, sliding; graded strip widths.
THREE = (Patch(yc=0.0123, b=3e-3, n_strips=STRIPS_PER_PATCH, graded=True),
         Patch(yc=0.0302, a=4e-3, b=2.5e-3, normal_force=2e4, creep=0.06, n_strips=STRIPS_PER_PATCH, graded=True),
         Patch(yc=0.0477, a=3e-3, b=2e-3, normal_force=1e4, creep=0.08, n_strips=STRIPS_PER_PATCH, graded=True))


def three_patches(t):
    return patch_inputs(t, THREE, t_ramp=0.5)


def assert_same(fmu_out, py_out):
    for name in REALS + tuple(ARRAYS):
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
def test_fmu_equals_python_with_three_patches_in_every_slot(wear_fmu, method):
    params = WearParameters(method=method, amplification=3, smoothing=2e-3)
    model, slave = run_both(wear_fmu, params, inputs=three_patches)
    try:
        py_out = model.outputs()
        single, single_slave = run_both(wear_fmu, params, inputs=lambda t: patch_inputs(t, THREE[:1], t_ramp=0.5))
        single_slave.close()
        assert py_out["volume_archard"] > 1.5 * single.volume_archard  # the other patches wear too
        assert_same(slave.outputs(), py_out)
    finally:
        slave.close()


@pytest.mark.parametrize("method", [PAPER, STRIP])
def test_fmu_equals_python_through_all_jendel_regions(wear_fmu, method):
    """Warm-up, three patches, standstill, region 3, a loaded patch that does not slide
    (tests/support.py JENDEL_RUN; tests/unit/wear/test_contact_stats.py checks the Python)."""
    params = WearParameters(method=method, wear_from=JENDEL_RUN_WEAR_FROM)
    start, steps = jendel_run_inputs()
    model = WearModel(params, s_roll=start["s_roll"])
    slave = Slave(wear_fmu, params)
    try:
        slave.initialize(start)
        for _, inp in steps:
            model.step(inp, JENDEL_RUN_H)
            slave.step(inp, JENDEL_RUN_H)
        py_out, fmu_out = model.outputs(), slave.outputs()
        assert np.all(py_out["volume_region"] > 0.0) and 0.0 < py_out["multi_patch_share"] < 1.0
        assert 0.0 < py_out["volume_gross_slip"] < py_out["volume_archard"] and py_out["yc_std"] > 1e-3
        assert_same(fmu_out, py_out)
        assert float(np.sum(fmu_out["volume_region"])) == pytest.approx(fmu_out["volume_archard"], rel=1e-12)
    finally:
        slave.close()


@pytest.mark.parametrize("amplification", [2, 3])
@pytest.mark.parametrize("method", [PAPER, STRIP])
def test_fmu_equals_python_amplifying_with_the_measured_sigma(wear_fmu, method, amplification):
    """sigma_measured: eq. (7) with the run's own yc_std (four patch positions, yc_std about
    10 mm), read twice (the kernel is made once per changed sigma) and after more steps."""
    params = WearParameters(method=method, amplification=amplification, sigma_measured=True, sigma=5e-3, seed=3,
                            wear_from=JENDEL_RUN_WEAR_FROM)
    start, steps = jendel_run_inputs()
    model = WearModel(params, s_roll=start["s_roll"])
    slave = Slave(wear_fmu, params)
    fixed = WearModel(WearParameters(method=method, amplification=amplification, sigma=5e-3, seed=3,
                                     wear_from=JENDEL_RUN_WEAR_FROM), s_roll=start["s_roll"])
    try:
        slave.initialize(start)
        for k, (_, inp) in enumerate(steps):
            model.step(inp, JENDEL_RUN_H)
            fixed.step(inp, JENDEL_RUN_H)
            slave.step(inp, JENDEL_RUN_H)
            if k in (12, 13, 30):
                py_out = model.outputs()
                assert_same(slave.outputs(), py_out)
                assert_same(slave.outputs(), py_out)
        py_out = model.outputs()
        assert_same(slave.outputs(), py_out)
        # the measured sigma is not the parameter's, and amplifying with it differs from amplifying with 5 mm
        assert py_out["yc_std"] > 5e-3 * 1.5
        assert np.max(np.abs(py_out["wheel_dr_new"] - fixed.outputs()["wheel_dr_new"])) > 1e-3 * np.max(py_out["wheel_dr_new"])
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


@pytest.mark.parametrize("method", [PAPER, STRIP])
@pytest.mark.parametrize("y0", [0.030, 0.02777])
def test_fmu_profile_centroid_is_where_the_wear_is(wear_fmu, method, y0):
    """The FMU's depth_profile and profile update of a track symmetric about y0 have their
    centroid at y0 within 0.05 mm (tests/unit/wear/test_patches.py for the Python)."""
    params = WearParameters(method=method, amplification=3)
    _, slave = run_both(wear_fmu, params, inputs=lambda t: patch_inputs(t, [Patch(yc=y0, b=3e-3)], t_ramp=0.5))
    try:
        out = slave.outputs()
    finally:
        slave.close()
    y = np.linspace(0.0, params.tread_width, TREAD_POINTS)
    assert profile_centroid(y, out["depth_profile"]) == pytest.approx(y0, abs=5e-5)
    assert profile_centroid(y, out["wheel_dr_new"] - np.array(params.wheel_dr)) == pytest.approx(y0, abs=5e-5)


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


@pytest.mark.parametrize("name, slot, value", [("patch_v_slide", 2, float("inf")), ("strip_w", 40, -1e-4)])
def test_bad_patch_or_strip_input_is_an_error_naming_it(wear_fmu, name, slot, value):
    slave = Slave(wear_fmu, WearParameters(method=PAPER))
    slave.initialize(three_patches(0.1))
    inp = three_patches(0.2)
    inp[name][slot] = value
    with pytest.raises(Exception):
        slave.step(inp, 0.005)
    assert any(f"{name}[{slot}]" in m for m in slave.messages)
    slave.fmu.freeInstance()
