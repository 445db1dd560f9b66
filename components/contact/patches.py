"""Contact patches described by lateral strips: the normal solution that the tangential one and
the wear take (docs/DESIGN.md, contact chapter).

A patch is cut into lateral strips in its own contact plane (the plane tangent to the rail at the
patch's reference point, inclined by the contact angle gamma).  Strip j has its centre y_j (from
the reference point, in the plane) and width w_j, the half-length xl_j in the rolling direction
(the strip covers -xl_j .. xl_j, leading edge at +xl_j) and two pressures:

- the normal pressure p(x) = p_j sqrt(1 - x^2/xl_j^2), semi-elliptic along the strip (Hertz;
  Kik and Piotrowski 2008), sum_j (pi/2) p_j xl_j w_j = the patch load;
- the parabolic pressure q(x) = q_j (1 - x^2/xl_j^2) of Kalker's FASTSIM traction bound, with
  q_j proportional to the strip's interpenetration (xl_j^2, its virtual penetration) and
  sum_j (4/3) q_j xl_j w_j = the same load.  On a Hertz ellipse it is Kalker's parabola
  (2N/(pi a b))(1 - x^2/a^2 - y^2/b^2) (Kalker 1982).

The tangential solution uses Kalker's flexibilities of the patch's equivalent ellipse: the area
kept, the semi-axis ratio that of the patch's largest half-length to its half-width (Piotrowski
and Kik 2008).  On a Hertz patch the equivalent ellipse is the Hertz ellipse.

Strips on the tread: the strip centre y_j sits at tread position yc + y_j cos(gamma) and covers
w_j cos(gamma) of the tread, which is what the wear grid receives.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from components.contact.geometry import ContactPoint
from components.contact.hertz import hertz_contact
from components.contact.kalker import kalker_coefficients


@dataclass(frozen=True)
class StripPatch:
    """One contact patch: its load (N), reference point (tread position yc, m; contact angle
    gamma, rad; rolling radius r_roll, m), equivalent ellipse (a, b, m), area (m2), peak normal
    pressure p_max (Pa), Kalker's coefficients of the equivalent ellipse and the strips (module
    docstring): y, w, xl in m, p_peak and q_peak in Pa, y_tread and w_tread on the tread in m."""

    normal_force: float
    yc: float
    gamma: float
    r_roll: float
    a: float
    b: float
    area: float
    p_max: float
    c11: float
    c22: float
    c23: float
    y: np.ndarray
    w: np.ndarray
    xl: np.ndarray
    p_peak: np.ndarray
    q_peak: np.ndarray
    hertz_fallback: bool = False

    @property
    def y_tread(self) -> np.ndarray:
        return self.yc + self.y * math.cos(self.gamma)

    @property
    def w_tread(self) -> np.ndarray:
        return self.w * math.cos(self.gamma)

    @property
    def n_strips(self) -> int:
        return int(self.y.size)


def strip_pressures(normal_force: float, w: np.ndarray, xl: np.ndarray, shape: np.ndarray):
    """(p_peak, q_peak) of strips whose normal pressure peaks are proportional to ``shape`` and
    whose parabolic peaks are proportional to xl^2 (the interpenetration), each scaled so that its
    strip sum carries exactly ``normal_force`` (module docstring)."""
    elliptic = float(np.sum(0.5 * math.pi * shape * xl * w))
    parabolic = float(np.sum(4.0 / 3.0 * xl**3 * w))
    if not (elliptic > 0.0 and parabolic > 0.0):
        zero = np.zeros_like(xl)
        return zero, zero.copy()
    return shape * (normal_force / elliptic), xl * xl * (normal_force / parabolic)


def equivalent_ellipse(area: float, half_length: float, half_width: float) -> tuple[float, float]:
    """(a, b) of the ellipse of the given area whose semi-axis ratio is half_length / half_width
    (Piotrowski and Kik 2008): the patch size Kalker's coefficients and flexibilities take."""
    ratio = half_length / half_width
    return math.sqrt(area * ratio / math.pi), math.sqrt(area / (math.pi * ratio))


def make_patch(normal_force: float, yc: float, gamma: float, r_roll: float, nu: float, y: np.ndarray,
               w: np.ndarray, xl: np.ndarray, shape: np.ndarray, half_width: float,
               hertz_fallback: bool = False, ellipse: tuple[float, float] | None = None,
               p_max: float | None = None) -> StripPatch:
    """A StripPatch from strips (y, w, xl) whose normal-pressure peaks are proportional to
    ``shape``; ``ellipse`` (a, b) and ``p_max`` override the equivalent ellipse (and its area
    pi a b) and the largest strip peak: the Hertz ellipse and its p0."""
    p_peak, q_peak = strip_pressures(normal_force, w, xl, shape)
    if ellipse is None:
        area = float(np.sum(2.0 * xl * w))
        a, b = equivalent_ellipse(area, float(np.max(xl)), half_width)
    else:
        a, b = ellipse
        area = math.pi * a * b
    c11, c22, c23 = kalker_coefficients(a / b, nu)
    if p_max is None:
        p_max = float(np.max(p_peak))
    return StripPatch(normal_force, yc, gamma, r_roll, a, b, area, p_max, c11, c22, c23,
                      y, w, xl, p_peak, q_peak, hertz_fallback)


def chebyshev_edges(lo: float, hi: float, n_strips: int) -> np.ndarray:
    """Edges of n_strips strips over [lo, hi], narrower towards the ends: lo + (hi - lo)
    (1 - cos(pi k / n)) / 2.  On an ellipse the strip quantities vary like sqrt(1 - y^2/b^2); these
    widths halve the lateral quadrature error of equal ones (measured on FASTSIM's friction power:
    0.71 % against 1.78 % with 12 strips, tests/unit/contact/test_strip_tangential.py)."""
    return lo + (hi - lo) * 0.5 * (1.0 - np.cos(math.pi * np.arange(n_strips + 1) / n_strips))


def hertz_strip_patch(point: ContactPoint, normal_force: float, E: float, nu: float, n_strips: int) -> StripPatch:
    """The Hertz ellipse of one contact point (DESIGN 6.4) cut into n_strips strips of Chebyshev
    widths (``chebyshev_edges``): xl_j = a sqrt(1 - y_j^2/b^2), normal pressure peaks
    p0 sqrt(1 - y_j^2/b^2), Kalker's parabola for the bound; a conformal point without a Hertz
    solution is flagged."""
    patch = hertz_contact(normal_force, point.A, point.B, E, nu)
    a, b = patch.a, patch.b
    edges = chebyshev_edges(-b, b, n_strips)
    y = 0.5 * (edges[1:] + edges[:-1])
    w = np.diff(edges)
    lateral = np.sqrt(np.maximum(1.0 - (y / b) ** 2, 0.0))
    return make_patch(normal_force, point.yc, point.gamma, point.r_roll, nu, y, w, a * lateral, lateral, b,
                      hertz_fallback=patch.clipped, ellipse=(a, b), p_max=patch.p0)


__all__ = ["StripPatch", "strip_pressures", "equivalent_ellipse", "make_patch", "chebyshev_edges", "hertz_strip_patch"]
