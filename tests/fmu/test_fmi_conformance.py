"""What the FMI standard asks of a master beyond what the project's own FMUs use, pinned with
hand-written vendor FMUs (tests/fmu/third_party): communication points that end exactly at the
stop time, termination requests (FMI 2 Discard + fmi2Terminated, FMI 3 terminateSimulation),
an initial-value exchange iterated until it settles, String connections."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator.engine.errors import SimulationError
from orchestrator.engine.master import Master, simulate
from orchestrator.engine.recorder import ParquetRecorder, read_metadata

H = 0.01  # communication step, s


def _edge(vendor, stop=1.0, step=H, record=("e.x",), every=1, **parameters):
    return {
        "instances": {"e": {"fmu": vendor["vendor_edge2"], "parameters": {"u": 1.0, **parameters}}},
        "step": step, "stop": stop, "record": {"signals": list(record), "every": every},
    }


# ---- communication points -------------------------------------------------------------------

STOP_2 = 0.5
STEPS_2 = sorted({int(round(n)) for n in np.geomspace(STOP_2 / 1e-2, STOP_2 / 1e-4, 64)})


def test_the_step_sizes_are_ones_an_accumulating_master_gets_wrong():
    """More than 60 step sizes between 1e-4 and 1e-2 s, and for many of them the last step of
    a master adding H (or taking (n-1) H + H) ends past the stop time."""
    sizes = [STOP_2 / n for n in STEPS_2]
    assert len(sizes) >= 60 and 1e-4 <= min(sizes) and max(sizes) <= 1e-2 * (1 + 1e-12)
    overshoot = sum(((n - 1) * (STOP_2 / n) + STOP_2 / n) > STOP_2 for n in STEPS_2)
    accumulated = sum(math.fsum([STOP_2 / n] * n) != STOP_2 or sum([STOP_2 / n] * n) > STOP_2 for n in STEPS_2)
    assert overshoot + accumulated > 10


@pytest.mark.parametrize("native", [True, False])
def test_every_step_size_ends_exactly_at_the_stop_time_fmi2(vendor, native):
    """The FMU refuses a step that ends past its stopTime or starts off where the last one ended."""
    for n in STEPS_2:
        result = simulate(_edge(vendor, stop=STOP_2, step=STOP_2 / n, every=n), native=native)
        assert result.complete and result.steps == n, n
        assert result.data[-1, 0] == STOP_2 and result.time == STOP_2
        assert result.data[-1, 1] == pytest.approx(STOP_2, rel=1e-12)  # x = integral of u = 1


def test_every_step_size_ends_exactly_at_the_stop_time_fmi3(vendor):
    stop = 0.05
    steps = sorted({int(round(n)) for n in np.geomspace(stop / 1e-2, stop / 1e-4, 72)})
    assert len(steps) >= 60
    for n in steps:
        result = simulate({"instances": {"f": {"fmu": vendor["vendor_lag3"], "parameters": {"u": 1.0}}},
                           "step": stop / n, "stop": stop, "record": {"signals": ["f.y"], "every": n}})
        assert result.complete and result.steps == n and result.data[-1, 0] == stop, n
        assert result.data[-1, 1] == pytest.approx(1 - math.exp(-stop / 0.1), rel=1e-9)


def test_runs_in_pieces_keep_the_points_of_one_run(vendor):
    m = Master(_edge(vendor, stop=STOP_2, step=STOP_2 / 777))
    try:
        m.initialize()
        first = m.run(stop=STOP_2 / 777 * 300)
        second = m.run()
        assert first.complete and second.complete and second.time == STOP_2
        assert m.get("e.steps") == 777
    finally:
        m.free()


# ---- termination requests ---------------------------------------------------------------------

@pytest.mark.parametrize("native", [True, False])
def test_an_fmi2_termination_request_ends_the_run_with_the_final_row(vendor, native):
    result = simulate(_edge(vendor, terminate_at=0.505), native=native)
    assert not result.complete and result.error is None
    assert "instance 'e' requested termination at t = 0.505" in result.ended
    np.testing.assert_allclose(result.data[:-1, 0], np.arange(51) * H, rtol=0, atol=1e-15)
    assert result.data[-1, 0] == 0.505 and result.time == 0.505
    assert result.data[-1, 1] == pytest.approx(0.505, rel=1e-12)  # x integrated up to 0.505
    assert result.steps == 50  # whole steps; the 51st ended early


def test_the_parquet_result_says_why_the_run_ended_early(vendor, tmp_path):
    path = tmp_path / "run.parquet"
    simulate(_edge(vendor, terminate_at=0.505, record=("e.x", "e.y"), every=7), recorder=ParquetRecorder(path))
    import pandas as pd

    frame = pd.read_parquet(path)
    assert frame["time"].iloc[-1] == 0.505 and len(frame) == 50 // 7 + 2
    meta = read_metadata(path)
    assert meta["cranewear.complete"] == "false" and "cranewear.error" not in meta
    assert "requested termination at t = 0.505" in meta["cranewear.ended"]


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("native_loop", [True, False])
def test_an_fmi3_termination_request_ends_the_run(vendor, scheme, native_loop):
    """Recording e.x (Real) keeps the system in the native loop, e.steps (Integer) takes the
    general path; f's step that reached terminate_at is completed by e too, so both stop
    after 30 steps with the final row at 0.3."""
    raw = {"instances": {"f": {"fmu": vendor["vendor_lag3"], "parameters": {"u": 1.0, "terminate_at": 0.295}},
                         "e": {"fmu": vendor["vendor_edge2"]}},
           "connections": [{"src": "f.y", "dst": "e.u"}],
           "step": H, "stop": 1.0, "scheme": scheme, "record": {"signals": ["f.y", "e.x" if native_loop else "e.steps"]}}
    m = Master(raw)
    try:
        m.initialize()
        assert m._fast_path_ok() is native_loop
        result = m.run()
        e_steps = m.get("e.steps")
    finally:
        m.free()
    assert not result.complete and "instance 'f' requested termination at t = 0.3" in result.ended
    assert result.steps == 30 and e_steps == 30
    assert len(result.data) == 31 and result.data[-1, 0] == pytest.approx(0.3, abs=1e-15)
    assert result.data[-1, 1] == pytest.approx(1 - math.exp(-0.3 / 0.1), rel=1e-12)
    if not native_loop:
        assert result.data[-1, 2] == 30
    else:  # e.x integrates f.y as held over each of its 30 steps: y(t_k+1) after f's step, y(t_k) with Jacobi
        y = [1 - math.exp(-k * H / 0.1) for k in range(31)]
        held = y[1:] if scheme == "gauss-seidel" else y[:30]
        assert result.data[-1, 2] == pytest.approx(sum(held) * H, rel=1e-12)


#: FMUs that ask to end the run at t = 0.3 = 30 H, with their recorded output's analytic value
#: there: VendorEdge2 (FMI 2 Discard + fmi2Terminated at terminate_at; x = integral of u = 1) and
#: VendorLag3 (FMI 3 terminateSimulation after the step reaching terminate_at; y = 1 - exp(-t / T)).
TERMINATORS = {"fmi2": ("vendor_edge2", 0.3, "f.x", 0.3),
               "fmi3": ("vendor_lag3", 0.295, "f.y", 1 - math.exp(-0.3 / 0.1))}

#: The loops, by (Master's native flag, an Integer column): the C loop, the Python fast loop (FMI 2
#: only), the general loop.
LOOPS = {"native": (True, False), "fast": (False, False), "general": (True, True)}


def _terminator_beside_integrator(vendor, terminator, scheme, terminator_first, integer_column):
    """f asks to terminate at the end of its step to 0.3; e integrates u = 1 beside it,
    unconnected, declared before or after it."""
    fmu, terminate_at, output, _ = TERMINATORS[terminator]
    f = ("f", {"fmu": vendor[fmu], "parameters": {"u": 1.0, "terminate_at": terminate_at}})
    e = ("e", {"fmu": vendor["vendor_edge2"], "parameters": {"u": 1.0}})
    return {"instances": dict([f, e] if terminator_first else [e, f]), "step": H, "stop": 1.0, "scheme": scheme,
            "record": {"signals": ["e.x", output] + (["e.steps"] if integer_column else [])}}


@pytest.mark.parametrize("terminator, loop", [("fmi2", "native"), ("fmi2", "fast"), ("fmi2", "general"),
                                              ("fmi3", "native"), ("fmi3", "general")])
@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
@pytest.mark.parametrize("terminator_first", [True, False])
def test_the_row_after_a_termination_request_does_not_depend_on_the_order(vendor, terminator, loop, scheme,
                                                                          terminator_first):
    """Issue 18 item 2: e stepped after f kept its value of 0.29 in the row labelled 0.3.  In
    both orders, every loop and either FMI version's request the last row is t = 0.3 with
    e.x = 30 H (x = integral of 1) and f's output at 0.3, and the 30 steps all count."""
    native, integer_column = LOOPS[loop]
    _, _, output, value = TERMINATORS[terminator]
    m = Master(_terminator_beside_integrator(vendor, terminator, scheme, terminator_first, integer_column),
               native=native)
    try:
        m.initialize()
        assert m._fast_path_ok() is not integer_column
        result = m.run()
    finally:
        m.free()
    frame = result.frame()
    last = frame.iloc[-1]
    assert result.steps == 30 and result.time == 30 * H
    assert len(frame) == 31 and last["time"] == 30 * H
    assert last["e.x"] == pytest.approx(0.3, rel=1e-12)
    assert last[output] == pytest.approx(value, rel=1e-12)
    if integer_column:
        assert last["e.steps"] == 30


