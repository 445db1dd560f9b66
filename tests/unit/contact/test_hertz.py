"""Hertz normal contact (DESIGN 6.4) against closed forms and the classical coefficient tables."""

import ctypes
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from components.contact import hertz

E, NU = 2.1e11, 0.3

#: Timoshenko & Goodier, "Theory of Elasticity" (1951), art. 140: a = m c, b = n c with
#: c = [3 N / (4 (A+B) E*)]^(1/3), against theta, cos(theta) = |B-A| / (A+B).
#: The slender end (10 and 20 deg) as tabulated in the same article (also Boresi and Schmidt,
#: "Advanced Mechanics of Materials", table 17.3), where the old code clipped the curvature ratio.
TIMOSHENKO = {
    10: (6.604, 0.3112),
    20: (3.813, 0.4123),
    30: (2.731, 0.493),
    35: (2.397, 0.530),
    40: (2.136, 0.567),
    45: (1.926, 0.604),
    50: (1.754, 0.641),
    55: (1.611, 0.678),
    60: (1.486, 0.717),
    65: (1.378, 0.759),
    70: (1.284, 0.802),
    75: (1.202, 0.846),
    80: (1.128, 0.893),
    85: (1.061, 0.944),
    90: (1.000, 1.000),
}


@pytest.mark.parametrize("radius, force", [(0.01, 100.0), (0.25, 5e4), (0.5, 1e3)])
def test_sphere_on_flat_gives_the_classical_radius(radius, force):
    a, b, p0 = hertz.hertz_patch(force, 0.5 / radius, 0.5 / radius, E, NU)
    e_star = E / (2 * (1 - NU**2))
    assert a == pytest.approx(b, rel=1e-12)
    assert a**3 == pytest.approx(3 * force * radius / (4 * e_star), rel=1e-10)
    assert p0 == pytest.approx(3 * force / (2 * math.pi * a * a), rel=1e-12)


@pytest.mark.parametrize("theta_deg", sorted(TIMOSHENKO))
def test_semi_axes_match_timoshenkos_table(theta_deg):
    m, n = hertz.hertz_coefficients(math.radians(theta_deg))
    m_ref, n_ref = TIMOSHENKO[theta_deg]
    assert m == pytest.approx(m_ref, rel=3e-3)
    assert n == pytest.approx(n_ref, rel=3e-3)


@pytest.mark.parametrize("theta_deg", [30, 50, 70])
def test_peak_pressure_follows_from_the_table_coefficients(theta_deg):
    c = math.cos(math.radians(theta_deg))
    A, B, force = 2.0 * (1 + c), 2.0 * (1 - c), 4e4
    a, b, p0 = hertz.hertz_patch(force, A, B, E, NU)
    m_ref, n_ref = TIMOSHENKO[theta_deg]
    scale = (3 * force / (4 * (A + B) * hertz.effective_modulus(E, NU))) ** (1 / 3)
    assert p0 == pytest.approx(3 * force / (2 * math.pi * m_ref * n_ref * scale**2), rel=5e-3)


def test_major_axis_lies_along_the_smaller_curvature():
    a, b, _ = hertz.hertz_patch(1e4, 2.0, 1.0, E, NU)
    assert b > a
    a2, b2, _ = hertz.hertz_patch(1e4, 1.0, 2.0, E, NU)
    assert a2 == pytest.approx(b) and b2 == pytest.approx(a)


def test_semi_axis_ratio_solves_the_elliptic_integral_equation():
    for ratio in [1.0 + 1e-6, 1.5, 10.0, 1e3, 1e6]:
        k = hertz.semi_axis_ratio(ratio)
        assert hertz.curvature_ratio_function(k) == pytest.approx(ratio, rel=1e-10)


def test_patch_scales_with_force_to_the_one_third():
    a1, b1, p1 = hertz.hertz_patch(1e4, 2.0, 1.6, E, NU)
    a8, b8, p8 = hertz.hertz_patch(8e4, 2.0, 1.6, E, NU)
    assert (a8 / a1, b8 / b1, p8 / p1) == pytest.approx((2.0, 2.0, 2.0), rel=1e-12)


def test_nominal_patch_is_the_new_wheel_on_the_crown():
    a, b, p0 = hertz.nominal_patch(6e4)
    assert (a, b, p0) == hertz.hertz_from_radii(6e4, 0.25, math.inf, 0.3, E, NU)
    assert b > a  # the wheel (R 0.25 m) is more curved along x than the crown (R 0.3 m) along y
    assert 3 * 6e4 / (2 * math.pi * a * b) == pytest.approx(p0)


