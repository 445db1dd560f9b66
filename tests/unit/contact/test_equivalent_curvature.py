"""Equivalent transverse wheel curvature over the Hertz patch (geometry module docstring;
Piotrowski and Kik 2008): exact for quadratic treads, the new wheel's patch unchanged, short
ripples averaged out, worn shoulders measured over their own patch width."""

import math

import numpy as np
import pytest

from components.contact.geometry import (N_REF, ContactTable, CurvatureWindow, WheelProfile,
                                         equivalent_wheel_curvature, find_contact)
from components.contact.hertz import hertz_contact, hertz_patch
from components.contact.model import ContactModel, ContactParameters

R0, WIDTH, OFFSET, E, NU = 0.25, 0.060, 0.030, 2.1e11, 0.3
Y_T = np.linspace(0.0, WIDTH, 61)
LOCAL = CurvatureWindow(N_ref=0.0)
EQUIVALENT = CurvatureWindow()

#: A tread after a few worn-profile updates of the paper study (mm at y = 15..45 mm, 1 mm apart):
#: a 0.44 mm groove with a sharp shoulder at 19-20 mm, on which the contact sits at dy = 0.
WORN = np.zeros(61)
WORN[15:46] = 1e-3 * np.array([0.0, 0.0, 0.01, 0.02, 0.03, 0.09, 0.19, 0.3, 0.39, 0.42, 0.44, 0.44, 0.42, 0.37, 0.32,
                               0.29, 0.29, 0.29, 0.29, 0.29, 0.28, 0.25, 0.22, 0.19, 0.17, 0.15, 0.12, 0.08, 0.04,
                               0.01, 0.0])


def ripples(wavelength: float, amplitude: float = 5e-6) -> np.ndarray:
    """A new tread with ripples of the given wavelength and amplitude (m) on its 1 mm points:
    2 mm alternates +-amplitude from point to point, 4 mm is a sine through the tread centre."""
    phase = 0.0 if wavelength < 0.003 else -0.5 * np.pi
    return amplitude * np.cos(2.0 * np.pi * (Y_T - OFFSET) / wavelength + phase)


def patches(point, normal_force=N_REF):
    """Hertz (a, b, p0) of every point of a contact, each under its share of the normal force."""
    return [hertz_patch(normal_force * q.share, q.A, q.B, E, NU) for q in point.points]


@pytest.mark.parametrize("dy", [-0.02, -0.0073, 0.0, 0.004, 0.02])
def test_new_wheel_keeps_exactly_the_local_patch(dy):
    local, equivalent = find_contact(np.zeros(61), dy, window=LOCAL), find_contact(np.zeros(61), dy, window=EQUIVALENT)
    assert (equivalent.A, equivalent.B, equivalent.R_wy) == (local.A, local.B, local.R_wy) == (0.5 / R0, 0.5 / 0.3, math.inf)
    for new, old in zip(hertz_patch(N_REF, equivalent.A, equivalent.B, E, NU), hertz_patch(N_REF, local.A, local.B, E, NU)):
        assert new == pytest.approx(old, rel=1e-12)


@pytest.mark.parametrize("depth", [3e-4, -2e-4])
@pytest.mark.parametrize("centre, half_width", [(0.030, 1e-4), (0.030, 0.003), (0.030, 0.012), (0.026, 0.008)])
def test_a_parabolic_tread_gives_its_exact_curvature_whatever_the_window(depth, centre, half_width):
    """dr = depth (1 - ((y - 30 mm)/30 mm)^2): a groove (depth > 0) or a crown; its spline is the
    parabola to rounding more than 15 points from the tread ends (natural end conditions)."""
    profile = WheelProfile(depth * (1.0 - ((Y_T - OFFSET) / OFFSET) ** 2), R0, WIDTH)
    slope = -2.0 * depth * (centre - OFFSET) / OFFSET**2
    exact = -2.0 * depth / OFFSET**2 / (1.0 + slope**2) ** 1.5
    assert profile.fitted_curvature(centre, half_width) == pytest.approx(exact, rel=1e-9)
    assert profile.fitted_curvature(centre, 0.0) == pytest.approx(exact, rel=1e-9)


