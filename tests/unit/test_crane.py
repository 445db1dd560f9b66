"""The crane model (components/crane.py): what its CasADi functions compute against hand
calculations, analytic beam theory and conservation laws (DESIGN 5)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg

from components.casadi_model import InputError, ParameterError, substeps
from components.crane import (
    GRAVITY,
    STATE_NAMES,
    build_casadi_model,
    cantilever_tip_mass_wavenumber,
    cantilever_wavenumbers,
    crane_parameters,
    guide_dead_zone,
    mast_functions,
    nominal_creep_start,
    rail_alignment,
)
from components.crane_params import PAPER_CRANE, resolve_parameters

MODEL = build_casadi_model()
IQ = slice(0, 3)
IQD = slice(3, 6)
IVY = STATE_NAMES.index("vy")


def outputs(x, u, p) -> dict[str, float]:
    return dict(zip(MODEL.output_names, np.asarray(MODEL.output(x, u, p)).ravel()))


def total_mass(P: dict, payload: float) -> float:
    return P["m_traverse"] + P["m_mast"] + P["m_top"] + P["m_carriage"] + payload


def cantilever_frequency(P: dict, tip_mass: float) -> float:
    """First bending frequency (Hz) of a uniform cantilever with a tip point mass (Blevins 1979)."""
    b = cantilever_tip_mass_wavenumber(tip_mass / P["m_mast"])
    mass_per_length = P["m_mast"] / P["L_mast"]
    return b * b * math.sqrt(P["EI_mast"] / (mass_per_length * P["L_mast"] ** 4)) / (2 * math.pi)


# --- parameter sets and the table -------------------------------------------------------


def test_every_parameter_has_a_source_and_the_table_starts_at_the_paper_crane():
    starts = {v.name: v.start for v in MODEL.variables if v.causality == "parameter"}
    assert set(starts) == set(PAPER_CRANE)
    for name, entry in PAPER_CRANE.items():
        assert entry.source.startswith(("paper", "A: ")), name
        assert starts[name] == entry.value
    assert all(v.type == "Real" for v in MODEL.variables)


def test_named_set_with_overrides_rejects_unknown_fields():
    params = resolve_parameters("paper_crane", {"EI_mast": 2e9})
    assert params["EI_mast"] == 2e9 and params["L_mast"] == 30.0
    with pytest.raises(KeyError, match="EI"):
        resolve_parameters("paper_crane", {"EI": 2e9})
    with pytest.raises(KeyError, match="unknown"):
        resolve_parameters("no_such_crane")


def test_creep_law_inputs_start_at_the_new_wheel_patch():
    """The law's Jacobian starts at -f11, -f22 = -G a b C11, -G a b C22 of the Hertz patch under
    half the weight, its saturation at mu N of that load, the forces at zero."""
    from components.contact import nominal_creep_coefficients

    P = resolve_parameters()
    half_weight = 0.5 * GRAVITY * total_mass(P, 2000.0)
    f11, f22 = nominal_creep_coefficients(half_weight, 0.25, 2.1e11, 0.3)
    starts = {v.name: v.start for v in MODEL.variables}
    for w in ("front", "rear"):
        assert starts[f"dFx_dxi_{w}"] == pytest.approx(-f11, rel=1e-12)
        assert starts[f"dFy_deta_{w}"] == pytest.approx(-f22, rel=1e-12)
        assert starts[f"F_max_{w}"] == pytest.approx(P["mu"] * half_weight, rel=1e-12)
        assert starts[f"r_roll_{w}"] == P["R0"]
        assert starts[f"Fx_c_{w}"] == starts[f"dFx_deta_{w}"] == starts[f"dFy_dxi_{w}"] == 0.0
    assert nominal_creep_start() == (f11, f22)
    assert 1e6 < f22 < f11 < 1e8


# --- wheel loads ------------------------------------------------------------------------


@pytest.mark.parametrize("x_mast, x_traverse, z_ref, payload", [(0.0, 0.0, 10.0, 2000.0), (1.2, -0.5, 25.0, 500.0)])
def test_static_wheel_loads_add_up_to_the_weight_and_split_by_the_centre_of_gravity(x_mast, x_traverse, z_ref, payload):
    P = resolve_parameters(overrides={"x_mast": x_mast, "x_traverse": x_traverse})
    p = MODEL.parameter_vector(P)
    u = MODEL.input_vector({"z_ref": z_ref, "m_payload": payload})
    y = outputs(MODEL.init(p, u), u, p)
    weight = GRAVITY * total_mass(P, payload)
    x_cg = (P["m_traverse"] * x_traverse + (total_mass(P, payload) - P["m_traverse"]) * x_mast) / total_mass(P, payload)
    assert y["N_front"] + y["N_rear"] == pytest.approx(weight, rel=1e-12)
    assert y["N_front"] == pytest.approx(weight * (0.5 + x_cg / P["wheelbase"]), rel=1e-12)
    assert y["Fx_law_front"] == pytest.approx(0.0, abs=1e-9) and y["mast_base_moment"] == pytest.approx(0.0, abs=1e-9)


def ramp_profile(a: float, v0: float, t_ramp: float, t: np.ndarray) -> dict[str, np.ndarray]:
    """x_ref, v_ref, a_ref of an acceleration ramped linearly from 0 to a over t_ramp, then held
    (exact integrals)."""
    a_ref = a * np.clip(t / t_ramp, 0.0, 1.0)
    early = t <= t_ramp
    v_ramp, x_ramp = v0 + 0.5 * a * t_ramp, v0 * t_ramp + a * t_ramp ** 2 / 6.0
    late = t - t_ramp
    v_ref = np.where(early, v0 + a * t * t / (2 * t_ramp), v_ramp + a * late)
    x_ref = np.where(early, v0 * t + a * t ** 3 / (6 * t_ramp), x_ramp + v_ramp * late + 0.5 * a * late * late)
    return {"x_ref": x_ref, "v_ref": v_ref, "a_ref": a_ref}


def test_stiff_mast_load_transfer_during_acceleration_equals_the_rigid_body_hand_calculation():
    """A stiff mast (first mode 12 Hz) under a ramp to a = 0.5 m/s2: the drive accelerates the
    traverse at a within 1 %; during the constant acceleration the wheels' forces are m a plus
    the resistances, the load transfer is a sum(m h) / wheelbase and the base moment
    -a sum(m z) (rigid bodies, d'Alembert), a the traverse's own acceleration."""
    P = resolve_parameters(overrides={"EI_mast": 1e11, "zeta_mast": 0.3})
    a, z_c, payload, v = 0.5, 12.0, 2000.0, 1.0
    h, t_stop = 0.002, 2.5
    t = h * np.arange(int(round(t_stop / h)) + 1)
    inputs = {**ramp_profile(a, v, 0.5, t), "z_ref": np.full(t.size, z_c), "m_payload": np.full(t.size, payload)}
    r = MODEL.simulate(P, inputs, t_stop, h)
    a_sim = r.states[:, STATE_NAMES.index("a_last")]
    late = r.time > 2.0
    assert np.max(np.abs(a_sim[late] - a)) < 0.01 * a
    m_c = P["m_carriage"] + payload
    moment_of_masses = (P["m_traverse"] * P["h_traverse"] + P["m_mast"] * (P["h_base"] + P["L_mast"] / 2)
                        + P["m_top"] * (P["h_base"] + P["L_mast"]) + m_c * (P["h_base"] + z_c))
    weight = GRAVITY * total_mass(P, payload)
    transfer = a_sim[late] * moment_of_masses / P["wheelbase"]
    np.testing.assert_allclose(r.outputs["N_front"][late], weight / 2 - transfer, rtol=2e-4)
    np.testing.assert_allclose(r.outputs["N_rear"][late], weight / 2 + transfer, rtol=2e-4)
    forces = r.outputs["Fx_law_front"][late] + r.outputs["Fx_law_rear"][late]
    np.testing.assert_allclose(forces, total_mass(P, payload) * a_sim[late], rtol=2e-3)
    base = -a_sim[late] * (P["m_mast"] * P["L_mast"] / 2 + P["m_top"] * P["L_mast"] + m_c * z_c)
    np.testing.assert_allclose(r.outputs["mast_base_moment"][late], base, rtol=2e-4)


def test_hoist_acceleration_adds_the_carriage_inertia_to_the_wheel_loads():
    P = resolve_parameters()
    p, az = MODEL.parameter_vector(P), 0.8
    u0 = MODEL.input_vector({"z_ref": 5.0})
    u1 = MODEL.input_vector({"z_ref": 5.0, "az_ref": az})
    x = MODEL.init(p, u0)
    y0, y1 = outputs(x, u0, p), outputs(x, u1, p)
    extra = (P["m_carriage"] + 2000.0) * az
    assert (y1["N_front"] + y1["N_rear"]) - (y0["N_front"] + y0["N_rear"]) == pytest.approx(extra, rel=1e-12)


# --- mast dynamics ------------------------------------------------------------------------


def test_cantilever_roots_are_the_textbook_values():
    np.testing.assert_allclose(cantilever_wavenumbers(3), [1.875104069, 4.694091133, 7.854757438], rtol=1e-9)
    assert cantilever_tip_mass_wavenumber(0.0) == pytest.approx(1.875104069, rel=1e-9)


def mast_parts(P: dict, **inputs) -> dict[str, np.ndarray]:
    values = mast_functions()(MODEL.parameter_vector(P), MODEL.input_vector(inputs))
    return {n: np.asarray(v) for n, v in zip(mast_functions().name_out(), values)}


def test_first_mast_frequency_matches_the_cantilever_with_tip_mass():
    """Modal matrices at the carriage at the clamp (only the top traverse as tip mass) and at the
    top (top traverse + carriage + payload as tip mass): Euler-Bernoulli with tip mass, 2 %;
    gravity (K_g) lowers it by 0.4 to 1 %."""
    P = resolve_parameters(overrides={"z_carriage_max": 30.0})
    for z_ref, tip in ((0.0, P["m_top"]), (30.0, P["m_top"] + P["m_carriage"] + 2000.0)):
        m = mast_parts(P, z_ref=z_ref)
        f_model = math.sqrt(scipy.linalg.eigh(m["K"], m["M"], eigvals_only=True)[0]) / (2 * math.pi)
        f_gravity = math.sqrt(scipy.linalg.eigh(m["K"] - m["K_g"], m["M"], eigvals_only=True)[0]) / (2 * math.pi)
        assert f_model == pytest.approx(cantilever_frequency(P, tip), rel=0.02)
        assert f_model == pytest.approx(cantilever_frequency(P, tip), rel=2e-3)
        assert 0.98 * f_model < f_gravity < f_model
    assert cantilever_frequency(P, P["m_top"]) == pytest.approx(1.23, abs=0.01)


@pytest.mark.parametrize("loaded, z_ref, critical", [
    ("m_top", 0.0, lambda EI, L: math.pi ** 2 * EI / (4 * L * L)),  # Euler, tip load
    ("m_mast", 0.0, lambda EI, L: 7.837 * EI / (L * L)),  # Greenhill, self-weight
    ("m_carriage", 15.0, lambda EI, L: math.pi ** 2 * EI / (4 * 15.0 ** 2)),  # load at height a: pi^2 EI / (4 a^2)
])
def test_geometric_stiffness_gives_the_cantilever_buckling_loads(loaded, z_ref, critical):
    """K v = lambda K_g v: the smallest lambda times the weight is the buckling load
    (Timoshenko & Gere 1961); Rayleigh-Ritz with three modes is an upper bound."""
    light = {n: 1e-9 for n in ("m_top", "m_mast", "m_carriage") if n != loaded}
    P = resolve_parameters(overrides={**light, "z_carriage_max": 30.0})
    m = mast_parts(P, z_ref=z_ref, m_payload=0.0)
    load_factor = scipy.linalg.eigh(m["K"], m["K_g"], eigvals_only=True)[0]
    ratio = load_factor * P[loaded] * GRAVITY / critical(P["EI_mast"], P["L_mast"])
    assert 1.0 - 1e-3 < ratio < 1.02


def test_simulated_free_vibration_has_the_cantilever_period():
    """Release the mast from its static deflection under a = 0.5 m/s2: the tip crosses zero
    every half period of the first mode (Euler-Bernoulli with tip mass)."""
    P = resolve_parameters(overrides={"zeta_mast": 0.0, **FIXED_BASE})
    h, t_stop = 0.002, 8.0
    n = int(round(t_stop / h))
    r = MODEL.simulate(P, {"a_ref": np.r_[0.5, np.zeros(n)]}, t_stop, h)
    tip = r.outputs["mast_tip_dx"]
    k = np.flatnonzero(np.sign(tip[1:]) != np.sign(tip[:-1]))
    crossings = r.time[k] - tip[k] * h / (tip[k + 1] - tip[k])
    period = 2 * np.mean(np.diff(crossings))
    assert 1.0 / period == pytest.approx(cantilever_frequency(P, P["m_top"]), rel=0.02)


#: A traverse so heavy that the wheel forces cannot move it: the mast on a fixed base.
FIXED_BASE = {"m_traverse": 1e15}


def mast_energy(x, u, p) -> float:
    """Kinetic plus elastic plus gravity potential energy of the modal mast (carriage at rest)."""
    values = mast_functions()(p, u)
    m = {n: np.asarray(v) for n, v in zip(mast_functions().name_out(), values)}
    q, qd = x[IQ], x[IQD]
    return 0.5 * qd @ m["M"] @ qd + 0.5 * q @ (m["K"] - m["K_g"]) @ q


@pytest.mark.parametrize("h", [0.002, 0.02])
def test_free_undamped_mast_vibration_keeps_its_energy(h):
    """Damping off, traverse held (FIXED_BASE), carriage at rest half-way up: the trapezoidal
    step keeps 1/2 q'M q' + 1/2 q (K - K_g) q of the modal system over 10 s."""
    P = resolve_parameters(overrides={"zeta_mast": 0.0, **FIXED_BASE})
    p = MODEL.parameter_vector(P)
    u = MODEL.input_vector({"z_ref": 15.0})
    x = np.asarray(MODEL.init(p, MODEL.input_vector({"z_ref": 15.0, "a_ref": 1.0}))).ravel()
    x[IQD] = [0.01, -0.002, 0.0005]
    e0 = mast_energy(x, u, p)
    energies = []
    for _ in range(int(round(10.0 / h))):
        x = np.asarray(MODEL.step(x, u, p, h)).ravel()
        energies.append(mast_energy(x, u, p))
    assert e0 > 1.0
    np.testing.assert_allclose(energies, e0, rtol=1e-9)


def test_mast_damping_dissipates_energy():
    p = MODEL.parameter_vector(resolve_parameters(overrides=FIXED_BASE))
    u = MODEL.input_vector()
    x = np.asarray(MODEL.init(p, MODEL.input_vector({"a_ref": 1.0}))).ravel()
    e = [mast_energy(x, u, p)]
    for _ in range(500):
        x = np.asarray(MODEL.step(x, u, p, 0.005)).ravel()
        e.append(mast_energy(x, u, p))
    assert np.all(np.diff(e) <= 1e-12 * e[0])
    zeta = resolve_parameters()["zeta_mast"]
    omega = 2 * math.pi * cantilever_frequency(resolve_parameters(), 400.0)
    # first-mode energy decays as exp(-2 zeta omega t)
    assert e[-1] / e[0] == pytest.approx(math.exp(-2 * zeta * omega * 2.5), rel=0.05)


# --- lateral dynamics and the integrator --------------------------------------------------


def travel(t: float) -> dict[str, float]:
    """Standstill 1 s, 0.5 m/s2 to 4 m/s, cruise, 0.5 m/s2 down to standstill; hoisting up."""
    t1, t2, t3 = 1.0, 9.0, 13.0
    if t < t1:
        a, v, x = 0.0, 0.0, 0.0
    elif t < t2:
        a, v, x = 0.5, 0.5 * (t - t1), 0.25 * (t - t1) ** 2
    elif t < t3:
        a, v, x = 0.0, 4.0, 16.0 + 4.0 * (t - t2)
    elif t < t3 + 8.0:
        s = t - t3
        a, v, x = -0.5, 4.0 - 0.5 * s, 32.0 + 4.0 * s - 0.25 * s * s
    else:
        a, v, x = 0.0, 0.0, 48.0
    z = min(0.8 * t, 20.0)
    return {"x_ref": x, "v_ref": v, "a_ref": a, "z_ref": z, "vz_ref": 0.8 if z < 20.0 else 0.0}


@pytest.fixture(scope="module")
def travel_runs():
    return {h: MODEL.simulate(None, travel, 24.0, h) for h in (0.002, 0.005, 0.02)}


def test_stable_from_standstill_to_top_speed_at_steps_2_to_20_ms(travel_runs):
    fine = travel_runs[0.002]
    for h, r in travel_runs.items():
        for name, values in r.outputs.items():
            assert np.all(np.isfinite(values)), (h, name)
        assert np.all(r.outputs["N_front"] > 0) and np.all(r.outputs["N_rear"] > 0)
        ref = {k: v[::10] for k, v in fine.outputs.items()}
        got = {k: v[::int(round(0.02 / h))] for k, v in r.outputs.items()}
        # beyond MAX_STEP the references are held over the host's sub-steps, and the position
        # loop sees a sawtooth of k_x v h (DESIGN 5.4): the drive force is compared up to 5 ms
        for name in ("N_front", "N_rear", "Fx_law_front") if h <= MODEL.max_step else ("N_front", "N_rear"):
            scale = np.abs(ref[name]).max()
            assert np.max(np.abs(got[name] - ref[name])) < 0.025 * scale, (h, name)
        for name in ("dy_front", "dy_rear"):
            assert np.max(np.abs(got[name] - ref[name])) < 0.1 * resolve_parameters()["guide_clearance"], (h, name)
        assert r.outputs["x"][-1] == pytest.approx(48.0, abs=1e-3)
        # the wheel turns a little less than it travels: the driven wheel creeps forward
        assert 47.9 < r.outputs["s_roll_rear"][-1] < 48.0 + 1e-3
    assert substeps(0.02, MODEL.max_step) == 4


#: Speed control without the position loop: a constant v_ref with a constant x_ref holds the speed.
HOLD_SPEED = {"position_gain": 0.0}


def test_lateral_slide_at_standstill_and_at_speed_decays_without_reversal():
    """A lateral kick of 5 cm/s: the wheels slide (creep force at mu N) and stick again; the
    stiff creep damping f22/v_eps never makes the slip change sign step to step."""
    p = MODEL.parameter_vector(resolve_parameters(overrides=HOLD_SPEED))
    for v in (0.0, 4.0):
        u = MODEL.input_vector({"v_ref": v})
        for h in (0.002, 0.02):
            x = np.asarray(MODEL.init(p, u)).ravel()
            x[IVY] = 0.05
            eta0 = outputs(x, u, p)["eta_front"]
            etas = []
            for _ in range(int(round(0.5 / h))):
                x = np.asarray(MODEL.step(x, u, p, h)).ravel()
                etas.append(outputs(x, u, p)["eta_front"])
            etas = np.array(etas)
            assert np.all(etas > -1e-6 * eta0), (v, h)
            assert np.all(np.diff(etas) < 1e-6 * eta0), (v, h)
            assert abs(etas[-1]) < 1e-6 * eta0, (v, h)


def test_sliding_wheels_decelerate_the_crane_at_mu_g():
    """At standstill, a lateral speed well above v_eps slides both wheels: y'' = -mu g."""
    P = resolve_parameters()
    p = MODEL.parameter_vector(P)
    u = MODEL.input_vector()
    x = np.asarray(MODEL.init(p, u)).ravel()
    x[IVY] = 0.05
    for h in (0.001, 0.005):
        x1 = np.asarray(MODEL.step(x, u, p, h)).ravel()
        assert (x1[IVY] - x[IVY]) / h == pytest.approx(-P["mu"] * GRAVITY, rel=0.02)


def test_guide_rollers_have_a_dead_zone_of_the_clearance():
    c = 2e-3
    values = {d: float(guide_dead_zone(d, c)) for d in (0.0, 1e-3, -1e-3, 3e-3, -3e-3)}
    assert values[0.0] == 0.0
    assert values[1e-3] == 0.0 and values[-1e-3] == 0.0 and float(guide_dead_zone(c, c)) == 0.0
    e = 0.05 * c
    assert values[3e-3] == pytest.approx(1e-3 - e / 2, rel=1e-12) and values[-3e-3] == pytest.approx(-1e-3 + e / 2, rel=1e-12)
    assert float(guide_dead_zone(c + e / 2, c)) == pytest.approx(e / 8, rel=1e-12)


def test_rail_irregularity_has_its_rms_and_follows_the_seed():
    import casadi as ca

    P = resolve_parameters()
    xs = ca.SX.sym("x")
    sym = {k: ca.SX(v) for k, v in P.items()}
    f = ca.Function("y_irr", [xs], [rail_alignment(xs, sym)[0]])
    sym2 = dict(sym, irr_seed=ca.SX(2.0))
    f2 = ca.Function("y_irr2", [xs], [rail_alignment(xs, sym2)[0]])
    x = np.linspace(0.0, 20000.0, 400001)
    y, y2 = np.asarray(f.map(x.size)(x)).ravel(), np.asarray(f2.map(x.size)(x)).ravel()
    assert np.sqrt(np.mean(y ** 2)) == pytest.approx(P["irr_rms"], rel=0.02)
    assert np.sqrt(np.mean(y2 ** 2)) == pytest.approx(P["irr_rms"], rel=0.02)
    assert np.max(np.abs(y - y2)) > P["irr_rms"]


def test_crane_follows_its_heading_without_lateral_creep_when_rolling_freely():
    """At constant speed with no guide contact the creepage relaxes to zero: y' = V psi."""
    P = resolve_parameters(overrides={"irr_rms": 0.0, **HOLD_SPEED})
    p = MODEL.parameter_vector(P)
    u = MODEL.input_vector({"v_ref": 2.0})
    x = np.asarray(MODEL.init(p, u)).ravel()
    x[STATE_NAMES.index("psi")] = 1e-4
    for _ in range(200):
        x = np.asarray(MODEL.step(x, u, p, 0.005)).ravel()
    y = outputs(x, u, p)
    assert abs(y["eta_front"]) < 1e-9 and abs(y["eta_rear"]) < 1e-9
    assert x[IVY] == pytest.approx(x[STATE_NAMES.index("v")] * x[STATE_NAMES.index("psi")], rel=1e-4)
    assert y["dy_front"] == pytest.approx(y["dy_rear"] + P["wheelbase"] * x[STATE_NAMES.index("psi")], rel=1e-9)


# --- bad input ------------------------------------------------------------------------------


@pytest.mark.parametrize("field, value, message", [
    ("m_mast", 0.0, "m_mast must be > 0"),
    ("m_carriage", -1.0, "m_carriage must be > 0"),
    ("L_mast", -30.0, "L_mast must be > 0"),
    ("wheelbase", 0.0, "wheelbase must be > 0"),
    ("mu", 0.0, "mu must be > 0"),
    ("guide_clearance", 0.0, "guide_clearance must be > 0"),
    ("z_carriage_max", 31.0, "z_carriage_max must be <= L_mast"),
    ("zeta_mast", 1.5, "zeta_mast must lie in [0, 1)"),
    ("EI_mast", float("nan"), "EI_mast must be > 0"),
])
def test_invalid_parameters_are_rejected_with_field_and_reason(field, value, message):
    P = resolve_parameters(overrides={field: value})
    code = int(float(MODEL.check(MODEL.parameter_vector(P))))
    assert code > 0 and MODEL.check_messages[code - 1].startswith(message)
    with pytest.raises(ParameterError, match=field):
        crane_parameters(overrides={field: value})
    with pytest.raises(ParameterError, match=field):
        MODEL.simulate(P, None, 0.01, 0.005)


def test_the_validator_lists_every_problem_and_check_returns_the_first():
    overrides = {"m_top": 0.0, "R0": -0.25, "z_carriage_max": 40.0}
    problems = MODEL.problems(resolve_parameters(overrides=overrides))
    assert [m.split()[0] for m in problems] == ["m_top", "R0", "z_carriage_max"]
    code = int(float(MODEL.check(MODEL.parameter_vector(resolve_parameters(overrides=overrides)))))
    assert MODEL.check_messages[code - 1] == problems[0]
    assert MODEL.problems(resolve_parameters()) == []
    assert int(float(MODEL.check(MODEL.parameter_vector()))) == 0


def test_a_carriage_above_the_mast_is_rejected_before_the_run():
    with pytest.raises(InputError, match="z_ref.*above z_carriage_max"):
        MODEL.simulate(None, {"z_ref": [0.0, 29.0, 10.0]}, 0.01, 0.005)
    with pytest.raises(InputError, match="m_payload"):
        MODEL.simulate(None, lambda t: {"m_payload": -5.0}, 0.01, 0.005)


# --- the local creep-force law (DESIGN 5.5) ----------------------------------------------------

def law(F0, J, F_max, s0, s) -> np.ndarray:
    from components.crane import creep_law_function

    return np.asarray(creep_law_function()(np.asarray(F0, float), np.asarray(J, float), float(F_max),
                                            np.asarray(s0, float), np.asarray(s, float))).ravel()


def law_jacobian(F0, J, F_max, s0, s, step=1e-9) -> np.ndarray:
    """Central differences of the law (an oracle that does not use CasADi's derivatives)."""
    out = np.empty((2, 2))
    for k in range(2):
        d = np.zeros(2)
        d[k] = step
        out[:, k] = (law(F0, J, F_max, s0, np.asarray(s) + d) - law(F0, J, F_max, s0, np.asarray(s) - d)) / (2 * step)
    return out


@pytest.mark.parametrize("F0, J, s0", [
    ((0.0, 0.0), ((-2.0e7, 0.0), (0.0, -1.7e7)), (0.0, 0.0)),                 # Kalker's linear theory
    ((4000.0, -1500.0), ((-1.2e7, 1.0e6), (8.0e5, -1.1e7)), (-3e-4, 1e-4)),     # partial slip, combined, spin
    ((-9000.0, 300.0), ((-2.0e6, 5.0e4), (1.0e5, -4.0e6)), (2e-3, -1e-5)),      # near saturation
])
def test_local_law_matches_the_contact_value_and_jacobian_and_saturates_at_mu_n(F0, J, s0):
    """At the contact's creepage the law gives the contact's forces and Jacobian; elsewhere its
    magnitude stays below F_max and reaches it at large creepage (mu N)."""
    F_max = 10000.0
    np.testing.assert_allclose(law(F0, J, F_max, s0, s0), F0, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(law_jacobian(F0, J, F_max, s0, s0), J, rtol=2e-5, atol=1e-3 * np.abs(J).max())
    rng = np.random.default_rng(3)
    for s in rng.normal(scale=5e-3, size=(200, 2)):
        assert np.linalg.norm(law(F0, J, F_max, s0, s)) <= F_max * (1 + 1e-12)
    for direction in ((1.0, 0.0), (0.0, -1.0), (0.6, 0.8)):
        far = law(F0, J, F_max, s0, np.asarray(s0) + 0.5 * np.asarray(direction))
        assert np.linalg.norm(far) == pytest.approx(F_max, rel=1e-9)


def test_local_law_at_zero_force_is_kalker_linear_theory_saturated_by_tanh():
    """F0 = 0, J = -diag(f11, f22): F = -F_max tanh(|k|) k / |k| with k = (f11 xi, f22 eta) / F_max."""
    f11, f22, F_max = 2.0e7, 1.7e7, 13000.0
    J = ((-f11, 0.0), (0.0, -f22))
    for xi, eta in ((1e-6, 0.0), (3e-4, -2e-4), (-5e-3, 1e-3), (0.0, 0.02)):
        k = np.array([f11 * xi, f22 * eta]) / F_max
        expected = -F_max * math.tanh(np.linalg.norm(k)) * k / np.linalg.norm(k)
        np.testing.assert_allclose(law((0.0, 0.0), J, F_max, (0.0, 0.0), (xi, eta)), expected, rtol=1e-9)


def test_local_law_leaves_little_lateral_force_when_the_longitudinal_force_nears_mu_n():
    """Combined slip (one saturation for the resultant): a lateral creepage that alone gives
    0.5 mu N gives about half of that when a longitudinal creepage that alone gives 0.95 mu N is
    added; the resultant stays below mu N and points along (f11 xi, f22 eta)."""
    f11, f22, F_max = 2.0e7, 1.7e7, 13000.0
    J = ((-f11, 0.0), (0.0, -f22))
    eta = -math.atanh(0.5) * F_max / f22
    alone = law((0.0, 0.0), J, F_max, (0.0, 0.0), (0.0, eta))
    assert alone[1] == pytest.approx(0.5 * F_max, rel=1e-9)
    xi = -math.atanh(0.95) * F_max / f11
    both = law((0.0, 0.0), J, F_max, (0.0, 0.0), (xi, eta))
    assert np.linalg.norm(both) < F_max and both[0] > 0.9 * F_max and 0 < both[1] < 0.6 * alone[1]
    assert both[1] / both[0] == pytest.approx(f22 * eta / (f11 * xi), rel=1e-9)


# --- travel drive (DESIGN 5.3, 5.4) ----------------------------------------------------------

def contact_loop(P: dict, inputs, t_stop: float, h: float, mu: float = 0.2):
    """The crane with a stand-in contact in the loop: each step F_max_w = mu N_w of the crane's
    last output, the law at Kalker's linear theory (F0 = 0, J = -diag(f11, f22)): the crane's
    law against an analytic creep-force law, as the contact FMU would feed it at a new wheel."""
    p = MODEL.parameter_vector(P)
    n = int(round(t_stop / h))
    u = MODEL.input_vector(inputs(0.0))
    x = np.asarray(MODEL.init(p, u)).ravel()
    rows, states = [outputs(x, u, p)], [x]
    for k in range(n):
        y = rows[-1]
        u = MODEL.input_vector({**inputs((k + 1) * h), "F_max_front": mu * y["N_front"], "F_max_rear": mu * y["N_rear"]})
        x = np.asarray(MODEL.step(x, u, p, h)).ravel()
        states.append(x)
        rows.append(outputs(x, u, p))
    out = {name: np.array([r[name] for r in rows]) for name in rows[0]}
    return h * np.arange(n + 1), out, np.array(states)


def double_cycle_travel(z_ref: float = 10.0):
    """The travel references of one FEM 9.851 double cycle, the carriage held at z_ref."""
    from components.motion import schedule

    s = schedule(n_cycles=1)

    def inputs(t: float) -> dict[str, float]:
        values = s.evaluate(np.array([t]))
        return {"x_ref": float(values["x_ref"][0]), "v_ref": float(values["v_ref"][0]), "a_ref": float(values["a_ref"][0]),
                "z_ref": z_ref, "m_payload": 2000.0}
    return inputs, s.duration


def resisting_torques(P: dict, normal_force, omega) -> np.ndarray:
    """Rolling resistance c_roll N R0 and bearing friction mu_b N d_b / 2 (new wheel: r = R0)."""
    lever = P["c_roll"] * P["R0"] + 0.5 * P["mu_bearing"] * P["d_bearing"]
    return lever * normal_force * np.tanh(omega * P["R0"] / P["v_eps"])


@pytest.fixture(scope="module")
def double_cycle_run():
    P = resolve_parameters(overrides={"irr_rms": 0.0})
    inputs, duration = double_cycle_travel()
    t, out, states = contact_loop(P, inputs, math.ceil(duration) + 3.0, 0.005)
    return P, inputs, t, out, states


def test_without_slip_the_traverse_follows_the_profile_within_the_drive_tracking_error(double_cycle_run):
    """Over a double cycle (jerk-limited, 0.5 m/s2, 4 m/s): the position error of the PI speed
    control with feed-forward and position loop stays below 5 mm, the speed error below 2 cm/s,
    and the crane ends within 1 mm of the last rack position; no step saturates the torque."""
    P, inputs, t, out, states = double_cycle_run
    v_ref = np.array([inputs(tk)["v_ref"] for tk in t])
    assert np.max(np.abs(out["tracking_error"])) < 5e-3
    assert np.max(np.abs(states[:, STATE_NAMES.index("v")] - v_ref)) < 0.02
    assert abs(out["tracking_error"][-1]) < 1e-3
    assert out["torque_limited"].max() == 0.0
    f11 = -MODEL.input_vector()[MODEL.input_names.index("dFx_dxi_front")]
    assert np.max(np.abs(f11 * out["xi_front"]) / (0.2 * out["N_front"])) < 3.0  # no gross slip


def test_double_cycle_energy_balance_within_half_a_percent(double_cycle_run):
    """Motor work = change of kinetic and elastic energy + dissipation (creep friction power of
    both wheels from the law's forces and the slip velocities, gear loss, rolling and bearing
    resistance, mast damping), over a double cycle, within 0.5 % of the motor's gross work.
    The carriage is held (its hoist is kinematic and would add its own work); straight rail."""
    P, _, t, out, states = double_cycle_run
    h = t[1] - t[0]
    p = MODEL.parameter_vector(P)
    u = MODEL.input_vector({"z_ref": 10.0, "m_payload": 2000.0})
    m = {n: np.asarray(v) for n, v in zip(mast_functions().name_out(), mast_functions()(p, u))}
    S = {name: states[:, k] for k, name in enumerate(STATE_NAMES)}
    q, qd = states[:, IQ], states[:, IQD]
    gamma = m["Gamma"].ravel()
    m_tot = total_mass(P, 2000.0)
    J_f, J_r = P["J_wheel"] + P["gear_ratio"] ** 2 * P["J_motor"], P["J_wheel"]
    j_yaw = (P["m_traverse"] + P["m_top"]) * P["wheelbase"] ** 2 / 12.0
    kinetic = (0.5 * m_tot * S["v"] ** 2 + S["v"] * (qd @ gamma) + 0.5 * np.einsum("ki,ij,kj->k", qd, m["M"], qd)
               + 0.5 * J_f * S["omega_front"] ** 2 + 0.5 * J_r * S["omega_rear"] ** 2
               + 0.5 * m_tot * S["vy"] ** 2 + 0.5 * j_yaw * S["psi_rate"] ** 2)
    elastic = 0.5 * np.einsum("ki,ij,kj->k", q, m["K"] - m["K_g"], q)
    energy = kinetic + elastic
    motor = out["T_motor"] * out["omega_motor"]
    dissipated = np.zeros(t.size)
    for w, lever in (("front", 0.5 * P["wheelbase"]), ("rear", -0.5 * P["wheelbase"])):
        slip_x = S["v"] - S[f"omega_{w}"] * P["R0"]
        slip_y = S["vy"] + lever * S["psi_rate"] - S["v"] * S["psi"]
        dissipated += -(out[f"Fx_law_{w}"] * slip_x + out[f"Fy_law_{w}"] * slip_y)
    # the step takes the resisting torques at the loads of its start, the speeds of its end
    for w in ("front", "rear"):
        torque = resisting_torques(P, out[f"N_{w}"][:-1], out[f"omega_{w}"][1:])
        dissipated[1:] += torque * out[f"omega_{w}"][1:]
    dissipated += (1 - P["gear_efficiency"]) * P["gear_ratio"] * np.abs(out["T_motor"]) \
        * np.tanh(S["omega_front"] * P["R0"] / P["v_eps"]) * S["omega_front"]
    qd_mid = 0.5 * (qd[1:] + qd[:-1])
    damping = np.einsum("ki,ij,kj->k", qd_mid, m["C"], qd_mid)
    work = h * np.sum(motor[1:])
    balance = work - (energy[-1] - energy[0]) - h * np.sum(dissipated[1:]) - h * np.sum(damping)
    gross = h * np.sum(np.abs(motor[1:]))
    assert gross > 1e5
    assert abs(balance) < 5e-3 * gross, (balance, gross)


def ramp_beyond_adhesion(t: float) -> dict[str, float]:
    """An acceleration reference ramped at 0.1 m/s3 from standstill: it passes what mu N of the
    front wheel can carry (about 1 m/s2) after about 10 s."""
    a = 0.1 * t
    return {"x_ref": a * t * t / 6.0, "v_ref": 0.5 * a * t, "a_ref": a, "z_ref": 1.0, "m_payload": 2000.0}


ADHESION = {"EI_mast": 1e11, "zeta_mast": 0.3, "T_motor_max": 2000.0, "irr_rms": 0.0}


def test_the_driven_wheel_slips_at_the_torque_where_fx_reaches_mu_n():
    """Rigid-body hand calculation of the slip onset: while the wheel rolls, a = (Fx_f + Fx_r) /
    m, and the motor torque i eta T_m = r Fx_f + T_res + J_f a / r; at Fx_f = mu N_front the
    torque is T* = (r mu N + T_res + J_f a* / r) / (i eta) with a* = (mu N + Fx_r) / m.  The
    simulated torque at the onset of gross slip (|f11 xi| = 3 mu N, linear theory's full slip)
    is T* within 2 %; the front wheel's force never exceeds mu N."""
    P = resolve_parameters(overrides=ADHESION)
    t, out, states = contact_loop(P, ramp_beyond_adhesion, 16.0, 0.005)
    f11 = -MODEL.input_vector()[MODEL.input_names.index("dFx_dxi_front")]
    mu_n = 0.2 * out["N_front"]
    onset = int(np.flatnonzero(np.abs(f11 * out["xi_front"]) >= 3.0 * mu_n)[0])
    assert 5.0 < t[onset] < 14.0  # the front wheel unloads as the crane accelerates
    J_f = P["J_wheel"] + P["gear_ratio"] ** 2 * P["J_motor"]
    m = total_mass(P, 2000.0)
    a_star = (mu_n[onset] + out["Fx_law_rear"][onset]) / m
    T_res = resisting_torques(P, out["N_front"][onset], out["omega_front"][onset])
    T_star = (P["R0"] * mu_n[onset] + T_res + J_f * a_star / P["R0"]) / (P["gear_ratio"] * P["gear_efficiency"])
    assert out["T_motor"][onset] == pytest.approx(T_star, rel=0.02)
    assert np.all(np.abs(out["Fx_law_front"]) <= mu_n * (1 + 1e-9))


def test_in_gross_slip_the_wheel_spins_up_as_the_drive_dictates_and_traction_control_prevents_it():
    """Past the onset the slip speed omega r - v grows to what the drive's torque surplus over mu N r
    gives (the speed controller then pulls the torque back); with traction control at 0.9 the
    torque never asks for more than 0.9 mu N r and the wheel keeps rolling."""
    P = resolve_parameters(overrides=ADHESION)
    t, out, states = contact_loop(P, ramp_beyond_adhesion, 16.0, 0.005)
    slip_speed = out["omega_front"] * P["R0"] - states[:, STATE_NAMES.index("v")]
    assert slip_speed.max() > 0.05
    # in gross slip the wheel's angular acceleration over a step is the torque surplus over
    # mu N r (mu N of the step's start, as the contact gives it) over J_f
    J_f = P["J_wheel"] + P["gear_ratio"] ** 2 * P["J_motor"]
    k = int(np.argmax(slip_speed > 0.02))
    surplus = P["gear_ratio"] * P["gear_efficiency"] * out["T_motor"][k + 1] - P["R0"] * 0.2 * out["N_front"][k] \
        - resisting_torques(P, out["N_front"][k], out["omega_front"][k + 1])
    rate = (out["omega_front"][k + 1] - out["omega_front"][k]) / (t[k + 1] - t[k])
    assert rate == pytest.approx(surplus / J_f, rel=0.01)

    controlled = resolve_parameters(overrides={**ADHESION, "traction_control": 0.9})
    _, out_c, states_c = contact_loop(controlled, ramp_beyond_adhesion, 16.0, 0.005)
    f11 = -MODEL.input_vector()[MODEL.input_names.index("dFx_dxi_front")]
    assert np.all(np.abs(f11 * out_c["xi_front"]) < 3.0 * 0.2 * out_c["N_front"])
    slip_c = out_c["omega_front"] * P["R0"] - states_c[:, STATE_NAMES.index("v")]
    assert slip_c.max() < 0.01 * slip_speed.max()
    assert np.all(np.abs(out_c["Fx_law_front"]) < 0.92 * 0.2 * out_c["N_front"])


@pytest.mark.parametrize("field, value, message", [
    ("gear_efficiency", 1.2, "gear_efficiency must lie in (0, 1]"),
    ("J_wheel", 0.0, "J_wheel must be > 0"),
    ("traction_control", -0.1, "traction_control must lie in [0, 2]"),
    ("speed_reset_time", 0.0, "speed_reset_time must be > 0"),
])
def test_invalid_drive_parameters_are_rejected_with_field_and_reason(field, value, message):
    problems = MODEL.problems(resolve_parameters(overrides={field: value}))
    assert any(p.startswith(message) for p in problems), problems