@pytest.mark.parametrize("ratio", [1e3, 1e6, 1e12, 1e50, 1e150])
def test_slender_ellipse_matches_the_asymptotic_formulas(ratio):
    """k -> 0: K = ln(4/k) + O(k^2 ln k), E = 1 + O(k^2 ln k), so B/A = 1 / (k^2 (ln(4/k) - 1))
    and major^3 = 3 N / (2 pi k^2 (A+B) E*) (Johnson eq. 4.39-4.40 as e -> 1); no clipping."""
    A, force = 2.0, 6e4
    patch = hertz.hertz_contact(force, A, A / ratio, E, NU)
    assert not patch.clipped
    k = patch.ratio
    tolerance = 20.0 * k * k * math.log(4.0 / k) + 1e-13
    assert 1.0 / (k * k * (math.log(4.0 / k) - 1.0)) == pytest.approx(ratio, rel=tolerance)
    major = (3.0 * force / (2.0 * math.pi * k * k * (A + A / ratio) * hertz.effective_modulus(E, NU))) ** (1 / 3)
    assert patch.b == pytest.approx(major, rel=tolerance)
    assert patch.a == pytest.approx(k * patch.b, rel=1e-12)


@pytest.mark.parametrize("B", [0.0, -0.5, 2.0e-201])
def test_no_hertz_solution_gives_the_flagged_fallback_not_nan(B):
    """Smaller curvature <= 0 (or flat, below FLAT_RATIO): the fallback ellipse, flagged."""
    patch = hertz.hertz_contact(6e4, 2.0, B, E, NU)
    assert patch.clipped
    widest = hertz.hertz_contact(6e4, 2.0, 2.0 * hertz.MIN_CURVATURE_RATIO, E, NU)
    assert not widest.clipped
    assert (patch.a, patch.b, patch.p0) == pytest.approx((widest.a, widest.b, widest.p0))
    assert all(np.isfinite([patch.a, patch.b, patch.p0]))


def test_small_positive_curvature_is_not_clipped():
    """Below the old 1/100 clip the patch keeps growing with the curvature ratio."""
    patches = [hertz.hertz_contact(6e4, 2.0, B, E, NU) for B in (2e-2, 2e-3, 2e-5)]
    assert not any(p.clipped for p in patches)
    assert patches[0].b < patches[1].b < patches[2].b


@pytest.mark.parametrize("force", [0.0, -10.0])
def test_no_load_gives_no_patch(force):
    assert hertz.hertz_patch(force, 2.0, 1.6, E, NU) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize(
    "args, field",
    [
        ((1e4, 2.0, 1.0, -1.0, 0.3), "E"),
        ((1e4, 2.0, 1.0, E, 0.5), "nu"),
        ((1e4, math.nan, 1.0, E, 0.3), "A"),
        ((math.inf, 2.0, 1.0, E, 0.3), "normal_force"),
        ((1e4, -1.0, -1.0, E, 0.3), "A, B"),
    ],
)
def test_bad_input_names_the_field(args, field):
    with pytest.raises(ValueError, match=field):
        hertz.hertz_patch(*args)


@pytest.fixture(scope="module")
def cg_hertz(tmp_path_factory):
    """cg_hertz of components/native/contact_geometry.c in a test-only shared library."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed")
    source = Path(__file__).resolve().parents[3] / "components" / "native" / "contact_geometry.c"
    lib_path = tmp_path_factory.mktemp("cg_hertz") / "libcg.so"
    subprocess.run(["gcc", "-std=gnu99", "-O2", "-fPIC", "-Wall", "-Werror", "-shared", "-o", str(lib_path), str(source), "-lm"], check=True)
    lib = ctypes.CDLL(str(lib_path))
    d, pd = ctypes.c_double, ctypes.POINTER(ctypes.c_double)
    lib.cg_hertz.argtypes = [d, d, d, d, d, pd, pd, pd]

    def call(N, A, B, E=E, nu=NU):
        a, b, p0 = d(), d(), d()
        rc = lib.cg_hertz(N, A, B, E, nu, ctypes.byref(a), ctypes.byref(b), ctypes.byref(p0))
        return rc, (a.value, b.value, p0.value)

    return call


def test_c_hertz_agrees_with_python(cg_hertz):
    """AGM elliptic integrals and Newton in C against scipy's Carlson integrals and Brent."""
    for force in (1.0, 6e4):
        for A in (2.0, 0.7):
            for B in list(np.geomspace(1e-4, 1e4, 200)) + list(A * np.geomspace(1e-150, 1e-5, 30)) + [
                    A, A * (1 + 1e-10), A * (1 + 1e-7), 0.0, -1.0, 1e-201 * A]:
                rc, c_values = cg_hertz(force, A, B)
                patch = hertz.hertz_contact(force, A, B, E, NU)
                assert rc == (1 if patch.clipped else 0)
                assert c_values == pytest.approx((patch.a, patch.b, patch.p0), rel=1e-12)


def test_c_hertz_no_load_and_bad_input(cg_hertz):
    assert cg_hertz(0.0, 2.0, 1.6) == (0, (0.0, 0.0, 0.0))
    assert cg_hertz(-5.0, 2.0, 1.6) == (0, (0.0, 0.0, 0.0))
    for args in [(math.nan, 2.0, 1.6), (1e4, math.inf, 1.6), (1e4, -1.0, -1.0), (1e4, 2.0, 1.6, -1.0), (1e4, 2.0, 1.6, E, 0.5)]:
        assert cg_hertz(*args) == (-1, (0.0, 0.0, 0.0))
