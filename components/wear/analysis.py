"""Evaluation of the accumulated wear over iterations (paper section 4, Fig. 8 and Table 2).

The study records the accumulated maximum wear depth after each iteration; one iteration stands
for cycles_per_iteration * N real work cycles (paper: 100 * 100 = 10^4).  From that curve:
a fourth-degree polynomial fit z_accum(n), the wear rate of each stage in mm per 10^4 cycles,
and the number of cycles until a wear limit is reached (maintenance planning).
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
