"""Kik-Piotrowski normal contact (components.contact.normal) against Hertz, against an elastic
half-space solver written for these tests only, and its C twin against the Python.

The oracle: Boussinesq influence coefficients of uniformly loaded square cells (Love 1929; Johnson,
"Contact Mechanics", eq. 3.25) on a 0.2 mm grid over the candidate region, solved with the
non-negativity condition and the total load enforced by Polonsky and Keer's conjugate gradient
(Wear 231, 1999) with FFT convolution.  Same sampled gap as the model, in the tread frame (the
cases lie on the R300 crown, where cos(gamma) > 0.998).
"""

import ctypes
import functools
import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from scipy import ndimage
from scipy.integrate import quad
from scipy.signal import fftconvolve

from components.contact import hertz, normal
from components.contact.geometry import WheelProfile

E, NU, N68 = 2.1e11, 0.3, 68.0e3
E_STAR = hertz.effective_modulus(E, NU)
R0, WIDTH, OFFSET = 0.25, 0.060, 0.030
Y_T = np.linspace(0.0, WIDTH, 61)
NATIVE = Path(__file__).resolve().parents[3] / "components" / "native"


def groove(radius: float, depth: float, centre: float = 0.030) -> np.ndarray:
    """Radius loss of a circular worn groove (radius, depth in m) around tread position centre."""
    return np.maximum(0.0, depth - (radius - np.sqrt(np.maximum(radius**2 - (Y_T - centre) ** 2, 0.0))))


#: A tread after a few worn-profile updates of the paper study: a 0.44 mm groove with a sharp
#: shoulder at 19-20 mm (test_equivalent_curvature.WORN).
WORN = np.zeros(61)
WORN[15:46] = 1e-3 * np.array([0.0, 0.0, 0.01, 0.02, 0.03, 0.09, 0.19, 0.3, 0.39, 0.42, 0.44, 0.44, 0.42, 0.37, 0.32,
                               0.29, 0.29, 0.29, 0.29, 0.29, 0.28, 0.25, 0.22, 0.19, 0.17, 0.15, 0.12, 0.08, 0.04,
                               0.01, 0.0])
#: A smooth (cosine) groove 0.3 mm deep and 16 mm wide.
COSINE = np.where(np.abs(Y_T - 0.030) < 0.008, 0.15e-3 * (1.0 + np.cos(2.0 * np.pi * (Y_T - 0.030) / 0.016)), 0.0)


#: The scalar and the strip fields of a patch.
_FIELDS = ("y_ref", "y_centroid", "y_lo", "y_hi", "load", "area", "p_max", "a_eq", "b_eq", "gamma", "r_roll", "penetration",
           "penetration_factor")
_STRIPS = ("strip_y", "strip_w", "strip_xl", "strip_p", "strip_q")


def gap_of(dr, dy=0.0):
    return normal.sample_gap(WheelProfile(dr, R0, WIDTH), OFFSET, dy)


# ---- the oracle ------------------------------------------------------------------------------


def _love(x, y):
    """Antiderivative of 1/sqrt(x^2 + y^2) in x and y: x ln((y + r)/|x|) + y ln((x + r)/|y|)."""
    r = np.hypot(x, y)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(x != 0.0, x * np.log((y + r) / np.abs(x)), 0.0) + np.where(y != 0.0, y * np.log((x + r) / np.abs(y)), 0.0)


