"""60E1 head from its arcs against the benchmark points and its own geometry (DESIGN 6.1)."""

import numpy as np
import pytest

from components.contact import rail


def test_arcs_match_the_benchmark_points_within_0_01_mm():
    points = rail.measured_head_points()
    assert len(points) > 300
    error = rail.rail_z(points[:, 0]) - points[:, 1]
    assert np.max(np.abs(error)) < 1e-5


def test_arcs_join_tangentially_and_the_published_joints_hold():
    assert rail.JOINTS == pytest.approx((0.0105, 0.02599, 0.0360), abs=2e-5)
    for joint in rail.JOINTS:
        below, above = joint - 1e-9, joint + 1e-9
        rise = rail.rail_z(above) - rail.rail_z(below)
        assert rise == pytest.approx(rail.rail_slope(joint) * 2e-9, abs=1e-11)
        assert rail.rail_slope(below) == pytest.approx(rail.rail_slope(above), rel=1e-4)


def test_crown_is_the_highest_point_and_the_head_is_symmetric():
    y = np.linspace(-0.05, 0.05, 2001)
    z = rail.rail_z(y)
    assert rail.rail_z(0.0) == 0.0
    assert np.all(z >= 0.0)
    np.testing.assert_allclose(z, z[::-1], atol=1e-15)
    np.testing.assert_allclose(rail.rail_slope(y), -rail.rail_slope(-y), atol=1e-12)


def test_slope_and_second_derivative_are_the_derivatives_of_z():
    y = np.concatenate([np.linspace(-0.045, -0.001, 300), np.linspace(0.001, 0.045, 300)])
    y = y[np.min(np.abs(np.abs(y)[:, None] - np.array(rail.JOINTS)[None, :]), axis=1) > 1e-5]
    h = 1e-7
    numeric_slope = (rail.rail_z(y + h) - rail.rail_z(y - h)) / (2 * h)
    np.testing.assert_allclose(rail.rail_slope(y), numeric_slope, rtol=1e-6, atol=1e-7)
    numeric_second = (rail.rail_slope(y + h) - rail.rail_slope(y - h)) / (2 * h)
    np.testing.assert_allclose(rail.rail_second_derivative(y), numeric_second, rtol=1e-5, atol=1e-4)


def test_curvature_is_that_of_each_arc_and_zero_on_the_flank():
    assert rail.rail_radius([0.0, -0.005, 0.02, -0.03, 0.04]) == pytest.approx([0.3, 0.3, 0.08, 0.013, np.inf])
    # On an arc, z''/(1+z'^2)^(3/2) is the arc's curvature.
    y = np.array([0.004, 0.018, 0.031])
    geometric = rail.rail_second_derivative(y) / (1 + rail.rail_slope(y) ** 2) ** 1.5
    np.testing.assert_allclose(geometric, rail.rail_curvature(y), rtol=1e-10)


def test_flank_is_inclined_1_in_20():
    assert rail.rail_slope(0.037) == pytest.approx(20.0)
    assert rail.rail_slope(-0.04) == pytest.approx(-20.0)
