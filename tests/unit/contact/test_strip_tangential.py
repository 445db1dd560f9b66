"""Strip-exact tangential contact (components.contact.strip_tangential, its C twin
components/native/strip_tangential.c) against a brute-force FASTSIM written here.

Oracle: Kalker's FASTSIM march (Kalker 1982) on the same strip patch, elements evaluated at
their centres, 400 lateral strips (the Hertz ellipse cut into 400 equal strips; a non-Hertzian
strip patch with each strip cut laterally into 25 sub-strips, so the spin's y-variation inside a
strip is resolved).  Along x the march is graded (elements of equal angle psi, x = xl cos psi)
and Richardson-extrapolated from 400 and 1600 elements: FASTSIM's friction power converges only
to first order in the element size (the slip at the zone edges), and a uniform 400 x 400 march
is itself low in friction power at small creepage (measured on the Hertz patch: at xi = 1e-4
69 % with the elliptic bound and 13 % with the parabolic, at 4e-4 11 % and 3.3 %, at 1.6e-3 and
above 1.5 % or less) while its forces are within 0.05 %.
"""

from __future__ import annotations

import ctypes
import functools
import math
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from components.contact.fastsim import flexibilities
from components.contact.kalker import kalker_coefficients
from components.contact.strip_tangential import STRIPS_PER_PATCH, strip_tangential

NATIVE = Path(__file__).resolve().parents[3] / "components" / "native"

A, B, N, G, NU, MU = 0.008, 0.004, 82.0e3, 82.0e9, 0.28, 0.3
C11, C22, C23 = kalker_coefficients(A / B, NU)
L1, L2, L3 = flexibilities(A, B, G, C11, C22, C23)
#: Lateral strips of the model on the Hertz ellipse (Chebyshev widths, see hertz_strips).
MODEL_STRIPS = 16
ORACLE_STRIPS = 400
SUBSTRIPS = 25


def fastsim_march(y, w, xl, peak, elliptic, xi, eta, phi, n_elem, flex, normal_force=None):
    """FASTSIM on strips (vectorised over strips): march from the leading edge xl to -xl in
    elements of equal psi, trial p - rigid slip / L * dx, scaled back onto mu * pressure when
    above it; local slip L (p_trial - p) / dx.  The pressure is peak * shape(x / xl), scaled to
    the normal force when given (as fastsim.py)."""
    L1_, L2_, L3_ = flex
    y, w, xl, peak = (np.asarray(v, dtype=float) for v in (y, w, xl, peak))
    edges = np.cos(np.pi * np.arange(n_elem + 1) / n_elem)[:, None] * xl
    x_c = 0.5 * (edges[:-1] + edges[1:])
    dx = edges[:-1] - edges[1:]
    shape = np.maximum(1.0 - (x_c / xl) ** 2, 0.0)
    pressure = peak * (np.sqrt(shape) if elliptic else shape)
    if normal_force is not None:
        pressure *= normal_force / np.sum(pressure * dx * w)
    px, py, x_prev = np.zeros_like(y), np.zeros_like(y), xl.copy()
    Fx = Fy = Mz = 0.0
    work = np.zeros_like(y)
    rate_x = xi / L1_ - phi * y / L3_
    for k in range(n_elem):
        x = x_c[k]
        step = x_prev - x
        pxt = px - rate_x * step
        pyt = py - (eta / L2_ + phi * 0.5 * (x_prev + x) / L3_) * step
        bound = MU * pressure[k]
        magnitude = np.hypot(pxt, pyt)
        sliding = magnitude > bound
        scale = np.where(sliding, bound / np.where(magnitude > 0.0, magnitude, 1.0), 1.0)
        px, py = pxt * scale, pyt * scale
        slip = np.where(sliding, np.hypot(L1_ * (pxt - px), L2_ * (pyt - py)) / step, 0.0)
        area = dx[k] * w
        Fx += np.sum(px * area)
        Fy += np.sum(py * area)
        Mz += np.sum((x * py - y * px) * area)
        work += pressure[k] * slip * dx[k]
        x_prev = x
    return np.array([Fx, Fy, Mz, MU * np.sum(work * w)])


