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