@pytest.mark.parametrize("scheme, held", [("gauss-seidel", 10), ("jacobi", 9)])
@pytest.mark.parametrize("counter_first", [True, False])
def test_a_follower_reads_the_count_its_counter_terminated_with(vendor, scheme, held, counter_first):
    """Issue 18 item 2 connected, in the general loop (an FMI 3 Int64 into an FMI 2 Integer): f
    counts its steps and asks to terminate after the 10th (t = 0.1), g samples f.count at each
    doStep (held_count).  Declared in either order, g completes that step (10 steps, not the 9
    of a follower left behind): held_count is f's count after the step (10) with Gauss-Seidel,
    at its start (9) with Jacobi."""
    f = ("f", {"fmu": vendor["vendor_lag3"], "parameters": {"u": 1.0, "terminate_at": 0.095}})
    g = ("g", {"fmu": vendor["vendor_integrator"]})
    raw = {"instances": dict([f, g] if counter_first else [g, f]), "step": H, "stop": 1.0, "scheme": scheme,
           "connections": [{"src": "f.count", "dst": "g.count_in"}],
           "record": {"signals": ["f.count", "g.held_count", "g.steps"]}}
    result = simulate(raw)
    last = result.frame().iloc[-1]
    assert not result.complete and result.steps == 10 and "requested termination at t = 0.1 s" in result.ended
    assert len(result.data) == 11 and last["time"] == 10 * H
    assert (last["f.count"], last["g.held_count"], last["g.steps"]) == (10, held, 10)