def converged_fastsim(y, w, xl, peak, elliptic, xi, eta, phi, flex=(L1, L2, L3), normal_force=None):
    """Fx, Fy, Mz, P_fric/|V| of FASTSIM, Richardson-extrapolated (first order) from 400 and
    1600 graded elements."""
    coarse = fastsim_march(y, w, xl, peak, elliptic, xi, eta, phi, 400, flex, normal_force)
    fine = fastsim_march(y, w, xl, peak, elliptic, xi, eta, phi, 1600, flex, normal_force)
    return fine + (fine - coarse) / 3.0


def hertz_strips(n):
    """n strips across the Hertz ellipse with Chebyshev widths (edges at -b cos(pi k / n)),
    peaks p0 sqrt(1 - y^2/b^2) and Kalker's parabola (2N/(pi a b))(1 - y^2/b^2), each rescaled
    so that the discrete normal force is N (issue 9's strip contract)."""
    theta = np.pi * np.arange(n + 1) / n
    edges = -B * np.cos(theta)
    y = -B * np.cos(0.5 * (theta[:-1] + theta[1:]))
    w = np.diff(edges)
    lateral = 1.0 - (y / B) ** 2
    xl = A * np.sqrt(lateral)
    p_peak = 3.0 * N / (2.0 * np.pi * A * B) * np.sqrt(lateral)
    q_peak = 2.0 * N / (np.pi * A * B) * lateral
    p_peak *= N / np.sum(0.5 * np.pi * p_peak * xl * w)
    q_peak *= N / np.sum(4.0 / 3.0 * q_peak * xl * w)
    return y, w, xl, p_peak, q_peak


@functools.lru_cache(maxsize=None)
def hertz_oracle(elliptic, xi, eta, phi):
    y = B * (-1.0 + (2.0 * np.arange(ORACLE_STRIPS) + 1.0) / ORACLE_STRIPS)
    w = np.full(ORACLE_STRIPS, 2.0 * B / ORACLE_STRIPS)
    lateral = 1.0 - (y / B) ** 2
    peak = np.sqrt(lateral) if elliptic else lateral
    return converged_fastsim(y, w, A * np.sqrt(lateral), peak, elliptic, xi, eta, phi, normal_force=N)


def model(strips, bound, xi, eta, phi, flex=(L1, L2, L3), speed=1.0, **kw):
    return strip_tangential(*strips, *flex, MU, xi, eta, phi, speed, bound, **kw)


def errors(result, reference):
    """Relative errors of (Fx, Fy) against |F|, Mz against max(|Mz|, |F| * 1 mm), P_fric."""
    F = math.hypot(reference[0], reference[1])
    return (abs(result.Fx - reference[0]) / F, abs(result.Fy - reference[1]) / F,
            abs(result.Mz - reference[2]) / max(abs(reference[2]), 1e-3 * F),
            abs(result.P_fric - reference[3]) / reference[3])


#: Creepages (xi, eta, phi [1/m]) from the linear range to full slip: longitudinal, lateral,
#: spin and combined.
HERTZ_CASES = [(1e-4, 0.0, 0.0), (4e-4, 0.0, 0.0), (1.6e-3, 0.0, 0.0), (6e-3, 0.0, 0.0), (3e-2, 0.0, 0.0),
               (0.0, 1e-4, 0.0), (0.0, 1.5e-3, 0.0), (0.0, 2e-2, 0.0),
               (0.0, 0.0, 0.1), (0.0, 0.0, 0.625), (0.0, 0.0, 3.0),
               (1e-3, 5e-4, 0.3), (0.0, -6.25e-4, 0.625), (2e-3, -1e-3, 2.0), (1e-2, 5e-3, -1.0)]


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("xi, eta, phi", HERTZ_CASES)
def test_hertz_patch_matches_converged_fastsim(bound, xi, eta, phi):
    """Forces within 1 % and friction power within 2 % of FASTSIM converged (issue 9), with 16
    Chebyshev strips across the ellipse."""
    reference = hertz_oracle(bound == "elliptic", xi, eta, phi)
    result = model(hertz_strips(MODEL_STRIPS), bound, xi, eta, phi)
    e_fx, e_fy, e_mz, e_p = errors(result, reference)
    assert max(e_fx, e_fy) < 0.01
    assert e_p < 0.02
    assert e_mz < 0.02