def half_space_contact(g, normal_force, cell=2e-4, x_half=0.009, gap_window=3e-4):
    """Pressure (Pa) on cells of size ``cell`` over |x| < x_half and the tread where the gap is
    within gap_window of its minimum; returns (pressure, y of the cell centres)."""
    f = g.gap - g.gap.min()
    keep = np.flatnonzero(f < gap_window)
    y = np.arange(g.y_t[keep[0]], g.y_t[keep[-1]], cell) + 0.5 * cell
    x = np.arange(-x_half, x_half, cell) + 0.5 * cell
    h = np.interp(y, g.y_t, f)[None, :] + x[:, None] ** 2 / (2.0 * np.interp(y, g.y_t, g.r_roll)[None, :])
    nx, ny = h.shape
    X = cell * np.arange(-nx + 1, nx)[:, None]
    Y = cell * np.arange(-ny + 1, ny)[None, :]
    c = 0.5 * cell
    influence = (_love(X + c, Y + c) - _love(X - c, Y + c) - _love(X + c, Y - c) + _love(X - c, Y - c)) / (math.pi * E_STAR)

    def displacement(p):
        return fftconvolve(p, influence, mode="valid")

    area = cell * cell
    p = np.where(h < np.percentile(h, 5), 1.0, 0.0)
    p *= normal_force / (area * p.sum())
    t, g_old, conjugate = np.zeros_like(p), 1.0, 0.0
    for _ in range(3000):
        on = p > 0.0
        residual = displacement(p) + h
        residual -= residual[on].mean()
        g_norm = float(np.sum(residual[on] ** 2))
        t = np.where(on, residual + conjugate * (g_norm / g_old) * t, 0.0)
        g_old = g_norm
        r = displacement(t)
        r -= r[on].mean()
        step = float(np.sum(residual[on] * t[on]) / np.sum(r[on] * t[on]))
        p_old = p
        p = np.maximum(np.where(on, p - step * t, 0.0), 0.0)
        enter = (p == 0.0) & (residual < 0.0)
        conjugate = 0.0 if enter.any() else 1.0
        p[enter] -= step * residual[enter]
        p *= normal_force / (area * p.sum())
        if np.abs(p - p_old).sum() < 1e-9 * p.sum():
            break
    return p, y, area


def oracle_patches(result, g, normal_force):
    """The oracle's pressure summed over the model's patches (cells by nearest patch y-range):
    a list of (load, area, peak) per model patch, and the oracle's overall peak."""
    p, y, area = half_space_contact(g, normal_force)
    labels, count = ndimage.label(p > 0.0)
    per_patch = [[0.0, 0.0, 0.0] for _ in result.patches]
    for k in range(1, count + 1):
        blob = labels == k
        y_blob = float(np.sum(p * blob * y[None, :]) / np.sum(p[blob]))
        distance = [0.0 if q.y_lo <= y_blob <= q.y_hi else min(abs(y_blob - q.y_lo), abs(y_blob - q.y_hi)) for q in result.patches]
        i = int(np.argmin(distance))
        per_patch[i][0] += float(p[blob].sum() * area)
        per_patch[i][1] += float(blob.sum() * area)
        per_patch[i][2] = max(per_patch[i][2], float(p[blob].max()))
    return per_patch, float(p.max())


def test_oracle_reproduces_hertz_on_the_new_wheel():
    """The half-space solver itself: Hertz on the crown within its grid resolution."""
    g = gap_of(np.zeros(61))
    p, _, area = half_space_contact(g, N68)
    a, b, p0 = hertz.nominal_patch(N68)
    assert p.sum() * area == pytest.approx(N68, rel=1e-9)
    assert np.count_nonzero(p) * area == pytest.approx(math.pi * a * b, rel=0.03)
    assert p.max() == pytest.approx(p0, rel=0.01)


# ---- kernels ---------------------------------------------------------------------------------


@pytest.mark.parametrize("tau", [1e-6, 1e-3, 0.1, 1.0, 7.0, 1e3, 1e6])
def test_strip_kernel_density_is_the_integral_of_the_semi_ellipse(tau):
    expected = 2.0 * quad(lambda s: math.sqrt(1.0 - s * s) / math.hypot(s, tau), 0.0, 1.0, points=[min(tau, 0.5)],
                          epsabs=0.0, epsrel=1e-13, limit=200)[0]
    assert normal.strip_kernel_density(tau) == pytest.approx(expected, rel=1e-11)


@pytest.mark.parametrize("T", [1e-5, 0.006, 0.4, 1.0, 3.0, 50.0])
def test_reference_strip_integral_handles_the_log_singularity(T):
    """Phi(T) against adaptive quadrature of G with the singular point at the end."""
    expected = quad(lambda t: float(normal.strip_kernel_density(t)), 0.0, T, epsabs=0.0, epsrel=1e-12, limit=400)[0]
    assert normal.reference_strip_integral(T) == pytest.approx(expected, rel=2e-9)


