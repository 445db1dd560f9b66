"""Motion FMU round trip: the C kernel gives the outputs of components.motion at every step."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from components.motion import MotionParameters, encode_log, fem_points, schedule
from fmus.build import build_fmu

H = 0.005  # s, the default communication step (DESIGN 8.1)
REALS = ("x_ref", "v_ref", "a_ref", "z_ref", "vz_ref", "az_ref", "m_payload")


@pytest.fixture(scope="module")
def motion_fmu(tmp_path_factory):
    fmu = build_fmu("motion", tmp_path_factory.mktemp("motion"))
    md = read_model_description(str(fmu))
    return fmu, md, extract(str(fmu), unzipdir=str(tmp_path_factory.mktemp("motion_unzipped")))


class Slave:
    """One instance driven step by step through fmpy's thin FMI layer."""

    def __init__(self, motion_fmu, name="motion", **parameters):
        _, md, unzipped = motion_fmu
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                             instanceName=name)  # fmt: skip
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        for key, value in parameters.items():
            if isinstance(value, str):
                self.fmu.setString([self.vr[key]], [value])
            else:
                (self.fmu.setInteger if isinstance(value, int) else self.fmu.setReal)([self.vr[key]], [value])
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()
        self.time = 0.0
        self.rows = []
        self.record()

    def record(self):
        reals = self.fmu.getReal([self.vr[n] for n in REALS])
        cycle = self.fmu.getInteger([self.vr["cycle"]])[0]
        done = self.fmu.getBoolean([self.vr["done"]])[0]
        self.rows.append((self.time, *reals, cycle, bool(done)))

    def step(self, t_next=None):
        """One step to ``t_next`` (default: time + H, as a master adding H would)."""
        t_next = self.time + H if t_next is None else t_next
        self.fmu.doStep(self.time, t_next - self.time)
        self.time = t_next
        self.record()

    def outputs(self):
        cols = list(zip(*self.rows))
        return np.array(cols[0]), {n: np.array(c) for n, c in zip((*REALS, "cycle", "done"), cols[1:])}

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def assert_matches_python(times, out, params):
    """Rows after the first were reached by steps of H (the event tolerance scales with it)."""
    first, rest = schedule(params).evaluate(times[:1]), schedule(params).evaluate(times[1:], step=H)
    ref = {name: np.concatenate([first[name], rest[name]]) for name in first}
    for name in REALS:
        scale = max(1.0, float(np.max(np.abs(ref[name]))))
        assert np.max(np.abs(out[name] - ref[name])) <= 1e-12 * scale, name
    assert np.array_equal(out["cycle"], ref["cycle"])
    assert np.array_equal(out["done"], ref["done"])


@pytest.mark.parametrize(
    "parameters",
    [
        {},  # the paper's double cycle at the FEM points
        dict(mode=4, placement=1, seed=-7, first_cycle=11, n_cycles=2, io_x=1.5, io_z=0.7),
        dict(mode=1, placement=1, seed=99, first_cycle=3, n_cycles=3, n_bins_x=7, n_bins_z=4, t_handling=0.0),
        # a duty log of three cycles, started in its middle and repeated
        dict(mode=1, placement=2, first_cycle=4, n_cycles=4,
             log_moves=encode_log([(10.0, 3.0, 500.0), (79.5, 27.25, 0.0), (0.1 + 0.2, 28.0, 2500.0)])),
        dict(mode=4, placement=2, n_cycles=2, log_moves=encode_log([(1.0, 2.0, 30.0, 4.0, 30.0, 4.0, 80.0, 0.0, 900.0)])),
    ],
)
def test_round_trip_against_python(motion_fmu, parameters):
    params = MotionParameters(**parameters)
    duration = schedule(params).duration
    slave = Slave(motion_fmu, **parameters)
    while slave.time < duration + 1.0:
        slave.step()
    slave.close()
    times, out = slave.outputs()
    assert_matches_python(times, out, params)
    assert out["done"][-1] and out["cycle"][-1] == params.first_cycle + params.n_cycles
    assert np.ptp(out["m_payload"]) > 0.0 and np.max(np.abs(out["v_ref"])) > 1.0


def test_a_log_of_the_fem_points_gives_the_fem_outputs_bit_for_bit(motion_fmu):
    """[motion] placement = "log" with the FEM 9.851 positions (DESIGN 4.2) drives the crane as
    placement = "fem" does: every output at every step the same double."""
    (p1, p2), n = fem_points(MotionParameters()), 3
    runs = []
    for parameters in ({"n_cycles": n}, {"n_cycles": n, "placement": 2, "log_moves": encode_log([(*p1, *p2, 2000.0)])}):
        slave = Slave(motion_fmu, **parameters)
        while slave.time < schedule(MotionParameters(n_cycles=n)).duration + 1.0:
            slave.step()
        slave.close()
        runs.append(slave.outputs()[1])
    fem, log = runs
    assert all(np.array_equal(fem[name], log[name]) for name in fem)