def two_lobed_strips():
    """A worn tread's two-lobed patch: 16 strips of 0.75 mm over 12 mm, half-lengths and peaks
    of two bumps of unequal size with a waist between them."""
    y = -6e-3 + 0.75e-3 * (np.arange(16) + 0.5)
    w = np.full(16, 0.75e-3)
    lobes = np.exp(-(((y + 2.8e-3) / 1.9e-3) ** 2)) + 0.7 * np.exp(-(((y - 3.0e-3) / 1.6e-3) ** 2))
    xl = 7e-3 * np.sqrt(np.maximum(lobes, 0.02))
    p_peak = 1.1e9 * np.sqrt(np.maximum(lobes, 0.02))
    return normalised(y, w, xl, p_peak)


def flat_topped_strips():
    """A conformal (flat-topped) patch: 14 strips of 1 mm, constant half-length over the middle
    and rounded ends, pressure peaking off-centre."""
    y = -7e-3 + 1e-3 * (np.arange(14) + 0.5)
    w = np.full(14, 1e-3)
    u = np.abs(y) / 7e-3
    xl = 5e-3 * np.sqrt(np.clip(1.0 - u ** 6, 0.05, None))
    p_peak = 0.8e9 * (1.0 + 0.3 * y / 7e-3) * np.sqrt(np.clip(1.0 - u ** 4, 0.05, None))
    return normalised(y, w, xl, p_peak)


def normalised(y, w, xl, p_peak):
    """Strips carrying N, q_peak with each strip's parabolic load equal to its elliptic one."""
    p_peak = p_peak * N / np.sum(0.5 * np.pi * p_peak * xl * w)
    q_peak = 3.0 * np.pi / 8.0 * p_peak
    return y, w, xl, p_peak, q_peak


def equivalent_flexibilities(strips):
    """L1, L2, L3 of the equivalent ellipse: a = max xl, pi a b = the strip area."""
    y, w, xl, _, _ = strips
    a = float(np.max(xl))
    b = float(np.sum(2.0 * xl * w)) / (math.pi * a)
    return flexibilities(a, b, G, *kalker_coefficients(a / b, NU))


NON_HERTZ_CASES = [(4e-4, 0.0, 0.0), (3e-3, 0.0, 0.0), (0.0, 1e-3, 0.0), (0.0, 0.0, 0.625),
                   (1e-3, -6e-4, 0.8), (3e-2, 1e-2, 0.5)]


@functools.lru_cache(maxsize=None)
def non_hertz_oracle(shape, elliptic, xi, eta, phi):
    strips = PATCHES[shape]()
    y, w, xl, p_peak, q_peak = strips
    offsets = (np.arange(SUBSTRIPS) + 0.5) / SUBSTRIPS - 0.5
    sub_y = (y[:, None] + offsets[None, :] * w[:, None]).ravel()
    repeat = lambda v: np.repeat(v, SUBSTRIPS)  # noqa: E731
    return converged_fastsim(sub_y, repeat(w / SUBSTRIPS), repeat(xl), repeat(p_peak if elliptic else q_peak),
                             elliptic, xi, eta, phi, flex=equivalent_flexibilities(strips))


PATCHES = {"two-lobed": two_lobed_strips, "flat-topped": flat_topped_strips}


@pytest.mark.parametrize("shape", sorted(PATCHES))
@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("xi, eta, phi", NON_HERTZ_CASES)
def test_non_hertzian_strip_patch_matches_converged_fastsim(shape, bound, xi, eta, phi):
    strips = PATCHES[shape]()
    reference = non_hertz_oracle(shape, bound == "elliptic", xi, eta, phi)
    result = model(strips, bound, xi, eta, phi, flex=equivalent_flexibilities(strips))
    e_fx, e_fy, e_mz, e_p = errors(result, reference)
    assert max(e_fx, e_fy) < 0.01
    assert e_p < 0.02
    assert e_mz < 0.03


