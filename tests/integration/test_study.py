"""The study runner end to end, co-simulated (issue 5, parts 5 and 6): what the wear iteration
loop computes (volume kept, step independence, chunks against one piece, the chunks'
combination) and how it fails (an FMU failure mid-study, a bad study file, the CLI).

Each study here runs one to four double cycles of the paper crane (about 86 s of crane time
each) in this process (workers = 0)."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import orchestrator.runner as runner
from components.motion import schedule
from components.variables import TREAD_POINTS
from components.wear.amplify import amplify
from components.wear.grid import TreadGrid
from components.wear.paper import PAPER_VOLUME_FRACTION
from components.wear.profile import combine_chunks, profile_update
from fmus.examples import LAG
from orchestrator.results import read_meta
from orchestrator.runner import StudyError, WheelState, chunk_specs, run_chunk, run_study
from orchestrator.study import parse_study
from support import cranewear

ROOT = Path(__file__).resolve().parents[2]
WHEELS = ("front", "rear")
#: A crane whose state does not carry over from one cycle to the next: the mast's vibration
#: dies out during the 8 s handling (zeta 0.3 instead of 0.02) and a straight rail leaves no
#: lateral offset frozen at standstill (DESIGN 5.6).
SETTLING_CRANE = {"zeta_mast": 0.3, "irr_rms": 0.0}


@pytest.fixture(scope="module", autouse=True)
def fmus(fmu_path):
    """The project's FMUs, built (or found up to date) once."""
    return {name: fmu_path(name) for name in ("motion", "crane", "contact", "wear")}


def _study(tmp_path=None, crane=None, **sections):
    """A study of the paper crane; ``study``, ``wear``, ... override its sections."""
    raw = {"study": {"iterations": 1, "cycles_per_iteration": 1, "chunks": 1, "workers": 0, "profile_update": False,
                     **sections.pop("study", {})},
           "motion": {"mode": "double"}, "crane": crane or {}, **sections}
    if tmp_path is not None:
        raw["study"]["output"] = str(tmp_path / "out")
    return parse_study(raw)


def _run(study, write=False):
    return run_study(study, progress=False, write=write)


def _rel(a, b) -> float:
    """Largest difference relative to the largest value."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


# ---- volume -------------------------------------------------------------------------------------


def test_strip_grid_volume_equals_its_archard_volume_in_a_cosimulated_cycle():
    """Strip method: the grid keeps the Archard volume of the run exactly (DESIGN 7.4); the
    paper's eq. (6) beside it carries its 80 % (1.5 * 8/15) on the 1 mm grid."""
    r = _run(_study(study={"compare_methods": True}, wear={"method": "strip", "amplification": "none"}))
    grid = TreadGrid()
    for w in WHEELS:
        strip, paper = r.first[f"wear_{w}"], r.first[f"wear_{w}_paper"]
        assert strip["volume"] > 0.0
        assert strip["volume"] == pytest.approx(strip["volume_archard"], rel=1e-9)
        assert strip["grid"].sum() * grid.cell_area == pytest.approx(strip["volume"], rel=1e-9)
        assert strip["volume_lost"] == 0.0
        assert paper["volume"] / paper["volume_archard"] == pytest.approx(PAPER_VOLUME_FRACTION, rel=0.03)
        assert paper["grid"].sum() * grid.cell_area == pytest.approx(paper["volume"], rel=1e-9)
    front, rear = r.first["wear_front"]["volume"], r.first["wear_rear"]["volume"]
    assert front > 100 * rear  # the driven front wheel carries the inertia forces, the idle rear one rolling resistance


# ---- communication step -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def by_step():
    """One double cycle at H = 1, 2.5 and 5 ms, strip method with the paper method beside it."""
    return {h: _run(_study(study={"step": h, "compare_methods": True}, wear={"method": "strip", "amplification": "none"})).first
            for h in (0.001, 0.0025, 0.005)}


@pytest.mark.parametrize("instance", ["wear_front", "wear_rear", "wear_front_paper", "wear_rear_paper"])
def test_wear_does_not_depend_on_the_communication_step(by_step, instance):
    """Wear volume and maximum depth at 2.5 and 5 ms agree with 1 ms within 2 % (issue 10;
    measured at 5 ms: front -0.09 %, rear -1.48 % (strip), -0.05 %, -0.35 % (paper)).  The
    crane integrates the contact's creep law inside its step (DESIGN 5.5), so what is left is
    the O(H) lag of the law's fit and of the references held over a step.  At 10 ms (beyond the
    crane's 5 ms sub-step) the position loop sees the held x_ref as a sawtooth (DESIGN 5.4) and
    the wear moves by -3.5 to -5 %."""
    ref = by_step[0.001][instance]
    for h in (0.0025, 0.005):
        got = by_step[h][instance]
        assert got["volume"] == pytest.approx(ref["volume"], rel=0.02), h
        assert got["depth_profile"].max() == pytest.approx(ref["depth_profile"].max(), rel=0.02), h
        assert got["volume_archard"] == pytest.approx(ref["volume_archard"], rel=0.02), h