@pytest.mark.parametrize("ratio", [1.0, 0.5, 0.1, 1e-3])
def test_penetration_factor_gives_the_hertz_area_of_a_quadratic_gap(ratio):
    """eps from the module docstring: on a circle eps = 1/2 (Hertz: a^2 = R delta); for every
    ratio the virtual ellipse carrying the semi-ellipsoid of central displacement delta has the
    Hertz area and load (Johnson eq. 3.39: u(0) = p0 b K(e) / E*)."""
    A, B, force = 2.0, 2.0 * ratio, 5e4
    eps, from_hertz = normal.penetration_factor(A, B)
    assert from_hertz
    if ratio == 1.0:
        assert eps == pytest.approx(0.5, rel=1e-13)
    h = hertz.hertz_contact(force, A, B, E, NU)

    def load(delta):
        a_v, b_v = math.sqrt(eps * delta / A), math.sqrt(eps * delta / B)
        minor, major = min(a_v, b_v), max(a_v, b_v)
        from scipy.special import ellipk
        p0 = delta * E_STAR / (minor * ellipk(1.0 - (minor / major) ** 2))
        return 2.0 / 3.0 * math.pi * a_v * b_v * p0, math.pi * a_v * b_v

    from scipy.optimize import brentq
    delta = brentq(lambda d: load(d)[0] - force, 1e-9, 1e-2, xtol=1e-20, rtol=1e-14)
    assert load(delta)[1] == pytest.approx(math.pi * h.a * h.b, rel=1e-9)


def test_no_hertz_solution_takes_kik_piotrowskis_factor():
    assert normal.penetration_factor(2.0, 0.0) == (normal.FALLBACK_PENETRATION_FACTOR, False)
    assert normal.penetration_factor(2.0, -1.0) == (normal.FALLBACK_PENETRATION_FACTOR, False)


# ---- the model against Hertz and the oracle --------------------------------------------------


@pytest.mark.parametrize("dy, force", [(0.0, N68), (0.005, N68), (0.0, 2.0e4)])
def test_new_wheel_on_the_crown_is_hertz(dy, force):
    result = normal.solve_normal_contact(gap_of(np.zeros(61), dy), force, E, NU)
    (p,) = result.patches
    A = 0.5 * math.cos(p.gamma) / p.r_roll
    h = hertz.hertz_contact(force, A, 0.5 / hertz.CROWN_RADIUS, E, NU)
    assert p.load == pytest.approx(force, rel=1e-12)
    assert p.area == pytest.approx(math.pi * h.a * h.b, rel=2e-3)
    assert p.p_max == pytest.approx(h.p0, rel=2e-3)
    assert p.y_centroid == pytest.approx(OFFSET - dy, abs=1e-6)
    assert p.hertz_factor and result.load_scale == pytest.approx(1.0, rel=1e-12)


def _assert_strip_contract(patch, n):
    assert patch.strip_y.size == n
    assert np.sum(0.5 * math.pi * patch.strip_p * patch.strip_xl * patch.strip_w) == pytest.approx(patch.load, rel=1e-12)
    assert np.sum(4.0 / 3.0 * patch.strip_q * patch.strip_xl * patch.strip_w) == pytest.approx(patch.load, rel=1e-12)
    assert np.sum(2.0 * patch.strip_xl * patch.strip_w) == pytest.approx(patch.area, rel=1e-12)
    assert np.sum(patch.strip_w) == pytest.approx((patch.y_hi - patch.y_lo) / math.cos(patch.gamma), rel=1e-12)
    assert math.pi * patch.a_eq * patch.b_eq == pytest.approx(patch.area, rel=1e-12)


@pytest.mark.parametrize("n", [1, 5, 16])
def test_strips_tile_the_patch_and_carry_its_load(n):
    result = normal.solve_normal_contact(gap_of(WORN), N68, E, NU, n_strips=n)
    for patch in result.patches:
        _assert_strip_contract(patch, n)