def test_spin_case_with_the_elliptic_bound_meets_kalkers_exact_solution():
    """a = 8, b = 4 mm, eta = -6.25e-4, spin 0.625 1/m: Kalker's exact solution (CONTACT) gives
    Fy = -14.94 kN and Mz = -48.21 N m; the elliptic bound within 3 % and 10 % (issue 9)."""
    result = model(hertz_strips(MODEL_STRIPS), "elliptic", 0.0, -6.25e-4, 0.625)
    assert result.Fy == pytest.approx(-14.94e3, rel=0.03)
    assert result.Mz == pytest.approx(-48.21, rel=0.10)


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, -1.0), (0.6, 0.8)])
def test_large_creepage_saturates_at_mu_n(bound, direction):
    strips = hertz_strips(MODEL_STRIPS)
    result = model(strips, bound, 2.0 * direction[0], 2.0 * direction[1], 0.0)
    assert math.hypot(result.Fx, result.Fy) == pytest.approx(MU * N, rel=1e-9 if bound == "parabolic" else 1e-6)
    # the force opposes the rigid slip divided by the flexibilities, (xi/L1, eta/L2)
    slip = np.array([direction[0] / L1, direction[1] / L2])
    slip /= np.linalg.norm(slip)
    assert (result.Fx * slip[0] + result.Fy * slip[1]) == pytest.approx(-MU * N, rel=1e-6)
    spinning = model(strips, bound, 2.0 * direction[0], 2.0 * direction[1], 0.5)
    # spin turns the sliding direction across the patch: |F| < mu N by ~5e-7 here; the stiff
    # slip zones (second order there) add up to 1e-4
    assert math.hypot(spinning.Fx, spinning.Fy) == pytest.approx(MU * N, rel=2e-4)
    assert math.hypot(spinning.Fx, spinning.Fy) < MU * N


def test_small_creepage_gives_kalkers_linear_theory():
    """Fx = -G c^2 C11 xi, Fy = -G c^2 C22 eta, Fy = -G c^3 C23 phi (Kalker 1990) within the
    lateral quadrature error of 16 Chebyshev strips (the strip integrals are exact)."""
    strips = hertz_strips(MODEL_STRIPS)
    c2 = A * B
    y = strips[0]
    quadrature = [abs(np.sum(strips[1] * (1 - (y / B) ** 2) ** (k / 2)) / (2 * B * exact) - 1)
                  for k, exact in ((2, 2.0 / 3.0), (3, 3.0 * np.pi / 16.0))]
    assert max(quadrature) < 5e-3
    for bound in ("elliptic", "parabolic"):
        assert model(strips, bound, 1e-8, 0.0, 0.0).Fx == pytest.approx(-G * c2 * C11 * 1e-8, rel=quadrature[0] * 1.01)
        assert model(strips, bound, 0.0, 1e-8, 0.0).Fy == pytest.approx(-G * c2 * C22 * 1e-8, rel=quadrature[0] * 1.01)
        spin = model(strips, bound, 0.0, 0.0, 1e-6)
        assert spin.Fy == pytest.approx(-G * c2 ** 1.5 * C23 * 1e-6, rel=quadrature[1] * 1.01 + 1e-6)


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("xi, eta, phi, speed", [(1e-3, 0.0, 0.0, 3.0), (2e-3, -1e-3, 0.8, -2.5), (0.0, -6.25e-4, 0.625, 1.0),
                                                 (-5e-2, 1e-3, 0.0, 4.0)])
