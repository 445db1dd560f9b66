"""The inverse tangential problem: the longitudinal creepage xi that makes FASTSIM's Fx equal
the force the crane demands (DESIGN 6.5).

Fx(xi) is monotone (non-increasing: Fx = -f11 xi in the linear limit) and saturates at mu N when
the whole patch slides.  In the demand's direction t = |xi| the force F(t) grows from 0; the
search starts from the previous step's xi and a Newton step with its slope dF/dt (warm
start), or from the linear-theory guess t = |Fx| / f11 with slope f11; it expands by doubled
secant steps until the root is bracketed, then closes it by the Illinois variant of regula
falsi (a bracketed secant).  The creepage is limited to
t_cap = max(2 xi_sat, v_slip_drive / |V|): xi_sat = 32 mu N / (3 pi f11) is where FASTSIM's
patch slides completely under pure xi (parabolic bound, Kalker 1982), and a drive in gross slip
runs at its slip velocity.  A demand the patch cannot carry below t_cap sets gross slip and
takes xi at t_cap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from components.contact.fastsim import FastsimResult

#: Force tolerance of the inverse problem: DEMAND_TOLERANCE of the demand, at least
#: FORCE_TOLERANCE of mu N.  1e-4 of the force is 2e-4 of the friction power in partial slip
#: (P ~ F^2), far below what the wear model resolves; each further digit costs a tangential
#: solution per step (measured: 1e-6 mu N took the contact FMU's doStep from 6.7 to 10.2 us).
DEMAND_TOLERANCE = 1.0e-4
FORCE_TOLERANCE = 1.0e-6
#: Largest number of FASTSIM evaluations per solve.
MAX_EVALUATIONS = 60


@dataclass(frozen=True)
class WarmStart:
    """The previous step's solution: its creepage and the local slope dF/d|xi| (N) there."""

    xi: float
    slope: float


@dataclass(frozen=True)
class CreepSolution:
    """Creepage carrying the demand, the FASTSIM solution there, the gross-slip flag, the
    number of FASTSIM evaluations spent and the warm start for the next step."""

    xi: float
    result: FastsimResult
    gross_slip: bool
    evaluations: int
    warm_start: WarmStart | None = None


def saturation_creepage(mu: float, normal_force: float, f11: float) -> float:
    """xi at which the whole FASTSIM patch slides under pure longitudinal creepage:
    xi_sat = 32 mu N / (3 pi f11) (leading-edge slope of the parabolic bound, Kalker 1982)."""
    return 32.0 * mu * normal_force / (3.0 * math.pi * f11)


def creepage_cap(mu: float, normal_force: float, f11: float, speed: float,
                 v_slip_drive: float) -> float:
    """Largest |xi| the solver admits: max(2 xi_sat, v_slip_drive / |V|)."""
    return max(2.0 * saturation_creepage(mu, normal_force, f11), v_slip_drive / abs(speed))


def solve_longitudinal_creepage(demand_fx: float, longitudinal: Callable[[float], FastsimResult],
                                f11: float, mu: float, normal_force: float, speed: float,
                                v_slip_drive: float, warm_start: WarmStart | None = None) -> CreepSolution:
    """xi with FASTSIM Fx(xi) = demand_fx (N, force of the rail on the wheel), by a warm-started
    bracketed secant (Illinois), to DEMAND_TOLERANCE of the demand (at least FORCE_TOLERANCE mu N);
    ``longitudinal(xi)`` evaluates the tangential solution at the step's other
    creepages.  A warm start of the same direction gives the first point and a Newton step
    with its slope.  Requires N > 0, f11 > 0, V != 0."""
    if not (normal_force > 0.0 and f11 > 0.0 and speed != 0.0):
        raise ValueError(f"normal_force, f11, speed: need N > 0, f11 > 0, V != 0, got "
                         f"{normal_force}, {f11}, {speed}")
    direction = -1.0 if demand_fx > 0.0 else 1.0
    target = abs(demand_fx)
    tolerance = max(DEMAND_TOLERANCE * abs(demand_fx), FORCE_TOLERANCE * mu * normal_force)
    t_cap = creepage_cap(mu, normal_force, f11, speed, v_slip_drive)
    evaluations = 0

    def force(t: float) -> tuple[float, FastsimResult]:
        nonlocal evaluations
        evaluations += 1
        result = longitudinal(direction * t)
        return -direction * result.Fx, result

    if target == 0.0:
        _, result = force(0.0)
        return CreepSolution(0.0, result, False, evaluations, warm_start)

    warm = warm_start is not None and warm_start.xi * direction > 0.0 and warm_start.slope > 0.0
    t = min(abs(warm_start.xi), t_cap) if warm else min(target / f11, t_cap)
    slope_start = warm_start.slope if warm else f11
    t_lo, f_lo = 0.0, 0.0
    t_hi = f_hi = None
    last = None
    best_t, best = t, None
    side = 0
    gross = False
    while evaluations < MAX_EVALUATIONS:
        f, result = force(t)
        previous, last = last, (t, f)
        best_t, best = t, result
        if abs(f - target) <= tolerance:
            break
        if f < target:
            if t >= t_cap:
                gross = True
                break
            t_lo, f_lo = t, f
            if side == -1 and f_hi is not None:
                f_hi = target + 0.5 * (f_hi - target)
            side = -1
        else:
            t_hi, f_hi = t, f
            if side == 1:
                f_lo = target + 0.5 * (f_lo - target)
            side = 1
        if evaluations == 1:
            t_next = t + (target - f) / slope_start
        elif t_hi is None:
            slope = (f - previous[1]) / (t - previous[0]) if t != previous[0] else 0.0
            t_next = t + 2.0 * (target - f) / slope if slope > 0.0 else 2.0 * t
        else:
            if t_hi - t_lo <= 1e-12 * t_hi:
                break
            t_next = t_lo + (target - f_lo) * (t_hi - t_lo) / (f_hi - f_lo)
        if t_hi is None:
            t = min(max(t_next, t * (1.0 + 1e-9)), t_cap)
        else:
            t = t_next if t_lo < t_next < t_hi else 0.5 * (t_lo + t_hi)
    slope_end = slope_start
    if previous is not None and last[0] != previous[0]:
        secant = (last[1] - previous[1]) / (last[0] - previous[0])
        if secant > 0.0:
            slope_end = secant
    return CreepSolution(direction * best_t, best, gross, evaluations,
                         WarmStart(direction * best_t, slope_end))
