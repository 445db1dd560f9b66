"""The master runs FMUs it did not build: a hand-written FMI 3.0 co-simulation FMU and a
hand-written FMI 2.0 one (tests/fmu/third_party), alone and mixed with the project's lag FMU,
against the exact discrete recurrence of the coupled system with zero-order hold."""

from __future__ import annotations

import ctypes
import inspect
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmus.examples import LAG
from orchestrator.engine.errors import ConfigError, SimulationError
from orchestrator.engine.master import FmuInstance, Master, simulate
from orchestrator.engine.system import load_system, read_fmu_info
from support import THIRD_PARTY, vendor_build


H = 0.01  # communication step, s


@pytest.fixture(scope="module")
def lag(fmu_path):
    return fmu_path(LAG)


# ---- the FMUs themselves --------------------------------------------------------------------

@pytest.mark.parametrize("name, version", [("vendor_lag3", "3.0"), ("vendor_integrator", "2.0")])
def test_fmpy_validates_the_vendor_fmus(vendor, name, version):
    assert validate_fmu(vendor[name]) == []
    assert read_model_description(vendor[name]).fmiVersion == version


def test_fmi3_fmu_exports_every_function_fmpy_binds(vendor, tmp_path):
    """fmpy's FMU3Slave binds every fmi3* method name of its class to the library; the
    unsupported ones answer fmi3Error with a log message."""
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    unzipdir = extract(vendor["vendor_lag3"], str(tmp_path / "x"))
    lib = ctypes.CDLL(str(Path(unzipdir) / "binaries" / "x86_64-linux" / "vendor_lag3.so"))
    bound = [n for n, _ in inspect.getmembers(FMU3Slave) if n.startswith("fmi3")]
    assert len(bound) > 70 and [n for n in bound if not hasattr(lib, n)] == []
    messages = []
    info = read_fmu_info(Path(vendor["vendor_lag3"]))
    fmu = FMU3Slave(guid=info.guid, unzipDirectory=unzipdir, modelIdentifier="vendor_lag3", instanceName="v")
    fmu.instantiate(logMessage=lambda env, status, category, message: messages.append((status, message)))
    with pytest.raises(Exception, match="status 3"):
        fmu.enterEventMode()
    assert messages == [(3, b"fmi3EnterEventMode is not supported by VendorLag3")]
    fmu.freeInstance()


def test_the_fmi2_fmu_is_not_built_like_ours(vendor):
    """Value references scattered over the types, Integer and Boolean variables, variable steps."""
    md = read_model_description(vendor["vendor_integrator"])
    vrs = {v.name: (v.type, v.valueReference) for v in md.modelVariables}
    assert vrs["count_in"] == ("Integer", 2) and vrs["x"] == ("Real", 3) and vrs["gate"] == ("Boolean", 5)
    assert vrs["u"] == ("Real", 12) and vrs["positive"] == ("Boolean", 30)
    assert md.coSimulation.canHandleVariableCommunicationStepSize
    source = (THIRD_PARTY / "vendor_integrator.c").read_text()
    assert "cw_model.h" not in source and "cw_vars.h" not in source


# ---- the system description ---------------------------------------------------------------

def _mixed(vendor, lag, scheme="gauss-seidel", stop=0.5, **f2):
    """FMI 3 lag -> our lag -> FMI 2 integrator -> back to the FMI 3 lag (Real feedback loop)."""
    return {
        "instances": {
            "f3": {"fmu": vendor["vendor_lag3"], "parameters": {"K": 2.0, "T": 0.2, "y0": 1.0}},
            "lag": {"fmu": lag, "parameters": {"tau": 0.1}},
            "f2": {"fmu": vendor["vendor_integrator"], "parameters": {"k": -3.0, "x0": 0.5, **f2}},
        },
        "connections": [{"src": "f3.y", "dst": "lag.u"}, {"src": "lag.y", "dst": "f2.u"}, {"src": "f2.x", "dst": "f3.u"}],
        "step": H, "stop": stop, "scheme": scheme,
        "record": {"signals": ["f3.y", "lag.y", "f2.x"]},
    }


