"""Motion references: S-curve limits and closed-form durations, FEM 9.851 cycles, duty logs, chunking."""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.motion import (
    VARIABLES,
    MotionParameterError,
    MotionParameters,
    cycle_duration,
    cycle_random_stream,
    decode_log,
    encode_log,
    fem_points,
    rack_positions,
    s_curve,
    schedule,
)

DEFAULT = MotionParameters()


def move_time(d, v, a, j):
    """Closed-form duration of a rest-to-rest jerk-limited move (Biagiotti & Melchiorri 2008)."""
    if d == 0.0:
        return 0.0
    if v * j >= a * a:
        if d >= v * (v / a + a / j):
            return d / v + v / a + a / j
        if d >= 2.0 * a**3 / j**2:
            return a / j + math.sqrt((a / j) ** 2 + 4.0 * d / a)
        return 4.0 * (d / (2.0 * j)) ** (1.0 / 3.0)
    if d >= 2.0 * v * math.sqrt(v / j):
        return d / v + 2.0 * math.sqrt(v / j)
    return 4.0 * (d / (2.0 * j)) ** (1.0 / 3.0)


# (distance m, v, a, j): cruise; a reached but not v; neither; v reached but not a; not a, not v
CASES = [
    (37.3, 4.0, 0.5, 1.0),
    (16.0, 4.0, 0.5, 1.0),
    (0.1, 4.0, 0.5, 1.0),
    (10.0, 0.2, 0.8, 2.0),
    (0.01, 0.2, 0.8, 2.0),
    (18.6667, 1.5, 0.8, 2.0),
    (34.0, 4.0, 0.5, 1.0),  # exactly at the cruise boundary
    (0.25, 4.0, 0.5, 1.0),  # exactly at the boundary where a is just reached
]


@pytest.mark.parametrize("d, v, a, j", CASES)
def test_s_curve_duration_is_closed_form(d, v, a, j):
    profile = s_curve(d, v, a, j)
    assert profile.duration == pytest.approx(move_time(d, v, a, j), rel=1e-12)
    assert sum(profile.segment_durations) == pytest.approx(profile.duration, rel=1e-14)
    assert min(profile.segment_durations) >= 0.0


@pytest.mark.parametrize("d, v, a, j", CASES)
def test_s_curve_respects_limits_and_arrives_exactly(d, v, a, j):
    profile = s_curve(d, v, a, j)
    t = np.linspace(-0.5, profile.duration + 0.5, 200_001)
    s, vel, acc = profile.evaluate(t)
    assert np.all(np.abs(vel) <= v * (1 + 1e-12))
    assert np.all(vel >= 0.0)
    assert np.all(np.abs(acc) <= a * (1 + 1e-12))
    jerk = np.diff(acc) / np.diff(t)
    assert np.all(np.abs(jerk) <= j * (1 + 1e-6))
    assert np.all(np.diff(s) >= -1e-15)
    end_s, end_v, end_a = profile.evaluate(profile.duration)
    assert (float(end_s), float(end_v), float(end_a)) == (d, 0.0, 0.0)
    assert float(profile.evaluate(0.0)[0]) == 0.0
    assert profile.peak_velocity <= v * (1 + 1e-12)
    assert profile.peak_acceleration <= a * (1 + 1e-12)


@pytest.mark.parametrize("d, v, a, j", CASES)
def test_s_curve_velocity_and_acceleration_are_derivatives(d, v, a, j):
    profile = s_curve(d, v, a, j)
    h = 1e-5
    t = np.linspace(0.0, profile.duration, 2001)
    s, vel, acc = profile.evaluate(t)
    sp, vp, _ = profile.evaluate(t + h)
    sm, vm, _ = profile.evaluate(t - h)
    assert np.max(np.abs((sp - sm) / (2 * h) - vel)) < 1e-8
    assert np.max(np.abs((vp - vm) / (2 * h) - acc)) < 2 * j * h