@pytest.mark.parametrize("native", [True, False])
def test_a_follower_completes_the_step_its_leader_terminated_in(vendor, native):
    """FMI 2: a integrates u = 1 and terminates at 0.35 (its 0.35 is one rounding unit below
    the master's 35 H); a.x -> b.u, and b samples its input at each doStep (b.y = b.u), so
    in the final row b.y = a.x = 0.35, not the 0.34 of the step before; 35 whole steps."""
    raw = {"instances": {"a": {"fmu": vendor["vendor_edge2"], "parameters": {"u": 1.0, "terminate_at": 0.35}},
                         "b": {"fmu": vendor["vendor_edge2"]}},
           "connections": [{"src": "a.x", "dst": "b.u"}],
           "step": H, "stop": 1.0, "record": {"signals": ["a.x", "b.y"]}}
    assert 35 * H != 0.35
    result = simulate(raw, native=native)
    assert not result.complete and result.steps == 35 and "requested termination at t = 0.35" in result.ended
    assert len(result.data) == 36 and result.data[-1, 0] == 35 * H
    assert result.data[-1, 1:].tolist() == pytest.approx([0.35, 0.35], rel=1e-12)


@pytest.mark.parametrize("native", [True, False])
def test_a_termination_inside_a_step_beside_another_instance_writes_no_mixed_row(vendor, native):
    """a stops at 0.505, inside the step to 0.51 that b completes: no one time holds both, so
    no row after 0.5, and the result says why."""
    raw = {"instances": {"a": {"fmu": vendor["vendor_edge2"], "parameters": {"u": 1.0, "terminate_at": 0.505}},
                         "b": {"fmu": vendor["vendor_edge2"], "parameters": {"u": 1.0}}},
           "step": H, "stop": 1.0, "record": {"signals": ["a.x", "b.x"]}}
    result = simulate(raw, native=native)
    assert not result.complete and result.steps == 50
    assert result.data[-1, 0] == 50 * H and result.data[-1, 1:].tolist() == pytest.approx([0.5, 0.5], rel=1e-12)
    assert "no final row" in result.ended and "'b' at t = 0.51" in result.ended