def test_load_system_accepts_the_mixed_system(vendor, lag):
    system = load_system(_mixed(vendor, lag))
    assert system.order == ["f3", "lag", "f2"]
    assert system.fmus["f3"].fmi_version == "3.0" and system.fmus["f2"].fmi_version == "2.0"
    count = system.fmus["f3"].variables["count"]
    assert (count.type, count.fmi_type, count.vr, count.depends_on) == ("Integer", "Int64", 7, ("offset",))
    x = system.fmus["f2"].variables["x"]
    assert (x.type, x.vr, x.unit, x.depends_on) == ("Real", 3, "m", ())


def test_load_system_rejects_bad_connections_to_vendor_fmus(vendor, lag):
    raw = _mixed(vendor, lag)
    raw["instances"]["f3"]["parameters"].update(K="two", nope=1.0)
    raw["instances"]["f2"]["parameters"]["count_in"] = 1.5
    raw["connections"] += [
        {"src": "f2.steps", "dst": "lag.u"},
        {"src": "f3.y", "dst": "f2.u"},
        {"src": "lag.y", "dst": "f3.y"},
        {"src": "f3.T", "dst": "f2.gate"},
        {"src": "f3.nope", "dst": "f2.gate"},
        {"src": "f3.rising", "dst": "f2.gate"},
        {"src": "f3.rising", "dst": "f2.gate"},
        {"src": "f2.held_count", "dst": "f2.count_in"},
    ]
    with pytest.raises(ConfigError) as info:
        load_system(raw)
    problems = info.value.problems
    expected = [
        "instances.f3.parameters.K: expects Real, got str 'two'",
        "instances.f3.parameters.nope: unknown variable of vendor_lag3.fmu",
        "instances.f2.parameters.count_in: expects Integer, got float 1.5",
        "connections[3]: type mismatch: f2.steps is Integer, lag.u is Real",
        "connections[3].dst: input lag.u is already connected by connections[0]",
        "connections[4]: unit mismatch: f3.y in 'm', f2.u in 'm/s'",
        "connections[4].dst: input f2.u is already connected by connections[1]",
        "connections[5].dst: f3.y is a output, a connection dst must be an input",
        "connections[6].src: f3.T is a parameter, a connection src must be an output",
        "connections[7].src: unknown variable 'nope' of instance 'f3'",
        "connections[9].dst: input f2.gate is already connected by connections[8]",
        "connections[10].dst: input f2.count_in is connected and also set under parameters",
        "connections[10]: connects instance 'f2' to itself",
    ]
    assert sorted(problems) == sorted(expected)


# ---- running them --------------------------------------------------------------------------

def _mixed_reference(n: int, jacobi: bool) -> np.ndarray:
    """Exact ZOH recurrence of the loop, instances stepped f3, lag, f2: Gauss-Seidel hands each
    new output on at once, Jacobi only after all have stepped.  Rows [t, f3.y, lag.y, f2.x]."""
    K, T, tau, k = 2.0, 0.2, 0.1, -3.0
    a, b = np.exp(-H / T), np.exp(-H / tau)
    y3, ay, x = 1.0, 0.0, 0.5
    rows = [(0.0, y3, ay, x)]
    for j in range(1, n + 1):
        y3_new = K * x + (y3 - K * x) * a
        ay_new = (y3 if jacobi else y3_new) + (ay - (y3 if jacobi else y3_new)) * b
        x_new = x + k * (ay if jacobi else ay_new) * H
        y3, ay, x = y3_new, ay_new, x_new
        rows.append((j * H, y3, ay, x))
    return np.array(rows)


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_mixed_system_equals_the_zoh_recurrence(vendor, lag, scheme):
    """FMI 3, FMI 2 and our FMU in one native loop (Float64 / Real connections only)."""
    m = Master(_mixed(vendor, lag, scheme))
    try:
        m.instantiate()
        assert m._fast_path_ok()
    finally:
        m.free()
    result = simulate(_mixed(vendor, lag, scheme))
    exact = _mixed_reference(50, scheme == "jacobi")
    assert result.complete and result.steps == 50
    np.testing.assert_allclose(result.data, exact, rtol=1e-12, atol=1e-14)
    assert np.ptp(result.data[:, 3]) > 0.5  # the loop does move: f2.x falls below zero


def test_a_reset_runs_the_mixed_system_again(vendor, lag):
    m = Master(_mixed(vendor, lag))
    try:
        first = m.run().data
        m.reset()
        second = m.run().data
    finally:
        m.free()
    np.testing.assert_array_equal(first, second)