def test_s_curve_peak_values_per_case():
    assert s_curve(37.3, 4.0, 0.5, 1.0).peak_velocity == pytest.approx(4.0, rel=1e-14)
    short = s_curve(16.0, 4.0, 0.5, 1.0)
    assert short.peak_acceleration == pytest.approx(0.5, rel=1e-14) and short.t_cruise == 0.0
    # a = 0.5 reached, v from v^2/a + v a/j = d
    assert short.peak_velocity == pytest.approx(0.25 * (-0.5 + math.sqrt(0.25 + 128.0)), rel=1e-13)
    tiny = s_curve(0.1, 4.0, 0.5, 1.0)
    assert tiny.t_accel == 0.0 and tiny.peak_acceleration == pytest.approx((0.05) ** (1 / 3), rel=1e-13)
    slow = s_curve(10.0, 0.2, 0.8, 2.0)
    assert slow.peak_acceleration == pytest.approx(math.sqrt(0.4), rel=1e-13)
    assert slow.peak_velocity == pytest.approx(0.2, rel=1e-13)


def test_zero_length_move_takes_no_time():
    profile = s_curve(0.0, 4.0, 0.5, 1.0)
    assert profile.duration == 0.0
    assert [float(x) for x in profile.evaluate(1.0)] == [0.0, 0.0, 0.0]


@pytest.mark.parametrize("args, field", [((-1.0, 4, 0.5, 1), "distance"), ((1.0, 0, 0.5, 1), "v_max"),
                                         ((1.0, 4, -0.5, 1), "a_max"), ((1.0, 4, 0.5, math.nan), "j_max")])
def test_s_curve_rejects_bad_arguments(args, field):
    with pytest.raises(ValueError, match=field):
        s_curve(*args)


# ---- cycles -----------------------------------------------------------------------------------


def move(p, a, b):
    return max(move_time(abs(b[0] - a[0]), p.v_travel, p.a_travel, p.j_travel),
               move_time(abs(b[1] - a[1]), p.v_hoist, p.a_hoist, p.j_hoist))  # fmt: skip


def test_fem_points():
    p = MotionParameters(rack_length=60.0, rack_height=21.0)
    assert fem_points(p) == ((12.0, 14.0), (40.0, 21.0 / 5.0))
    assert rack_positions(p, 0) == [(12.0, 14.0), (40.0, 4.2)]
    assert rack_positions(MotionParameters(mode=4), 3) == [*fem_points(DEFAULT), *fem_points(DEFAULT)[::-1]]
    assert rack_positions(MotionParameters(mode=1), 4) == [fem_points(DEFAULT)[0]]
    assert rack_positions(MotionParameters(mode=1), 5) == [fem_points(DEFAULT)[1]]


def test_double_cycle_time_is_the_closed_form_sum():
    p = MotionParameters(n_cycles=3, io_x=2.0, io_z=1.0)
    io, (p1, p2) = (p.io_x, p.io_z), fem_points(p)
    expected = move(p, io, p1) + move(p, p1, p2) + move(p, p2, io) + 4 * p.t_handling
    assert cycle_duration(p, 0) == pytest.approx(expected, rel=1e-12)
    assert schedule(p).duration == pytest.approx(3 * expected, rel=1e-12)
    assert 80.0 < expected < 95.0  # DESIGN 4.4: a double cycle of 86.4 s


def test_single_and_quadruple_cycle_times():
    single = MotionParameters(mode=1, n_cycles=2)
    io, (p1, p2) = (0.0, 0.0), fem_points(single)
    expected = 2 * move(single, io, p1) + 2 * move(single, io, p2) + 4 * single.t_handling
    assert schedule(single).duration == pytest.approx(expected, rel=1e-12)
    quad = MotionParameters(mode=4, t_handling=5.0)
    expected = move(quad, io, p1) + 2 * move(quad, p1, p2) + move(quad, p1, io) + 8 * quad.t_handling
    assert schedule(quad).duration == pytest.approx(expected, rel=1e-12)


