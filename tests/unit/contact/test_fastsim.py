"""FASTSIM (Kalker 1982): linear-theory limit, saturation, slip growth, friction power and
grid convergence on a hand-made Hertz patch."""

import math

import numpy as np
import pytest

from components.contact.fastsim import fastsim, flexibilities
from components.contact.kalker import kalker_coefficients

G = 2.1e11 / (2 * 1.3)
NU = 0.3
N = 68000.0
MU = 0.2


def patch(a_over_b=0.9, c=0.0049):
    """Semi-axes (a, b) of an elliptic patch of mean radius c = sqrt(a b) (m)."""
    return c * math.sqrt(a_over_b), c / math.sqrt(a_over_b)


def run(a, b, xi=0.0, eta=0.0, phi=0.0, speed=3.0, n=40, normal_force=N, mu=MU):
    c11, c22, c23 = kalker_coefficients(a / b, NU)
    return fastsim(a, b, normal_force, mu, G, c11, c22, c23, xi, eta, phi, speed, n, n)


@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0])
def test_small_creepage_tends_to_kalkers_linear_theory(a_over_b):
    """Fx = -G c^2 C11 xi, Fy = -G c^2 C22 eta, Fy = -G c^3 C23 phi (Kalker 1990) within 1 %."""
    a, b = patch(a_over_b)
    c11, c22, c23 = kalker_coefficients(a_over_b, NU)
    c2 = a * b
    small = 1e-8
    assert run(a, b, xi=small, n=60).Fx == pytest.approx(-G * c2 * c11 * small, rel=0.01)
    assert run(a, b, eta=small, n=60).Fy == pytest.approx(-G * c2 * c22 * small, rel=0.01)
    spin = run(a, b, phi=1e-6, n=60)
    assert spin.Fy == pytest.approx(-G * c2**1.5 * c23 * 1e-6, rel=0.01)
    assert abs(spin.Fx) < 1e-9 * abs(spin.Fy)


def test_flexibilities_reproduce_kalkers_definitions():
    a, b = patch(0.5)
    L1, L2, L3 = flexibilities(a, b, G, 3.0, 2.5, 1.1)
    assert (L1, L2, L3) == pytest.approx((8 * a / (3 * 3.0 * G), 8 * a / (3 * 2.5 * G),
                                          math.pi * a * math.sqrt(a / b) / (4 * 1.1 * G)))


@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0), (0.6, -0.8)])
def test_large_creepage_saturates_at_mu_n(direction):
    a, b = patch()
    result = run(a, b, xi=0.5 * direction[0], eta=0.5 * direction[1], n=30)
    assert math.hypot(result.Fx, result.Fy) == pytest.approx(MU * N, rel=1e-3)
    assert result.slip_fraction == pytest.approx(1.0)
    if 0.0 in direction:
        assert (result.Fx * direction[0] + result.Fy * direction[1]) == pytest.approx(-MU * N, rel=1e-3)


def test_slip_area_and_force_grow_with_creepage():
    a, b = patch()
    xis = np.geomspace(1e-5, 1e-2, 25)
    results = [run(a, b, xi=x, eta=0.3 * x) for x in xis]
    slip = [r.slip_fraction for r in results]
    force = [math.hypot(r.Fx, r.Fy) for r in results]
    assert np.all(np.diff(slip) >= 0) and slip[0] < 0.05 and slip[-1] == pytest.approx(1.0)
    assert np.all(np.diff(force) >= -1e-9 * MU * N) and force[-1] == pytest.approx(MU * N, rel=1e-6)


def test_friction_power_is_traction_times_sliding_velocity():
    """P_fric = sum of |p_t| v_s dA; sliding elements carry |p_t| = mu p, so
    P_fric = mu |V| sum_j strip_work_j dy_j (the strips' p |s| dx integrals)."""
    a, b = patch()
    n = 24
    for xi, eta, phi in ((1e-3, 0.0, 0.0), (2e-3, -1e-3, 0.8), (-5e-2, 1e-3, 0.0)):
        result = run(a, b, xi=xi, eta=eta, phi=phi, speed=-2.5, n=n)
        assert result.P_fric == pytest.approx(MU * 2.5 * np.sum(result.strip_work) * 2 * b / n, rel=1e-12)
        if eta == 0.0 and phi == 0.0:  # parallel traction: integral |p| dA = |F_t|
            assert result.v_slide == pytest.approx(result.P_fric / math.hypot(result.Fx, result.Fy), rel=1e-12)
        moving = result.strip_vs > 0.0
        assert result.strip_vs[moving].min() * (1 - 1e-12) <= result.v_slide <= result.strip_vs.max() * (1 + 1e-12)


