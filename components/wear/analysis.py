"""Evaluation of the accumulated wear over iterations (paper section 4, Fig. 8 and Table 2).

The study records the accumulated maximum wear depth after each iteration; one iteration stands
for cycles_per_iteration * N real work cycles (paper: 100 * 100 = 10^4).  From that curve:
a fourth-degree polynomial fit z_accum(n), the wear rate of each stage in mm per 10^4 cycles
(stages at the paper's bounds, or found from the fit's inflection points), and the number of
cycles until a wear limit is reached (maintenance planning).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numpy.polynomial import Polynomial

#: The paper's stages (Table 2): 0 - 3e4, 3e4 - 7e4 and above 7e4 work cycles.
PAPER_STAGE_BOUNDS = (0.0, 3e4, 7e4, math.inf)
#: Cycles the stage rates are expressed per (paper: mm per 10^4 work cycles).
RATE_CYCLES = 1e4


def _curve(cycles: Sequence[float], depth: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    x = np.asarray(cycles, dtype=float)
    z = np.asarray(depth, dtype=float)
    if x.ndim != 1 or x.shape != z.shape:
        raise ValueError(f"cycles and depth must be 1-D of equal length, got {x.shape} and {z.shape}")
    if x.size < 2:
        raise ValueError("cycles: need at least two points of the wear curve")
    if not (np.all(np.isfinite(x)) and np.all(np.isfinite(z))):
        raise ValueError("cycles, depth: values must be finite")
    if np.any(np.diff(x) <= 0.0):
        raise ValueError("cycles: must be strictly increasing")
    return x, z


def fit_max_depth(iterations: Sequence[float], depth: Sequence[float], degree: int = 4) -> Polynomial:
    """Least-squares polynomial z_accum(n) of the accumulated maximum depth against the
    iteration number (paper Fig. 8: fourth degree), in the units of ``depth``; coefficients in
    the plain power basis of n (``fit.coef[k]`` multiplies n^k)."""
    n, z = _curve(iterations, depth)
    if n.size <= degree:
        raise ValueError(f"degree = {degree}: needs more than {degree} points, got {n.size}")
    return Polynomial.fit(n, z, degree).convert()


@dataclass(frozen=True)
class StageRate:
    """Mean wear rate over one range of work cycles."""

    first_cycle: float
    last_cycle: float
    rate_mm_per_1e4_cycles: float


def stage_wear_rates(cycles: Sequence[float], depth_m: Sequence[float],
                     bounds: Sequence[float] = PAPER_STAGE_BOUNDS) -> list[StageRate]:
    """Mean growth of the maximum depth (m) per 10^4 cycles over each stage between consecutive
    ``bounds`` (paper Table 2), the curve interpolated linearly between its points; a stage's
    end beyond the curve is taken at its last point."""
    x, z = _curve(cycles, depth_m)
    out = []
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        lo_c, hi_c = max(float(lo), x[0]), min(float(hi), x[-1])
        if not hi_c > lo_c:
            raise ValueError(f"bounds: stage {lo} .. {hi} lies outside the curve ({x[0]} .. {x[-1]} cycles)")
        rise = float(np.interp(hi_c, x, z) - np.interp(lo_c, x, z))
        out.append(StageRate(lo_c, hi_c, rise * 1e3 * RATE_CYCLES / (hi_c - lo_c)))
    return out


def inflection_points(poly: Polynomial, lo: float, hi: float, rel_tol: float = 1e-9) -> list[float]:
    """The points strictly inside (lo, hi) where the curvature of ``poly`` changes sign: the
    real roots of its second derivative (a double root, where it touches zero, is none).  A
    curvature that changes the slope over the range by less than ``rel_tol`` of the slope (a
    straight line fitted with rounding-level higher terms) has none."""
    second = poly.deriv(2)
    width = hi - lo
    xs = np.linspace(lo, hi, 201)
    if not np.max(np.abs(second(xs))) * width > rel_tol * np.max(np.abs(poly.deriv(1)(xs))):
        return []
    out = []
    for r in np.sort_complex(second.roots()):
        x = float(r.real)
        if abs(r.imag) > 1e-9 * max(1.0, abs(x)) or not lo < x < hi:
            continue
        eps = 1e-6 * width
        if second(x - eps) * second(x + eps) < 0.0:
            out.append(x)
    return out


def curve_stage_bounds(cycles: Sequence[float], depth: Sequence[float], degree: int = 4) -> list[float]:
    """Wear stages found from the curve itself: the ``degree`` fit of depth over cycles (in
    units of RATE_CYCLES, so that the power basis stays well conditioned) and its inflection
    points inside the data range, where the wear rate has an extremum (paper Fig. 8: the
    regimes of Table 2).  Returns the bounds [first cycle, inflection points..., inf] for
    :func:`stage_wear_rates`; one stage (no inflection point in range) means one regime."""
    x, z = _curve(cycles, depth)
    poly = fit_max_depth(x / RATE_CYCLES, z, degree)
    inner = [p * RATE_CYCLES for p in inflection_points(poly, x[0] / RATE_CYCLES, x[-1] / RATE_CYCLES)]
    return [float(x[0]), *inner, math.inf]


def cycles_to_limit(cycles: Sequence[float], depth: Sequence[float], limit: float) -> float | None:
    """Work cycles until the maximum depth first reaches ``limit`` (same unit as ``depth``),
    interpolated linearly on the curve; None when the curve stays below it."""
    x, z = _curve(cycles, depth)
    if not math.isfinite(limit):
        raise ValueError(f"limit = {limit!r}: must be finite")
    if z[0] >= limit:
        return float(x[0])
    above = np.nonzero(z >= limit)[0]
    if above.size == 0:
        return None
    k = int(above[0])
    return float(x[k - 1] + (limit - z[k - 1]) * (x[k] - x[k - 1]) / (z[k] - z[k - 1]))


def cycles_of_iterations(iterations: Sequence[float], cycles_per_iteration: int = 100,
                         amplification: int = 100) -> np.ndarray:
    """Real work cycles that ``iterations`` stand for (each cycles_per_iteration * N)."""
    return np.asarray(iterations, dtype=float) * (cycles_per_iteration * amplification)


def profile_centroid(y, depth) -> float:
    """Lateral centroid of a transverse wear profile sampled at the points y (m), trapezoidal rule
    (on the default grid exactly the centroid of the grid columns, components.wear.grid)."""
    y = np.asarray(y, dtype=float)
    d = np.asarray(depth, dtype=float)
    if y.ndim != 1 or y.shape != d.shape or y.size < 2:
        raise ValueError(f"y and depth must be 1-D of equal length >= 2, got {y.shape} and {d.shape}")
    dy = np.diff(y)
    area = float(np.sum(0.5 * (d[1:] + d[:-1]) * dy))
    if not area > 0.0:
        raise ValueError("depth: the profile carries no wear, it has no centroid")
    moment = float(np.sum(0.5 * (y[1:] * d[1:] + y[:-1] * d[:-1]) * dy))
    return moment / area