def handling_midpoints(sched):
    return np.array([ph.start + 0.5 * ph.duration for ph in sched.phases if ph.kind == "handling"])


def test_double_cycle_stops_and_payload_sequence():
    p = MotionParameters(m_load=1500.0)
    sched = schedule(p)
    assert [ph.kind for ph in sched.phases] == ["handling", "move"] * 3 + ["handling"]
    io, (p1, p2) = (0.0, 0.0), fem_points(p)
    out = sched.evaluate(handling_midpoints(sched))
    assert list(zip(out["x_ref"], out["z_ref"])) == [io, p1, p2, io]
    assert np.all(out["v_ref"] == 0.0) and np.all(out["vz_ref"] == 0.0)
    mid = sched.evaluate(np.array([ph.start + 0.5 * ph.duration for ph in sched.phases]))
    # pick at I/O, carry to P1, drop, travel empty, pick at P2, carry back, drop at I/O
    assert list(mid["m_payload"]) == [0.0, 1500.0, 1500.0, 0.0, 0.0, 1500.0, 1500.0]
    end = sched.evaluate(sched.duration)
    assert float(end["m_payload"]) == 0.0 and bool(end["done"]) and int(end["cycle"]) == 1


def test_quadruple_cycle_payload_sequence():
    p = MotionParameters(mode=4, m_load=1000.0)
    sched = schedule(p)
    mid = sched.evaluate(np.array([ph.start + 0.5 * ph.duration for ph in sched.phases]))
    kinds = [ph.kind[0] for ph in sched.phases]
    assert "".join(kinds) == "hhmhmhmhmhmhh"
    assert list(mid["m_payload"] / 1000.0) == [0, 1, 2, 2, 1, 1, 0, 0, 1, 1, 2, 2, 1]
    assert sum(ph.duration for ph in sched.phases if ph.kind == "handling") == 8 * p.t_handling


def test_whole_run_respects_limits_and_is_continuous():
    p = MotionParameters(mode=4, placement=1, seed=11, n_cycles=3)
    sched = schedule(p)
    dt = 1e-3
    t = np.arange(-1.0, sched.duration + 2.0, dt)
    out = sched.evaluate(t)
    assert np.all(np.abs(out["v_ref"]) <= p.v_travel * (1 + 1e-12))
    assert np.all(np.abs(out["a_ref"]) <= p.a_travel * (1 + 1e-12))
    assert np.all(np.abs(out["vz_ref"]) <= p.v_hoist * (1 + 1e-12))
    assert np.all(np.abs(out["az_ref"]) <= p.a_hoist * (1 + 1e-12))
    assert np.max(np.abs(np.diff(out["x_ref"]))) <= p.v_travel * dt * (1 + 1e-9)
    assert np.max(np.abs(np.diff(out["z_ref"]))) <= p.v_hoist * dt * (1 + 1e-9)
    assert np.max(np.abs(np.diff(out["a_ref"]))) <= p.j_travel * dt * (1 + 1e-9)
    assert np.max(np.abs(np.diff(out["az_ref"]))) <= p.j_hoist * dt * (1 + 1e-9)
    assert np.all((out["x_ref"] >= 0.0) & (out["x_ref"] <= p.rack_length))
    assert np.all((out["z_ref"] >= 0.0) & (out["z_ref"] <= p.rack_height))
    # cycle index and done flag follow the cycle boundaries
    expected_cycle = np.clip(np.searchsorted(sched.cycle_starts, t, side="right") - 1, 0, p.n_cycles)
    assert np.array_equal(out["cycle"], p.first_cycle + expected_cycle)
    assert np.array_equal(out["done"], t >= sched.duration)
    assert np.all(out["x_ref"][t >= sched.duration] == p.io_x)


