"""A whole double cycle of the paper crane co-simulated with the master (issue: motion and crane).

The six instances of DESIGN 2.1 over one FEM 9.851 double cycle at H = 5 ms: wheel loads
stay positive and add up to the weight, nothing is NaN, the traction demand obeys the momentum
balance and its dynamic bound, and the contact saturates exactly where the demand exceeds
mu N.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from components.crane import GRAVITY, crane_parameters
from components.motion import schedule
from orchestrator.crane_system import crane_system
from orchestrator.master import simulate

H = 0.005
SIGNALS = ["motion.a_ref", "motion.v_ref", "motion.m_payload", "motion.az_ref", "crane.N_front", "crane.N_rear",
           "crane.Fx_front", "crane.Fx_rear", "crane.V_front", "crane.dy_front", 
           "contact_front.Fx_c", "contact_front.p0", "wear_front.volume"]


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
    assert np.isfinite(frame.to_numpy()).all()
    assert frame["crane.N_front"].min() > 0 and frame["crane.N_rear"].min() > 0


def test_wheel_loads_carry_the_weight(cycle):
    """Vertical equilibrium: N_front + N_rear = sum of m g plus the carriage's vertical inertia."""
    frame, p = cycle
    fixed = (p["m_traverse"] + p["m_mast"] + p["m_top"]) * GRAVITY
    carriage = (p["m_carriage"] + frame["motion.m_payload"]) * (GRAVITY + frame["motion.az_ref"])
    np.testing.assert_allclose(frame["crane.N_front"] + frame["crane.N_rear"], fixed + carriage, rtol=1e-9)


def test_traction_demand_obeys_the_momentum_balance(cycle):
    """Without rolling resistance the drive force is the rate of the crane's horizontal momentum:
    its impulse over a cycle from rest to rest is zero, and it stays below twice the rigid-body
    inertia force (dynamic amplification of a jerk-limited load on the mast modes)."""
    frame, p = cycle
    weight = frame["crane.N_front"] + frame["crane.N_rear"]
    direction = np.tanh(frame["crane.V_front"] / p["v_eps"])
    inertial = frame["crane.Fx_front"] - p["c_roll"] * weight * direction
    impulse = np.trapezoid(inertial, dx=H)
    assert abs(impulse) < 0.01 * np.trapezoid(np.abs(inertial), dx=H)
    total_mass = p["m_traverse"] + p["m_mast"] + p["m_top"] + p["m_carriage"] + frame["motion.m_payload"]
    rigid = (total_mass * frame["motion.a_ref"].abs()).max()
    assert np.abs(inertial).max() < 2.0 * rigid
    assert np.abs(inertial).max() > 0.9 * rigid
    # the idle rear wheel only rolls against its resistance
    assert (np.abs(frame["crane.Fx_rear"]) <= p["c_roll"] * frame["crane.N_rear"] * (1 + 1e-9)).all()


def test_contact_carries_the_demand_up_to_mu_n(cycle):
    frame, p = cycle
    limit = p["mu"] * frame["crane.N_front"]
    demand = frame["crane.Fx_front"]
    carried = frame["contact_front.Fx_c"]
    below = np.abs(demand) < 0.98 * limit
    np.testing.assert_allclose(carried[below], demand[below], rtol=1e-3, atol=1.0)
    assert (np.abs(carried) <= limit * (1 + 1e-6)).all()
    assert frame["wear_front.volume"].is_monotonic_increasing and frame["wear_front.volume"].iloc[-1] > 0