# ---- chunks -------------------------------------------------------------------------------------


def _chunked(n_chunks, crane=None, method="strip"):
    s = _study(crane=crane, study={"cycles_per_iteration": 4, "chunks": n_chunks},
               wear={"method": method, "amplification": "normal", "N_amp": 100})
    return _run(s).first


@pytest.fixture(scope="module")
def settled():
    return {n: _chunked(n, SETTLING_CRANE) for n in (1, 2, 4)}


@pytest.fixture(scope="module")
def default_crane():
    return {n: _chunked(n) for n in (1, 2, 4)}


@pytest.mark.parametrize("n_chunks", [2, 4])
def test_a_chunked_iteration_equals_one_piece(settled, n_chunks):
    """4 cycles in 2 or 4 chunks against one piece, when no crane state carries over from cycle
    to cycle: the amplified increments and the depth profiles agree to 1e-5 (measured 5e-7).
    The idle rear wheel of this crane hardly wears: on a straight rail it never reaches the guide
    rollers, and its rolling-resistance creepage (2e-5) leaves only the trailing-edge slip zone
    of the strip-exact solution, of relative length |w| xl / (2 mu q) ~ 1e-3 (Kalker's strip
    theory; FASTSIM's 12 elements never resolved it): its Archard volume is below 1e-3 of the
    front wheel's (measured 4.4e-4), and its chunks combine as exactly."""
    one, cut = settled[1]["wear_front"], settled[n_chunks]["wear_front"]
    assert _rel(cut["increment"], one["increment"]) < 1e-5
    assert _rel(cut["depth_profile"], one["depth_profile"]) < 1e-5
    assert cut["volume"] == pytest.approx(one["volume"], rel=1e-5)
    for r in (settled[1], settled[n_chunks]):
        assert 0.0 < r["wear_rear"]["volume_archard"] < 1e-3 * r["wear_front"]["volume_archard"]
    rear_one, rear_cut = settled[1]["wear_rear"], settled[n_chunks]["wear_rear"]
    assert rear_cut["volume"] == pytest.approx(rear_one["volume"], rel=1e-5)


@pytest.mark.parametrize("n_chunks", [2, 4])
def test_chunk_starts_of_the_default_crane_leave_an_explained_residual(default_crane, n_chunks):
    """With the paper crane (mast damping 2 %, rail irregularity 0.5 mm rms) a chunk starts from
    rest, centred on the rail, while one piece enters the next cycle with the mast still ringing
    (its 1 Hz mode loses only 1 - exp(-2 pi 0.02 8) = 63 % of its amplitude in the 8 s handling)
    and with the lateral offset left at standstill (0.6 mm front, 1.3 mm rear after the first
    cycle).  Front wheel, measured: +0.3 % volume per chunk start, the profile shifted by the
    offset (L1 difference 2.7 % with 2 chunks, 5.9 % with 4).  The idle rear wheel wears mostly
    where the centred start brings it onto a guide roller in its first cycle (lateral creepage
    1e-4 there, 2e-9 elsewhere), and a little in the trailing-edge slip zone of its rolling
    resistance: every chunk start adds at most one piece's start, so its wear lies between one
    piece's and n_chunks times that.  The test above shows the residual goes away with that
    state."""
    one, cut = default_crane[1]["wear_front"], default_crane[n_chunks]["wear_front"]
    assert cut["volume"] == pytest.approx(one["volume"], rel=0.004 * (n_chunks - 1))
    l1 = np.abs(cut["depth_profile"] - one["depth_profile"]).sum() / one["depth_profile"].sum()
    assert l1 < 0.035 * (n_chunks - 1), l1
    assert _rel(cut["increment"], one["increment"]) < 0.03 * (n_chunks - 1)
    rear_one, rear_cut = default_crane[1]["wear_rear"], default_crane[n_chunks]["wear_rear"]
    assert rear_one["volume"] > 0.0
    assert rear_one["volume"] < rear_cut["volume"] <= n_chunks * rear_one["volume"] * (1.0 + 1e-3)