def _lag_into_integrator(vendor, lag, scheme, **f2):
    return {
        "instances": {"lag": {"fmu": lag, "parameters": {"tau": 0.1, "y0": 1.0}},
                      "f2": {"fmu": vendor["vendor_integrator"], "parameters": {"k": 2.0, "x0": -0.5, **f2}}},
        "connections": [{"src": "lag.y", "dst": "f2.u"}],
        "step": H, "stop": 1.0, "scheme": scheme,
        "record": {"signals": ["lag.y", "f2.x"], "every": 2},
    }


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_native_loop_steps_the_vendor_fmi2_fmu(vendor, lag, scheme):
    """Real connections only: the C loop calls the vendor's own fmi2DoStep/GetReal/SetReal.
    y = exp(-t/tau) at the communication points; x adds k y H with this step's y (Gauss-Seidel)
    or the last step's (Jacobi)."""
    system = _lag_into_integrator(vendor, lag, scheme)
    m = Master(system)
    m.instantiate()
    assert m._fast_path_ok()
    m.free()
    native = simulate(system, native=True)
    python = simulate(system, native=False)
    np.testing.assert_array_equal(native.data, python.data)
    j = np.arange(101)
    y = np.exp(-j * H / 0.1)
    used = y[1:] if scheme == "gauss-seidel" else y[:-1]
    x = -0.5 + 2.0 * H * np.concatenate([[0.0], np.cumsum(used)])
    np.testing.assert_allclose(native.data[:, 1], y[::2], rtol=1e-12)
    np.testing.assert_allclose(native.data[:, 2], x[::2], rtol=1e-12, atol=1e-15)


def _third_party_only(vendor, scheme):
    """f2.x -> f3.u (Real), f3.count -> f2.count_in (Int64 -> Integer), f2.positive -> f3.freeze
    (Boolean): the general loop."""
    return {
        "instances": {
            "f3": {"fmu": vendor["vendor_lag3"], "parameters": {"K": 1.5, "T": 0.05, "y0": 0.2, "offset": 100}},
            "f2": {"fmu": vendor["vendor_integrator"], "parameters": {"k": 1.0, "x0": 0.3, "u": -1.0}},
        },
        "connections": [{"src": "f2.x", "dst": "f3.u"}, {"src": "f3.count", "dst": "f2.count_in"},
                        {"src": "f2.positive", "dst": "f3.freeze"}],
        "step": H, "stop": 0.6, "scheme": scheme,
        "record": {"signals": ["f3.y", "f3.count", "f3.rising", "f2.x", "f2.held_count", "f2.positive"]},
    }


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_integer_and_boolean_connections_between_vendor_fmus(vendor, scheme):
    """While x > 0 the Boolean positive freezes the FMI 3 lag; count (Int64, steps + offset)
    reaches the FMI 2 FMU's Integer input, which it holds at each step."""
    result = simulate(_third_party_only(vendor, scheme))
    jacobi = scheme == "jacobi"
    K, T = 1.5, 0.05
    y, x, count, held, freeze = 0.2, 0.3, 100, 0, True
    rows = [(0.0, y, count, False, x, held, x > 0)]
    for j in range(1, 61):
        y_new = y if freeze else K * x + (y - K * x) * np.exp(-H / T)
        rising, count_new = y_new > y, count + 1
        held = count if jacobi else count_new
        x = x - 1.0 * H
        y, count = y_new, count_new
        freeze = x > 0
        rows.append((j * H, y, count, rising, x, held, x > 0))
    exact = np.array(rows, dtype=float)
    np.testing.assert_allclose(result.data, exact, rtol=1e-12, atol=1e-12)
    frozen = exact[:, 1] == 0.2
    assert 25 < frozen.sum() < 35 and exact[-1, 1] < 0  # frozen while x > 0, then it follows K x


