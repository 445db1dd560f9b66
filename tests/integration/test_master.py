"""The fixed-step master: accuracy against an analytic solution, its two loops, recording,
and failures (issue: foundation, parts 4 and 5)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from fmus.examples import LAG
from fmus.examples.oscillator import OSC_COUPLING, OSC_MASS, analytic
from orchestrator.engine.errors import SimulationError
from orchestrator.engine.master import Master, simulate
from orchestrator.engine.recorder import ParquetRecorder, read_metadata


@pytest.fixture(scope="module")
def osc(fmu_path):
    return fmu_path(OSC_MASS), fmu_path(OSC_COUPLING)


def _oscillator(osc, step, scheme, every=1):
    mass, coupling = osc
    return {
        "instances": {"m": {"fmu": mass}, "c": {"fmu": coupling}},
        "connections": [{"src": "m.x1", "dst": "c.x1"}, {"src": "m.v1", "dst": "c.v1"}, {"src": "c.F", "dst": "m.F"}],
        "step": step, "stop": 1.0, "scheme": scheme,
        "record": {"signals": ["m.x1", "m.v1", "c.x2"], "every": every},
    }


def _max_error(result) -> float:
    exact = np.array([analytic(t) for t in result.data[:, 0]])
    return float(np.abs(result.data[:, 1] - exact[:, 0]).max())


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_coupling_error_falls_at_first_order(osc, scheme):
    """Zero-order hold of the coupling signals: global error O(H) for both schemes."""
    steps = [0.004, 0.002, 0.001, 0.0005]
    errors = [_max_error(simulate(_oscillator(osc, h, scheme, every=int(round(0.004 / h))))) for h in steps]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.diff(errors) < 0)
    assert 0.9 < orders[-1] < 1.15, orders
    assert errors[-1] < {"gauss-seidel": 0.02, "jacobi": 0.05}[scheme]


def test_gauss_seidel_is_more_accurate_than_jacobi(osc):
    gs = _max_error(simulate(_oscillator(osc, 0.001, "gauss-seidel")))
    jac = _max_error(simulate(_oscillator(osc, 0.001, "jacobi")))
    assert gs < jac


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_native_loop_equals_the_python_loop(osc, scheme):
    a = simulate(_oscillator(osc, 0.002, scheme), native=True)
    b = simulate(_oscillator(osc, 0.002, scheme), native=False)
    np.testing.assert_array_equal(a.data, b.data)


def test_initial_values_are_exchanged_before_the_first_step(osc):
    """At t = 0 the coupling already sees x1 = x1_0 = 1: its force output is k (x2 - x1) = -400 N."""
    m = Master(_oscillator(osc, 0.001, "gauss-seidel"))
    m.initialize()
    assert m.get("c.F") == pytest.approx(-400.0)
    m.free()


def _chain(lag, **lag0):
    return {
        "instances": {"a": {"fmu": lag, "parameters": {"tau": 0.1, **lag0}}, "b": {"fmu": lag, "parameters": {"tau": 0.1}}},
        "connections": [{"src": "a.y", "dst": "b.u"}],
        "step": 0.01, "stop": 1.0,
        "record": {"signals": ["a.y", "b.y"], "every": 5},
    }


def test_recorder_streams_parquet_with_the_configuration(fmu_path, tmp_path):
    system = _chain(fmu_path(LAG), y0=1.0)
    out = tmp_path / "run.parquet"
    result = simulate(system, ParquetRecorder(out, {"system": system}, batch_rows=7))
    frame = pd.read_parquet(out)
    assert list(frame.columns) == ["time", "a.y", "b.y"]
    assert len(frame) == 21 and frame["time"].iloc[-1] == pytest.approx(1.0)
    # a: y0 = 1, input 0 -> exp(-t / tau) exactly at the communication points
    np.testing.assert_allclose(frame["a.y"], np.exp(-frame["time"] / 0.1), rtol=1e-12)
    meta = read_metadata(out)
    assert meta["cranewear.complete"] == "true"
    assert json.loads(meta["cranewear.config"])["system"]["step"] == 0.01
    assert result.complete and result.steps == 100


@pytest.mark.parametrize("native", [True, False])
def test_a_failing_fmu_stops_the_run_and_keeps_the_rows(fmu_path, tmp_path, native):
    system = _chain(fmu_path(LAG), fail_at=0.503)
    out = tmp_path / "run.parquet"
    with pytest.raises(SimulationError) as info:
        simulate(system, ParquetRecorder(out), native=native)
    e = info.value
    assert e.instance == "a" and e.status == "Error"
    assert e.time == pytest.approx(0.50)
    assert any("failing on purpose" in line for line in e.log)
    frame = pd.read_parquet(out)
    assert frame["time"].iloc[-1] == pytest.approx(0.50)  # rows up to the last finished step are kept
    meta = read_metadata(out)
    assert meta["cranewear.complete"] == "false" and "instance 'a'" in meta["cranewear.error"]


@pytest.mark.parametrize("native", [True, False])
def test_a_nan_output_stops_the_run(fmu_path, native):
    system = _chain(fmu_path(LAG), nan_at=0.2)
    with pytest.raises(SimulationError) as info:
        simulate(system, native=native)
    assert info.value.instance == "a" and "non-finite output y" in info.value.status
    assert info.value.time == pytest.approx(0.21)
    assert info.value.result.complete is False


def test_recorded_columns_carry_their_own_signals(osc):
    """Signals of several instances, interleaved in the spec: each column holds its own signal,
    whatever the order they are asked for in."""
    system = _oscillator(osc, 0.002, "gauss-seidel")
    frames = []
    for order in (["c.x2", "m.x1", "c.F", "m.v1"], ["m.v1", "c.F", "m.x1", "c.x2"]):
        system["record"]["signals"] = order
        for native in (True, False):
            frames.append(simulate(system, native=native).frame())
    for f in frames[1:]:
        for col in ("m.x1", "m.v1", "c.x2", "c.F"):
            np.testing.assert_array_equal(f[col], frames[0][col])
    exact = np.array([analytic(t) for t in frames[0]["time"]])
    assert np.abs(frames[0]["m.x1"] - exact[:, 0]).max() < 0.1
    assert np.abs(frames[0]["c.x2"] - exact[:, 2]).max() < 0.1


@pytest.mark.parametrize("native", [True, False])
def test_reinitialize_restarts_some_instances_while_the_others_go_on(fmu_path, native):
    """b re-initialised at t = 0.5 with new parameters (y0 = 2, tau = 0.2) while a runs on: a
    still follows exp(-t / tau) exactly, b starts at 2 with a's current output as its input,
    and from there the chain equals a fresh chain started from those values (the lag is
    time-invariant): the same rows, shifted by 0.5 s."""
    lag = fmu_path(LAG)
    m = Master(_chain(lag, y0=1.0), native=native)
    m.initialize()
    m.run(stop=0.5)
    m.reinitialize({"b": {"tau": 0.2, "y0": 2.0}})
    assert m.get("b.y") == 2.0 and m.get("b.u") == m.get("a.y")
    after = m.run(stop=1.0).data
    m.free()
    np.testing.assert_allclose(after[:, 1], np.exp(-after[:, 0] / 0.1), rtol=1e-12)
    fresh_system = _chain(lag, y0=float(np.exp(-0.5 / 0.1)))
    fresh_system["instances"]["b"]["parameters"].update(tau=0.2, y0=2.0)
    fresh_system["stop"] = 0.5
    fresh = simulate(fresh_system, native=native).data
    np.testing.assert_allclose(after[:, 0], fresh[1:, 0] + 0.5, rtol=1e-12)
    np.testing.assert_allclose(after[:, 1:], fresh[1:, 1:], rtol=1e-12)
    with pytest.raises(KeyError, match="no instance c"):
        m2 = Master(_chain(lag))
        try:
            m2.initialize()
            m2.reinitialize({"c": {}})
        finally:
            m2.free()