def test_move_ends_when_both_axes_arrive():
    sched = schedule(MotionParameters())
    first_move = sched.phases[1]
    x_time, z_time = first_move.travel.profile.duration, first_move.hoist.profile.duration
    assert first_move.duration == max(x_time, z_time) and x_time != z_time
    end = sched.evaluate(first_move.start + first_move.duration)
    p1 = fem_points(DEFAULT)[0]
    assert (float(end["x_ref"]), float(end["z_ref"])) == p1


# ---- random bins and chunks -------------------------------------------------------------------


def test_splitmix64_reference_values():
    """SplitMix64 from state 1234567: the first outputs of Vigna's reference splitmix64.c."""
    from components.motion import _GOLDEN_GAMMA, _MASK64, _mix64

    state, words = 1234567, []
    for _ in range(5):
        state = (state + _GOLDEN_GAMMA) & _MASK64
        words.append(_mix64(state))
    assert words == [6457827717110365317, 3203168211198807973, 9817491932198370423,
                     4593380528125082431, 16408922859458223821]  # fmt: skip


def test_random_bins_are_bin_centres_and_uniform():
    p = MotionParameters(placement=1, mode=1, seed=5, n_bins_x=8, n_bins_z=5)
    xs, zs = np.array([rack_positions(p, c)[0] for c in range(8000)]).T
    ix = (xs / (p.rack_length / 8) - 0.5)
    iz = (zs / (p.rack_height / 5) - 0.5)
    assert np.allclose(ix, np.round(ix), atol=1e-12) and np.allclose(iz, np.round(iz), atol=1e-12)
    counts = np.bincount(np.round(ix).astype(int), minlength=8)
    assert counts.size == 8 and np.all(np.abs(counts - 1000) < 5 * math.sqrt(1000))  # 5 sigma
    counts = np.bincount(np.round(iz).astype(int), minlength=5)
    assert counts.size == 5 and np.all(np.abs(counts - 1600) < 5 * math.sqrt(1600))


def test_rack_positions_depend_only_on_seed_and_cycle():
    a = MotionParameters(placement=1, mode=4, seed=42, first_cycle=0, n_cycles=10)
    b = MotionParameters(placement=1, mode=4, seed=42, first_cycle=7, n_cycles=1)
    assert rack_positions(a, 7) == rack_positions(b, 7)
    assert rack_positions(a, 7) != rack_positions(a, 8)
    other = MotionParameters(placement=1, mode=4, seed=43)
    assert rack_positions(a, 7) != rack_positions(other, 7)
    assert next(cycle_random_stream(-1, 3)) == next(cycle_random_stream(2**64 - 1, 3))
    first = schedule(a)
    again = schedule(a)
    assert [ph.travel.target for ph in first.phases] == [ph.travel.target for ph in again.phases]


@pytest.mark.parametrize("mode", [1, 2, 4])
def test_chunked_cycles_equal_the_single_run(mode):
    common = dict(mode=mode, placement=1, seed=2024)
    whole = schedule(MotionParameters(**common, first_cycle=0, n_cycles=6))
    t_whole = np.linspace(0.0, whole.duration, 30_001)
    out_whole = whole.evaluate(t_whole)
    for first, n in ((0, 2), (2, 3), (5, 1)):
        chunk = schedule(MotionParameters(**common, first_cycle=first, n_cycles=n))
        offset = whole.cycle_starts[first]
        assert chunk.duration == pytest.approx(whole.cycle_starts[first + n] - offset, rel=1e-13)
        mine = [(ph.kind, ph.cycle, ph.duration, ph.payload, ph.travel.target, ph.hoist.target) for ph in chunk.phases]
        k0 = sum(1 for ph in whole.phases if ph.cycle < first)
        theirs = [(ph.kind, ph.cycle, ph.duration, ph.payload, ph.travel.target, ph.hoist.target)
                  for ph in whole.phases[k0 : k0 + len(mine)]]  # fmt: skip
        assert mine == theirs
        inside = (t_whole >= offset + 1e-6) & (t_whole < offset + chunk.duration - 1e-6)
        # away from the phase boundaries, where an ulp of time offset may switch the phase
        starts = np.array([ph.start for ph in chunk.phases])
        tc = t_whole[inside] - offset
        clear = np.min(np.abs(tc[:, None] - starts[None, :]), axis=1) > 1e-9
        out_chunk = chunk.evaluate(tc[clear])
        for name in ("x_ref", "v_ref", "a_ref", "z_ref", "vz_ref", "az_ref"):
            assert np.allclose(out_chunk[name], out_whole[name][inside][clear], rtol=0, atol=1e-9), name
        for name in ("m_payload", "cycle", "done"):
            assert np.array_equal(out_chunk[name], out_whole[name][inside][clear]), name


