"""Table 2 of the report by the paper's stage bounds and by the stages the curve shows (the
fourth-degree fit's inflection points), on synthetic results folders whose curves are known
quartics: the stages must be where z'' = 0 (analytic), and a curve without inflection point in
range is reported as one regime."""

from __future__ import annotations

import re

import numpy as np
import pytest

from orchestrator.report import write_report
from support import synthetic_results

CYCLES = np.arange(0, 16) * 1e4  # 15 iterations of 100 cycles at N = 100


def _quartic(x1, x2, a=-2e-6, b=1e-3):
    """depth (m) over x = real cycles / 1e4 with z'' = a (x - x1)(x - x2), z(0) = 0, z'(0) = b."""
    return lambda x: a * (x ** 4 / 12 - (x1 + x2) * x ** 3 / 6 + x1 * x2 * x ** 2 / 2) + b * x


def _folder(tmp_path, curves):
    return synthetic_results(tmp_path, {v: f(CYCLES / 1e4) for v, f in curves.items()}, CYCLES)


def _table2(report: str) -> list[list[str]]:
    section = report.split("## Table 2", 1)[1].split("\n## ", 1)[0]
    return [[c.strip() for c in line.strip("|").split("|")] for line in section.splitlines()
            if line.startswith("| front") or line.startswith("| rear")]


def _numbers(cell: str) -> list[float]:
    return [float(x.replace(",", "")) for x in re.findall(r"[\d,]+(?:\.\d+)?", cell)]


def test_the_curves_stages_are_the_inflection_points_of_the_quartic(tmp_path):
    curves = {"update": _quartic(3.0, 7.0), "no_update": lambda x: 0.8e-3 * x}
    folder = _folder(tmp_path, curves)
    assert np.all(np.diff(curves["update"](CYCLES / 1e4)) > 0)
    report = write_report(folder).read_text()
    rows = [r for r in _table2(report) if r[0] == "front" and r[1] == "update"]
    assert [r[2] for r in rows] == ["I", "II", "III"]
    f = curves["update"]
    for row, (lo, hi), paper in zip(rows, [(0, 3), (3, 7), (7, 15)], (0.73, 2.8, 0.56)):
        # the paper's bounds are these inflection points: both stagings give the quartic's mean slope
        for cycles, rate in ((row[3], row[4]), (row[5], row[6])):
            first, last = _numbers(cycles)
            assert (first, last) == pytest.approx((lo * 1e4, hi * 1e4), abs=1.0)
            assert float(rate) == pytest.approx((f(hi) - f(lo)) * 1e3 / (hi - lo), rel=6e-3)
        assert float(row[8]) == paper
    assert "- front, update: the fit has 2 inflection points inside 0 - 150,000 real cycles, at 30,000, 70,000" in report
    assert "- front, no_update: the fit has no inflection point inside 0 - 150,000 real cycles: one regime" in report
    one = [r for r in _table2(report) if r[0] == "front" and r[1] == "no_update"]
    assert len(one) == 3 and one[0][5] == "0 - 150,000" and one[1][5] == "-"  # paper bounds: 3 stages; curve: 1
    assert float(one[0][6]) == pytest.approx(0.8, rel=1e-9)


def test_inflection_points_off_the_paper_bounds_give_other_stages(tmp_path):
    curves = {"update": _quartic(4.5, 11.0)}
    report = write_report(_folder(tmp_path, curves)).read_text()
    rows = [r for r in _table2(report) if r[0] == "rear" and r[1] == "update"]
    bounds = [_numbers(r[5]) for r in rows]
    assert bounds[0][1] == pytest.approx(4.5e4, rel=1e-4) and bounds[1] == pytest.approx([4.5e4, 11e4], rel=1e-4)
    assert [_numbers(r[3]) for r in rows] == [[0.0, 3e4], [3e4, 7e4], [7e4, 15e4]]


def test_inflection_points_of_a_nearly_straight_curve_are_one_regime(tmp_path):
    """The converged life's curve (stage rates within a few per cent) has inflection points too;
    they are not the paper's regimes, whose rates differ by factors of 3.8 and 5."""
    curves = {"update": _quartic(3.0, 7.0, a=-2e-7), "no_update": _quartic(3.0, 7.0, a=5e-5, b=1e-4)}
    report = write_report(_folder(tmp_path, curves)).read_text()
    f = curves["update"]
    rates = [(f(hi) - f(lo)) * 1e3 / (hi - lo) for lo, hi in [(0, 3), (3, 7), (7, 15)]]
    assert max(rates) / min(rates) < 1.05  # a known, nearly straight curve
    line = next(x for x in report.splitlines() if x.startswith("- front, update: the fit has 2 inflection points"))
    assert "one regime, not the paper's three" in line and "as the paper's three regimes" not in line
    g = curves["no_update"]
    steep = [(g(hi) - g(lo)) * 1e3 / (hi - lo) for lo, hi in [(0, 3), (3, 7), (7, 15)]]
    assert max(steep) / min(steep) > 4.0  # 1.04, 1.18, 5.18 mm per 1e4 cycles
    line = next(x for x in report.splitlines() if x.startswith("- front, no_update: the fit has 2 inflection points"))
    assert line.endswith("as the paper's three regimes")