def test_strips_of_the_hertz_patch_are_kalkers_parabola():
    (p,) = normal.solve_normal_contact(gap_of(np.zeros(61)), N68, E, NU, n_strips=16).patches
    half = 0.5 * np.sum(p.strip_w)
    assert np.max(np.abs(p.strip_y)) < half
    shape = p.strip_q / p.strip_q.max()
    assert shape == pytest.approx(1.0 - (p.strip_y / half) ** 2, abs=0.01)


CASES = {
    "new wheel": (np.zeros(61), 0.0, N68),
    "new wheel light": (np.zeros(61), 0.0, 2.0e4),
    "cosine groove, offset": (COSINE, 0.004, N68),
    "cosine groove, two-point": (COSINE, 0.0, N68),
    "worn shoulder": (WORN, 0.0, N68),
    "circular groove, two-point": (groove(0.200, 3e-4), 0.0, N68),
}
#: (case, quantity) where Kik-Piotrowski misses the 10 % (measured, see the test below): the sharp
#: groove edge (a kink in the gap) concentrates the elastic pressure beyond KP's sqrt shape, and
#: on the worn tread the oracle splits the second patch in two where KP keeps one.
KNOWN_MISSES = {("circular groove, two-point", "area"), ("circular groove, two-point", "peak"), ("worn shoulder", "peak")}
QUANTITIES = ("load", "area", "peak")


@functools.lru_cache(maxsize=None)
def solved_with_oracle(name):
    """(model result, oracle per model patch, oracle peak) of a case, solved once per session."""
    dr, dy, force = CASES[name]
    g = gap_of(dr, dy)
    result = normal.solve_normal_contact(g, force, E, NU)
    return (result, *oracle_patches(result, g, force))


def _relative_errors(name):
    result, per_patch, _ = solved_with_oracle(name)
    return np.array([[m.load / load - 1.0, m.area / area - 1.0, m.p_max / peak - 1.0]
                     for m, (load, area, peak) in zip(result.patches, per_patch)])


@pytest.mark.parametrize("name", sorted(CASES))
def test_load_is_carried_and_pressure_stays_below_one_and_a_half_oracle_peaks(name):
    result, _, oracle_peak = solved_with_oracle(name)
    assert sum(p.load for p in result.patches) == pytest.approx(CASES[name][2], rel=1e-12)
    assert max(p.p_max for p in result.patches) <= 1.5 * oracle_peak


@pytest.mark.parametrize("quantity", QUANTITIES)
@pytest.mark.parametrize("name", sorted(CASES))
def test_patches_agree_with_the_half_space_oracle(name, quantity, request):
    """Per patch: load, area and peak pressure within 10 % of the oracle's."""
    if (name, quantity) in KNOWN_MISSES:
        request.applymarker(pytest.mark.xfail(strict=True, reason="Kik-Piotrowski's pressure shape at a sharp groove edge"))
    assert np.all(np.abs(_relative_errors(name)[:, QUANTITIES.index(quantity)]) < 0.10)


@pytest.mark.parametrize("name, quantity", sorted(KNOWN_MISSES))
def test_known_misses_stay_within_their_measured_errors(name, quantity):
    """The misses as measured (circular groove: area -14 %, peak -22 %; worn shoulder: second
    patch peak -18 %, the oracle's highest of the two blobs it makes there): no worse than 25 %."""
    assert np.all(np.abs(_relative_errors(name)[:, QUANTITIES.index(quantity)]) < 0.25)


def test_second_patch_appears_continuously_with_the_offset():
    """Cosine groove: as the wheel moves, the far groove edge lets go of its load (at dy ~ 2.3
    mm); that load goes to zero continuously and no patch load changes by more than 1 % of N
    between offsets 0.02 mm apart (measured: 0.56 %)."""
    dys = np.arange(0.0016, 0.0030 + 1e-12, 2e-5)
    loads = []
    for dy in dys:
        patches = normal.solve_normal_contact(gap_of(COSINE, dy), N68, E, NU, n_strips=4).patches
        by_side = {"left": 0.0, "right": 0.0}
        for p in patches:
            by_side["left" if p.y_ref < OFFSET - dy else "right"] += p.load
        loads.append((by_side["left"], by_side["right"]))
    loads = np.array(loads)
    counts = (loads > 0.0).sum(axis=1)
    assert counts[0] == 2 and counts[-1] == 1
    assert np.all(np.abs(np.diff(loads, axis=0)) < 0.01 * N68)
    switch = int(np.argmax(counts == 1))
    assert loads[switch - 1].min() < 0.005 * N68
    assert loads.sum(axis=1) == pytest.approx(N68, rel=1e-12)


