"""Inverse creep problem: demanded Fx -> xi -> Fx round trip, the linear limit, saturation with
gross slip at the drive's slip velocity, monotonicity and the warm start."""

import math

import numpy as np
import pytest

from components.contact.creep import creepage_cap, saturation_creepage, solve_longitudinal_creepage
from components.contact.fastsim import fastsim
from components.contact.kalker import kalker_coefficients

G = 2.1e11 / 2.6
NU = 0.3
N = 68000.0
MU = 0.2
A, B = 0.00465, 0.00525
C11, C22, C23 = kalker_coefficients(A / B, NU)
F11 = G * A * B * C11


def solve(demand, eta=0.0, phi=0.0, speed=3.0, warm_start=None, v_slip_drive=0.1, n=12):
    def longitudinal(xi):
        return fastsim(A, B, N, MU, G, C11, C22, C23, xi, eta, phi, speed, n, n)

    return solve_longitudinal_creepage(demand, longitudinal, F11, MU, N, speed, v_slip_drive, warm_start)


@pytest.mark.parametrize("eta, phi, speed", [(0.0, 0.0, 3.0), (8e-4, 0.0, 3.0), (-5e-4, 0.6, -2.0), (1e-4, -0.3, 0.02)])
def test_demand_round_trips_through_the_creepage(eta, phi, speed):
    for demand in (1.0, 150.0, -2500.0, 7000.0, -11000.0, 13000.0, 13550.0):
        tolerance = max(1e-4 * abs(demand), 1e-6 * MU * N)  # creep.DEMAND_TOLERANCE, FORCE_TOLERANCE
        solution = solve(demand, eta, phi, speed)
        assert not solution.gross_slip
        assert solution.result.Fx == pytest.approx(demand, abs=tolerance)
        again = fastsim(A, B, N, MU, G, C11, C22, C23, solution.xi, eta, phi, speed, 12, 12)
        assert again.Fx == pytest.approx(demand, abs=tolerance)
        assert math.copysign(1.0, solution.xi) == -math.copysign(1.0, demand)


def test_small_demand_gives_the_linear_theory_creepage():
    solution = solve(20.0, n=60)
    assert solution.xi == pytest.approx(-20.0 / F11, rel=0.01)


def test_creepage_grows_monotonically_with_the_demand():
    demands = np.linspace(0.0, 0.999 * MU * N, 40)
    xis = [-solve(d).xi for d in demands]
    assert np.all(np.diff(xis) > 0)


@pytest.mark.parametrize("speed", [4.0, 0.05, -0.5])
def test_demand_above_mu_n_saturates_with_gross_slip_at_the_drive_slip(speed):
    solution = solve(1.05 * MU * N, speed=speed)
    assert solution.gross_slip
    assert solution.result.Fx == pytest.approx(MU * N, rel=1e-9)
    assert solution.result.slip_fraction == pytest.approx(1.0)
    cap = creepage_cap(MU, N, F11, speed, 0.1)
    assert solution.xi == pytest.approx(-cap)
    if 0.1 / abs(speed) > 2 * saturation_creepage(MU, N, F11):
        # the whole patch slides at about the drive's slip velocity |V| |xi| = v_slip_drive
        assert solution.result.v_slide == pytest.approx(0.1, rel=0.05)


def test_saturation_creepage_is_where_the_patch_slides_completely():
    xi_sat = saturation_creepage(MU, N, F11)
    below = fastsim(A, B, N, MU, G, C11, C22, C23, 0.9 * xi_sat, 0.0, 0.0, 3.0, 80, 80)
    above = fastsim(A, B, N, MU, G, C11, C22, C23, 1.02 * xi_sat, 0.0, 0.0, 3.0, 80, 80)
    assert below.slip_fraction < 0.999
    assert above.slip_fraction == pytest.approx(1.0)


def test_warm_start_from_the_previous_step_saves_evaluations():
    cold = [solve(d).evaluations for d in np.linspace(4000, 4100, 10)]
    warm, start = [], None
    for d in np.linspace(4000, 4100, 10):
        s = solve(d, warm_start=start)
        assert s.result.Fx == pytest.approx(d, rel=1e-4)  # creep.DEMAND_TOLERANCE
        warm.append(s.evaluations)
        start = s.warm_start
    assert sum(warm[1:]) < 0.7 * sum(cold[1:])


def test_zero_demand_needs_no_creepage():
    solution = solve(0.0, eta=5e-4, phi=0.2)
    assert solution.xi == 0.0 and solution.evaluations == 1
    assert solution.result.Fx == pytest.approx(0.0, abs=1e-9)


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="speed"):
        solve_longitudinal_creepage(100.0, lambda xi: None, F11, MU, N, 0.0, 0.1)