@pytest.mark.parametrize("native", [True, False])
@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_boolean_connection_between_fmi2_fmus_takes_the_fast_loops(vendor, scheme, native):
    """a.positive (x_a > 0, x_a falling by H per step) gates b's integrator (x_b rising by H
    per step while the gate is true): a Boolean connection between FMI 2 FMUs stays in the
    native (and the Python fast) loop, and b follows the exact recurrence with zero-order hold."""
    system = {
        "instances": {"a": {"fmu": vendor["vendor_integrator"], "parameters": {"k": 1.0, "x0": 0.3, "u": -1.0}},
                      "b": {"fmu": vendor["vendor_integrator"], "parameters": {"k": 1.0, "x0": 0.0, "u": 1.0}}},
        "connections": [{"src": "a.positive", "dst": "b.gate"}],
        "step": H, "stop": 0.6, "scheme": scheme, "record": {"signals": ["a.x", "b.x"]},
    }
    m = Master(system, native=native)
    try:
        m.initialize()
        assert m._fast_path_ok()
        result = m.run()
    finally:
        m.free()
    x_a, x_b, gate = 0.3, 0.0, True  # the gate as exchanged at initialization: 0.3 > 0
    rows = [(0.0, x_a, x_b)]
    for j in range(1, 61):
        x_a = x_a - 1.0 * H
        if scheme == "gauss-seidel":
            gate = x_a > 0  # a steps first, its new output reaches b before b steps
        x_b = x_b + 1.0 * H if gate else x_b
        if scheme == "jacobi":
            gate = x_a > 0
        rows.append((j * H, x_a, x_b))
    exact = np.array(rows)
    np.testing.assert_allclose(result.data, exact, rtol=1e-12, atol=1e-12)
    assert 0.25 < exact[-1, 2] < 0.35 and exact[-1, 1] < 0  # gated while x_a > 0, held after


def test_general_loop_reads_every_vendor_type_after_initialization(vendor):
    m = Master(_third_party_only(vendor, "gauss-seidel"))
    try:
        m.initialize()
        assert m.get("f3.count") == 100 and m.get("f3.freeze") is True and m.get("f2.count_in") == 100
        assert m.get("f3.u") == pytest.approx(0.3) and m.get("f2.positive") == 1  # fmi2Boolean is an int
    finally:
        m.free()


# ---- failures ------------------------------------------------------------------------------

@pytest.mark.parametrize("native", [True, False])
def test_a_failing_vendor_fmi2_fmu_stops_the_native_run(vendor, lag, native):
    with pytest.raises(SimulationError) as info:
        simulate(_lag_into_integrator(vendor, lag, "gauss-seidel", fail_at=0.3), native=native)
    e = info.value
    assert (e.instance, e.status, e.what) == ("f2", "Error", "fmi2DoStep")
    assert e.time == pytest.approx(0.3)
    message = "step 31 from t = 0.3000 s refused by f2: past fail_at = 0.3 s"  # the logger's printf, expanded
    assert e.log == [f"[Error] logStatusError: {message}"]
    assert message in str(e) and "instance 'f2'" in str(e) and "t = 0.300000 s" in str(e)
    assert e.result.steps == 30


def test_a_failing_vendor_fmi2_fmu_stops_the_general_run(vendor, lag):
    with pytest.raises(SimulationError) as info:
        simulate(_mixed(vendor, lag, fail_at=0.25))
    e = info.value
    assert (e.instance, e.status, e.time) == ("f2", "Error", pytest.approx(0.25))
    assert "step 26 from t = 0.2500 s refused by f2: past fail_at = 0.25 s" in str(e)


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("native, call", [(True, "fmi3DoStep"), (False, "doStep")])
def test_a_failing_vendor_fmi3_fmu_stops_the_run(vendor, lag, scheme, native, call):
    """In the native loop (FMI 3 C calls) and the general path (fmpy's doStep) alike."""
    system = _mixed(vendor, lag, scheme)
    system["instances"]["f3"]["parameters"]["fail_at"] = 0.2
    with pytest.raises(SimulationError) as info:
        simulate(system, native=native)
    e = info.value
    assert (e.instance, e.status, e.what, e.time) == ("f3", "Error", call, pytest.approx(0.2))
    assert "f3: step from t = 0.2 s fails, past fail_at = 0.2 s" in str(e)
    np.testing.assert_allclose(e.result.data, _mixed_reference(20, scheme == "jacobi"), rtol=1e-12, atol=1e-14)


def test_a_vendor_fmi3_parameter_check_fails_the_initialization(vendor, lag):
    system = _mixed(vendor, lag)
    system["instances"]["f3"]["parameters"]["T"] = 0.0
    with pytest.raises(SimulationError) as info:
        simulate(system)
    e = info.value
    assert (e.instance, e.what, e.status) == ("f3", "exitInitializationMode", "Error")
    assert "T = 0 s: the time constant must be > 0" in str(e)


