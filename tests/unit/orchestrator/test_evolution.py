"""The wear-evolution integrator (orchestrator.evolution) against analytic solutions of linear
ODEs, and the cycle jump's circumferential sum against a brute-force sum of shifted grids."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orchestrator.evolution import Rate, evolve, roll_sum


def linear(lam: float, target: float, calls: list | None = None):
    """dp/dn = -lam (p - target): p(n) = target (1 - exp(-lam n)) from p = 0."""
    def rate(p, n, stage):
        if calls is not None:
            calls.append(stage)
        return Rate({"w": -lam * (p["w"] - target)})
    return rate


def exact(lam, target, n):
    return target * (1.0 - math.exp(-lam * n))


def run(rate, end, **kw):
    steps = []
    p, n, why = evolve(rate, {"w": np.zeros(1)}, end, on_step=lambda a, q: steps.append(a), **kw)
    return float(p["w"][0]), n, why, steps


def test_fixed_euler_is_first_order():
    lam, target, end = 1e-3, 1e-3, 2000.0
    errors = [abs(run(linear(lam, target), end, scheme="fixed", step=h)[0] - exact(lam, target, end)) for h in (100, 50, 25)]
    assert errors[0] / errors[1] == pytest.approx(2.0, rel=0.1)
    assert errors[1] / errors[2] == pytest.approx(2.0, rel=0.1)


def test_fixed_euler_beyond_its_stability_limit_runs_away():
    """Explicit Euler on dp/dn = -lam p: |1 - lam h| > 1 beyond h = 2 / lam (the paper's N)."""
    lam = 1e-2
    bounded = run(linear(lam, 1e-3), 4000.0, scheme="fixed", step=150.0)[0]
    away = run(linear(lam, 1e-3), 4000.0, scheme="fixed", step=250.0)[0]
    assert abs(bounded - 1e-3) < 1e-6
    assert abs(away - 1e-3) > 100 * 1e-3  # |1 - lam h|^16 = 1.5^16 times the start's distance


def test_adaptive_error_follows_the_tolerance():
    """Global error of the Heun-Euler pair shrinks with the tolerance (order 2: about tol^(1/2)
    per halving of the steps) and stays within a few times the tolerance here."""
    lam, target, end = 5e-4, 1e-3, 10000.0
    errs = []
    for tol in (1e-7, 1e-8, 1e-9):
        p, n, why, steps = run(linear(lam, target), end, scheme="adaptive", step=10.0, tolerance=tol, max_step=1e5)
        assert n == pytest.approx(end) and why == ""
        errs.append(abs(p - exact(lam, target, end)))
        assert errs[-1] < 20 * tol
    assert errs[0] > errs[1] > errs[2]


def test_adaptive_on_a_stiff_problem_stays_near_the_stability_limit():
    """Where the stiffness, not the accuracy, bounds the step, the controlled explicit step
    settles about the stability limit 2 / lam (HNW II, IV.2) and the solution stays bounded."""
    lam, target = 1e-1, 1e-3
    p, n, why, steps = run(linear(lam, target), 5000.0, scheme="adaptive", step=1.0, tolerance=1e-9, max_step=1e4)
    assert abs(p - target) < 1e-8
    late = [a.h for a in steps if a.n > 2000.0]
    assert 0.2 * 2.0 / lam < np.median(late) < 2.5 * 2.0 / lam


def test_rejected_steps_are_retried_smaller():
    lam, target = 1e-2, 1e-3
    p, n, why, steps = run(linear(lam, target), 2000.0, scheme="adaptive", step=1000.0, tolerance=1e-7, max_step=1e4)
    assert steps[0].rejected >= 1 and steps[0].h < 1000.0
    assert steps[0].error <= 1e-7


def test_without_update_the_rate_is_frozen_and_steps_grow():
    calls: list = []
    p, n, why, steps = run(linear(1e-2, 1e-3, calls), 50000.0, scheme="adaptive", step=100.0, tolerance=1e-9,
                           max_step=5000.0, update=False)
    assert p == 0.0  # the profile the rate sees stays the new wheel's
    worn = sum(float(a.change["w"][0]) for a in steps)
    assert worn == pytest.approx(1e-2 * 1e-3 * 50000.0, rel=1e-12)  # 50000 cycles at the rate on the new wheel
    assert max(a.h for a in steps) == 5000.0


def test_should_stop_ends_the_run_with_its_reason():
    count = [0]

    def stop():
        count[0] += 1
        return "enough" if count[0] > 3 else ""

    p, n, why = evolve(linear(1e-3, 1e-3), {"w": np.zeros(1)}, 1e5, scheme="fixed", step=10.0, should_stop=stop)
    assert why == "enough" and n == pytest.approx(30.0)


@pytest.mark.parametrize("scheme, update", [("fixed", True), ("adaptive", True), ("adaptive", False), ("rkc", True),
                                            ("rkc", False)])
def test_going_on_from_an_accepted_step_repeats_the_rest_exactly(scheme, update):
    """``start=`` an accepted step's ``after`` (its n, next step, the PI controller's error
    estimate, RKC's spectral radius), from the profile after it: the same evaluations, steps and
    profiles after it, bit for bit (a resumed life, orchestrator.life)."""
    kw = dict(scheme=scheme, step=7.0, tolerance=2e-6, max_step=800.0, update=update)
    calls: list = []
    whole = []
    evolve(linear(3e-3, 1e-3, calls), {"w": np.zeros(1)}, 3000.0,
           on_step=lambda a, q: whole.append((a, q["w"].copy(), len(calls))), **kw)
    assert len(whole) > 6 and (scheme == "fixed" or len({a.h for a, *_ in whole}) > 3)  # the controller at work
    for k in (1, len(whole) // 2, len(whole) - 1):
        a, q, made = whole[k - 1]
        again: list = []
        rest = []
        evolve(linear(3e-3, 1e-3, again), {"w": q}, 3000.0, on_step=lambda a, q: rest.append((a, q["w"].copy())),
               start=a.after, **kw)
        assert again == calls[made:]
        assert [(b.n, b.h, b.error, b.rejected, b.after) for b, _ in rest] == \
               [(b.n, b.h, b.error, b.rejected, b.after) for b, *_ in whole[k:]]
        assert all(np.array_equal(x, y) for (_, x), (_, y, _) in zip(rest, whole[k:]))


def test_unknown_scheme_is_refused():
    with pytest.raises(ValueError, match="scheme"):
        evolve(linear(1.0, 1.0), {"w": np.zeros(1)}, 10.0, scheme="paper", step=1.0)


@pytest.mark.parametrize("shift, phase", [(3.0, 0.0), (7.0, 5.0), (-2.0, 11.0)])
def test_roll_sum_equals_the_brute_force_sum_of_shifted_grids(shift, phase):
    rng = np.random.default_rng(4)
    grid = rng.random((64, 5))
    count = 9
    brute = sum(np.roll(grid, int(phase + j * shift), axis=0) for j in range(count))
    np.testing.assert_allclose(roll_sum(grid, shift, count, phase), brute, atol=1e-12)


def test_roll_sum_keeps_the_volume_for_any_shift():
    grid = np.zeros((100, 3))
    grid[10, 1] = 1.0
    total = roll_sum(grid, 2.37, 41.0, 0.6)
    assert total.sum() == pytest.approx(41.0, rel=1e-12)
    # a wheel that comes back to the same angle every cycle wears the same cells every time
    same = roll_sum(grid, 0.0, 41.0, 0.0)
    assert same[10, 1] == pytest.approx(41.0) and same.sum() == pytest.approx(41.0)


# ---- rkc: the damped second-order Runge-Kutta-Chebyshev method ---------------------------------


def _rkc_amplification(s: int, z: float) -> float:
    """R(z) of one RKC step on dy/dn = lam y, z = h lam, from the recurrence itself (eq. 2.4 of
    Sommeijer, Shampine and Verwer 1997), written out for the scalar case."""
    from orchestrator.evolution import rkc_coefficients

    mu, nu, mut, gat = rkc_coefficients(s)
    y0 = 1.0
    y_prev2, y_prev = y0, y0 + mut[1] * z * y0
    for j in range(2, s + 1):
        y = (1 - mu[j] - nu[j]) * y0 + mu[j] * y_prev + nu[j] * y_prev2 + mut[j] * z * y_prev + gat[j] * z * y0
        y_prev2, y_prev = y_prev, y
    return y_prev


@pytest.mark.parametrize("s", [2, 5, 10, 25])
def test_rkc_is_stable_up_to_its_bound_and_second_order(s):
    from orchestrator.evolution import rkc_bound

    beta = rkc_bound(s)
    assert beta == pytest.approx(2.0 / 3.0 * (s * s - 1) * (1 - 2.0 / 15.0 * 2.0 / 13.0), rel=0.02)  # Verwer et al.
    zs = np.linspace(-beta, 0.0, 400)
    assert max(abs(_rkc_amplification(s, z)) for z in zs) <= 1.0 + 1e-9
    assert abs(_rkc_amplification(s, -1.5 * beta)) > 1.0  # past the bound the Chebyshev polynomial grows
    for z in (1e-2, -1e-2):  # R(z) = exp(z) + O(z^3): second order
        assert abs(_rkc_amplification(s, z) - math.exp(z)) < 0.2 * abs(z) ** 3


def test_rkc_steps_far_beyond_eulers_limit_on_a_stiff_problem():
    """dp/dn = -lam (p - target) with lam = 0.1 (Euler stable below 20 cycles): RKC takes steps of
    hundreds of cycles with more stages and lands on the solution."""
    lam, target = 1e-1, 1e-3
    p, n, why, steps = run(linear(lam, target), 5000.0, scheme="rkc", step=1.0, tolerance=1e-9, max_step=1e4)
    assert abs(p - target) < 1e-9
    assert max(a.h for a in steps) > 20 * 2.0 / lam
    assert all(a.h * lam <= __import__("orchestrator.evolution", fromlist=["rkc_bound"]).rkc_bound(a.stages) * 1.0001
               for a in steps)


def test_rkc_error_follows_the_tolerance_on_a_smooth_problem():
    lam, target, end = 5e-4, 1e-3, 10000.0
    errs = [abs(run(linear(lam, target), end, scheme="rkc", step=10.0, tolerance=tol, max_step=1e5)[0]
                - exact(lam, target, end)) for tol in (1e-7, 1e-8, 1e-9)]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 1e-8