def test_more_regions_than_patches_keep_the_largest_loads():
    """Four dimples 8 mm apart on a flat stretch: only MAX_PATCHES patches, still carrying N."""
    y = np.linspace(0.0, WIDTH, 601)
    dr = 3e-4 * (1.0 - np.cos(2.0 * np.pi * (y - 0.018) / 0.008)) / 2.0
    dr[(y < 0.014) | (y > 0.046)] = 3e-4
    g = normal.SampledGap(y0=0.0, spacing=1e-4, gap=dr + 1e-9 * (y - 0.03) ** 2, r_roll=np.full(601, R0), gamma=np.zeros(601))
    result = normal.solve_normal_contact(g, N68, E, NU)
    assert len(result.patches) == normal.MAX_PATCHES
    assert sum(p.load for p in result.patches) == pytest.approx(N68, rel=1e-12)


#: Two cosine dimples of the gap (humps of the wheel) 0.3 and 0.29 mm deep, 8 mm wide, at tread
#: positions 15 and 31 mm of a flat gap, on 601 samples 0.1 mm apart: two patches at 68 kN.
_Y = 1e-4 * np.arange(601)


def _dimple(centre: float, depth: float, width: float = 0.008) -> np.ndarray:
    return np.where(np.abs(_Y - centre) < 0.5 * width, 0.5 * depth * (1.0 + np.cos(2.0 * np.pi * (_Y - centre) / width)), 0.0)


_TWO_HUMPS = 3e-4 - _dimple(0.015, 3e-4) - _dimple(0.031, 2.9e-4)


def _humps(level=None) -> normal.SampledGap:
    """The two humps, and with ``level`` a third one at 48 mm whose gap minimum lies ``level`` (m)
    above the smallest gap."""
    gap = _TWO_HUMPS if level is None else _TWO_HUMPS - _dimple(0.048, 3e-4 - level)
    return normal.SampledGap(y0=0.0, spacing=1e-4, gap=gap, r_roll=np.full(601, R0), gamma=np.zeros(601))


