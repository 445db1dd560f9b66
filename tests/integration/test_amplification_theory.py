"""Brute force against amplification at small size (issue 13 item 6): the first iteration of a
study without amplification and of amplified ones agree where theory says they must -- linear
N = 1 is no amplification, linear N is N times the unamplified increment, eq. (7)'s normal
amplification keeps N times the volume (what it shifts off the tread counted as lost) -- and a
tiny studies/brute_force.toml (2 iterations of 1 cycle) stands for one real cycle per simulated
one, its profile updated after each.  One double cycle per study, in this process."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import orchestrator.runner as runner
from components.wear.grid import TreadGrid
from orchestrator.runner import run_study
from orchestrator.study import parse_study, read_toml

ROOT = Path(__file__).resolve().parents[2]
WHEELS = ("front", "rear")


@pytest.fixture(scope="module", autouse=True)
def fmus(fmu_path):
    return {name: fmu_path(name) for name in ("motion", "crane", "contact", "wear")}


def _first(amplification: str, n_amp: int = 1, sigma=1e-3):
    study = parse_study({"study": {"iterations": 1, "cycles_per_iteration": 1, "chunks": 1, "workers": 0,
                                   "profile_update": True},
                         "motion": {"mode": "double"},
                         "wear": {"method": "strip", "amplification": amplification, "N_amp": n_amp, "sigma": sigma,
                                  "seed": 11}})
    return study, run_study(study, progress=False, write=False)


@pytest.fixture(scope="module")
def unamplified():
    return _first("none")


def test_linear_amplification_with_n_1_is_no_amplification(unamplified):
    _, none = unamplified
    _, one = _first("linear", 1)
    for w in WHEELS:
        a, b = none.first[f"wear_{w}"], one.first[f"wear_{w}"]
        np.testing.assert_array_equal(a["grid"], b["grid"])
        np.testing.assert_array_equal(a["increment"], b["increment"])
    assert [r["real_cycles"] for r in one.iterations] == [r["real_cycles"] for r in none.iterations] == [1, 1]


def test_linear_amplification_is_n_times_the_unamplified_increment(unamplified):
    _, none = unamplified
    _, seven = _first("linear", 7)
    for w in WHEELS:
        base = none.first[f"wear_{w}"]["increment"]
        assert np.any(base > 0)
        np.testing.assert_allclose(seven.first[f"wear_{w}"]["increment"], 7 * base, rtol=1e-12, atol=1e-22)
    assert {r["real_cycles"] for r in seven.iterations} == {7}


@pytest.mark.parametrize("sigma", [1e-3, "measured"])
def test_normal_amplification_keeps_n_times_the_volume(unamplified, sigma):
    """Sum of the amplified grid + the volume the wear FMU says left the tread = N x the
    unamplified grid's volume; the wear stays where it was on average (centroid within the
    shifts' mean, a few sigma / sqrt(N))."""
    _, none = unamplified
    study, normal = _first("normal", 25, sigma)
    area = TreadGrid().cell_area
    for w in WHEELS:
        comb = normal.first[f"wear_{w}"]
        np.testing.assert_array_equal(comb["grid"], none.first[f"wear_{w}"]["grid"])  # the same simulation
        used = runner.sigma_of(study, comb)
        amplified = runner._amplified_grid(study, comb["grid"], study.wear.seed, 25, used)
        kept = amplified.sum() * area + comb["volume_lost"]
        assert kept == pytest.approx(25 * comb["grid"].sum() * area, rel=1e-12)
        columns = (np.arange(comb["grid"].shape[1]) + 0.5)
        centre = columns @ comb["grid"].sum(axis=0) / comb["grid"].sum()
        moved = columns @ amplified.sum(axis=0) / amplified.sum()
        assert abs(moved - centre) < 4 * used * 1e3 / 5  # mm columns: 4 standard errors of the mean shift


def test_a_tiny_brute_force_study_counts_real_cycles_one_to_one_and_updates_every_iteration():
    raw = read_toml(ROOT / "studies" / "brute_force.toml")
    raw["study"].update(iterations=2, cycles_per_iteration=1, chunks=1, workers=0)
    study = parse_study(raw)
    result = run_study(study, progress=False, write=False)
    front = [r for r in result.iterations if r["wheel"] == "front"]
    assert [r["real_cycles"] for r in front] == [1, 2] and {r["amplification"] for r in front} == {1}
    assert all(r["volume"] == r["volume_unamplified"] > 0 for r in front)
    assert front[1]["depth_max"] > front[0]["depth_max"] > 0
    profile_after_1 = [p["wheel_dr"] for p in result.profiles if p["iteration"] == 1 and p["wheel"] == "front"]
    wear_after_1 = [p["wear"] for p in result.profiles if p["iteration"] == 1 and p["wheel"] == "front"]
    assert profile_after_1 == wear_after_1 and max(profile_after_1) > 0  # the update reached the profile