# ---- duty log (placement 2) ------------------------------------------------------------------


def fem_log(p: MotionParameters) -> str:
    """The FEM 9.851 positions of DESIGN 4.2 as a duty log of ``p``'s mode, loads m_load."""
    p1, p2 = fem_points(p)
    rows = {1: [[*p1], [*p2]], 2: [[*p1, *p2]], 4: [[*p1, *p2, *p2, *p1]]}[p.mode]
    return encode_log([(*row, p.m_load) for row in rows])


@pytest.mark.parametrize("mode", [1, 2, 4])
def test_a_log_of_the_fem_points_is_the_fem_placement_bit_for_bit(mode):
    fem = MotionParameters(mode=mode, first_cycle=3, n_cycles=4, m_load=1700.0)
    log = MotionParameters(mode=mode, first_cycle=3, n_cycles=4, m_load=1700.0, placement=2, log_moves=fem_log(fem))
    a, b = schedule(fem), schedule(log)
    t = np.arange(0.0, a.duration + 2.0, 0.005)
    out_a, out_b = a.evaluate(t, step=0.005), b.evaluate(t, step=0.005)
    assert a.duration == b.duration
    assert all(np.array_equal(out_a[k], out_b[k]) for k in out_a)


def test_the_log_text_reads_back_as_the_same_doubles():
    rows = [(16.0, 2.0 * 28.0 / 3.0, 0.1 + 0.2, 1e-300, 2000.0), (80.0, 0.0, 53.333333333333336, 5.6, 0.0)]
    assert decode_log(encode_log(rows), 2) == tuple(rows)


def test_a_two_row_log_alternates_its_positions_and_payloads():
    """Each cycle stops at its log row's x, z (row = cycle % 2) and carries the row's payload."""
    log = [(10.0, 3.5, 70.0, 20.0, 500.0), (42.25, 27.0, 0.5, 1.0, 3000.0)]
    p = MotionParameters(placement=2, log_moves=encode_log(log), first_cycle=0, n_cycles=5)
    sched = schedule(p)
    for cycle in range(5):
        row = log[cycle % 2]
        stops = [ph for ph in sched.phases if ph.cycle == cycle and ph.kind == "handling"]
        out = sched.evaluate(np.array([ph.start + 0.5 * ph.duration for ph in stops]))
        # pick at I/O, store at Q0, retrieve at Q1, drop at I/O (DESIGN 4.1)
        assert list(zip(out["x_ref"], out["z_ref"])) == [(0.0, 0.0), row[0:2], row[2:4], (0.0, 0.0)]
        assert list(out["cycle"]) == [cycle] * 4
        moves = [ph for ph in sched.phases if ph.cycle == cycle and ph.kind == "move"]
        carried = sched.evaluate(np.array([ph.start + 0.5 * ph.duration for ph in moves]))["m_payload"]
        assert list(carried) == [row[4], 0.0, row[4]]
    assert rack_positions(p, 7) == [log[1][0:2], log[1][2:4]]  # repeated: cycle 7 is row 1


# ---- parameters and the variable table --------------------------------------------------------


