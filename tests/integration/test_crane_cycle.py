"""A whole double cycle of the paper crane co-simulated with the master (issue 10: the drive train).

The six instances of DESIGN 2.1 over one FEM 9.851 double cycle at H = 5 ms: wheel loads stay
positive and add up to the weight, nothing is NaN, the horizontal momentum balance holds from rest
to rest, the traverse follows the motion profile, the force the crane integrated is the contact's
strip-exact force on the same creepage, and the contact never carries more than mu N.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.crane import GRAVITY, crane_parameters
from components.motion import schedule
from orchestrator.crane_system import crane_system
from orchestrator.engine.master import simulate

H = 0.005
SIGNALS = ["motion.a_ref", "motion.v_ref", "motion.m_payload", "motion.az_ref", "crane.N_front", "crane.N_rear",
           "crane.Fx_law_front", "crane.Fx_law_rear", "crane.Fy_law_front", "crane.Fy_law_rear", "crane.V_front",
           "crane.x", "crane.tracking_error", "crane.dy_front", "contact_front.Fx_c", "contact_rear.Fx_c",
           "contact_front.Fy_c", "contact_rear.Fy_c", "contact_front.F_max", "contact_front.xi", "contact_front.f11",
           "contact_front.p0", "wear_front.volume"]


@pytest.fixture(scope="module")
def cycle(fmu_path):
    for name in ("motion", "crane", "contact", "wear"):
        fmu_path(name)
    duration = schedule(n_cycles=1).duration
    stop = math.ceil(duration / H) * H + 5.0  # 5 s at rest after the cycle: the mast settles
    params = crane_parameters()
    system = crane_system({"n_cycles": 1}, params, {"front": {}, "rear": {}}, {"front": {"method": 1}, "rear": {"method": 1}},
                          stop=stop, step=H, record=SIGNALS)
    result = simulate(system)
    return result.frame(), params


def test_nothing_is_nan_and_the_wheels_stay_loaded(cycle):
    frame, _ = cycle
    assert np.isfinite(frame.astype(float).to_numpy()).all()
    assert frame["crane.N_front"].min() > 0 and frame["crane.N_rear"].min() > 0


def test_wheel_loads_carry_the_weight(cycle):
    """Vertical equilibrium: N_front + N_rear = sum of m g plus the carriage's vertical inertia."""
    frame, p = cycle
    fixed = (p["m_traverse"] + p["m_mast"] + p["m_top"]) * GRAVITY
    carriage = (p["m_carriage"] + frame["motion.m_payload"]) * (GRAVITY + frame["motion.az_ref"])
    np.testing.assert_allclose(frame["crane.N_front"] + frame["crane.N_rear"], fixed + carriage, rtol=1e-9)


def test_the_horizontal_momentum_balance_holds_from_rest_to_rest(cycle):
    """The wheels' forces are the rate of the crane's horizontal momentum: from rest to rest their
    impulse is zero (1 % of the impulse of |F|); the drive force stays below twice the rigid-body
    inertia force of the profile (dynamic amplification on the mast modes) and above 0.9 of it;
    the idle rear wheel's force only turns it against its resistances and accelerates its own
    rotation: |Fx_rear| <= ((c_roll R0 + mu_b d_b / 2) N_rear + J_wheel |a| / R0) / R0 (|a|
    bounded by 1.5 |a_ref|)."""
    frame, p = cycle
    force = frame["crane.Fx_law_front"] + frame["crane.Fx_law_rear"]
    impulse = np.trapezoid(force, dx=H)
    assert abs(impulse) < 0.01 * np.trapezoid(np.abs(force), dx=H)
    total_mass = p["m_traverse"] + p["m_mast"] + p["m_top"] + p["m_carriage"] + frame["motion.m_payload"]
    rigid = (total_mass * frame["motion.a_ref"].abs()).max()
    assert 0.9 * rigid < np.abs(frame["crane.Fx_law_front"]).max() < 2.0 * rigid
    lever = p["c_roll"] * p["R0"] + 0.5 * p["mu_bearing"] * p["d_bearing"]
    bound = (lever * frame["crane.N_rear"] + p["J_wheel"] * 1.5 * frame["motion.a_ref"].abs().max() / p["R0"]) / p["R0"]
    assert (frame["crane.Fx_law_rear"].abs() <= bound).all()


def test_the_traverse_follows_the_profile_within_the_drive_tracking_error(cycle):
    """Position error below 5 mm (PI speed control with feed-forward and the position loop,
    DESIGN 5.4), at rest within 1 mm of the rack position."""
    frame, _ = cycle
    assert frame["crane.tracking_error"].abs().max() < 5e-3
    assert abs(frame["crane.tracking_error"].iloc[-1]) < 1e-3


def test_gross_slip_only_where_the_unloaded_front_wheel_cannot_carry_the_drive_force(cycle):
    """The front wheel unloads while the crane accelerates (the mast's base moment, up to half its
    static load with the carriage high): there the drive force exceeds mu N and the wheel slips,
    in a few tenths of a percent of the steps (measured: 47 of 18279).  In gross slip (linear
    theory's full-slip limit, f11 |xi| >= 3 mu N) the contact carries at least 97 % of mu N and
    the front wheel's load is below 80 % of its static value."""
    frame, p = cycle
    gross = (frame["contact_front.f11"] * frame["contact_front.xi"].abs() >= 3.0 * frame["contact_front.F_max"]).to_numpy()
    assert 0 < gross.mean() < 0.01
    carried = np.hypot(frame["contact_front.Fx_c"], frame["contact_front.Fy_c"])[gross]
    assert (carried >= 0.97 * frame["contact_front.F_max"][gross]).all()
    assert frame["crane.N_front"][gross].max() < 0.8 * frame["crane.N_front"].iloc[0]


@pytest.mark.parametrize("wheel", ["front", "rear"])
def test_the_force_the_crane_integrated_is_the_contacts_force_on_the_same_creepage(cycle, wheel):
    """The crane's local creep law (fitted to the contact's value and Jacobian one step before)
    against the contact's strip-exact solution on the creepage the crane produced: RMS
    difference below 2 % of the RMS force, longitudinal and lateral together (issue 10)."""
    frame, _ = cycle
    moving = (frame["crane.V_front"].abs() > 1e-3).to_numpy()
    law = np.c_[frame[f"crane.Fx_law_{wheel}"], frame[f"crane.Fy_law_{wheel}"]][moving]
    contact = np.c_[frame[f"contact_{wheel}.Fx_c"], frame[f"contact_{wheel}.Fy_c"]][moving]
    rms_difference = np.sqrt(np.mean(np.sum((law - contact) ** 2, axis=1)))
    rms_force = np.sqrt(np.mean(np.sum(contact ** 2, axis=1)))
    assert rms_difference < 0.02 * rms_force, (rms_difference, rms_force)


def test_the_contact_never_carries_more_than_mu_n(cycle):
    frame, p = cycle
    limit = frame["contact_front.F_max"]
    np.testing.assert_allclose(limit, p["mu"] * frame["crane.N_front"], rtol=1e-9)
    carried = np.hypot(frame["contact_front.Fx_c"], frame["contact_front.Fy_c"])
    assert (carried <= limit * (1 + 1e-9)).all()
    assert frame["wear_front.volume"].is_monotonic_increasing and frame["wear_front.volume"].iloc[-1] > 0
