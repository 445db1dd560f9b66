"""Archard's wear law with Jendel's wear map (paper eq. (2) and Fig. 5; Jendel 2002).

V = k F_N s / H: worn volume from normal force, sliding distance and the hardness of the softer
material.  k depends on the contact pressure p and the sliding velocity v_s; the paper uses the
mean coefficient of each of Jendel's four regions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class JendelMap:
    """Jendel's wear map reduced to four regions (paper section 3.4.1).

    Region 1: v_s < vs_12, region 2: vs_12 <= v_s < vs_23, region 3: v_s >= vs_23, all for
    p < p_ratio H; region 4: p >= p_ratio H.
    """

    hardness: float = 2.55e9
    k1: float = 5e-4
    k2: float = 35e-4
    k3: float = 5e-4
    k4: float = 350e-4
    vs_12: float = 0.2
    vs_23: float = 0.7
    p_ratio: float = 0.8

    def __post_init__(self) -> None:
        problems = []
        if not (self.hardness > 0.0 and math.isfinite(self.hardness)):
            problems.append(f"hardness = {self.hardness!r}: must be positive and finite (Pa)")
        for name in ("k1", "k2", "k3", "k4"):
            k = getattr(self, name)
            if not (k >= 0.0 and math.isfinite(k)):
                problems.append(f"{name} = {k!r}: a wear coefficient must be >= 0 and finite")
        if not (0.0 <= self.vs_12 < self.vs_23 and math.isfinite(self.vs_23)):
            problems.append(f"vs_12 = {self.vs_12!r}, vs_23 = {self.vs_23!r}: need 0 <= vs_12 < vs_23 < inf")
        if not (self.p_ratio > 0.0 and math.isfinite(self.p_ratio)):
            problems.append(f"p_ratio = {self.p_ratio!r}: must be positive and finite")
        if problems:
            raise ValueError("; ".join(problems))

    def region(self, pressure, sliding_velocity) -> np.ndarray:
        """Jendel region 1..4 of pressure p (Pa) and sliding velocity v_s (m/s)."""
        p = np.asarray(pressure, dtype=float)
        vs = np.abs(np.asarray(sliding_velocity, dtype=float))
        by_velocity = np.where(vs < self.vs_12, 1, np.where(vs < self.vs_23, 2, 3))
        return np.where(p >= self.p_ratio * self.hardness, 4, by_velocity)

    def coefficient(self, pressure, sliding_velocity) -> np.ndarray:
        """Dimensionless wear coefficient k(p, v_s) of the map."""
        k = np.array([0.0, self.k1, self.k2, self.k3, self.k4])
        return k[self.region(pressure, sliding_velocity)]

    def volume(self, normal_force: float, sliding_distance: float, pressure: float,
               sliding_velocity: float) -> float:
        """Archard volume V = k F_N s / H in m^3 (paper eq. (2))."""
        k = float(self.coefficient(pressure, sliding_velocity))
        return k * normal_force * abs(sliding_distance) / self.hardness