def test_strip_power_sums_to_the_patch_friction_power(bound, xi, eta, phi, speed):
    """P_fric = mu |V| sum_j work_j w_j = sum_j vs_j traction_j w_j = v_slide integral |p| dA
    (to 1e-9): v_slide is the traction-weighted mean of the strips' sliding speeds."""
    strips = hertz_strips(MODEL_STRIPS)
    w = strips[1]
    result = model(strips, bound, xi, eta, phi, speed=speed)
    assert MU * abs(speed) * np.sum(result.strip_work * w) == pytest.approx(result.P_fric, rel=1e-9)
    assert np.sum(result.strip_vs * result.strip_traction * w) == pytest.approx(result.P_fric, rel=1e-9)
    assert np.sum(result.strip_traction * w) * result.v_slide == pytest.approx(result.P_fric, rel=1e-9)
    assert np.sum(result.strip_fx * w) == pytest.approx(result.Fx, rel=1e-9)
    assert np.array_equal(result.strip_y, strips[0]) and np.array_equal(result.strip_p, strips[3])


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
def test_mean_sliding_speed_stays_bounded_where_the_resultant_force_vanishes(bound):
    """v_slide is P_fric over integral |p| dA, so it lies between the strips' smallest and largest
    sliding speeds.  P_fric / |F_t| (the paper's form) equals it where the traction is parallel
    (pure longitudinal creep: |F_t| = integral |p| dA) and diverges where traction of opposite
    directions cancels: pure spin in large slip (Fx = 0 by symmetry, Fy a few % of the traction),
    what a worn tread's two-direction slip passes through for single 5 ms steps when the drive's
    force changes sign (there P_fric / |F_t| spiked to 0.2-1 m/s from 0.02)."""
    strips = hertz_strips(MODEL_STRIPS)
    w = strips[1]
    parallel = model(strips, bound, 2e-3, 0.0, 0.0, speed=4.0)
    assert parallel.v_slide == pytest.approx(parallel.P_fric / math.hypot(parallel.Fx, parallel.Fy), rel=1e-9)
    for xi, eta, phi in ((0.0, 0.0, 40.0), (0.0, 0.0, 400.0)):
        r = model(strips, bound, xi, eta, phi, speed=4.0)
        moving = r.strip_traction > 0.0
        assert r.P_fric > 0.0
        assert r.strip_vs[moving].min() * (1 - 1e-9) <= r.v_slide <= r.strip_vs[moving].max() * (1 + 1e-9)
        assert r.P_fric / math.hypot(r.Fx, r.Fy) > 2.0 * r.strip_vs.max()  # the paper's form: above every strip's speed


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("creepage", [1e-5, 1e-4, 1e-3, 5e-3, 0.1])
def test_friction_power_balances_the_creep_force_power(bound, creepage):
    """Pure longitudinal or lateral creepage: P_fric = -|V| (Fx xi + Fy eta) exactly in the
    continuous strip theory (per strip, L |g| integral B + L B_s^2 / 2 of the slip zone equals
    |g| L times the adhesion zone's and slip zone's traction; the stored elastic energy leaves
    at the trailing edge at zero traction), from the linear range to full slip.  A uniform
    400 x 400 FASTSIM misses this at small creepage (elliptic bound: 69 % at 1e-4)."""
    strips = hertz_strips(MODEL_STRIPS)
    for xi, eta in ((creepage, 0.0), (0.0, -creepage)):
        result = model(strips, bound, xi, eta, 0.0, speed=2.0)
        assert result.P_fric == pytest.approx(-2.0 * (result.Fx * xi + result.Fy * eta), rel=1e-9)


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("xi, eta, phi", [(0.0, -6.25e-4, 0.625), (2e-3, 1e-3, 2.0), (1e-3, 5e-4, 0.3), (0.0, 0.0, 3.0),
                                          (3e-4, 0.0, 0.1), (2e-2, 0.0, 0.5)])
def test_friction_power_balances_the_creep_power_with_spin_for_equal_flexibilities(bound, xi, eta, phi):
    """With L1 = L2 = L3 the slip s = L (g - dp/dxi) is parallel to p, so the dissipation is
    -|V| (Fx xi + Fy eta + Mz phi) exactly for any spin: a check on the direction equation,
    the re-adhesion and the zone bookkeeping (Magnus-Simpson error: 2e-3 at the default
    substeps, 1e-6 at 64)."""
    strips = hertz_strips(MODEL_STRIPS)
    flex = (L1, L1, L1)
    for substeps, tolerance in ((8, 2e-3), (64, 1e-6)):
        result = model(strips, bound, xi, eta, phi, flex=flex, speed=2.0, substeps=substeps)
        balance = -2.0 * (result.Fx * xi + result.Fy * eta + result.Mz * phi)
        assert result.P_fric == pytest.approx(balance, rel=tolerance)


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
def test_slip_zone_substeps_are_converged(bound):
    """The default substeps per slip zone against 128, from small creepage with a little spin to
    spin-dominated full slip: forces, moment and power within 2e-3."""
    strips = hertz_strips(12)
    for xi, eta, phi in [(0.0, -6.25e-4, 0.625), (2e-3, 1e-3, 2.0), (1e-3, 5e-4, 0.3), (5e-3, -3e-3, 1.0),
                         (0.0, 0.0, 3.0), (2e-2, 0.0, 0.5), (1e-4, 0.0, 0.05), (3e-4, 0.0, 0.1), (0.0, 1e-4, 0.1),
                         (0.0, 0.0, 0.05), (2e-4, 1e-4, 0.02)]:
        reference = model(strips, bound, xi, eta, phi, substeps=128)
        result = model(strips, bound, xi, eta, phi)
        assert max(errors(result, (reference.Fx, reference.Fy, reference.Mz, reference.P_fric))) < 2e-3