def test_simulate_fmu_double_cycle(motion_fmu):
    fmu, _, _ = motion_fmu
    params = MotionParameters()
    stop = schedule(params).duration
    result = simulate_fmu(str(fmu), stop_time=stop, step_size=H, output_interval=H, output=[*REALS, "cycle", "done"])
    ref = schedule(params).evaluate(result["time"], step=H)
    for name in REALS:
        assert np.allclose(result[name], ref[name], rtol=0, atol=1e-9), name
    assert np.array_equal(result["cycle"], ref["cycle"])


def test_two_instances_are_independent_and_reset_restarts(motion_fmu):
    a = Slave(motion_fmu, "a")
    b = Slave(motion_fmu, "b", mode=4, placement=1, seed=3)
    for _ in range(4000):
        a.step()
        b.step()
    _, out_a = a.outputs()
    _, out_b = b.outputs()
    a.fmu.reset()
    a.fmu.setupExperiment(startTime=0.0)
    a.fmu.enterInitializationMode()
    a.fmu.exitInitializationMode()
    a.time, a.rows = 0.0, []
    a.record()
    for _ in range(4000):
        a.step()
    times, again = a.outputs()
    a.close()
    b.close()
    assert_matches_python(times, out_a, MotionParameters())
    assert_matches_python(times, out_b, MotionParameters(mode=4, placement=1, seed=3))
    assert all(np.array_equal(again[n], out_a[n]) for n in out_a)


def test_phase_starts_do_not_hinge_on_a_rounding_unit(motion_fmu):
    """Issue 18 item 4: the paper's double cycles start a payload phase at 229.32500000000002 s,
    one rounding unit above the point 45865 H; a master taking points k H (229.32500000000002),
    one adding H (229.32499999992...) and one counting integer nanoseconds (229.325) get the
    same payload, cycle and done at every point, bit for bit, the new payload at that point."""
    start = schedule(MotionParameters(n_cycles=3))._starts
    k_event = 45865
    event = start[np.argmin(np.abs(start - k_event * H))]
    assert event == 229.32500000000002 and k_event * H == event and k_event * 5_000_000 / 1e9 < event
    points = {"k H": lambda k: k * H, "t += H": None, "integer ns": lambda k: k * 5_000_000 / 1e9}
    runs = {}
    for name, point in points.items():
        slave = Slave(motion_fmu, n_cycles=3)
        for k in range(1, k_event + 40):
            slave.step(None if point is None else point(k))
        slave.close()
        times, out = slave.outputs()
        assert_matches_python(times, out, MotionParameters(n_cycles=3))
        runs[name] = out
    for name in ("m_payload", "cycle", "done"):
        assert all(np.array_equal(runs["k H"][name], runs[other][name]) for other in points), name
    payload = runs["integer ns"]["m_payload"]
    assert payload[k_event] != payload[k_event - 1]


@pytest.mark.parametrize(
    "start_values, expected",
    [
        (dict(v_travel=-1.0), "v_travel"),
        (dict(rack_length=0.0), "rack_length"),
        (dict(mode=3), "mode = 3"),
        (dict(n_cycles=0), "n_cycles"),
        (dict(placement=5), "placement"),
        (dict(placement=2), "log_moves: placement 2 (duty log) needs at least one cycle"),
        (dict(placement=2, log_moves="1,2,3,4,5;6,7,8"), "cycle 1 of the log is not 5 finite numbers"),
        (dict(placement=2, log_moves="1,2,3,4,5;6,7,8,9,10,"), "cycle 1 of the log is not 5 finite numbers"),
        (dict(placement=2, log_moves="1,2,3,4,inf"), "cycle 0 of the log is not 5 finite numbers"),
        (dict(placement=2, log_moves="1,2,3,29,5"), "cycle 0 of the log: position 1 (3, 29) m lies outside the rack"),
        (dict(placement=2, log_moves="1,2,3,4,-5"), "the unit load -5 kg is negative"),
    ],
)
def test_invalid_parameter_fails_initialization_with_a_message(motion_fmu, start_values, expected):
    fmu, _, _ = motion_fmu
    messages = []

    def logger(env, instance, status, category, message):
        messages.append((status, message.decode()))

    with pytest.raises(Exception, match="failed with status 3"):
        simulate_fmu(str(fmu), stop_time=1.0, step_size=H, start_values=start_values, logger=logger)
    errors = [m for status, m in messages if status == 3]  # fmi2Error
    assert any(expected in m for m in errors), messages
