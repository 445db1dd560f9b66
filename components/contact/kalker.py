"""Kalker's creepage coefficients C11, C22, C23 of the linear theory of rolling contact.

Source: J.J. Kalker, *Three-Dimensional Elastic Bodies in Rolling Contact*, Kluwer 1990,
Table E.3 (elliptic contact areas, nu = 0, 0.25, 0.5, 0.1 <= a/b <= 10) and, beyond it, the
asymptotic expressions of appendix E for slender ellipses (first given in Kalker's 1967 thesis),
in the form of E.A.H. Vollebregt's CONTACT (``linrol`` in ``src/m_hertz.f90`` of
github.com/eve70a/CONTACT, Apache 2.0), which also switches from the table to the asymptotes
without a blend.  The table is read from ``data/kalker_linear_coefficients.csv``, a copy of the
project's reference data; the C kernel (``components/native/kalker.c``) carries the same numbers.

Linear theory (Kalker 1990): Fx = -G c^2 C11 xi, Fy = -G c^2 C22 eta - G c^3 C23 phi,
c = sqrt(a b), a the semi-axis in the rolling direction, b the lateral one.
"""

from __future__ import annotations

import math
from functools import lru_cache
from importlib import resources

import numpy as np

#: Poisson ratios of Kalker's Table E.3.
NU_NODES = (0.0, 0.25, 0.5)
#: Semi-axis ratio a/b below which (or above whose reciprocal) the asymptotes take over.
TABLE_END = 0.1


@lru_cache(maxsize=1)
def kalker_table() -> tuple[np.ndarray, np.ndarray]:
    """Kalker 1990 Table E.3 as (a_over_b nodes (19,), C (19, 3 nu, 3 coefficients))."""
    text = resources.files("components.contact").joinpath(
        "data/kalker_linear_coefficients.csv").read_text()
    rows = [line.split(",") for line in text.splitlines()
            if line and not line.startswith("#") and not line.startswith("a_over_b")]
    data = np.array(rows, dtype=float)
    a_over_b = np.unique(data[:, 0])
    coefficients = np.empty((a_over_b.size, len(NU_NODES), 3))
    for i, g in enumerate(a_over_b):
        for k, nu in enumerate(NU_NODES):
            row = data[(data[:, 0] == g) & (data[:, 1] == nu)]
            if row.shape[0] != 1:
                raise ValueError(f"kalker table: no unique row for a/b={g}, nu={nu}")
            coefficients[i, k] = row[0, 2:]
    return a_over_b, coefficients


def _interpolate_nu(c_at_nodes: np.ndarray, nu: float) -> np.ndarray:
    """Quadratic interpolation of 1/C through nu = 0, 0.25, 0.5 (as CONTACT's linrol)."""
    n0, n1, n2 = NU_NODES
    w0 = (nu - n1) * (nu - n2) / ((n0 - n1) * (n0 - n2))
    w1 = (nu - n0) * (nu - n2) / ((n1 - n0) * (n1 - n2))
    w2 = (nu - n0) * (nu - n1) / ((n2 - n0) * (n2 - n1))
    return 1.0 / (w0 / c_at_nodes[0] + w1 / c_at_nodes[1] + w2 / c_at_nodes[2])


def _table_coefficients(a_over_b: float, nu: float) -> np.ndarray:
    """Table E.3 inside 0.1 <= a/b <= 10: linear in min(a/b, b/a) within each half, then nu."""
    nodes, table = kalker_table()
    if a_over_b <= 1.0:
        x, xs = a_over_b, nodes
    else:
        x, xs = 1.0 / a_over_b, 1.0 / nodes
    order = np.argsort(xs)
    xs_sorted, table_sorted = xs[order], table[order]
    half = (nodes <= 1.0)[order] if a_over_b <= 1.0 else (nodes >= 1.0)[order]
    xs_half, table_half = xs_sorted[half], table_sorted[half]
    c_nodes = np.array([[np.interp(x, xs_half, table_half[:, k, j]) for j in range(3)]
                        for k in range(len(NU_NODES))])
    return _interpolate_nu(c_nodes, nu)


def kalker_asymptotes(a_over_b: float, nu: float) -> np.ndarray:
    """Kalker's slender-ellipse asymptotes (Kalker 1990 appendix E; Kalker 1967) for a/b -> 0 or inf.

    With g = min(a/b, b/a) and Lambda = ln(16 / g^2), as in CONTACT's ``linrol``:

    - a/b -> 0: C11 = pi^2 / (4 (1 - nu)), C22 = pi^2 / 4,
      C23 = pi sqrt(g) / (3 (1 - nu)) (1 + nu (Lambda / 2 + ln 4 - 5));
    - b/a -> 0: with S = Lambda - 2 nu and W = (1 - nu) Lambda + 2 nu,
      C11 = 2 pi / (S g) (1 + (3 - ln 4) / S), C22 = 2 pi / (W g) (1 + (1 - nu) (3 - ln 4) / W),
      C23 = 2 pi / (3 g^(3/2) ((1 - nu) Lambda - 2 + 4 nu)).
    """
    if a_over_b <= 1.0:
        g = a_over_b
        c11 = math.pi ** 2 / (4.0 * (1.0 - nu))
        c22 = math.pi ** 2 / 4.0
        c23 = math.pi * math.sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (math.log(16.0 / g) - 5.0))
    else:
        g = 1.0 / a_over_b
        lam = math.log(16.0 / g ** 2)
        s = lam - 2.0 * nu
        w = (1.0 - nu) * lam + 2.0 * nu
        c11 = 2.0 * math.pi / (s * g) * (1.0 + (3.0 - math.log(4.0)) / s)
        c22 = 2.0 * math.pi / (g * w) * (1.0 + (1.0 - nu) * (3.0 - math.log(4.0)) / w)
        c23 = 2.0 * math.pi / (3.0 * g ** 1.5 * ((1.0 - nu) * lam - 2.0 + 4.0 * nu))
    return np.array([c11, c22, c23])


def kalker_coefficients(a_over_b: float, nu: float) -> tuple[float, float, float]:
    """(C11, C22, C23) for an elliptic patch with semi-axis ratio a/b and Poisson ratio nu.

    Kalker 1990 Table E.3 inside 0.1 <= a/b <= 10; outside, Kalker's asymptotes (appendix E,
    ``kalker_asymptotes``) themselves, as CONTACT's ``linrol`` does.  The two do not meet at
    the table's ends: the leading-order asymptotes are a few per cent off Kalker's numerical
    values there, so the coefficients jump as a/b leaves the table (DESIGN 6.5; at nu = 0.3 by
    -0.3, -2.2, -5.5 % in C11, C22, C23 at a/b = 0.1 and by -3.7, -2.2, -0.05 % at a/b = 10).
    """
    if not (math.isfinite(a_over_b) and a_over_b > 0.0):
        raise ValueError(f"a_over_b: must be a finite positive semi-axis ratio, got {a_over_b}")
    if not (math.isfinite(nu) and 0.0 <= nu <= 0.5):
        raise ValueError(f"nu: Poisson ratio must lie in [0, 0.5] (Kalker's table), got {nu}")
    if min(a_over_b, 1.0 / a_over_b) >= TABLE_END:
        c = _table_coefficients(a_over_b, nu)
    else:
        c = kalker_asymptotes(a_over_b, nu)
    return float(c[0]), float(c[1]), float(c[2])