@pytest.mark.parametrize("native", [True, False])
def test_a_discard_without_termination_is_an_error_naming_it(vendor, native):
    with pytest.raises(SimulationError) as info:
        simulate(_edge(vendor, discard_at=0.3), native=native)
    e = info.value
    assert e.status == "Discard" and e.instance == "e" and e.time == pytest.approx(0.3)
    assert "returned Discard" in str(e) and "discarded: past discard_at = 0.3" in str(e)
    assert len(e.result.data) == 31 and e.result.data[-1, 0] == pytest.approx(0.3)


# ---- initial values in a loop ------------------------------------------------------------------

def _feedback_pair(vendor, gain_a, offset_a, gain_b=1.0, offset_b=0.0):
    """a.y = gain_a a.u + offset_a and b.y = gain_b b.u + offset_b in initialization, a.y -> b.u,
    b.y -> a.u: the consistent start is the fixed point of both."""
    return {
        "instances": {"a": {"fmu": vendor["vendor_edge2"], "parameters": {"gain": gain_a, "offset": offset_a}},
                      "b": {"fmu": vendor["vendor_edge2"], "parameters": {"gain": gain_b, "offset": offset_b}}},
        "connections": [{"src": "a.y", "dst": "b.u"}, {"src": "b.y", "dst": "a.u"}],
        "step": H, "stop": 0.1, "record": {"signals": ["a.y", "b.y", "a.x", "b.x"]},
    }


def test_initial_values_in_a_loop_are_exchanged_until_they_settle(vendor):
    """a.y = 0.5 b.y + 1, b.y = a.y: a.y = b.y = 2 (one pass in order would leave a.u = 0)."""
    m = Master(_feedback_pair(vendor, 0.5, 1.0))
    try:
        m.initialize()
        assert m.get("a.u") == pytest.approx(2.0, rel=1e-9) and m.get("b.u") == pytest.approx(2.0, rel=1e-9)
        frame = m.run().frame()
        assert frame[["a.y", "b.y"]].iloc[0].tolist() == pytest.approx([2.0, 2.0], rel=1e-9)
        # both inputs held at 2 over the steps: x = 2 t
        assert frame[["a.x", "b.x"]].iloc[-1].tolist() == pytest.approx([0.2, 0.2], rel=1e-9)
    finally:
        m.free()


