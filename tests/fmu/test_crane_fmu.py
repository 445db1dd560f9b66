"""Crane FMU round trip: the CasADi-generated C gives the outputs of the CasADi model
(components.crane, run by CasadiModel.simulate with the host's sub-stepping)."""

from __future__ import annotations

import math
from ctypes import byref

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.logging import addLoggerProxy

from components.crane import build_casadi_model
from fmus.build import build_fmu
from support import logging_callbacks

MODEL = build_casadi_model()


@pytest.fixture(scope="module")
def crane_fmu(tmp_path_factory):
    fmu = build_fmu("crane", tmp_path_factory.mktemp("crane"))
    md = read_model_description(str(fmu))
    return fmu, md, extract(str(fmu), unzipdir=str(tmp_path_factory.mktemp("crane_unzipped")))


def work_cycle(t: float) -> dict[str, float]:
    """Travel 0.5 m/s2 to 4 m/s and back, hoisting, a payload pick, a creep law that changes as
    the contact FMU would feed it back."""
    t1, t2 = 0.5, 8.5
    if t < t1:
        a, v, x = 0.0, 0.0, 0.0
    elif t < t2:
        a, v, x = 0.5, 0.5 * (t - t1), 0.25 * (t - t1) ** 2
    else:
        s = t - t2
        a, v, x = -0.5, 4.0 - 0.5 * s, 16.0 + 4.0 * s - 0.25 * s * s
    z = 2.0 + 1.5 * t if t < 8.0 else 14.0
    f22 = 7.0e6 * (1.0 + 0.1 * math.sin(t))
    return {"x_ref": x, "v_ref": v, "a_ref": a, "z_ref": z, "vz_ref": 1.5 if t < 8.0 else 0.0,
            "m_payload": 2000.0 if t < 3.0 else 800.0, "dFy_deta_front": -f22, "dFy_deta_rear": -0.9 * f22,
            "F_max_front": 12000.0 + 500.0 * math.cos(t), "Fx_c_front": 3000.0 * a, "dFx_deta_rear": 2.0e5,
            "r_roll_front": 0.2499, "xi_c_front": -1e-4 * a}


class Slave:
    """One crane instance driven through fmpy's thin FMI layer, inputs held over each step."""

    def __init__(self, crane_fmu, inputs, name="crane", messages=None, **parameters):
        _, md, unzipped = crane_fmu
        vr = {v.name: v.valueReference for v in md.modelVariables}
        self.u_vr = [vr[n] for n in MODEL.input_names]
        self.y_vr = [vr[n] for n in MODEL.output_names]
        self.inputs = inputs
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=name)  # fmt: skip
        self.fmu.instantiate(callbacks=self._callbacks(messages) if messages is not None else None)
        self.fmu.setupExperiment(startTime=0.0)
        if parameters:
            self.fmu.setReal([vr[k] for k in parameters], list(parameters.values()))
        self.fmu.enterInitializationMode()
        self.fmu.setReal(self.u_vr, list(MODEL.input_vector(inputs(0.0))))
        self.fmu.exitInitializationMode()
        self.rows = [self.fmu.getReal(self.y_vr)]

    def _callbacks(self, messages):
        callbacks = logging_callbacks(lambda status, message: messages.append((status, message)))
        addLoggerProxy(byref(callbacks))
        self._keep = callbacks
        return callbacks

    def run(self, t_stop: float, h: float) -> dict[str, np.ndarray]:
        for k in range(int(round(t_stop / h))):
            self.fmu.setReal(self.u_vr, list(MODEL.input_vector(self.inputs(k * h))))
            self.fmu.doStep(k * h, h)
            self.rows.append(self.fmu.getReal(self.y_vr))
        rows = np.array(self.rows)
        return {n: rows[:, j] for j, n in enumerate(MODEL.output_names)}

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def assert_same_outputs(fmu_out, ref_out):
    """Bit for bit: the generated C and CasADi's own evaluation of the same expressions."""
    for name in MODEL.output_names:
        np.testing.assert_array_equal(fmu_out[name], ref_out[name], err_msg=name)


