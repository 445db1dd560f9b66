"""Hertz normal contact of two elastic bodies of the same material (DESIGN 6.4).

With the relative curvatures A (rolling direction x) and B (lateral y), the contact patch is an
ellipse; its eccentricity e follows from the curvature ratio through the complete elliptic
integrals K(e), E(e) (Hertz 1882; Johnson, "Contact Mechanics", 1985, section 4.2):

    B_big / A_small = [E(e)/(1-e^2) - K(e)] / [K(e) - E(e)]
    major^3 = 3 N E(e) / (2 pi (1-e^2) (A+B) E*),   minor = major sqrt(1-e^2)
    p0 = 3 N / (2 pi a b)

with E* = E / (2 (1-nu^2)) for equal materials.  The major semi-axis lies along the direction of
smaller curvature.  scipy's ``ellipk``/``ellipe`` take the parameter m = e^2; the equation is
solved in the semi-axis ratio k = sqrt(1-e^2), with the curvature ratio written in Carlson's
R_D so that it keeps its precision for both nearly round and long thin patches.

The solution is exact for every curvature ratio where it exists (smaller sum > 0), however
slender the ellipse: k is found in ln k, and the ratio keeps its precision down to k ~ 1e-100
(curvature ratio 1e200; a smaller curvature below ``FLAT_RATIO`` times the larger, a radius above
1e200 m, counts as flat).
Conformal contact (a worn, concave tread fitting the rail crown) makes the smaller curvature sum
zero (or flat) or negative: there Hertz has no solution.  Only then is the smaller sum replaced by
``MIN_CURVATURE_RATIO`` times the larger one (the fallback patch: a Hertz ellipse of semi-axis
ratio 0.055, never NaN), and the result says so (``HertzPatch.clipped``, and ``CG_CLIPPED`` from
the C twin), so that the caller can output and log it.  The non-Hertzian model
(``components.contact.normal``) is the one that handles such contacts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq
from scipy.special import ellipe, elliprd

from components.crane_params import POISSON_RATIO, R0, YOUNGS_MODULUS

#: Ratio (smaller / larger relative curvature) of the fallback patch where Hertz has no solution
#: (smaller curvature sum <= 0, conformal contact).  1/100 gives a semi-axis ratio of 0.055: the
#: lateral semi-axis of a 0.25 m wheel at 60 kN is then 34 mm, about the half width of the 60E1
#: head (36 mm); wider patches do not fit on the rail and are not Hertzian anyway.
MIN_CURVATURE_RATIO = 1.0e-2
#: Smaller / larger curvature below which the smaller counts as zero (flat): the elliptic
#: integrals of the semi-axis ratio k ~ 1e-100 there are at the end of double precision.
FLAT_RATIO = 1.0e-200
#: Radius of the 60E1 crown arc (m), the rail radius of the nominal (new wheel) contact.
CROWN_RADIUS = 0.300


@dataclass(frozen=True)
class HertzPatch:
    """The Hertz ellipse: semi-axes a (rolling direction x) and b (lateral y) in m, peak
    pressure p0 in Pa, the semi-axis ratio minor/major, and ``clipped``: Hertz has no solution
    (smaller curvature sum <= 0) and this is the fallback patch of MIN_CURVATURE_RATIO."""

    a: float
    b: float
    p0: float
    ratio: float
    clipped: bool


def effective_modulus(E: float, nu: float) -> float:
    """E* = E / (2 (1 - nu^2)): contact modulus of two bodies of the same material (Pa)."""
    return E / (2.0 * (1.0 - nu * nu))


def curvature_ratio_function(k: float) -> float:
    """[E/(1-e^2) - K] / [K - E] at semi-axis ratio k = sqrt(1-e^2) (Johnson eq. 4.39): the ratio
    of the larger to the smaller relative curvature that gives that ellipse.  Written with
    Carlson's integral as R_D(0, 1, k^2) / R_D(0, k^2, 1) (DLMF 19.25.1: K - E = (e^2/3)
    R_D(0, k^2, 1), E/k^2 - K = (e^2/3) R_D(0, 1, k^2)), free of the cancellation of K - E
    near k = 1."""
    m1 = k * k
    return float(elliprd(0.0, 1.0, m1) / elliprd(0.0, m1, 1.0))


def semi_axis_ratio(curvature_ratio: float) -> float:
    """Minor/major semi-axis ratio k for a ratio B_big/A_small >= 1 of relative curvatures."""
    if not curvature_ratio >= 1.0:
        raise ValueError(f"curvature_ratio: must be >= 1, got {curvature_ratio!r}")
    if curvature_ratio - 1.0 < 1e-12:
        return 1.0
    log_ratio = math.log(curvature_ratio)

    def residual(log_k: float) -> float:
        return math.log(curvature_ratio_function(math.exp(log_k))) - log_ratio

    # k ~ ratio^(-2/3) (Greenwood's approximation); bracket it generously.
    guess = -2.0 / 3.0 * log_ratio
    lo, hi = guess - 1.0, min(0.0, guess + 1.0)
    if hi >= 0.0:
        hi = -1e-13
    while residual(lo) < 0.0:
        lo -= 1.0
    while residual(hi) > 0.0:
        hi *= 0.5
    return math.exp(brentq(residual, lo, hi, xtol=1e-15, rtol=8.9e-16, maxiter=200))


def ellipse_axes(k: float) -> tuple[float, float]:
    """(E(e), 1 - e^2) at semi-axis ratio k: the two factors of the major semi-axis."""
    m1 = k * k
    return float(ellipe(1.0 - m1)), m1


def hertz_contact(normal_force: float, A: float, B: float, E: float, nu: float) -> HertzPatch:
    """Hertz ellipse for normal force N (N) and relative curvatures A (x), B (y) in 1/m
    (DESIGN 6.4, Johnson 1985 section 4.2).  N <= 0 gives the empty patch (zeros).  Exact
    wherever the smaller curvature is > 0; else the flagged fallback (module docstring)."""
    _check_material(E, nu)
    for name, value in (("A", A), ("B", B), ("normal_force", normal_force)):
        if not math.isfinite(value):
            raise ValueError(f"{name}: must be finite, got {value!r}")
    if A <= 0.0 and B <= 0.0:
        raise ValueError(f"A, B: at least one relative curvature must be positive, got A={A!r}, B={B!r}")
    big, small = (A, B) if A >= B else (B, A)
    clipped = not small > FLAT_RATIO * big
    if clipped:
        small = MIN_CURVATURE_RATIO * big
    if normal_force <= 0.0:
        return HertzPatch(0.0, 0.0, 0.0, 1.0, clipped)
    k = semi_axis_ratio(big / small)
    E_e, m1 = ellipse_axes(k)
    major = (3.0 * normal_force * E_e / (2.0 * math.pi * m1 * (big + small) * effective_modulus(E, nu))) ** (1.0 / 3.0)
    minor = major * k
    # The major axis lies along the direction of smaller curvature.
    a, b = (minor, major) if A >= B else (major, minor)
    return HertzPatch(a, b, 3.0 * normal_force / (2.0 * math.pi * a * b), k, clipped)


def hertz_patch(normal_force: float, A: float, B: float, E: float, nu: float) -> tuple[float, float, float]:
    """(a, b, p0) of the Hertz ellipse: a along x (rolling), b along y (lateral), p0 in Pa."""
    patch = hertz_contact(normal_force, A, B, E, nu)
    return patch.a, patch.b, patch.p0


def relative_curvatures(R_wx: float, R_wy: float, R_ry: float, R_rx: float = math.inf) -> tuple[float, float]:
    """A = (1/R_wx + 1/R_rx)/2, B = (1/R_wy + 1/R_ry)/2 (DESIGN 6.4; radii in m, convex
    positive, concave negative, ``inf`` for flat)."""
    return 0.5 * (1.0 / R_wx + 1.0 / R_rx), 0.5 * (1.0 / R_wy + 1.0 / R_ry)


def hertz_from_radii(normal_force: float, R_wx: float, R_wy: float, R_ry: float, E: float, nu: float) -> tuple[float, float, float]:
    """(a, b, p0) of a wheel (rolling radius R_wx, transverse radius R_wy) on a straight rail of
    transverse radius R_ry (DESIGN 6.4)."""
    A, B = relative_curvatures(R_wx, R_wy, R_ry)
    return hertz_patch(normal_force, A, B, E, nu)


def nominal_patch(normal_force: float, R0: float = R0, E: float = YOUNGS_MODULUS, nu: float = POISSON_RATIO) -> tuple[float, float, float]:
    """(a, b, p0) of a new cylindrical wheel of radius R0 on the R300 crown of the 60E1 rail:
    the start values of the crane's creep law (DESIGN 5.5)."""
    return hertz_from_radii(normal_force, R0, math.inf, CROWN_RADIUS, E, nu)