def test_the_runner_combines_chunks_as_combine_chunks_and_the_increments_are_linear(tmp_path):
    """The runner's profile increment is wheel_dr + sum over chunks of (wheel_dr_new - wheel_dr)
    (components.wear.profile.combine_chunks), and equals the amplification of the chunks'
    summed grid (amplification and smoothing are linear; the same seed in every chunk)."""
    study = _study(study={"cycles_per_iteration": 3, "chunks": 3},
                   wear={"method": "paper", "amplification": "normal", "N_amp": 50, "smoothing": 0.004, "seed": 5})
    start = 2e-6 * np.sin(np.linspace(0.0, np.pi, TREAD_POINTS))  # a worn profile to start from
    states = {w: WheelState(start.copy(), np.zeros(TREAD_POINTS)) for w in WHEELS}
    iteration = 2
    results = [run_chunk(s) for s in chunk_specs(study, "update", iteration, states, tmp_path, compare=False)]
    assert not any(r.error for r in results) and len(results) == 3
    grid = TreadGrid()
    for w in WHEELS:
        name = f"wear_{w}"
        comb = runner._combine(study, results, name, start)
        expected = combine_chunks(start, [r.outputs[name]["wheel_dr_new"] for r in results]) - start
        np.testing.assert_array_equal(comb["increment"], expected)
        summed = sum(r.grids[name] for r in results)
        amplified, _lost = amplify(summed, grid, 2, 50, 1e-3, study.wear.seed + iteration)
        whole = profile_update(grid, amplified, start, 0.004).wheel_dr_new - start
        assert np.abs(comb["increment"] - whole).max() < 1e-9 * np.abs(whole).max()
        assert comb["volume"] == pytest.approx(sum(r.outputs[name]["volume"] for r in results), rel=1e-12)
        assert all(np.any(r.grids[name] > 0) for r in results)  # every chunk wore


def test_linear_amplification_is_n_times_the_iteration():
    r = _run(_study(study={"chunks": 1}, wear={"amplification": "linear", "N_amp": 100}))
    for w in WHEELS:
        comb = r.first[f"wear_{w}"]
        assert _rel(comb["increment"], 100 * comb["depth_profile"]) < 1e-12


def test_iterations_accumulate_and_the_profile_update_reaches_the_next_iteration():
    """Three iterations of one FEM double cycle, deterministic ("gaussian") amplification.
    Without update every iteration starts from the new wheel and wears the same: the accumulated
    wear is k times the first (constant wear rate).  With update the next contact gets the worn
    profile (profiles.parquet: wheel_dr = accumulated wear), and its iterations differ."""
    r = _run(_study(study={"iterations": 3, "profile_update": "both"}, wear={"amplification": "gaussian", "N_amp": 20}))
    it = pd.DataFrame(r.iterations)
    prof = pd.DataFrame(r.profiles)
    assert sorted(it["real_cycles"].unique()) == [20, 40, 60]
    for w in WHEELS:
        same = prof[(prof["variant"] == "no_update") & (prof["wheel"] == w)]
        first = same[same["iteration"] == 1]["wear"].to_numpy()
        assert first.max() > 0.0
        for k in (2, 3):
            np.testing.assert_allclose(same[same["iteration"] == k]["wear"].to_numpy(), k * first, rtol=1e-9, atol=1e-18)
        assert (same["wheel_dr"] == 0.0).all()
        rates = it[(it["variant"] == "no_update") & (it["wheel"] == w)]["wear_rate_mm_per_1e4"].to_numpy()
        np.testing.assert_allclose(rates, rates[0], rtol=1e-9)
        upd = prof[(prof["variant"] == "update") & (prof["wheel"] == w)]
        np.testing.assert_array_equal(upd["wheel_dr"].to_numpy(), upd["wear"].to_numpy())
        np.testing.assert_array_equal(upd[upd["iteration"] == 1]["wear"].to_numpy(), first)
    front_update = prof[(prof["variant"] == "update") & (prof["wheel"] == "front") & (prof["iteration"] == 3)]["wear"].to_numpy()
    front_same = prof[(prof["variant"] == "no_update") & (prof["wheel"] == "front") & (prof["iteration"] == 3)]["wear"].to_numpy()
    assert np.abs(front_update - front_same).max() > 1e-3 * front_same.max()  # the worn profile changed the contact


# ---- failures -----------------------------------------------------------------------------------


