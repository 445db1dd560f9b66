"""Kalker's linear-theory coefficients: Table E.3 nodes, the nu = 0.25 values of DESIGN 6.5,
Kalker's asymptotic expressions themselves outside the table (and the jump where the two meet),
and the C twin (components/native/kalker.c) against the Python."""

import ctypes
import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from components.contact.kalker import kalker_asymptotes, kalker_coefficients, kalker_table

CSV = Path(__file__).resolve().parents[3] / "components/contact/data/kalker_linear_coefficients.csv"
KERNEL = Path(__file__).resolve().parents[3] / "components/native/kalker.c"


def csv_rows():
    lines = [l for l in CSV.read_text().splitlines() if l and not l.startswith("#")][1:]
    return [tuple(float(v) for v in l.split(",")) for l in lines]


def test_the_table_is_reproduced_exactly_at_its_nodes():
    rows = csv_rows()
    assert len(rows) == 19 * 3
    for g, nu, c11, c22, c23 in rows:
        assert kalker_coefficients(g, nu) == pytest.approx((c11, c22, c23), rel=1e-12, abs=0)


def test_design_values_at_nu_one_quarter():
    a_over_b = (0.1, 0.5, 0.8, 0.9, 1.0, 2.0, 10.0)
    c11 = (3.31, 3.62, 3.91, 4.01, 4.12, 5.10, 11.7)
    c22 = (2.52, 3.01, 3.41, 3.54, 3.67, 4.90, 12.8)
    c23 = (0.473, 0.929, 1.25, 1.36, 1.47, 2.62, 14.6)
    for g, expected in zip(a_over_b, zip(c11, c22, c23)):
        assert kalker_coefficients(g, 0.25) == pytest.approx(expected, rel=1e-12)


def test_nu_zero_gives_equal_longitudinal_and_lateral_coefficients():
    """At nu = 0 the elastic half-space is isotropic in shear: C11 = C22 (Kalker 1990)."""
    for g in (0.05, 0.37, 1.0, 2.2, 7.0, 30.0):
        c11, c22, _ = kalker_coefficients(g, 0.0)
        assert c11 == pytest.approx(c22, rel=1e-12)


def published_asymptotes(a_over_b, nu):
    """Kalker's slender-ellipse expressions as published (Kalker 1990 appendix E, in the notation of
    Vollebregt's CONTACT, linrol in src/m_hertz.f90 of github.com/eve70a/CONTACT): g = min(a/b,
    b/a), Lambda = ln(16/g^2); written here from the formulas, not taken from the module."""
    g = min(a_over_b, 1 / a_over_b)
    lam = math.log(16 / g**2)
    if a_over_b < 1:
        return (math.pi**2 / 4 / (1 - nu), math.pi**2 / 4,
                math.pi * g**0.5 / 3 / (1 - nu) * (1 + nu * (lam / 2 + math.log(4) - 5)))
    k = 3 - 2 * math.log(2)
    s, w = lam - 2 * nu, (1 - nu) * lam + 2 * nu
    return (2 * math.pi / g / s * (1 + k / s), 2 * math.pi / g / w * (1 + (1 - nu) * k / w),
            2 * math.pi / 3 / g**1.5 / ((1 - nu) * lam - 2 + 4 * nu))


@pytest.mark.parametrize("a_over_b", [0.099, 0.05, 0.02, 0.01, 1e-5, 10.1, 20.0, 50.0, 100.0, 1e5])
@pytest.mark.parametrize("nu", [0.0, 0.25, 0.3, 0.5])
def test_beyond_the_table_the_coefficients_are_kalkers_asymptotes(a_over_b, nu):
    """Issue 18 item 7: the former blend was up to 5.8 % off (C23 at a/b = 0.1, nu = 0.3)."""
    assert kalker_coefficients(a_over_b, nu) == pytest.approx(published_asymptotes(a_over_b, nu), rel=1e-12)
    assert kalker_asymptotes(a_over_b, nu) == pytest.approx(published_asymptotes(a_over_b, nu), rel=1e-12)


def test_the_slender_limits_without_shape_dependence():
    """a/b -> 0: C11 = pi^2 / (4 (1 - nu)) and C22 = pi^2 / 4 (Kalker 1990), whatever a/b."""
    for g in (0.09, 1e-3):
        c11, c22, _ = kalker_coefficients(g, 0.3)
        assert (c11, c22) == pytest.approx((math.pi**2 / 2.8, math.pi**2 / 4), rel=1e-14)