def hertz_coefficients(theta_rad: float) -> tuple[float, float]:
    """Timoshenko's coefficients (m, n) with a = m c, b = n c, c = [3 N / (4 (A+B) E*)]^(1/3),
    for the curvature angle theta, cos(theta) = |B-A|/(A+B) (Timoshenko & Goodier 1951, art. 140)."""
    c = math.cos(theta_rad)
    patch = hertz_contact(1.0, 1.0 + c, 1.0 - c, 1.0, 0.0)
    scale = (3.0 / (4.0 * 2.0 * effective_modulus(1.0, 0.0))) ** (1.0 / 3.0)
    major, minor = max(patch.a, patch.b), min(patch.a, patch.b)
    return major / scale, minor / scale


def _check_material(E: float, nu: float) -> None:
    if not (math.isfinite(E) and E > 0.0):
        raise ValueError(f"E: Young's modulus must be finite and > 0 Pa, got {E!r}")
    if not (math.isfinite(nu) and -1.0 < nu < 0.5):
        raise ValueError(f"nu: Poisson's ratio must lie in (-1, 0.5), got {nu!r}")


__all__ = [
    "HertzPatch",
    "MIN_CURVATURE_RATIO",
    "FLAT_RATIO",
    "effective_modulus",
    "semi_axis_ratio",
    "hertz_contact",
    "hertz_patch",
    "hertz_from_radii",
    "relative_curvatures",
    "nominal_patch",
    "hertz_coefficients",
]