def _failing_in_iteration(monkeypatch, lag_fmu, failing_iteration, **probe):
    """chunk_specs with a probe instance (the lag FMU, unconnected) that fails in one iteration."""
    original = runner.chunk_specs

    def specs(study, variant, iteration, *args, **kwargs):
        out = original(study, variant, iteration, *args, **kwargs)
        if iteration != failing_iteration:
            return out
        patched = []
        for spec in out:
            system = dict(spec.system)
            system["instances"] = {**system["instances"], "probe": {"fmu": lag_fmu, "parameters": {"tau": 0.1, **probe}}}
            patched.append(dataclasses.replace(spec, system=system))
        return patched

    monkeypatch.setattr(runner, "chunk_specs", specs)


def _check_partial(out: Path, error_pattern: str, finished: int, variants=("update",)):
    """The iterations finished before the failure are on disk, marked incomplete with the error."""
    for table in ("iterations.parquet", "profiles.parquet"):
        meta = read_meta(out / table)
        assert meta["cranewear.complete"] == "false"
        assert re.search(error_pattern, meta["cranewear.error"]), meta["cranewear.error"]
    it = pd.read_parquet(out / "iterations.parquet")
    assert sorted(it["iteration"].unique()) == list(range(1, finished + 1))
    assert len(it) == finished * len(WHEELS) * len(variants)
    assert (it["depth_max"] > 0).all()
    prof = pd.read_parquet(out / "profiles.parquet")
    assert prof["iteration"].max() == finished


@pytest.mark.parametrize("where, probe, pattern", [
    ("doStep", {"fail_at": 30.0}, r"iteration 2, variant update, chunk 0: instance 'probe': fmi2DoStep returned Error at t = 30\.000"),
    ("initialization", {"tau": -1.0}, r"iteration 2, variant update, chunk 0: instance 'probe': \w+ returned Error at t = 0\.0"),
])
def test_an_fmu_failure_stops_the_study_and_keeps_the_finished_iterations(monkeypatch, fmu_path, tmp_path, where, probe, pattern):
    _failing_in_iteration(monkeypatch, fmu_path(LAG), 1, **probe)
    study = _study(tmp_path, study={"iterations": 3, "profile_update": True})
    with pytest.raises(StudyError, match=pattern) as info:
        _run(study, write=True)
    assert "1 iteration finished before, kept in" in str(info.value)
    assert "tau = -1: must be > 0" in str(info.value) if where == "initialization" else "failing on purpose" in str(info.value)
    _check_partial(study.output, pattern, finished=1)

    from orchestrator.report import write_report

    report = write_report(study.output).read_text()  # the partial results still give a report
    assert "**Incomplete results**" in report and "'probe'" in report


def test_a_failure_in_the_first_iteration_leaves_an_empty_marked_table(monkeypatch, fmu_path, tmp_path):
    _failing_in_iteration(monkeypatch, fmu_path(LAG), 0, fail_at=1.0)
    study = _study(tmp_path, study={"iterations": 2})
    with pytest.raises(StudyError, match=r"iteration 1, .*'probe': fmi2DoStep returned Error at t = 1\.000"):
        _run(study, write=True)
    meta = read_meta(study.output / "iterations.parquet")
    assert meta["cranewear.complete"] == "false" and "'probe'" in meta["cranewear.error"]
    assert len(pd.read_parquet(study.output / "iterations.parquet")) == 0


# ---- the command line ---------------------------------------------------------------------------

SMALL_STUDY = """
[study]
name = "small"
output = "{out}"
iterations = 2
cycles_per_iteration = 1
chunks = 1
workers = 0
profile_update = "both"
compare_methods = true

[motion]
mode = "double"

[wear]
method = "paper"
amplification = "normal"
N_amp = 10
"""


_cranewear = cranewear