def test_travel_direction_keeps_fx_minus_f11_xi_and_flips_the_spin_coupling():
    strips = hertz_strips(MODEL_STRIPS)
    forward = model(strips, "elliptic", 4e-4, 2e-4, 0.0, speed=3.0)
    backward = model(strips, "elliptic", 4e-4, 2e-4, 0.0, speed=-3.0)
    assert (backward.Fx, backward.Fy) == pytest.approx((forward.Fx, forward.Fy), rel=1e-12)
    spin_f = model(strips, "parabolic", 0.0, 0.0, 0.5, speed=3.0)
    spin_b = model(strips, "parabolic", 0.0, 0.0, 0.5, speed=-3.0)
    assert spin_b.Fy == pytest.approx(-spin_f.Fy, rel=1e-9)
    assert spin_b.strip_work == pytest.approx(spin_f.strip_work[::-1], rel=1e-9)


def test_bad_input_is_rejected_with_every_problem_named():
    y, w, xl, p, q = hertz_strips(4)
    w = w.copy()
    w[2] = -1.0
    with pytest.raises(ValueError) as error:
        strip_tangential(y, w, xl, p, q, L1, -L2, L3, MU, float("nan"), 0.0, 0.0, 1.0, "hertzian")
    message = str(error.value)
    for part in ("w[2]", "L2", "xi", "bound"):
        assert part in message
    with pytest.raises(ValueError, match="STRIPS_PER_PATCH"):
        too_many = np.zeros(STRIPS_PER_PATCH + 1)
        strip_tangential(too_many, too_many, too_many, too_many, too_many, L1, L2, L3, MU, 0.0, 0.0, 0.0, 1.0, "elliptic")


# ---- the C twin ----------------------------------------------------------------------------

_D = ctypes.c_double
_PD = ctypes.POINTER(_D)


class CResult(ctypes.Structure):
    _fields_ = ([(name, _D) for name in ("Fx", "Fy", "Mz", "slip_fraction", "P_fric", "v_slide")]
                + [(name, _D * STRIPS_PER_PATCH) for name in ("work", "vs", "slip_length", "fx", "fy", "traction")]
                + [("traction_total", _D)])