@pytest.mark.parametrize("h, parameters", [
    (0.005, {}),
    (0.02, {}),  # four sub-steps of the host
    (0.002, {"x_mast": 0.8, "EI_mast": 2.0e9, "irr_seed": 7.0, "guide_clearance": 0.5e-3}),
])
def test_round_trip_against_the_casadi_model(crane_fmu, h, parameters):
    t_stop = 12.0
    slave = Slave(crane_fmu, work_cycle, **parameters)
    fmu_out = slave.run(t_stop, h)
    slave.close()
    ref = MODEL.simulate(parameters, work_cycle, t_stop, h)
    assert_same_outputs(fmu_out, ref.outputs)
    assert np.ptp(ref.outputs["N_front"]) > 1e4 and np.ptp(ref.outputs["mast_tip_dx"]) > 1e-2


def test_two_instances_are_independent(crane_fmu):
    a = Slave(crane_fmu, work_cycle, name="a")
    b = Slave(crane_fmu, lambda t: {"a_ref": 0.3, "v_ref": 1.0}, name="b", m_top=800.0)
    out_a, out_b = [], []
    for k in range(400):
        for slave, out in ((a, out_a), (b, out_b)):
            slave.fmu.setReal(slave.u_vr, list(MODEL.input_vector(slave.inputs(k * 0.005))))
            slave.fmu.doStep(k * 0.005, 0.005)
            out.append(slave.fmu.getReal(slave.y_vr))
    a.close()
    b.close()
    ref_a = MODEL.simulate({}, work_cycle, 2.0, 0.005).outputs
    ref_b = MODEL.simulate({"m_top": 800.0}, lambda t: {"a_ref": 0.3, "v_ref": 1.0}, 2.0, 0.005).outputs
    for out, ref in ((out_a, ref_a), (out_b, ref_b)):
        rows = np.array(out)
        assert_same_outputs({n: np.r_[ref[n][0], rows[:, j]] for j, n in enumerate(MODEL.output_names)}, ref)


def test_creep_inputs_start_at_the_nominal_patch_so_the_crane_runs_alone(crane_fmu):
    fmu, md, _ = crane_fmu
    starts = {v.name: float(v.start) for v in md.modelVariables if v.causality == "input"}
    table = {v.name: v.start for v in MODEL.variables if v.causality == "input"}
    assert starts == pytest.approx(table, rel=1e-15)
    result = simulate_fmu(str(fmu), stop_time=1.0, step_size=0.005, output=["N_front", "eta_front", "x"])
    assert np.all(np.isfinite(result["N_front"])) and np.all(result["N_front"] > 0)
    assert np.all(np.abs(result["x"]) < 1e-6)  # at rest it stays


@pytest.mark.parametrize("start_values, expected", [
    ({"m_mast": 0.0}, "m_mast must be > 0"),
    ({"L_mast": -1.0}, "L_mast must be > 0"),
    ({"z_carriage_max": 31.0}, "z_carriage_max must be <= L_mast"),
    ({"guide_clearance": 0.0}, "guide_clearance must be > 0"),
])
def test_invalid_parameter_fails_initialization_with_a_message(crane_fmu, start_values, expected):
    fmu, _, _ = crane_fmu
    messages = []

    def logger(env, instance, status, category, message):
        messages.append((status, message.decode()))

    with pytest.raises(Exception, match="failed with status 3"):
        simulate_fmu(str(fmu), stop_time=0.1, step_size=0.005, start_values=start_values, logger=logger)
    errors = [m for status, m in messages if status == 3]  # fmi2Error
    assert any(expected in m for m in errors), messages


def test_nan_input_is_an_error_that_names_the_input(crane_fmu):
    messages = []
    slave = Slave(crane_fmu, lambda t: {"v_ref": float("nan")} if t > 0.0 else {}, messages=messages)
    with pytest.raises(Exception, match="status 3"):
        slave.run(0.01, 0.005)
    slave.fmu.freeInstance()
    assert any(status == 3 and "v_ref" in m and "not finite" in m for status, m in messages), messages