def test_a_parabolic_groove_keeps_its_local_hertz_curvature_in_the_table():
    dr = 3e-4 * (1.0 - ((Y_T - OFFSET) / OFFSET) ** 2)
    local = ContactTable.build(dr, dy_min=-0.005, dy_max=0.005, n=11, window=LOCAL)
    equivalent = ContactTable.build(dr, dy_min=-0.005, dy_max=0.005, n=11, window=EQUIVALENT)
    for p, q in zip(local.nodes, equivalent.nodes):
        assert len(p) == len(q) == 1
        assert q[0].B == pytest.approx(p[0].B, rel=1e-9) and q[0].yc == p[0].yc


def test_fit_is_the_least_squares_parabola_of_densely_sampled_points():
    """Gauss-Legendre on the spline pieces against numpy's least squares on samples at the
    centres of 20000 equal cells of the window (midpoint rule, error ~ 1e-9)."""
    profile = WheelProfile(WORN, R0, WIDTH)
    for y0, w in ((0.0191, 0.0011), (0.0305, 0.004), (0.0023, 0.003), (0.0595, 0.002)):
        lo, hi = max(y0 - w, 0.0), min(y0 + w, WIDTH)
        u = lo + (np.arange(20000) + 0.5) * (hi - lo) / 20000 - y0
        f = profile.radius_loss(y0 + u) - profile.radius_loss(y0)
        c1, c2 = np.linalg.lstsq(np.column_stack([u, u * u]), f, rcond=None)[0]
        expected = 2.0 * c2 / (1.0 + float(profile.slope(y0)) ** 2) ** 1.5
        assert profile.fitted_curvature(y0, w) == pytest.approx(expected, rel=1e-6)


def test_worn_shoulder_gets_the_curvature_of_its_own_patch():
    """At dy = 0 on WORN the local curvature gives R_wy 15.4 mm, b 1.02 mm, p0 4.63 GPa; the
    equivalent one R_wy 18.4 mm, b 1.10 mm, p0 4.34 GPa.  The shoulder is not shorter than the
    patch: the gap rises 38 um and 25 um 1 mm either side of the point, about the Hertz approach,
    so the patch is narrow, and the fit over its own half-width says so (a smooth cosine groove
    of the same width and depth bears on both shoulders at 1.97 GPa each)."""
    local, equivalent = find_contact(WORN, 0.0, window=LOCAL), find_contact(WORN, 0.0, window=EQUIVALENT)
    assert not equivalent.two_point and equivalent.yc == local.yc == pytest.approx(0.01914, abs=1e-5)
    (_, b_local, p_local), = patches(local)
    (_, b, p0), = patches(equivalent)
    assert (b_local, p_local) == pytest.approx((1.015e-3, 4.633e9), rel=1e-3)
    assert (b, p0, equivalent.R_wy) == pytest.approx((1.098e-3, 4.337e9, 18.39e-3), rel=1e-3)
    # Self-consistent: refitting over its own half-width changes it by less than 0.1 %.
    profile = WheelProfile(WORN, R0, WIDTH)
    refit = profile.fitted_curvature(equivalent.yc, b * math.cos(equivalent.gamma))
    assert refit == pytest.approx(1.0 / equivalent.R_wy, rel=1e-3)
    assert 1.0 / equivalent.R_wy == pytest.approx(2.0 * equivalent.B - 1.0 / equivalent.R_ry, rel=1e-12)


@pytest.mark.parametrize("wavelength", [0.002, 0.004])
def test_ripples_shorter_than_the_patch_leave_the_new_wheels_patch(wavelength):
    """5 um ripples on a new tread: the local curvature gives p0 2.3-3.2 GPa (1.7-2.4 times the
    new wheel's 1.33 GPa), the equivalent one 1.38 GPa (4 mm; b 4.97 against 5.25 mm) and
    1.22 GPa (2 mm: two equal minima 1.9 mm apart, each with half the load)."""
    (a_new, b_new, p_new), = patches(find_contact(np.zeros(61), 0.0))
    dr = ripples(wavelength)
    local, equivalent = find_contact(dr, 0.0, window=LOCAL), find_contact(dr, 0.0, window=EQUIVALENT)
    p_local = max(p for _, _, p in patches(local))
    p_equivalent = max(p for _, _, p in patches(equivalent))
    assert p_local > 1.7 * p_new
    assert p_equivalent == pytest.approx(p_new, rel=0.1)
    if not equivalent.two_point:
        (_, b, _), = patches(equivalent)
        assert b == pytest.approx(b_new, rel=0.07)