def test_friction_power_balances_the_creep_force_power_on_fine_grids():
    """Steady rolling dissipates the power of the creep forces, -|V| (Fx xi + Fy eta)
    (no spin; the stored elastic energy leaves the trailing edge at zero traction)."""
    a, b = patch()
    for xi, eta in ((3e-3, 0.0), (2e-3, 2e-3), (0.02, -0.01)):
        errors = []
        for n in (40, 160):
            result = run(a, b, xi=xi, eta=eta, n=n)
            errors.append(abs(result.P_fric / (-3.0 * (result.Fx * xi + result.Fy * eta)) - 1.0))
        assert errors[1] < errors[0] and errors[1] < 0.015


def test_results_converge_as_the_grid_is_refined():
    a, b = patch(0.7)
    grids = (40, 80, 160, 320)
    results = [run(a, b, xi=1.5e-3, eta=5e-4, phi=0.3, n=n) for n in grids]
    for name, tolerance in (("Fx", 0.002), ("Fy", 0.002), ("Mz", 0.005), ("P_fric", 0.02)):
        values = np.array([getattr(r, name) for r in results])
        steps = np.abs(np.diff(values))
        assert np.all(steps[1:] < 0.75 * steps[:-1]), name
        assert steps[-1] < tolerance * abs(values[-1]), name


def test_travel_direction_keeps_fx_minus_f11_xi_and_flips_the_spin_coupling():
    a, b = patch()
    forward = run(a, b, xi=4e-4, eta=2e-4, speed=3.0)
    backward = run(a, b, xi=4e-4, eta=2e-4, speed=-3.0)
    assert backward.Fx == pytest.approx(forward.Fx, rel=1e-12)
    assert backward.Fy == pytest.approx(forward.Fy, rel=1e-12)
    spin_f = run(a, b, phi=0.5, speed=3.0)
    spin_b = run(a, b, phi=0.5, speed=-3.0)
    assert spin_b.Fy == pytest.approx(-spin_f.Fy, rel=1e-12)
    assert spin_b.strip_work == pytest.approx(spin_f.strip_work[::-1], rel=1e-12)


def test_strip_pressure_is_the_hertz_pressure_across_the_patch():
    a, b = patch()
    n = 21
    result = run(a, b, xi=1e-3, n=n)
    p0 = 3 * N / (2 * math.pi * a * b)
    assert result.strip_p[n // 2] == pytest.approx(p0)
    assert result.strip_y[n // 2] == pytest.approx(0.0, abs=1e-15)
    assert result.strip_p == pytest.approx(p0 * np.sqrt(1 - (result.strip_y / b) ** 2))


@pytest.mark.parametrize("normal_force, a, b", [(0.0, 0.004, 0.005), (-10.0, 0.004, 0.005), (1000.0, 0.0, 0.0)])
def test_no_patch_gives_no_traction_and_no_nan(normal_force, a, b):
    result = fastsim(a, b, normal_force, MU, G, 4.0, 3.5, 1.4, 1e-3, 1e-3, 0.1, 3.0, 12, 12)
    assert result.Fx == result.Fy == result.Mz == result.P_fric == result.v_slide == 0.0
    assert np.all(result.strip_work == 0.0) and not np.any(np.isnan(result.strip_vs))


@pytest.mark.parametrize("fraction", [0.1, 0.4, 0.8])
def test_partial_slip_matches_the_strip_solution_of_the_simplified_theory(fraction):
    """Pure xi: each strip adheres from its leading edge until the traction (xi/L1)(a_j - x)
    meets the parabolic bound k (a_j^2 - x^2), then slides, so the slip length is
    u = xi / (L1 k) and the strip carries (4/3) k a_j^3 [1 - (1 - u/2a_j)^3] (Kalker's
    simplified theory); integrate across the patch and compare with FASTSIM on a fine grid."""
    a, b = patch(0.8)
    c11, c22, c23 = kalker_coefficients(a / b, NU)
    L1 = 8 * a / (3 * c11 * G)
    k = MU * 2 * N / (math.pi * a * b) / a**2
    xi = fraction * 2 * a * L1 * k
    y = np.linspace(-b, b, 20001)
    a_j = a * np.sqrt(1 - (y / b) ** 2)
    u = xi / (L1 * k)
    s = np.minimum(1.0, u / np.maximum(2 * a_j, 1e-300))
    force = np.trapezoid(4.0 / 3.0 * k * a_j**3 * (1 - (1 - s) ** 3), y)
    slip_area = np.trapezoid(np.minimum(u, 2 * a_j), y) / (math.pi * a * b)
    result = run(a, b, xi=xi, n=200)
    assert result.Fx == pytest.approx(-force, rel=2e-3)
    assert result.slip_fraction == pytest.approx(slip_area, rel=0.02, abs=2e-3)
