"""Kalker's linear-theory coefficients: Table E.3 nodes, the nu = 0.25 values of DESIGN 6.5, the
asymptotes outside the table and continuity where they join."""

import math
import re
from pathlib import Path

import numpy as np
import pytest

from components.contact.kalker import kalker_asymptotes, kalker_coefficients, kalker_table

CSV = Path(__file__).resolve().parents[3] / "components/contact/data/kalker_linear_coefficients.csv"
KERNEL = Path(__file__).resolve().parents[3] / "components/native/contact.c"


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


@pytest.mark.parametrize("end", [0.1, 10.0])
@pytest.mark.parametrize("nu", [0.0, 0.25, 0.3, 0.5])
def test_continuous_where_table_and_asymptotes_join(end, nu):
    inside = kalker_coefficients(end * (1 + 1e-10) if end < 1 else end * (1 - 1e-10), nu)
    outside = kalker_coefficients(end * (1 - 1e-10) if end < 1 else end * (1 + 1e-10), nu)
    assert outside == pytest.approx(inside, rel=1e-8)


@pytest.mark.parametrize("g", [1e-5, 1e5])
def test_slender_limits_tend_to_kalkers_asymptotes(g):
    c = np.array(kalker_coefficients(g, 0.3))
    asym = kalker_asymptotes(g, 0.3)
    assert c == pytest.approx(asym, rel=2e-3)
    if g < 1:
        assert asym[0] == pytest.approx(math.pi**2 / (4 * 0.7))
        assert asym[1] == pytest.approx(math.pi**2 / 4)


def test_nu_interpolation_is_quadratic_in_the_reciprocal():
    """1/C is a quadratic through the three nu nodes: the second difference at nu = 0.125,
    0.25, 0.375 matches the nodes' (CONTACT's linrol practice)."""
    g = 0.6
    inv = [1.0 / np.array(kalker_coefficients(g, nu)) for nu in (0.0, 0.125, 0.25, 0.375, 0.5)]
    coeff_nodes = np.polyfit([0.0, 0.25, 0.5], [inv[0], inv[2], inv[4]], 2)
    for nu, value in zip((0.125, 0.375), (inv[1], inv[3])):
        assert value == pytest.approx(np.polyval(coeff_nodes, nu), rel=1e-12)


def test_coefficients_grow_with_the_semi_axis_ratio():
    gs = np.geomspace(0.01, 100, 200)
    for j in range(3):
        values = [kalker_coefficients(g, 0.3)[j] for g in gs]
        assert np.all(np.diff(values) > 0)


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