def test_ripples_make_the_table_smooth_in_the_offset():
    """Over dy, the 4 mm ripples swing the local B through 67 1/m of total variation; the
    equivalent B varies 40 times less, and p0 stays within 1.33-1.39 GPa."""
    dr = ripples(0.004)
    variation = {}
    for name, window in (("local", LOCAL), ("equivalent", EQUIVALENT)):
        table = ContactTable.build(dr, window=window)
        B = np.array([max(node, key=lambda q: q.share).B for node in table.nodes])
        variation[name] = np.sum(np.abs(np.diff(B)))
        if name == "equivalent":
            p0 = [max(p for _, _, p in patches(table.lookup(dy))) for dy in np.linspace(-0.015, 0.015, 61)]
            assert 1.3e9 < min(p0) and max(p0) < 1.4e9
    assert variation["equivalent"] < variation["local"] / 20.0


def test_worn_table_is_continuous_in_the_offset():
    """Halving the dy step of the samples halves the largest step of the share-weighted B and of
    the largest p0: no jumps, also where a second point fades in."""
    table = ContactTable.build(WORN, dy_min=-0.004, dy_max=0.004, n=81)

    def largest_steps(n):
        B, p0 = [], []
        for dy in np.linspace(-0.004, 0.004, n):
            point = table.lookup(dy)
            B.append(sum(q.share * q.B for q in point.points))
            p0.append(max(p for _, _, p in patches(point)))
        return np.max(np.abs(np.diff(B))), np.max(np.abs(np.diff(p0)))

    coarse, fine = largest_steps(801), largest_steps(1601)
    assert fine[0] < 0.55 * coarse[0] and fine[1] < 0.55 * coarse[1]


def test_second_point_uses_its_own_share_of_the_reference_load():
    """Each point's window is its own patch under N_ref share: with the load halved on both
    ripple points, refitting over the half-share patch reproduces the curvature."""
    dr = ripples(0.002)
    point = find_contact(dr, 0.0)
    assert point.two_point
    profile = WheelProfile(dr, R0, WIDTH)
    for q in point.points:
        assert q.share == pytest.approx(0.5, abs=1e-9)
        k = equivalent_wheel_curvature(profile, q.yc, q.gamma, 1.0 / q.R_ry, q.share, EQUIVALENT)
        assert k == pytest.approx(1.0 / q.R_wy, rel=1e-12)
        b = hertz_contact(N_REF * q.share, q.A, q.B, E, NU).b
        assert profile.fitted_curvature(q.yc, b * math.cos(q.gamma)) == pytest.approx(k, rel=2e-3)


def test_model_passes_its_reference_load_to_the_table():
    worn_default = ContactModel({"wheel_dr": WORN, "normal": 0}, table_nodes=41)
    worn_local = ContactModel({"wheel_dr": WORN, "N_ref": 0.0, "normal": 0}, table_nodes=41)
    assert worn_default.params.N_ref == N_REF == 68000.0
    out_default = worn_default.evaluate(68000.0, 4.0, 16.0, 0.0, 0.0, 0.0)
    out_local = worn_local.evaluate(68000.0, 4.0, 16.0, 0.0, 0.0, 0.0)
    assert out_local["p0"] == pytest.approx(4.633e9, rel=1e-3)
    assert out_default["p0"] == pytest.approx(4.337e9, rel=1e-3)


@pytest.mark.parametrize("value", [-1.0, math.nan, math.inf])
def test_bad_reference_load_is_refused_naming_it(value):
    assert any(p.startswith("N_ref:") for p in ContactParameters(N_ref=value).problems())
    with pytest.raises(ValueError, match="N_ref"):
        ContactModel({"N_ref": value})
    with pytest.raises(ValueError, match="N_ref"):
        CurvatureWindow(N_ref=value)


@pytest.mark.parametrize("field, kwargs", [("E", dict(E=0.0)), ("nu", dict(nu=0.5))])
def test_bad_window_material_is_refused_naming_it(field, kwargs):
    with pytest.raises(ValueError, match=field):
        CurvatureWindow(**kwargs)