def test_fmi2_log_messages_are_formatted_like_libc(vendor, tmp_path):
    """A vendor logger call with more arguments than the registers hold (ints, doubles, strings,
    widths from arguments) reads the same as C's vsnprintf of the same call, on any platform:
    the master's logger formats in C and hands the text on."""
    library = tmp_path / "log_probe.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-fPIC", "-shared", "-Wall", "-Werror", f"-I{vendor_build.FMI_HEADERS}",
                    str(THIRD_PARTY / "log_probe.c"), "-o", str(library)], check=True)
    probe = ctypes.CDLL(str(library)).probe
    probe.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t]
    inst = FmuInstance("v", read_fmu_info(Path(vendor["vendor_integrator"])))
    try:
        expected = ctypes.create_string_buffer(2048)
        probe(ctypes.cast(inst._callbacks.logger, ctypes.c_void_p), inst._callbacks.componentEnvironment,
              expected, len(expected))
        text = expected.value.decode()
        assert text.startswith("probe #7: 0.5 -1234567890123 ff Z | 3.14|42  | 1.000000e-300") and text.endswith("17|abc")
        assert inst.log == [f"[Warning] logProbe: {text}"]
    finally:
        inst.free()


def test_a_log_message_longer_than_the_logger_buffer_arrives_whole(vendor):
    from orchestrator.engine import native

    inst = FmuInstance("v", read_fmu_info(Path(vendor["vendor_integrator"])))
    try:
        logger = native.library().ml_fmi2_logger
        long_text = "wear " * 1000
        logger(ctypes.c_void_p(inst._callbacks.componentEnvironment), b"v", 1, b"logLong", b"%s| %d %s",
               long_text.encode(), ctypes.c_int(-42), b"end")
        assert inst.log == [f"[Warning] logLong: {long_text}| -42 end"]
    finally:
        inst.free()


def _with_token(fmu: str, out: Path, token: str) -> str:
    """A copy of a vendor FMU whose model description names another GUID / instantiation token."""
    import re
    import zipfile

    with zipfile.ZipFile(fmu) as src, zipfile.ZipFile(out, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            if item.filename == "modelDescription.xml":
                data = re.sub(rb'(guid|instantiationToken)="[^"]*"', rb'\1="' + token.encode() + b'"', data)
            dst.writestr(item, data)
    return str(out)


@pytest.mark.parametrize("name, message", [
    ("vendor_integrator", "f: cannot instantiate (type 1, GUID {00000000-0000-0000-0000-000000000000})"),
    ("vendor_lag3", "instantiation token does not match"),
])
def test_a_vendor_fmu_refusing_to_instantiate_is_named_with_its_log(vendor, tmp_path, name, message):
    fmu = _with_token(vendor[name], tmp_path / f"{name}.fmu", "{00000000-0000-0000-0000-000000000000}")
    m = Master({"instances": {"f": {"fmu": fmu}}, "step": H, "stop": 0.1})
    with pytest.raises(SimulationError) as info:
        m.instantiate()
    e = info.value
    assert (e.instance, e.what, e.status) == ("f", "instantiate", "Error")
    assert e.log == [f"[Error] logStatusError: {message}"]


def test_two_instances_of_a_vendor_fmu_keep_their_state_and_their_logs(vendor, lag):
    """One library, two instances: each integrates with its own gain, and the failure of the
    second reaches only the second's log."""
    system = _lag_into_integrator(vendor, lag, "gauss-seidel")
    system["instances"]["g2"] = {"fmu": vendor["vendor_integrator"], "parameters": {"k": -1.0, "fail_at": 0.5}}
    system["connections"].append({"src": "lag.y", "dst": "g2.u"})
    system["record"]["signals"].append("g2.x")
    m = Master(system)
    try:
        m.initialize()
        with pytest.raises(SimulationError) as info:
            m.run()
        assert info.value.instance == "g2" and info.value.time == pytest.approx(0.5)
        assert m.instances["f2"].log == [] and len(m.instances["g2"].log) == 1
        data = info.value.result.data
        y_sum = np.concatenate([[0.0], np.cumsum(np.exp(-np.arange(1, 51) * H / 0.1))])[::2]
        np.testing.assert_allclose(data[:, 2], -0.5 + 2.0 * H * y_sum, rtol=1e-12)
        np.testing.assert_allclose(data[:, 3], -1.0 * H * y_sum, rtol=1e-12, atol=1e-15)
    finally:
        m.free()
