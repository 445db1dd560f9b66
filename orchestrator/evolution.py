"""The wheel's life as an ODE in real work cycles n (DESIGN 10): dp/dn = r(p), p the worn
profile of each wheel (radius loss at the profile points), r(p) the smoothed transverse wear
of one work cycle on it (orchestrator.cycles evaluates it, by co-simulation or replay).

This module decides the steps; it knows nothing of FMUs.  Three schemes:

- ``fixed``: explicit Euler, p_{k+1} = p_k + h r(p_k), h fixed (the brute force is h = 100);
- ``rkc``: the damped second-order Runge-Kutta-Chebyshev method (RKC: van der Houwen and
  Sommeijer 1980; Sommeijer, Shampine and Verwer 1997, "RKC: an explicit solver for parabolic
  PDEs", J. Comput. Appl. Math. 88), a stabilised explicit method: s stages reach the
  real-axis stability bound beta(s) ~ 0.65 s^2 for s + 1 evaluations, so a stiff problem whose
  Jacobian's eigenvalues lie near the negative real axis takes steps of beta(s) / rho where
  Euler takes 2 / rho.  Its error estimate (Sommeijer et al. eq. (2.9)) est = |12 (p_n -
  p_{n+1}) + 6 h (r_n + r_{n+1})| / 15, a step accepted when est <= tol, the next step h *
  min(10, max(0.1, 0.8 (tol / est)^(1/3))); the spectral radius rho of dr/dp estimated from the
  stages' own differences |r(Y_j) - r(Y_{j-1})| / |Y_j - Y_{j-1}| (a lower bound, taken 1.2
  times), s = ceil(sqrt(h rho / 0.65)) stages;
- ``adaptive``: the embedded Heun-Euler pair (explicit trapezoid, order 2, with Euler, order 1,
  as error estimate: Hairer, Norsett and Wanner, *Solving ODEs I*, 2nd ed. 1993, II.4), the
  local error est = h/2 |r(p + h r(p)) - r(p)|_inf in metres of depth, a step accepted when
  est <= tol, and the PI step controller of Gustafsson (1991; HNW *Solving ODEs II*, 2nd ed.
  1996, IV.2 eq. (2.43c)): h_new = h * 0.9 (tol / est)^(0.7/2) (est_prev / tol)^(0.4/2),
  limited to [h/5, 2 h] and to [1, max_step] cycles; a rejected step is retried with
  h * max(0.2, 0.9 (tol / est)^(1/2)).

The wear-rate ODE is stiff: a deeper spot unloads and wears less, with a time constant of a few
hundred cycles (DESIGN 10.1), so an explicit step is stable only below it; the controller finds
that limit by itself where the stiffness, not the accuracy, bounds the step (HNW II, IV.2).
What makes the life cheap is the evaluation: the multi-rate scheme of orchestrator.cycles.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

#: Safety factor and PI exponents of the step controller (HNW II, IV.2 eq. (2.43c), k = 2).
SAFETY = 0.9
ALPHA = 0.7 / 2
BETA = 0.4 / 2
FAC_MIN, FAC_MAX = 0.2, 2.0


@dataclass
class Rate:
    """r(p) of every wheel: the profile's rate of change per cycle (m per cycle at the profile
    points) and whatever the evaluation wants kept with it (``info``)."""

    dp: dict[str, np.ndarray]
    info: object = None


@dataclass
class Accepted:
    """One accepted step: from n to n + h, the profile change of each wheel, the error estimate,
    the rejected tries before it, and the evaluations (k1 at n, k2 at the predictor)."""

    n: float
    h: float
    change: dict[str, np.ndarray]
    error: float
    rejected: int
    k1: Rate
    k2: Rate | None
    weights: tuple[float, float]  # the share of h carried by k1 and k2 (Euler: 1, 0; Heun, RKC: 1/2, 1/2)
    stages: int = 1               # evaluations of the step besides k1 (Euler 0, Heun 1, RKC s)
    after: Controller | None = None  # where the integration stands after the step


@dataclass
class Controller:
    """Where an integration stands after an accepted step and what its step control carries to
    the next: enough to go on from it exactly (``evolve(start=...)``, a resumed life)."""

    n: float = 0.0        # real cycles reached
    h: float = math.nan   # the next step, real cycles (before it is cut to the end)
    error: float = math.nan  # adaptive: the step's error estimate, the PI controller's est_prev
    rho: float = 0.0      # rkc: the estimate of dr/dp's spectral radius (0: none yet)


def _add(p: dict[str, np.ndarray], dp: dict[str, np.ndarray], h: float) -> dict[str, np.ndarray]:
    return {w: p[w] + h * dp[w] for w in p}


def _norm(a: dict[str, np.ndarray], b: dict[str, np.ndarray]) -> float:
    return max(float(np.max(np.abs(a[w] - b[w]))) for w in a)


def evolve(rate: Callable[[dict[str, np.ndarray], float, int], Rate], p0: dict[str, np.ndarray], end: float, *,
           scheme: str, step: float, tolerance: float = 0.0, max_step: float = math.inf, update: bool = True,
           on_step: Callable[[Accepted, dict[str, np.ndarray]], None] | None = None,
           should_stop: Callable[[], str] | None = None,
           start: Controller | None = None) -> tuple[dict[str, np.ndarray], float, str]:
    """Integrate dp/dn = rate(p, n, stage) from n = 0 to ``end`` real cycles (stage 1: the
    step's first evaluation, at its start; 2: the predictor's).  ``start``: go on from an
    accepted step's ``after`` instead, ``p0`` the profile after that step.

    ``update`` false: the profile the rate sees stays ``p0`` (the paper's variant without
    profile update: the wear accumulates, the contact stays on the start profile), so every step is
    exact and the adaptive one grows to ``max_step``.  ``on_step(accepted, p)`` sees each
    accepted step and the profile after it.  Returns the last profile, the cycles reached and
    why it stopped ("" at ``end``, else ``should_stop``'s reason).
    """
    start = start or Controller(0.0, float(step), tolerance)
    if scheme == "rkc":
        return _rkc(rate, p0, end, start=start, tolerance=tolerance, max_step=max_step, update=update, on_step=on_step,
                    should_stop=should_stop)
    if scheme not in ("fixed", "adaptive"):
        raise ValueError(f"scheme = {scheme!r}: fixed, adaptive or rkc")
    p = {w: np.array(v, dtype=float) for w, v in p0.items()}
    n, h = start.n, start.h
    est_prev = start.error
    rejected = 0
    while n < end * (1.0 - 1e-12):
        reason = should_stop() if should_stop else ""
        if reason:
            return p, n, reason
        h = min(h, end - n)
        k1 = rate(p, n, 1)
        if scheme == "fixed":
            acc = Accepted(n, h, {w: h * k1.dp[w] for w in p}, math.nan, 0, k1, None, (1.0, 0.0))
        else:
            while True:
                k2 = rate(_add(p, k1.dp, h) if update else p, n + h, 2)
                est = 0.5 * h * _norm(k2.dp, k1.dp)
                if est <= tolerance or h <= 1.0:
                    break
                rejected += 1
                h = max(1.0, h * max(FAC_MIN, SAFETY * (tolerance / est) ** 0.5))
            acc = Accepted(n, h, {w: 0.5 * h * (k1.dp[w] + k2.dp[w]) for w in p}, est, rejected, k1, k2, (0.5, 0.5))
            rejected = 0
        if update:
            p = {w: p[w] + acc.change[w] for w in p}
        n += h
        if scheme == "adaptive":
            est = max(acc.error, 1e-300)
            fac = SAFETY * (tolerance / est) ** ALPHA * (est_prev / tolerance) ** BETA
            est_prev = est
            h = min(max_step, max(1.0, h * min(FAC_MAX, max(FAC_MIN, fac))))
        acc.after = Controller(n, h, est_prev)
        if on_step is not None:
            on_step(acc, p)
    return p, n, ""


#: RKC's damping (Sommeijer et al. 1997: epsilon = 2/13) and its stability bound per stage^2.
RKC_DAMPING = 2.0 / 13.0
RKC_BETA = 0.65
RKC_MAX_STAGES = 60


def rkc_coefficients(s: int) -> tuple[np.ndarray, ...]:
    """mu, nu, mu~, gamma~ of the damped RKC method with s >= 2 stages (Sommeijer, Shampine
    and Verwer 1997, eqs. (2.4)-(2.6)), from the Chebyshev polynomials T_j at w0 = 1 + eps/s^2
    and their first two derivatives; index j = 0 .. s (unused entries 0)."""
    w0 = 1.0 + RKC_DAMPING / s**2
    T, dT, ddT = np.zeros(s + 1), np.zeros(s + 1), np.zeros(s + 1)
    T[0], T[1], dT[1] = 1.0, w0, 1.0
    for j in range(2, s + 1):
        T[j] = 2 * w0 * T[j - 1] - T[j - 2]
        dT[j] = 2 * T[j - 1] + 2 * w0 * dT[j - 1] - dT[j - 2]
        ddT[j] = 4 * dT[j - 1] + 2 * w0 * ddT[j - 1] - ddT[j - 2]
    w1 = dT[s] / ddT[s]
    b = np.zeros(s + 1)
    b[2:] = ddT[2:] / dT[2:] ** 2
    b[0] = b[1] = b[2]
    mu, nu, mut, gat = np.zeros(s + 1), np.zeros(s + 1), np.zeros(s + 1), np.zeros(s + 1)
    mut[1] = b[1] * w1
    for j in range(2, s + 1):
        mu[j] = 2 * b[j] * w0 / b[j - 1]
        nu[j] = -b[j] / b[j - 2]
        mut[j] = 2 * b[j] * w1 / b[j - 1]
        gat[j] = -(1.0 - b[j - 1] * T[j - 1]) * mut[j]
    return mu, nu, mut, gat


def rkc_bound(s: int) -> float:
    """The damped RKC's real stability bound beta(s) = (1 + w0) / w1 (about 0.65 s^2)."""
    w0 = 1.0 + RKC_DAMPING / s**2
    T, dT, ddT = [1.0, w0], [0.0, 1.0], [0.0, 0.0]
    for j in range(2, s + 1):
        T.append(2 * w0 * T[-1] - T[-2])
        dT.append(2 * T[-2] + 2 * w0 * dT[-1] - dT[-2])
        ddT.append(4 * dT[-2] + 2 * w0 * ddT[-1] - ddT[-2])
    return (1.0 + w0) * ddT[s] / dT[s]


def _rkc(rate, p0, end, *, start, tolerance, max_step, update, on_step, should_stop):
    """The ``rkc`` scheme: damped RKC with its own error estimate and step control (module
    docstring); ``update`` false: the rate is frozen on ``p0`` and one stage per step is exact."""
    p = {w: np.array(v, dtype=float) for w, v in p0.items()}
    n, h = start.n, start.h
    rho = start.rho
    rejected = 0
    while n < end * (1.0 - 1e-12):
        reason = should_stop() if should_stop else ""
        if reason:
            return p, n, reason
        h = min(h, end - n)
        f0 = rate(p, n, 1)
        if not update:
            acc = Accepted(n, h, {w: h * f0.dp[w] for w in p}, 0.0, 0, f0, None, (1.0, 0.0))
            n += h
            h = min(max_step, 2.0 * h)
            acc.after = Controller(n, h, rho=rho)
            if on_step is not None:
                on_step(acc, p)
            continue
        if rho == 0.0:  # a first estimate of the spectral radius: one difference along r itself
            v = max(_norm(f0.dp, {w: 0.0 * f0.dp[w] for w in p}), 1e-300)
            probe = rate(_add(p, f0.dp, tolerance / v), n, 2)
            rho = 1.2 * _norm(probe.dp, f0.dp) / tolerance
        while True:
            s = int(min(RKC_MAX_STAGES, max(2, math.ceil(math.sqrt(h * rho / RKC_BETA)))))
            if h * rho > rkc_bound(s):  # even the largest s cannot take this step
                h = rkc_bound(s) / rho
            mu, nu, mut, gat = rkc_coefficients(s)
            y_prev2 = p
            y_prev = _add(p, f0.dp, mut[1] * h)
            seen = 0.0
            last = (p, f0.dp)  # the last point evaluated: its differences bound rho from below
            for j in range(2, s + 1):
                fj = rate(y_prev, n + h, 2)
                seen = max(seen, _norm(fj.dp, last[1]) / max(_norm(y_prev, last[0]), 1e-300))
                last = (y_prev, fj.dp)
                y = {w: (1.0 - mu[j] - nu[j]) * p[w] + mu[j] * y_prev[w] + nu[j] * y_prev2[w]
                     + mut[j] * h * fj.dp[w] + gat[j] * h * f0.dp[w] for w in p}
                y_prev2, y_prev = y_prev, y
            f1 = rate(y_prev, n + h, 2)
            seen = max(seen, _norm(f1.dp, last[1]) / max(_norm(y_prev, last[0]), 1e-300))
            est = max(float(np.max(np.abs(12.0 * (p[w] - y_prev[w]) + 6.0 * h * (f0.dp[w] + f1.dp[w])))) / 15.0 for w in p)
            rho = max(0.5 * rho, 1.2 * seen)  # a lower bound: taken 1.2 times; down slowly, up at once
            if est <= tolerance or h <= 1.0:
                break
            rejected += 1
            h = max(1.0, h * max(0.1, 0.8 * (tolerance / est) ** (1.0 / 3.0)))
        acc = Accepted(n, h, {w: y_prev[w] - p[w] for w in p}, est, rejected, f0, f1, (0.5, 0.5))
        acc.stages = s
        rejected = 0
        p = y_prev
        n += h
        h = min(max_step, max(1.0, h * min(10.0, max(0.1, 0.8 * (tolerance / max(est, 1e-300)) ** (1.0 / 3.0)))))
        acc.after = Controller(n, h, rho=rho)
        if on_step is not None:
            on_step(acc, p)
    return p, n, ""


def roll_sum(grid: np.ndarray, shift: float, count: float, phase: float) -> np.ndarray:
    """Sum over j = 0 .. count - 1 of ``grid`` shifted round the circumference (axis 0) by
    phase + j shift cells: the wear of ``count`` repeats of a cycle whose wheel advances
    ``shift`` cells per cycle, the first starting ``phase`` cells on (DESIGN 10.2).  By the Fourier
    shift theorem: each circumferential harmonic k times z^phase (1 - z^count) / (1 - z),
    z = exp(-2 pi i k shift / n_x); exact for whole counts, smooth in between."""
    n_x = grid.shape[0]
    spectrum = np.fft.rfft(grid, axis=0)
    k = np.arange(spectrum.shape[0])
    angle = -2.0 * np.pi * k * shift / n_x
    z = np.exp(1j * angle)
    with np.errstate(invalid="ignore", divide="ignore"):  # z^count as exp(i count angle): no branch cut
        series = np.where(np.abs(1.0 - z) < 1e-12, count, (1.0 - np.exp(1j * count * angle)) / (1.0 - z))
    spectrum *= (np.exp(-2j * np.pi * k * phase / n_x) * series)[:, None]
    return np.fft.irfft(spectrum, n=n_x, axis=0)


__all__ = ["evolve", "Rate", "Accepted", "Controller", "roll_sum"]