def test_initial_values_that_never_settle_are_a_clear_error(vendor):
    raw = _feedback_pair(vendor, 1.0, 1.0)  # a.y = b.y + 1, b.y = a.y: no fixed point
    raw["init_passes"] = 20
    with pytest.raises(SimulationError) as info:
        simulate(raw)
    text = str(info.value)
    assert "initial-value exchange" in text and "not settled after 20 passes" in text and "b.y -> a.u still changed by" in text


@pytest.mark.parametrize("native", [True, False])
def test_one_initial_pass_runs_one_gauss_seidel_pass(vendor, native):
    """init_passes = 1 with feedback (it raised UnboundLocalError): the links in order of their
    destination, from zero inputs: b.y = 0 -> a.u, then a.y = 0.5 * 0 + 1 = 1 -> b.u, and
    no settling check; the run then holds a.u = 0, b.u = 1 (a.y = 1, b.y = 1 sampled at the
    first step), so a.x = 0 and b.x = t."""
    raw = _feedback_pair(vendor, 0.5, 1.0)
    raw["init_passes"] = 1
    m = Master(raw, native=native)
    try:
        m.initialize()
        assert (m.get("a.u"), m.get("b.u")) == (0.0, 1.0)
        result = m.run()
    finally:
        m.free()
    assert result.complete
    assert result.frame()[["a.x", "b.x"]].iloc[1].tolist() == pytest.approx([0.0, H], rel=1e-12)


def test_two_initial_passes_that_do_not_settle_are_the_clear_error(vendor):
    """Pass 2 moves a.u from 0 to 1 and b.u from 1 to 1.5: not settled, named as such."""
    raw = _feedback_pair(vendor, 0.5, 1.0)
    raw["init_passes"] = 2
    with pytest.raises(SimulationError, match="not settled after 2 passes"):
        simulate(raw)


# ---- String connections --------------------------------------------------------------------------

def test_an_fmi2_string_connection_carries_text(vendor):
    raw = {"instances": {"a": {"fmu": vendor["vendor_edge2"], "parameters": {"label_in": "wheel 3, grüner Lauf"}},
                         "b": {"fmu": vendor["vendor_edge2"]}},
           "connections": [{"src": "a.label", "dst": "b.label_in"}], "step": H, "stop": 0.05}
    m = Master(raw)
    try:
        m.initialize()
        m.run()
        assert m.get("b.label") == "wheel 3, grüner Lauf"
    finally:
        m.free()


def test_an_fmi2_string_output_is_recorded_as_text_in_memory_and_in_parquet(vendor, tmp_path):
    """Issue 18 item 3 (recording a String was refused); label = label_in from the first step on."""
    import pyarrow.parquet as pq

    text = "Rad 3 – grüner Lauf, 車輪 🚧"
    raw = {"instances": {"a": {"fmu": vendor["vendor_edge2"], "parameters": {"label_in": text}}},
           "step": H, "stop": 3 * H, "record": {"signals": ["a.label", "a.y"]}}
    assert simulate(raw).frame()["a.label"].tolist() == ["", text, text, text]
    path = tmp_path / "label.parquet"
    simulate(raw, recorder=ParquetRecorder(path))
    table = pq.read_table(path)
    assert [str(t) for t in table.schema.types] == ["double", "string", "double"]
    assert table["a.label"].to_pylist() == ["", text, text, text]


def test_an_fmi2_string_that_is_not_utf8_is_a_simulation_error_naming_it(vendor):
    """FMI 2 Strings are UTF-8; bytes that are not (set here through the C call) name the variable."""
    import ctypes

    m = Master({"instances": {"a": {"fmu": vendor["vendor_edge2"]}}, "step": H, "stop": 2 * H,
                "record": {"signals": ["a.label"]}})
    try:
        m.initialize()
        a = m.instances["a"]
        a.fmu.fmi2SetString(a.component, (ctypes.c_uint * 1)(a.vr("label_in")), 1, (ctypes.c_char_p * 1)(b"\xff\xfe"))
        with pytest.raises(SimulationError, match=r"UTF-8 text of label"):
            m.run()
    finally:
        m.free()
