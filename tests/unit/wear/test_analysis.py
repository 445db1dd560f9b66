"""Fit, stage wear rates and cycles to a wear limit on synthetic wear curves (paper Fig. 8, Table 2)."""

import numpy as np
import pytest

from components.wear.analysis import (PAPER_STAGE_BOUNDS, curve_stage_bounds, cycles_of_iterations, cycles_to_limit,
                                      fit_max_depth, inflection_points, stage_wear_rates)


def test_fourth_degree_fit_recovers_a_quartic():
    n = np.arange(0, 16, dtype=float)
    coef = [0.01, 0.05, -0.02, 0.004, -0.0002]
    z = np.polynomial.polynomial.polyval(n, coef)
    fit = fit_max_depth(n, z)
    assert fit.coef == pytest.approx(coef, rel=1e-8, abs=1e-12)


def test_fit_needs_more_points_than_the_degree():
    with pytest.raises(ValueError, match="degree"):
        fit_max_depth([0, 1, 2, 3], [0, 1, 2, 3])


def test_stage_rates_of_a_three_regime_curve():
    """Piecewise-linear curve with the paper's rates 0.73, 2.8 and 0.56 mm per 10^4 cycles."""
    cycles = cycles_of_iterations(np.arange(0, 16))
    assert cycles[-1] == 15e4
    rate = np.where(cycles < 3e4, 0.73, np.where(cycles < 7e4, 2.8, 0.56)) * 1e-3 / 1e4  # m per cycle
    depth = np.concatenate([[0.0], np.cumsum(rate[:-1] * np.diff(cycles))])
    rates = stage_wear_rates(cycles, depth, PAPER_STAGE_BOUNDS)
    assert [r.rate_mm_per_1e4_cycles for r in rates] == pytest.approx([0.73, 2.8, 0.56], rel=1e-12)
    assert (rates[2].first_cycle, rates[2].last_cycle) == (7e4, 15e4)


def _quartic_with_inflections(x1, x2, a=-2e-6, b=1e-3):
    """z(x) (m, x in 1e4 cycles) with z'' = a (x - x1)(x - x2) and z'(0) = b: integrated by hand,
    z = a (x^4 / 12 - (x1 + x2) x^3 / 6 + x1 x2 x^2 / 2) + b x."""
    return lambda x: a * (x ** 4 / 12 - (x1 + x2) * x ** 3 / 6 + x1 * x2 * x ** 2 / 2) + b * x


@pytest.mark.parametrize("x1, x2", [(3.0, 7.0), (2.2, 11.5)])
def test_stages_from_the_curve_are_the_inflection_points_of_a_known_quartic(x1, x2):
    """The fit of a sampled quartic is the quartic; its stages begin where z'' = 0 (analytic)."""
    cycles = cycles_of_iterations(np.arange(0, 16))
    z = _quartic_with_inflections(x1, x2)(cycles / 1e4)
    assert np.all(np.diff(z) > 0)
    bounds = curve_stage_bounds(cycles, z)
    assert bounds[0] == 0.0 and bounds[-1] == np.inf
    assert bounds[1:-1] == pytest.approx([x1 * 1e4, x2 * 1e4], rel=1e-7)
    rates = stage_wear_rates(cycles, z, bounds)
    assert len(rates) == 3
    if (x1, x2) == (3.0, 7.0):  # bounds on samples: each stage's rate is the quartic's mean slope there
        f = _quartic_with_inflections(x1, x2)
        for r, (lo, hi) in zip(rates, [(0.0, 3.0), (3.0, 7.0), (7.0, 15.0)]):
            assert r.rate_mm_per_1e4_cycles == pytest.approx((f(hi) - f(lo)) * 1e3 / (hi - lo), rel=1e-6)


def test_one_inflection_inside_the_range_gives_two_stages():
    cycles = cycles_of_iterations(np.arange(0, 16))
    z = _quartic_with_inflections(5.0, 40.0, a=-1e-7, b=1e-3)(cycles / 1e4)
    assert curve_stage_bounds(cycles, z)[1:-1] == pytest.approx([5e4], rel=1e-7)


@pytest.mark.parametrize("curve", [lambda x: 1e-4 * x, lambda x: 1e-4 * x + 2e-6 * x ** 2,
                                   lambda x: 1e-4 * x + 1e-6 * (x - 7.0) ** 4])
def test_a_curve_without_inflection_in_range_is_one_regime(curve):
    """A line, a parabola and a quartic whose z'' = 12e-6 (x - 7)^2 only touches zero."""
    cycles = cycles_of_iterations(np.arange(0, 16))
    assert curve_stage_bounds(cycles, curve(cycles / 1e4)) == [0.0, np.inf]


def test_inflection_points_keep_sign_changes_inside_the_range_only():
    poly = np.polynomial.Polynomial.fromroots([1.0, 2.0, 4.0, 9.0])  # z'' has two real roots
    second = poly.deriv(2)
    inside = [float(r) for r in second.roots() if 0.0 < r < 5.0]
    assert inflection_points(poly, 0.0, 5.0) == pytest.approx(sorted(inside))
    assert inflection_points(poly, 0.0, 0.5) == []


def test_stage_rates_interpolate_inside_intervals():
    rates = stage_wear_rates([0.0, 2e4, 4e4], [0.0, 2e-3, 2e-3], bounds=(0.0, 1e4, 3e4))
    assert [r.rate_mm_per_1e4_cycles for r in rates] == pytest.approx([1.0, 0.5])


def test_cycles_to_limit_interpolates_on_the_curve():
    cycles = [0.0, 1e4, 2e4, 3e4]
    depth = [0.0, 1e-3, 3e-3, 4e-3]
    assert cycles_to_limit(cycles, depth, 2e-3) == pytest.approx(1.5e4)
    assert cycles_to_limit(cycles, depth, 1e-3) == pytest.approx(1e4)
    assert cycles_to_limit(cycles, depth, 5e-3) is None


def test_bad_curves_are_rejected():
    with pytest.raises(ValueError, match="increasing"):
        cycles_to_limit([0, 2, 1], [0, 1, 2], 1.0)
    with pytest.raises(ValueError, match="equal length"):
        stage_wear_rates([0, 1], [0, 1, 2])