@functools.lru_cache(maxsize=None)
def third_hump_level(share: float) -> float:
    """The level of a third hump that the approach at 68 kN just reaches, with about ``share`` of
    the load: a fixed point on its level, solved without the share threshold, the others'
    displacement there read off its true penetration and P ~ penetration^(3/2)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(normal, "MIN_PATCH_SHARE", 0.0)
        level = 0.5 * normal.solve_normal_contact(_humps(), N68, E, NU).approach
        for _ in range(6):
            result = normal.solve_normal_contact(_humps(level), N68, E, NU)
            third = result.patches[-1]
            displaced = result.approach - level - third.penetration
            level = result.approach - displaced - third.penetration * (share * N68 / third.load) ** (2.0 / 3.0)
    return level


def _unthresholded_shares(g):
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(normal, "MIN_PATCH_SHARE", 0.0)
        return [p.load / N68 for p in normal.solve_normal_contact(g, N68, E, NU).patches]


#: Third humps far below, just below and just above MIN_PATCH_SHARE (1e-6): the share aimed at,
#: the range the unthresholded solution gives it, and whether it is a patch.
THIRD_HUMPS = {"far below": (1e-14, (0.0, 1e-12), False), "just below": (5e-7, (2e-7, 9e-7), False),
               "just above": (2e-6, (1.1e-6, 5e-6), True)}


@pytest.mark.parametrize("name", sorted(THIRD_HUMPS))
def test_a_hump_the_approach_just_reaches_is_a_patch_only_above_the_share_threshold(name):
    """Without the threshold the third hump is a patch of about the share aimed at; with it, a
    patch below MIN_PATCH_SHARE is left out and the two others are the solution of the gap without
    the third hump (its basin left out, N solved again), and one above it is kept."""
    share, (low, high), kept = THIRD_HUMPS[name]
    g = _humps(third_hump_level(share))
    shares = _unthresholded_shares(g)
    assert len(shares) == 3 and low < shares[2] < high
    assert (shares[2] >= normal.MIN_PATCH_SHARE) == kept
    result = normal.solve_normal_contact(g, N68, E, NU)
    assert sum(p.load for p in result.patches) == pytest.approx(N68, rel=1e-12)
    assert result.load_scale == pytest.approx(1.0, rel=1e-12)
    if kept:
        assert len(result.patches) == 3
        assert result.patches[2].load / N68 == pytest.approx(shares[2], rel=1e-6)
        return
    without = normal.solve_normal_contact(_humps(), N68, E, NU)
    assert len(result.patches) == len(without.patches) == 2
    assert result.approach == pytest.approx(without.approach, rel=1e-9)
    for p, q in zip(result.patches, without.patches):
        for field in _FIELDS:
            assert getattr(p, field) == pytest.approx(getattr(q, field), rel=1e-9, abs=1e-15), field
        for field in _STRIPS:
            assert getattr(p, field) == pytest.approx(getattr(q, field), rel=1e-9, abs=1e-12), field


def test_the_normal_table_takes_no_run_below_the_share_threshold_as_a_patch():
    """The table's fields interpolate a patch away continuously, so a step may see a run of any
    small load: below MIN_PATCH_SHARE of the runs' total it is no patch and the others carry N."""
    from components.contact.model import ContactParameters
    from components.contact.normal_table import NormalTable

    xl, p = normal.sample_fields(_humps(third_hump_level(2e-6)), N68, E, NU)
    third = slice(440, None)  # the third hump's samples, beyond the second's (27 .. 35 mm)

    class Fixed(NormalTable):
        """Every node gives these fields, the third run's pressure times ``factor``."""

        factor = 1.0

        def node(self, k, m):
            scaled = p.copy()
            scaled[third] *= self.factor
            return xl, scaled

    table = Fixed(WheelProfile(np.zeros(61), R0, WIDTH), ContactParameters(N_ref=N68))
    kept = table.patches(N68, 0.0)
    assert len(kept) == 3 and sum(q.normal_force for q in kept) == pytest.approx(N68, rel=1e-12)
    assert 1e-6 < kept[2].normal_force / N68 < 5e-6
    table.factor = 0.1
    two = table.patches(N68, 0.0)
    assert len(two) == 2 and sum(q.normal_force for q in two) == pytest.approx(N68, rel=1e-12)
    ratio = kept[1].normal_force / kept[0].normal_force
    assert two[1].normal_force / two[0].normal_force == pytest.approx(ratio, rel=1e-12)


def test_no_load_gives_no_patch():
    assert normal.solve_normal_contact(gap_of(np.zeros(61)), 0.0, E, NU).patches == ()


def test_bad_input_is_refused_naming_every_problem():
    g = gap_of(np.zeros(61))
    bad = normal.SampledGap(g.y0, g.spacing, np.where(np.arange(g.gap.size) == 7, np.nan, g.gap), g.r_roll, g.gamma)
    with pytest.raises(ValueError) as err:
        normal.solve_normal_contact(bad, math.inf, -1.0, 0.7, 17)
    for field in ("normal_force", "E:", "nu:", "n_strips", "gap[7]"):
        assert field in str(err.value)


# ---- the C twin ------------------------------------------------------------------------------

_S = normal.STRIPS_PER_PATCH


class CPatch(ctypes.Structure):
    _fields_ = [(name, ctypes.c_double) for name in ("y_ref", "y_centroid", "y_lo", "y_hi", "load", "area", "p_max", "a_eq", "b_eq",
                                                    "gamma", "r_roll", "penetration", "penetration_factor")] + [
        ("hertz_factor", ctypes.c_int), ("n_strips", ctypes.c_int)] + [
        (name, ctypes.c_double * _S) for name in ("strip_y", "strip_w", "strip_xl", "strip_p", "strip_q")]


