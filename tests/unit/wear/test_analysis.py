"""Fit, stage wear rates and cycles to a wear limit on synthetic wear curves (paper Fig. 8, Table 2)."""

import numpy as np
import pytest

from components.wear.analysis import (PAPER_STAGE_BOUNDS, cycles_of_iterations, cycles_to_limit, fit_max_depth,
                                      stage_wear_rates)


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
