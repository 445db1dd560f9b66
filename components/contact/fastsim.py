"""FASTSIM: Kalker's simplified theory of rolling contact (Kalker 1982, "A fast algorithm for the
simplified theory of rolling contact", Vehicle System Dynamics 11).

The elliptic patch (semi-axes a along the rolling direction x, b lateral) is cut into lateral
strips; each strip is marched from its leading edge in steps dx.  The surface displacement is
L p (flexibilities L1, L2, L3 from Kalker's coefficients, DESIGN 6.5), so while the patch
adheres the traction grows by the rigid slip times the rolled distance; where it would exceed
the parabolic traction bound mu p_n (p_n = 2N/(pi a b) (1 - x^2/a^2 - y^2/b^2), the simplified
theory's pressure of the same total force as Hertz's ellipsoid, here scaled so that its sum over
the elements is exactly N and the patch saturates at mu N on any grid) it is scaled back onto the
bound and the element slides.

Elements are evaluated at their centres, so the linear limit is reproduced without the O(1/n)
bias of the node-based march.  Creepages are normalised by |V| and the patch is solved in the
frame of the rolling direction (rotated by pi about z when V < 0: xi and eta change sign there,
the spin phi = Omega_z / |V| does not), so Fx = -f11 xi and Fy = -f22 eta hold in the linear
limit for both travel directions, while the spin coupling -G c^3 C23 phi is odd in the rolling
direction.  Forces are those the rail exerts on the wheel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class FastsimResult:
    """Tangential solution on one patch.  Strip arrays run over the patch from -y to +y; strip
    positions are lateral coordinates (m) from the patch centre."""

    Fx: float
    Fy: float
    Mz: float
    slip_fraction: float
    P_fric: float
    v_slide: float
    strip_y: np.ndarray
    strip_work: np.ndarray
    strip_p: np.ndarray
    strip_vs: np.ndarray


def flexibilities(a: float, b: float, shear_modulus: float, c11: float, c22: float,
                  c23: float) -> tuple[float, float, float]:
    """Kalker's flexibilities (m/Pa): L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G),
    L3 = pi a sqrt(a/b) / (4 C23 G) (Kalker 1982; DESIGN 6.5)."""
    return (8.0 * a / (3.0 * c11 * shear_modulus),
            8.0 * a / (3.0 * c22 * shear_modulus),
            math.pi * a * math.sqrt(a / b) / (4.0 * c23 * shear_modulus))


def empty_result(n_strips: int) -> FastsimResult:
    """No patch (N <= 0) or no rolling: no traction, no sliding."""
    zeros = np.zeros(n_strips)
    return FastsimResult(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, zeros, zeros.copy(), zeros.copy(), zeros.copy())


def strip_centres(b: float, n_strips: int) -> np.ndarray:
    """Lateral centres (m) of n_strips strips of equal width 2b/n_strips across the patch."""
    return b * (-1.0 + (2.0 * np.arange(n_strips) + 1.0) / n_strips)


def fastsim(a: float, b: float, normal_force: float, mu: float, shear_modulus: float,
            c11: float, c22: float, c23: float, xi: float, eta: float, phi: float,
            speed: float, n_strips: int, n_elem: int) -> FastsimResult:
    """Tangential forces, spin moment, friction power and strip loads by FASTSIM (Kalker 1982).

    xi, eta are the longitudinal and lateral creepages, phi the spin creepage (1/m), all
    normalised by |V|; ``speed`` is V (m/s), its sign the travel direction.  Sliding velocity
    v_s = |V| |s| with the local slip s = L (p_trial - p) / dx of the elements that slide.
    """
    if n_strips < 1 or n_elem < 1:
        raise ValueError(f"n_strips, n_elem: need >= 1, got {n_strips}, {n_elem}")
    if not (normal_force > 0.0 and a > 0.0 and b > 0.0):
        return empty_result(n_strips)
    forward = speed >= 0.0
    if not forward:
        xi, eta = -xi, -eta
    L1, L2, L3 = flexibilities(a, b, shear_modulus, c11, c22, c23)
    p_hertz0 = 3.0 * normal_force / (2.0 * math.pi * a * b)
    v_abs = abs(speed)

    y = strip_centres(b, n_strips)
    dy_strip = 2.0 * b / n_strips
    half_length = a * np.sqrt(np.maximum(1.0 - (y / b) ** 2, 0.0))
    dx = 2.0 * half_length / n_elem
    bound_lateral = 1.0 - (y / b) ** 2

    x_centres = half_length - (np.arange(n_elem)[:, None] + 0.5) * dx
    pressure_grid = np.maximum(bound_lateral - (x_centres / a) ** 2, 0.0)
    pressure_grid *= normal_force / float(np.sum(pressure_grid * dx) * dy_strip)

    rate_x = xi / L1 - phi * y / L3
    px = np.zeros(n_strips)
    py = np.zeros(n_strips)
    x_prev = half_length.copy()
    Fx = Fy = Mz = 0.0
    slip_area = 0.0
    work = np.zeros(n_strips)
    traction_sum = np.zeros(n_strips)
    power_sum = np.zeros(n_strips)
    for k in range(n_elem):
        x = x_centres[k]
        step = x_prev - x
        x_mid = 0.5 * (x_prev + x)
        px_trial = px - rate_x * step
        py_trial = py - (eta / L2 + phi * x_mid / L3) * step
        pressure = pressure_grid[k]
        bound = mu * pressure
        magnitude = np.hypot(px_trial, py_trial)
        sliding = magnitude > bound
        scale = np.where(sliding, bound / np.where(magnitude > 0.0, magnitude, 1.0), 1.0)
        px = px_trial * scale
        py = py_trial * scale
        slip = np.where(sliding, np.hypot(L1 * (px_trial - px), L2 * (py_trial - py)) / step, 0.0)
        area = dx * dy_strip
        Fx += float(np.sum(px * area))
        Fy += float(np.sum(py * area))
        Mz += float(np.sum((x * py - y * px) * area))
        slip_area += float(np.sum(np.where(sliding, area, 0.0)))
        traction = np.hypot(px, py)
        work += pressure * slip * dx
        traction_sum += traction * dx
        power_sum += traction * v_abs * slip * dx
        x_prev = x

    P_fric = float(np.sum(power_sum) * dy_strip)
    total_area = float(np.sum(2.0 * half_length * dy_strip))
    strip_vs = np.divide(power_sum, traction_sum, out=np.zeros(n_strips), where=traction_sum > 0.0)
    strip_p = p_hertz0 * np.sqrt(np.maximum(bound_lateral, 0.0))
    traction = float(np.sum(traction_sum) * dy_strip)
    v_slide = P_fric / traction if traction > 0.0 else 0.0
    if not forward:
        Fx, Fy = -Fx, -Fy
        work, strip_p, strip_vs = work[::-1], strip_p[::-1], strip_vs[::-1]
    return FastsimResult(Fx, Fy, Mz, slip_area / total_area, P_fric, v_slide,
                         y, work, strip_p, strip_vs)