class CResult(ctypes.Structure):
    _fields_ = [("n_patches", ctypes.c_int), ("approach", ctypes.c_double), ("load_scale", ctypes.c_double),
                ("patch", CPatch * normal.MAX_PATCHES)]


@pytest.fixture(scope="module")
def native(tmp_path_factory):
    """normal_contact.c with contact_geometry.c (its cg_hertz) in a test-only shared library."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed")
    lib_path = tmp_path_factory.mktemp("normal_contact") / "libnc.so"
    subprocess.run(["gcc", "-std=gnu99", "-O2", "-fPIC", "-Wall", "-Werror", "-shared", "-o", str(lib_path),
                    str(NATIVE / "normal_contact.c"), str(NATIVE / "contact_geometry.c"), "-lm"], check=True)
    lib = ctypes.CDLL(str(lib_path))
    d, pd = ctypes.c_double, ctypes.POINTER(ctypes.c_double)
    lib.nc_solve.argtypes = [d, d, pd, pd, pd, ctypes.c_int, d, d, d, ctypes.c_int, ctypes.c_void_p, ctypes.POINTER(CResult),
                             ctypes.c_char_p, ctypes.c_int]
    lib.nc_strip_kernel_density.restype = d
    lib.nc_strip_kernel_density.argtypes = [d]
    lib.nc_reference_strip_integral.restype = d
    lib.nc_reference_strip_integral.argtypes = [d]
    lib.nc_penetration_factor.restype = d
    lib.nc_penetration_factor.argtypes = [d, d, ctypes.POINTER(ctypes.c_int)]
    work = ctypes.create_string_buffer(8 * 6 * 2401 + 64 * 128 + 64)

    def solve(g, force, n_strips=_S, E=E, nu=NU):
        arrays = [np.ascontiguousarray(a, dtype=float) for a in (g.gap, g.r_roll, g.gamma)]
        out, err = CResult(), ctypes.create_string_buffer(256)
        rc = lib.nc_solve(g.y0, g.spacing, *(a.ctypes.data_as(pd) for a in arrays), arrays[0].size, force, E, nu, n_strips,
                          work, ctypes.byref(out), err, len(err))
        return rc, out, err.value.decode()

    lib.solve = solve
    return lib


def test_c_kernels_agree_with_python(native):
    for tau in np.geomspace(1e-8, 1e8, 60):
        assert native.nc_strip_kernel_density(tau) == pytest.approx(float(normal.strip_kernel_density(tau)), rel=1e-13)
    for T in np.geomspace(1e-7, 1e3, 40):
        assert native.nc_reference_strip_integral(T) == pytest.approx(normal.reference_strip_integral(T), rel=1e-13)
    flag = ctypes.c_int()
    for A, B in [(2.0, 1.67), (2.0, 2.0), (0.3, 40.0), (2.0, 1e-6), (2.0, 0.0), (2.0, -1.0)]:
        eps, from_hertz = normal.penetration_factor(A, B)
        assert native.nc_penetration_factor(A, B, ctypes.byref(flag)) == pytest.approx(eps, rel=1e-12)
        assert flag.value == int(from_hertz)


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("n_strips", [3, 16])
def test_c_solution_agrees_with_python(native, name, n_strips):
    dr, dy, force = CASES[name]
    _assert_c_solves_as_python(native, gap_of(dr, dy), force, n_strips)


@pytest.mark.parametrize("name", sorted(THIRD_HUMPS))
def test_c_leaves_out_the_patches_python_leaves_out(native, name):
    """The third humps below and above the share threshold: the same patches."""
    _assert_c_solves_as_python(native, _humps(third_hump_level(THIRD_HUMPS[name][0])), N68, 16)


def test_c_header_has_the_python_patch_rules():
    """NC_MAX_PATCHES and NC_MIN_PATCH_SHARE (normal_contact.h) are the Python's constants."""
    header = (NATIVE / "normal_contact.h").read_text()
    defined = dict(re.findall(r"^#define (NC_\w+) (\S+)$", header, re.MULTILINE))
    assert int(defined["NC_MAX_PATCHES"]) == normal.MAX_PATCHES
    assert float(defined["NC_MIN_PATCH_SHARE"]) == normal.MIN_PATCH_SHARE