def test_cranewear_run_writes_the_tables_report_and_plots(tmp_path):
    """``cranewear run STUDY --out DIR``: DIR (not the file's output) gets everything."""
    out = tmp_path / "results"
    path = tmp_path / "small.toml"
    path.write_text(SMALL_STUDY.format(out=tmp_path / "unused"))
    done = _cranewear("run", str(path), "--out", str(out), "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert not (tmp_path / "unused").exists()
    last = done.stdout.strip().splitlines()[-1]
    m = re.fullmatch(r"study wall time: (\d+\.\d) s; simulated time: (\d+\.\d) s", last)
    assert m, last
    cycle = schedule(mode=2, first_cycle=0, n_cycles=1).duration
    # iteration 1 is shared by both variants, iteration 2 runs once per variant: three cycles
    assert float(m.group(2)) == pytest.approx(3 * cycle, abs=0.2)
    for name in ("iterations.parquet", "profiles.parquet", "first_iteration.parquet", "report.md", "fig6_methods.png",
                 "fig7_amplification.png", "fig8_iterations.png", "profiles.png"):
        assert (out / name).stat().st_size > 0, name
    assert read_meta(out / "iterations.parquet")["cranewear.complete"] == "true"
    it = pd.read_parquet(out / "iterations.parquet")
    assert sorted(it["variant"].unique()) == ["no_update", "update"] and it["iteration"].max() == 2
    assert set(it["real_cycles"]) == {10, 20}


def test_cranewear_run_with_a_bad_study_lists_every_problem_and_writes_nothing(tmp_path):
    out = tmp_path / "results"
    path = tmp_path / "bad.toml"
    path.write_text(SMALL_STUDY.format(out=out).replace("N_amp = 10", "N_amp = 0\nspeed = 3")
                    .replace('mode = "double"', 'mode = "triple"') + "\n[rails]\nkind = 1\n")
    done = _cranewear("run", str(path), "--quiet", cwd=tmp_path)
    assert done.returncode != 0
    assert "Traceback" not in done.stderr and done.stdout == ""
    err = done.stderr
    assert err.count("error:") == 1 and "4 problems" in err
    for place in ("[rails]", "[wear] N_amp", "[wear] speed", "[motion] mode"):
        assert place in err, err
    assert not out.exists()


def test_cranewear_run_reports_an_fmu_failure_with_instance_and_time(monkeypatch, fmu_path, tmp_path, capsys):
    from orchestrator.cli import main

    _failing_in_iteration(monkeypatch, fmu_path(LAG), 1, fail_at=30.0)
    out = tmp_path / "results"
    path = tmp_path / "small.toml"
    path.write_text(SMALL_STUDY.format(out=out).replace('profile_update = "both"', "profile_update = true"))
    assert main(["run", str(path), "--quiet"]) == 1  # a failed run (2 is for bad input)
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert re.search(r"iteration 2, variant update, chunk 0: instance 'probe': fmi2DoStep returned Error at t = 30\.000", err), err
    _check_partial(out, r"instance 'probe'", finished=1)


# ---- on dask workers ----------------------------------------------------------------------------


def test_chunks_on_dask_workers_give_what_they_give_in_this_process():
    """Two chunks on two worker processes: the same numbers as run here, bit for bit."""
    def run(workers):
        return _run(_study(study={"cycles_per_iteration": 2, "chunks": 2, "workers": workers},
                           wear={"amplification": "normal", "N_amp": 10})).first

    here, there = run(0), run(2)
    for w in WHEELS:
        for key in ("increment", "depth_profile", "grid"):
            np.testing.assert_array_equal(there[f"wear_{w}"][key], here[f"wear_{w}"][key])
        assert there[f"wear_{w}"]["volume"] == here[f"wear_{w}"]["volume"]


def test_an_fmu_failure_on_a_dask_worker_stops_the_study_with_instance_and_time(monkeypatch, fmu_path, tmp_path):
    _failing_in_iteration(monkeypatch, fmu_path(LAG), 1, fail_at=30.0)
    study = _study(tmp_path, study={"iterations": 2, "cycles_per_iteration": 2, "chunks": 2, "workers": 2, "profile_update": True})
    pattern = r"iteration 2, variant update, chunk 0: instance 'probe': fmi2DoStep returned Error at t = 30\.000"
    with pytest.raises(StudyError, match=pattern):
        _run(study, write=True)
    _check_partial(study.output, pattern, finished=1)


# ---- what the contact did -----------------------------------------------------------------------


@pytest.mark.parametrize("method", ["paper", "strip"])
def test_the_iterations_say_what_the_contact_did(method):
    """One double cycle on the new wheel: the contact statistics of the iteration table are those
    of the Hertz patch of the wheel loads the cycle sees (the Kik-Piotrowski patch equals Hertz's
    on the new wheel, DESIGN 6.4): the peak pressures lie between Hertz's p0 at half and at 1.5
    times the static load (the mast's load transfer while the crane accelerates), a single patch, mean semi-axes within 15 % of the static Hertz
    patch's, and the Jendel shares sum to one (all mild here: v_s < 0.2 m/s and p < 0.8 H)."""
    from components.contact.hertz import nominal_patch

    r = _run(_study(wear={"method": method, "amplification": "none"}))
    row = next(x for x in r.iterations if x["wheel"] == "front")
    a, b, p0 = nominal_patch(68000.0)
    assert nominal_patch(0.5 * 68000.0)[2] * 1e-6 < row["p0_mean_MPa"] <= row["p0_max_MPa"] < nominal_patch(1.5 * 68000.0)[2] * 1e-6
    assert row["a_mean_mm"] == pytest.approx(a * 1e3, rel=0.15) and row["b_mean_mm"] == pytest.approx(b * 1e3, rel=0.15)
    assert row["multi_patch_share"] == 0.0
    shares = [row[f"jendel_{k}_share"] for k in range(1, 5)]
    assert sum(shares) == pytest.approx(1.0, rel=1e-12) and shares[0] == pytest.approx(1.0)
    # the contact sat where the wear is, spread by less than the patch's half-width; the driven
    # wheel slipped in a few steps of the cycle (the wiring contact -> wear carries gross_slip),
    # the idle wheel, which only rolls against its rolling resistance, never
    rear = next(x for x in r.iterations if x["wheel"] == "rear")
    assert row["yc_mean_mm"] == pytest.approx(row["depth_max_y"] * 1e3, abs=1.0) and 0.0 < row["yc_std_mm"] < b * 1e3
    assert 0.0 < row["gross_slip_time_share"] < 0.05 and row["gross_slip_time_share"] < row["gross_slip_volume_share"] < 1.0
    assert rear["gross_slip_time_share"] == rear["gross_slip_volume_share"] == 0.0


def test_fig7_shows_the_studys_n_whatever_n_the_first_update_ran_with(tmp_path):
    """Fig. 7's curves (first_iteration.parquet) are the first iteration amplified at the study's
    N = N_amp, independent of a cap that lowered the update's N: a capped and an uncapped run give
    the same curves; the normal amplification keeps the linear factor's volume (eq. 7 only moves
    wear sideways; nothing reaches the tread's edges here) and lowers its peak."""
    import pandas as pd

    def fig7(folder, cap):
        s = _study(folder, study={"profile_update": True, "max_update": cap},
                   wear={"amplification": "normal", "N_amp": 100})
        r = _run(s, write=True)
        return r, pd.read_parquet(folder / "out" / "first_iteration.parquet")

    capped, f_capped = fig7(tmp_path / "capped", 2e-6)
    free, f_free = fig7(tmp_path / "free", 0.0)
    assert capped.iterations[0]["amplification"] < 100 == free.iterations[0]["amplification"]
    np.testing.assert_allclose(f_capped["amplified"], f_free["amplified"], rtol=1e-12, atol=0.0)
    front = f_free[f_free["instance"] == "wear_front"]
    assert front["amplified"].sum() == pytest.approx(front["linear"].sum(), rel=1e-3)
    assert front["amplified"].max() < front["linear"].max()


def test_a_variant_that_fails_stops_alone_and_the_other_finishes(monkeypatch, fmu_path, tmp_path):
    """Issue 20: the update variant's FMU fails in iteration 2; the no_update variant runs its
    three iterations, the study completes, and the tables and the result name the stopped
    variant with the instance, the time and the status."""
    original = runner.chunk_specs
    lag = fmu_path(LAG)

    def specs(study, variant, iteration, *args, **kwargs):
        out = original(study, variant, iteration, *args, **kwargs)
        if variant != "update" or iteration != 1:
            return out
        return [dataclasses.replace(s, system={**s.system, "instances": {
            **s.system["instances"], "probe": {"fmu": lag, "parameters": {"tau": 0.1, "fail_at": 1.0}}}}) for s in out]

    monkeypatch.setattr(runner, "chunk_specs", specs)
    study = _study(tmp_path, study={"iterations": 3, "profile_update": "both"})
    result = _run(study, write=True)
    assert result.complete and set(result.stopped) == {"update"}
    assert re.search(r"iteration 2, variant update, chunk 0: instance 'probe': fmi2DoStep returned Error at t = 1\.000",
                     result.stopped["update"])
    it = pd.read_parquet(study.output / "iterations.parquet")
    assert sorted(it[it["variant"] == "no_update"]["iteration"].unique()) == [1, 2, 3]
    assert sorted(it[it["variant"] == "update"]["iteration"].unique()) == [1]
    meta = read_meta(study.output / "iterations.parquet")
    assert meta["cranewear.complete"] == "true" and "'probe'" in json.loads(meta["cranewear.stopped"])["update"]