@pytest.fixture(scope="module")
def native(tmp_path_factory):
    """strip_tangential.c compiled alone into a test-only shared library."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed")
    header = (NATIVE / "strip_tangential.h").read_text()
    assert f"#define STRIPS_PER_PATCH {STRIPS_PER_PATCH}\n" in header, "C and Python strip slots differ"
    lib_path = tmp_path_factory.mktemp("strip_tangential") / "libst.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra", "-Werror", "-shared", "-o", str(lib_path),
                    str(NATIVE / "strip_tangential.c"), "-lm"], check=True)
    lib = ctypes.CDLL(str(lib_path))
    lib.strip_tangential.argtypes = [ctypes.c_int] + [_PD] * 5 + [_D] * 8 + [ctypes.c_int, ctypes.c_int, ctypes.POINTER(CResult)]
    lib.strip_tangential.restype = ctypes.c_int
    return lib


def run_c(lib, strips, bound, xi, eta, phi, speed, flex=(L1, L2, L3), substeps=0):
    arrays = [(_D * len(strips[0]))(*np.asarray(v, dtype=float)) for v in strips]
    out = CResult()
    rc = lib.strip_tangential(len(strips[0]), *arrays, *flex, MU, xi, eta, phi, speed,
                              0 if bound == "elliptic" else 1, substeps, ctypes.byref(out))
    assert rc == 0
    return out


def test_c_equals_python(native):
    """Random creepages (with and without spin, both travel directions, both bounds) on the Hertz
    and the non-Hertzian strip patches: every output within 1e-9 (relative to its scale)."""
    rng = np.random.default_rng(9)
    patches = [(hertz_strips(12), (L1, L2, L3))] + [(f(), equivalent_flexibilities(f())) for f in PATCHES.values()]
    worst = 0.0
    for case in range(150):
        strips, flex = patches[case % len(patches)]
        xi, eta = rng.normal(0.0, 3e-3, 2) * rng.integers(0, 2, 2)
        phi = rng.normal(0.0, 1.0) * rng.integers(0, 2)
        speed = float(rng.choice([-2.0, 3.0]))
        for bound in ("elliptic", "parabolic"):
            py = model(strips, bound, xi, eta, phi, flex=flex, speed=speed)
            c = run_c(native, strips, bound, xi, eta, phi, speed, flex)
            force = max(math.hypot(py.Fx, py.Fy), 1e-300)
            pairs = [(py.Fx, c.Fx, force), (py.Fy, c.Fy, force), (py.Mz, c.Mz, force * 1e-3),
                     (py.P_fric, c.P_fric, max(py.P_fric, 1e-300)), (py.v_slide, c.v_slide, max(py.v_slide, 1e-300)),
                     (py.slip_fraction, c.slip_fraction, 1.0)]
            n = len(strips[0])
            for name, values in (("work", py.strip_work), ("vs", py.strip_vs), ("slip_length", py.strip_slip_length),
                                 ("fx", py.strip_fx), ("fy", py.strip_fy), ("traction", py.strip_traction)):
                scale = max(float(np.max(np.abs(values))), 1e-300)
                pairs += [(values[j], getattr(c, name)[j], scale) for j in range(n)]
                assert all(getattr(c, name)[j] == 0.0 for j in range(n, STRIPS_PER_PATCH))
            worst = max(worst, max(abs(a - b) / s for a, b, s in pairs))
    assert worst < 1e-9


def test_c_rejects_bad_strip_counts_and_bounds(native):
    strips = hertz_strips(4)
    arrays = [(_D * 4)(*v) for v in strips]
    out = CResult()
    for n, bound in ((0, 0), (STRIPS_PER_PATCH + 1, 0), (4, 2)):
        assert native.strip_tangential(n, *arrays, L1, L2, L3, MU, 1e-3, 0.0, 0.0, 1.0, bound, 0, ctypes.byref(out)) == -1
        assert out.Fx == 0.0 and out.P_fric == 0.0


def central_jacobian(strips, flex, bound, xi, eta, phi, speed, h=1e-7):
    """d(Fx, Fy, Mz)/d(xi, eta) by central differences of strip_tangential (step h, an oracle
    written here): truncation (h / xi_sat)^2 ~ 1e-9 with the full-slip creepage xi_sat ~ 3e-3."""
    def forces(dx, de):
        r = model(strips, bound, xi + dx, eta + de, phi, flex=flex, speed=speed)
        return np.array([r.Fx, r.Fy, r.Mz])
    return np.column_stack([(forces(h, 0.0) - forces(-h, 0.0)) / (2.0 * h), (forces(0.0, h) - forces(0.0, -h)) / (2.0 * h)])


#: (xi, eta, phi 1/m, speed m/s): adhesion, partial slip, combined, with small (crane) and large
#: spin, both travel directions, deep slip with spin.
JACOBIAN_STATES = [(1e-5, 0.0, 0.0, 3.0), (1e-3, -5e-4, 0.0, 3.0), (-2e-3, 0.0, 0.0, -2.0), (1e-5, 0.0, 0.01, 1.0),
                   (3e-4, 0.0, 0.1, 3.0), (-6e-4, -6.25e-4, 0.625, -2.0), (2e-3, 1e-3, 0.3, 1.0), (2e-2, 0.0, 0.05, 2.0)]


@pytest.mark.parametrize("bound", ["elliptic", "parabolic"])
@pytest.mark.parametrize("state", JACOBIAN_STATES)
@pytest.mark.parametrize("shape", ["hertz", *PATCHES])
def test_jacobian_is_the_derivative_of_the_solution(shape, state, bound):
    """strip_tangential(jacobian=True) against its own central differences: within 1e-6 of the
    largest force entry (Mz's row scaled by 1 cm), on the Hertz and the non-Hertzian patches, in
    adhesion, partial slip and deep slip, with and without spin."""
    strips, flex = ((hertz_strips(12), (L1, L2, L3)) if shape == "hertz"
                    else (PATCHES[shape](), equivalent_flexibilities(PATCHES[shape]())))
    xi, eta, phi, speed = state
    got = model(strips, bound, xi, eta, phi, flex=flex, speed=speed, jacobian=True).jacobian
    expected = central_jacobian(strips, flex, bound, xi, eta, phi, speed)
    scale = float(np.max(np.abs(expected[:2])))
    np.testing.assert_allclose(got[:2], expected[:2], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(got[2], expected[2], rtol=0, atol=1e-6 * scale * 0.01)


@pytest.mark.parametrize("direction", [0.0, 0.7, 0.5 * math.pi, 2.5])
def test_jacobian_in_full_slip_is_mu_n_across_the_slip_direction(direction):
    """The parabolic bound beyond every strip's full-slip creepage (r >= 2, no spin): the whole
    patch slides along g = -(xi / L1, eta / L2), F = mu N g / |g| exactly (Kalker 1982), so
    dF/d(xi, eta) = mu N (I - e e^T) / |g| diag(-1/L1, -1/L2): nothing along the slip, the
    friction force's turning across it."""
    strips = hertz_strips(12)
    xi, eta = 0.05 * math.cos(direction), 0.05 * math.sin(direction)
    r = model(strips, "parabolic", xi, eta, 0.0, jacobian=True)
    g = -np.array([xi / L1, eta / L2])
    g_abs = float(np.hypot(*g))
    e = g / g_abs
    np.testing.assert_allclose([r.Fx, r.Fy], MU * N * e, rtol=1e-12)
    expected = MU * N * (np.eye(2) - np.outer(e, e)) / g_abs @ np.diag([-1.0 / L1, -1.0 / L2])
    np.testing.assert_allclose(r.jacobian[:2], expected, rtol=0, atol=1e-12 * MU * N / (g_abs * L1))
    assert abs(e @ r.jacobian[:2] @ np.array([-L1 * g[0], -L2 * g[1]])) < 1e-9 * MU * N


def test_jacobian_at_zero_creepage_is_linear_theory():
    """At xi = eta = phi = 0 every strip adheres whole: dFx/dxi = -sum 2 xl^2 w / L1 (Kalker's
    linear theory of the simplified model, Kalker 1982), dFy/deta likewise with L2."""
    y, w, xl, p, q = hertz_strips(12)
    for bound in ("elliptic", "parabolic"):
        J = model((y, w, xl, p, q), bound, 0.0, 0.0, 0.0, jacobian=True).jacobian
        stiffness = float(np.sum(2.0 * xl * xl * w))
        np.testing.assert_allclose(J[:2], -np.diag([stiffness / L1, stiffness / L2]), rtol=1e-12)
        assert J[2, 0] == pytest.approx(float(np.sum(2.0 * xl * xl * w * y)) / L1, abs=1e-9 * stiffness / L1 * B)


def test_c_jacobian_equals_python(native):
    """strip_tangential_jacobian (C) against the Python's forward mode on the random cases of
    test_c_equals_python: within 1e-9 of the largest force entry; the forces are those of
    strip_tangential."""
    native.strip_tangential_jacobian.argtypes = native.strip_tangential.argtypes + [_PD]
    native.strip_tangential_jacobian.restype = ctypes.c_int
    rng = np.random.default_rng(19)
    patches = [(hertz_strips(12), (L1, L2, L3))] + [(f(), equivalent_flexibilities(f())) for f in PATCHES.values()]
    worst = 0.0
    for case in range(120):
        strips, flex = patches[case % len(patches)]
        xi, eta = rng.normal(0.0, 3e-3, 2) * rng.integers(0, 2, 2)
        phi = rng.normal(0.0, 1.0) * rng.integers(0, 2)
        speed = float(rng.choice([-2.0, 3.0]))
        for bound in ("elliptic", "parabolic"):
            py = model(strips, bound, xi, eta, phi, flex=flex, speed=speed, jacobian=True)
            arrays = [(_D * len(strips[0]))(*np.asarray(v, dtype=float)) for v in strips]
            out, J = CResult(), (_D * 6)()
            assert native.strip_tangential_jacobian(len(strips[0]), *arrays, *flex, MU, xi, eta, phi, speed,
                                                    0 if bound == "elliptic" else 1, 0, ctypes.byref(out), J) == 0
            c = np.array(J[:]).reshape(3, 2)
            scale = float(np.max(np.abs(py.jacobian[:2])))
            assert (out.Fx, out.Fy, out.Mz) == (py.Fx, py.Fy, py.Mz) or math.hypot(out.Fx - py.Fx, out.Fy - py.Fy) < 1e-12 * math.hypot(py.Fx, py.Fy)
            worst = max(worst, float(np.max(np.abs(c[:2] - py.jacobian[:2]))) / scale,
                        float(np.max(np.abs(c[2] - py.jacobian[2]))) / (0.01 * scale))
    assert worst < 1e-9