def _assert_c_solves_as_python(native, g, force, n_strips):
    py = normal.solve_normal_contact(g, force, E, NU, n_strips=n_strips)
    rc, c, err = native.solve(g, force, n_strips)
    assert rc == 0, err
    assert c.n_patches == len(py.patches)
    assert c.approach == pytest.approx(py.approach, rel=1e-9)
    assert c.load_scale == pytest.approx(py.load_scale, rel=1e-9)
    for k, p in enumerate(py.patches):
        q = c.patch[k]
        for field in _FIELDS:
            assert getattr(q, field) == pytest.approx(getattr(p, field), rel=1e-9, abs=1e-15), field
        assert q.hertz_factor == int(p.hertz_factor) and q.n_strips == n_strips
        for field in _STRIPS:
            assert np.array(getattr(q, field))[:n_strips] == pytest.approx(getattr(p, field), rel=1e-9, abs=1e-12), field
            assert not np.any(np.array(getattr(q, field))[n_strips:])
    for k in range(len(py.patches), normal.MAX_PATCHES):
        assert c.patch[k].load == 0.0 and c.patch[k].n_strips == 0


def test_c_refuses_bad_input_naming_it(native):
    g = gap_of(np.zeros(61))
    for args, field in [((g, math.nan), "normal_force"), ((g, N68, 0), "n_strips"), ((g, N68, 4, -1.0), "E"),
                        ((g, N68, 4, E, 0.5), "nu")]:
        rc, out, err = native.solve(*args)
        assert rc == -1 and field in err and out.n_patches == 0
    bad = normal.SampledGap(g.y0, g.spacing, np.where(np.arange(g.gap.size) == 7, np.inf, g.gap), g.r_roll, g.gamma)
    rc, _, err = native.solve(bad, N68)
    assert rc == -1 and "[7]" in err


@pytest.mark.parametrize("dr, dy", [(WORN, 0.0), (groove(0.200, 3e-4), -0.0031), (np.zeros(61), 0.012)])
def test_c_samples_the_gap_of_the_python_and_solves_it_alike(native, dr, dy):
    """cg_gap_sample (contact_geometry.c) on the contact table's wheel is sample_gap."""
    native.cg_table_build.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_double), ctypes.c_int] + [ctypes.c_double] * 6 + [
        ctypes.c_char_p, ctypes.c_size_t]
    native.cg_gap_sample.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_int] + [ctypes.POINTER(ctypes.c_double)] * 3
    native.cg_table_free.argtypes = [ctypes.c_void_p]
    table, err = ctypes.create_string_buffer(1024), ctypes.create_string_buffer(256)  # opaque cg_table
    points = np.ascontiguousarray(dr, dtype=float)
    assert native.cg_table_build(table, points.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), points.size, R0, WIDTH, OFFSET,
                                 N68, E, NU, err, len(err)) == 0, err.value
    try:
        g = gap_of(dr, dy)
        arrays = [np.zeros(g.gap.size) for _ in range(3)]
        assert native.cg_gap_sample(table, dy, g.gap.size, *(a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in arrays)) == 0
    finally:
        native.cg_table_free(table)
    for c_values, py_values in zip(arrays, (g.gap, g.r_roll, g.gamma)):
        assert c_values == pytest.approx(py_values, rel=1e-13, abs=1e-18)
    c_gap = normal.SampledGap(0.0, WIDTH / (g.gap.size - 1), *arrays)
    rc, c, _ = native.solve(c_gap, N68)
    py = normal.solve_normal_contact(g, N68, E, NU)
    assert rc == 0 and c.n_patches == len(py.patches)
    assert [c.patch[k].load for k in range(c.n_patches)] == pytest.approx([p.load for p in py.patches], rel=1e-9)
