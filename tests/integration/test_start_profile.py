"""A study started from a measured wheel (issue 17 item 2), co-simulated: a zero start profile
computes bit for bit what the new wheel does, in the paper scheme and the life; a worn start
profile moves the first iteration's contact as the gap between rail head and worn tread says it
must (a uniform radius loss not at all, a groove beside the contact away from it); and the wear
reported counts from the start profile.

Each study runs one double cycle (paper scheme) or one evaluation (the warm-up and 4 cycles)
of the paper crane in this process (workers = 0)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from components.contact.rail import rail_z
from components.crane_params import RAIL_OFFSET, TREAD_WIDTH
from orchestrator.results import EVOLUTION_COLUMNS
from orchestrator.runner import run_study
from orchestrator.study import parse_study
from orchestrator.wheel_profile import write_profile

WHEELS = ("front", "rear")
#: A groove beside the new wheel's contact (about 29 mm on the tread): depth, centre, width (m).
GROOVE = (50e-6, 35e-3, 5e-3)
#: A uniform radius loss, m.
UNIFORM = 50e-6


@pytest.fixture(scope="module", autouse=True)
def fmus(fmu_path):
    return {name: fmu_path(name) for name in ("motion", "crane", "contact", "wear")}


def _groove(y):
    depth, centre, width = GROOVE
    return depth * np.exp(-0.5 * ((np.asarray(y) - centre) / width) ** 2)


def _files(folder):
    """zero.csv, uniform.csv and groove.csv, sampled every 0.1 mm over the tread."""
    y = np.linspace(0.0, TREAD_WIDTH, 601)
    write_profile(folder / "zero.csv", y * 1e3, np.zeros_like(y))
    write_profile(folder / "uniform.csv", y * 1e3, np.full_like(y, UNIFORM * 1e3))
    write_profile(folder / "groove.csv", y * 1e3, _groove(y) * 1e3)


def _study(folder, start: str | None, **sections):
    raw = {"study": {"iterations": 1, "cycles_per_iteration": 1, "chunks": 1, "workers": 0, "profile_update": True,
                     **sections.pop("study", {})},
           "motion": {"mode": "double"}, "wheel": {} if start is None else {"start_profile": start}, **sections}
    return parse_study(raw, str(folder / "study.toml"))


def _run(study):
    r = run_study(study, progress=False, write=False)
    return pd.DataFrame(r.iterations), pd.DataFrame(r.profiles)


def _life(steps: int = 1, **evolution):
    return {"evolution": {"scheme": "fixed", "step": 100.0, "cycles": 100.0 * steps, **evolution}}


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    path = tmp_path_factory.mktemp("start")
    _files(path)
    return path


def test_a_zero_start_profile_is_the_new_wheel_bit_for_bit_in_the_paper_scheme(folder):
    """Two iterations with and without update: every table entry equal, NaN where NaN."""
    plan = {"study": {"iterations": 2, "profile_update": "both"}}
    new, zero = _run(_study(folder, None, **plan)), _run(_study(folder, "zero.csv", **plan))
    for a, b in zip(new, zero):
        assert len(a) > 0 and a.equals(b)


def test_a_zero_start_profile_is_the_new_wheel_bit_for_bit_in_the_life(folder):
    """Two Euler steps (a co-simulation and a replay) with and without update."""
    plan = {"study": {"profile_update": "both"}, **_life(2)}
    (ni, npf), (zi, zpf) = _run(_study(folder, None, **plan)), _run(_study(folder, "zero.csv", **plan))
    assert len(ni) == 8 and ni.drop(columns="wall_s").equals(zi.drop(columns="wall_s")) and npf.equals(zpf)


def _contact_point(dy: float, dr) -> float:
    """Where the worn tread first touches the 60E1 head at the lateral offset dy: the minimum of
    the gap z_rail(y_t - rail_offset + dy) + dr(y_t) (DESIGN 6.3), searched on a 1 um grid."""
    y = np.arange(0.015, 0.045, 1e-6)
    return float(y[np.argmin(rail_z(y - RAIL_OFFSET + dy) + dr(y))])


@pytest.fixture(scope="module")
def first_iterations(folder):
    return {start: _run(_study(folder, start)) for start in (None, "uniform.csv", "groove.csv")}


def _rows(tables):
    iterations, _ = tables
    return {w: iterations[iterations["wheel"] == w].iloc[0] for w in WHEELS}


def test_a_uniform_radius_loss_moves_no_contact(first_iterations):
    """A constant radius loss adds a constant to the gap: the contact point and the patch stay
    (the wheel only rolls on a radius 50 um smaller, 2e-4 of R0)."""
    new, uniform = _rows(first_iterations[None]), _rows(first_iterations["uniform.csv"])
    for w in WHEELS:
        assert abs(uniform[w]["yc_mean_mm"] - new[w]["yc_mean_mm"]) < 0.01
        assert uniform[w]["p0_max_MPa"] == pytest.approx(new[w]["p0_max_MPa"], rel=1e-3)
        assert uniform[w]["depth_max"] == pytest.approx(new[w]["depth_max"], rel=1e-2)


def test_a_groove_beside_the_contact_moves_it_away_by_the_gap_s_minimum(first_iterations):
    """The groove at 35 mm raises the gap on the contact's outer side: the contact moves inwards
    by what the gap's minimum moves at the lateral offset the new wheel ran with (dy from its
    contact, rail_offset - yc), within 20 % (the offset varies over the cycle, and the groove
    guides the crane laterally)."""
    new, groove = _rows(first_iterations[None]), _rows(first_iterations["groove.csv"])
    for w in WHEELS:
        yc_new = new[w]["yc_mean_mm"] * 1e-3
        dy = RAIL_OFFSET - yc_new
        assert _contact_point(dy, lambda y: 0.0 * y) == pytest.approx(yc_new, abs=2e-6)
        expected = _contact_point(dy, _groove) - yc_new
        assert expected < -1e-3  # the geometry alone moves it by more than a millimetre
        assert groove[w]["yc_mean_mm"] * 1e-3 - yc_new == pytest.approx(expected, rel=0.2)
        assert groove[w]["depth_max_y"] < new[w]["depth_max_y"]


@pytest.mark.parametrize("start", ["uniform.csv", "groove.csv"])
def test_the_paper_scheme_counts_the_wear_from_the_start_profile(first_iterations, folder, start):
    """Iteration 0 of profiles.parquet is the start profile with no wear; iteration 1's profile
    is the start plus the wear, and depth_max is the wear's largest value, not the start's."""
    iterations, profiles = first_iterations[start]
    begin = _study(folder, start)
    for w in WHEELS:
        p = profiles[profiles["wheel"] == w]
        p0, p1 = p[p["iteration"] == 0], p[p["iteration"] == 1]
        assert np.array_equal(p0["wheel_dr"].to_numpy(), begin.start_profile(w)) and (p0["wear"] == 0.0).all()
        np.testing.assert_allclose(p1["wheel_dr"].to_numpy() - p0["wheel_dr"].to_numpy(), p1["wear"].to_numpy(),
                                   rtol=0, atol=1e-18)
        row = iterations[iterations["wheel"] == w].iloc[0]
        assert row["depth_max"] == p1["wear"].max() and 0.0 < row["depth_max"] < 0.5 * UNIFORM


def test_the_life_starts_from_the_start_profile_and_counts_the_wear_from_it(folder):
    """One Euler step of 100 cycles from the groove, with and without update: the step's contact
    moved away from the groove as the gap's minimum says, the no_update variant's profile stays the
    start profile, the wear of both counts from it."""
    plan = {"study": {"profile_update": "both"}, **_life(1)}
    new_i, _ = _run(_study(folder, None, **plan))
    iterations, profiles = _run(_study(folder, "groove.csv", **plan))
    begin = _study(folder, "groove.csv")
    for v in ("update", "no_update"):
        for w in WHEELS:
            p = profiles[(profiles["variant"] == v) & (profiles["wheel"] == w)]
            p0, p1 = p[p["iteration"] == 0], p[p["iteration"] == 1]
            assert np.array_equal(p0["wheel_dr"].to_numpy(), begin.start_profile(w)) and (p0["wear"] == 0.0).all()
            after = p1["wheel_dr"].to_numpy() - p0["wheel_dr"].to_numpy()
            np.testing.assert_allclose(after, p1["wear"].to_numpy() if v == "update" else 0.0, rtol=0, atol=1e-18)
            row = iterations[(iterations["variant"] == v) & (iterations["wheel"] == w)].iloc[0]
            assert row["depth_max"] == p1["wear"].max() and 0.0 < row["depth_max"] < GROOVE[0]
            yc_new = new_i[(new_i["variant"] == v) & (new_i["wheel"] == w)].iloc[0]["yc_mean_mm"] * 1e-3
            expected = _contact_point(RAIL_OFFSET - yc_new, _groove) - yc_new
            # the evaluation's counted cycle is the fifth from rest: the groove has guided the crane longer
            # than in one cycle (DESIGN 10.3), so the same direction and order (measured 1.2 times)
            assert 0.5 * expected > row["yc_mean_mm"] * 1e-3 - yc_new > 2.0 * expected
    assert set(EVOLUTION_COLUMNS) <= set(iterations.columns)