@pytest.mark.parametrize("end", [0.1, 10.0])
def test_the_coefficients_jump_where_the_table_ends(end):
    """At the end the table's last entry holds; just beyond it the asymptote.  They differ (the
    asymptotes are leading order, Table E.3 is Kalker's numerical solution): at nu = 0.3 the
    jump is -0.28, -2.17, -5.47 % at a/b = 0.1 and -3.73, -2.20, -0.05 % at a/b = 10 (DESIGN 6.5)."""
    nu = 0.3
    at_end = np.array(kalker_coefficients(end, nu))
    beyond = np.array(kalker_coefficients(end * (1 - 1e-12) if end < 1 else end * (1 + 1e-12), nu))
    nodes, table = kalker_table()
    row = table[list(nodes).index(end)]
    inv = np.polyfit([0.0, 0.25, 0.5], 1 / row, 2)
    assert at_end == pytest.approx(1 / np.polyval(inv, nu), rel=1e-12)
    assert beyond == pytest.approx(published_asymptotes(end, nu), rel=1e-9)
    jump = 100 * (beyond / at_end - 1)
    expected = (-0.28, -2.17, -5.47) if end < 1 else (-3.73, -2.20, -0.05)
    assert jump == pytest.approx(expected, abs=0.01)


def test_nu_interpolation_is_quadratic_in_the_reciprocal():
    """1/C is a quadratic through the three nu nodes: the second difference at nu = 0.125,
    0.25, 0.375 matches the nodes' (CONTACT's linrol practice)."""
    g = 0.6
    inv = [1.0 / np.array(kalker_coefficients(g, nu)) for nu in (0.0, 0.125, 0.25, 0.375, 0.5)]
    coeff_nodes = np.polyfit([0.0, 0.25, 0.5], [inv[0], inv[2], inv[4]], 2)
    for nu, value in zip((0.125, 0.375), (inv[1], inv[3])):
        assert value == pytest.approx(np.polyval(coeff_nodes, nu), rel=1e-12)


@pytest.mark.parametrize("lo, hi", [(1e-3, 0.0999), (0.1, 10.0), (10.001, 1e3)])
def test_coefficients_grow_with_the_semi_axis_ratio(lo, hi):
    """Within the table and within each asymptote; C11 (and C22 below a/b = 0.1, where it is
    constant) only does not fall.  Across a/b = 10 C11 and C22 fall by the jump."""
    gs = np.geomspace(lo, hi, 200)
    for j in range(3):
        values = [kalker_coefficients(g, 0.3)[j] for g in gs]
        assert np.all(np.diff(values) >= 0) if hi < 0.1 and j < 2 else np.all(np.diff(values) > 0)


def test_the_c_kernel_carries_the_same_table():
    text = KERNEL.read_text()
    ratios = re.search(r"KALKER_A_OVER_B\[KALKER_ROWS\] = \{([^}]*)\}", text).group(1)
    body = re.search(r"KALKER_C\[KALKER_ROWS\]\[3\]\[3\] = \{(.*?)\n\};", text, re.S).group(1)
    numbers = [float(v) for v in re.findall(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?", re.sub(r"/\*.*?\*/", "", body))]
    nodes, table = kalker_table()
    assert [float(v) for v in ratios.split(",")] == list(nodes)
    assert np.array(numbers).reshape(19, 3, 3).tolist() == table.tolist()


@pytest.mark.parametrize("bad, field", [((0.0, 0.3), "a_over_b"), ((math.nan, 0.3), "a_over_b"),
                                        ((1.0, 0.6), "nu"), ((1.0, -0.1), "nu")])
def test_bad_input_names_the_field(bad, field):
    with pytest.raises(ValueError, match=field):
        kalker_coefficients(*bad)


# ---- the C twin ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def native(tmp_path_factory):
    """kalker.c compiled alone into a test-only shared library."""
    if shutil.which("gcc") is None:
        pytest.skip("gcc is not installed")
    lib_path = tmp_path_factory.mktemp("kalker") / "libkalker.so"
    subprocess.run(["gcc", "-std=c99", "-O2", "-fPIC", "-Wall", "-Wextra", "-Werror", "-shared", "-o", str(lib_path),
                    str(KERNEL), "-lm"], check=True)
    lib = ctypes.CDLL(str(lib_path))
    for name in ("kalker_coefficients", "kalker_asymptotes"):
        getattr(lib, name).argtypes = [ctypes.c_double, ctypes.c_double, ctypes.POINTER(ctypes.c_double * 3)]
        getattr(lib, name).restype = None
    return lib


def test_c_equals_python(native):
    """Over the table, its ends and both asymptotes, nu on and between the table's nodes."""
    ends = [0.1 * (1 + e) for e in (-1e-12, 0.0, 1e-12)] + [10.0 * (1 + e) for e in (-1e-12, 0.0, 1e-12)]
    for a_over_b in [*np.geomspace(1e-4, 1e4, 161), *kalker_table()[0], *ends]:
        for nu in (0.0, 0.1, 0.25, 0.3, 0.5):
            out = (ctypes.c_double * 3)()
            native.kalker_coefficients(a_over_b, nu, ctypes.byref(out))
            assert list(out) == pytest.approx(kalker_coefficients(a_over_b, nu), rel=1e-13, abs=0)
            native.kalker_asymptotes(a_over_b, nu, ctypes.byref(out))
            assert list(out) == pytest.approx(kalker_asymptotes(a_over_b, nu), rel=1e-13, abs=0)