@pytest.mark.parametrize(
    "overrides, field, reason",
    [
        (dict(rack_length=0.0), "rack_length", "positive"),
        (dict(rack_height=-28.0), "rack_height", "positive"),
        (dict(v_travel=0.0), "v_travel", "positive"),
        (dict(a_hoist=-1.0), "a_hoist", "positive"),
        (dict(j_travel=math.inf), "j_travel", "finite"),
        (dict(mode=3), "mode", "1 \\(single\\), 2 \\(double\\) or 4"),
        (dict(mode=2.0), "mode", "integer"),
        (dict(placement=3), "placement", "0 \\(FEM points\\), 1 \\(random bins\\) or 2"),
        (dict(placement=2), "log_moves", "at least one cycle"),
        (dict(placement=2, log_moves="1,2,3,4"), "log_moves", "4 numbers, a mode 2 cycle 5"),
        (dict(placement=2, log_moves="1,2,3,x,5"), "log_moves", "not 5 numbers"),
        (dict(placement=2, log_moves="1,2,3,4,nan"), "log_moves", "not finite"),
        (dict(placement=2, log_moves="1,2,3,4,5;81,2,3,4,5"), "log_moves", "cycle 1 of the log: position 0 .* outside"),
        (dict(placement=2, log_moves="1,2,3,4,-5"), "log_moves", "unit load -5 kg is negative"),
        (dict(log_moves=7), "log_moves", "string"),
        (dict(n_cycles=0), "n_cycles", "at least 1"),
        (dict(first_cycle=-1), "first_cycle", "negative"),
        (dict(n_bins_x=0), "n_bins_x", "at least 1"),
        (dict(t_handling=-8.0), "t_handling", "negative"),
        (dict(io_x=math.nan), "io_x", "finite"),
        (dict(seed=2**40), "seed", "32-bit"),
    ],
)
def test_bad_parameters_name_field_and_reason(overrides, field, reason):
    with pytest.raises(MotionParameterError, match=f"{field}: .*{reason}"):
        MotionParameters(**overrides)


def test_every_problem_is_reported_at_once():
    with pytest.raises(MotionParameterError) as err:
        MotionParameters(mode=5, v_hoist=-1.0, rack_length=0.0)
    assert [msg.split(":")[0] for msg in err.value.problems] == ["mode", "rack_length", "v_hoist"]


def test_variable_table_matches_the_contract():
    by_name = {v.name: v for v in VARIABLES}
    params = [v.name for v in VARIABLES if v.causality == "parameter"]
    design = ["mode", "placement", "seed", "first_cycle", "n_cycles", "rack_length", "rack_height", "io_x", "io_z",
              "v_travel", "a_travel", "j_travel", "v_hoist", "a_hoist", "j_hoist", "t_handling", "m_load"]  # fmt: skip
    assert set(design) <= set(params)
    outputs = [v.name for v in VARIABLES if v.causality == "output"]
    assert outputs == ["x_ref", "v_ref", "a_ref", "z_ref", "vz_ref", "az_ref", "m_payload", "cycle", "done"]
    assert all(by_name[n].depends_on == () for n in outputs)
    assert (by_name["cycle"].type, by_name["done"].type, by_name["mode"].type) == ("Integer", "Boolean", "Integer")
    units = {n: by_name[n].unit for n in ("x_ref", "v_ref", "a_ref", "j_hoist", "m_payload", "t_handling", "mode")}
    assert units == {"x_ref": "m", "v_ref": "m/s", "a_ref": "m/s2", "j_hoist": "m/s3", "m_payload": "kg",
                     "t_handling": "s", "mode": ""}  # fmt: skip
    starts = {n: by_name[n].start for n in design}
    assert starts == dict(mode=2, placement=0, seed=0, first_cycle=0, n_cycles=1, rack_length=80.0, rack_height=28.0,
                          io_x=0.0, io_z=0.0, v_travel=4.0, a_travel=0.5, j_travel=1.0, v_hoist=1.5, a_hoist=0.8,
                          j_hoist=2.0, t_handling=8.0, m_load=2000.0)  # fmt: skip
