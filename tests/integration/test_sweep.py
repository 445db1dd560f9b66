"""Sweeps end to end: the same dataset serially and on two dask worker processes, resume after a
kill, a dead worker's case rerun, failed cases recorded, and the dataset schema and metadata."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pyarrow.dataset as ds
import pyarrow.parquet as pq
import pytest

from orchestrator import dataset
from orchestrator.engine.errors import ConfigError
from orchestrator.results import fmu_guids
from orchestrator.sweep import parse_sweep_study, run_sweep

SWEEP_TOML = """
[study]
name = "tiny"
iterations = 2
cycles_per_iteration = 2
profile_update = true
wear_limit = 1.0e-3

[motion]
mode = "double"
placement = "random"

[sweep]
mode = "zip"

[sweep.axes]
"motion.m_load" = [1000.0, 2500.0, 1500.0, 2000.0]
"wheel.friction" = [0.2, 0.3, 0.25, 0.2]
"motion.seed" = [1, 2, 3, 4]
"""
KEYS = {"iterations": ["case", "variant", "iteration", "wheel"], "profiles": ["case", "variant", "iteration", "wheel", "y"]}
ITERATION_COLUMNS = ["variant", "iteration", "wheel", "real_cycles", "simulated_cycles", "depth_max", "depth_max_mm",
                     "depth_max_y", "volume"]


def tiny_raw() -> dict:
    import tomllib

    return tomllib.loads(SWEEP_TOML)


def frames(out: Path) -> dict[str, pd.DataFrame]:
    return {t: dataset.read_table(out / "dataset", t).sort_values(KEYS[t]).reset_index(drop=True) for t in KEYS}


def assert_same_dataset(a: Path, b: Path) -> None:
    fa, fb = frames(a), frames(b)
    for t in KEYS:
        assert not fa[t].duplicated(KEYS[t]).any()
        pd.testing.assert_frame_equal(fa[t], fb[t], check_exact=True)


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("serial")
    result = run_sweep(parse_sweep_study(tiny_raw(), "tiny.toml", out), progress=False, workers=0)
    assert result.ran == [0, 1, 2, 3] and not result.failed
    return out


def test_two_worker_processes_give_the_serial_dataset(serial, tmp_path):
    result = run_sweep(parse_sweep_study(tiny_raw(), "tiny.toml", tmp_path), progress=False, workers=2)
    assert result.ran == [0, 1, 2, 3] and not result.failed
    assert_same_dataset(serial, tmp_path)


def test_running_again_skips_every_finished_case(serial):
    before = {p: p.stat().st_mtime_ns for p in (serial / "dataset").rglob("*.parquet")}
    result = run_sweep(parse_sweep_study(tiny_raw(), "tiny.toml", serial), progress=False, workers=0)
    assert result.ran == [] and result.skipped == [0, 1, 2, 3]
    assert {p: p.stat().st_mtime_ns for p in (serial / "dataset").rglob("*.parquet")} == before


def test_dataset_schema_and_metadata_are_as_documented(serial):
    raw = tiny_raw()
    params = [dict(zip(raw["sweep"]["axes"], v)) for v in zip(*raw["sweep"]["axes"].values())]
    it = pd.read_parquet(serial / "dataset" / "iterations")  # plain pandas reads the hive layout
    assert set(ITERATION_COLUMNS) <= set(it.columns) and {"case", "motion.m_load", "wheel.friction", "motion.seed"} <= set(it.columns)
    assert sorted(it["case"].astype(int).unique()) == [0, 1, 2, 3]
    assert len(it) == 4 * 2 * 2  # cases x iterations x wheels
    prof = ds.dataset(str(serial / "dataset" / "profiles"), format="parquet", partitioning="hive").to_table()
    assert {"case", "variant", "iteration", "wheel", "real_cycles", "y", "wheel_dr", "wear"} <= set(prof.column_names)
    assert prof.num_rows == 4 * 3 * 2 * 61  # cases x (new wheel + 2 iterations) x wheels x tread points
    guids = fmu_guids()
    manifest = json.loads((serial / "manifest.json").read_text())
    for case in range(4):
        for table in ("iterations", "profiles"):
            path = serial / "dataset" / table / f"case={case:04d}" / "part-0.parquet"
            meta = dataset.read_meta(path)
            assert meta["cranewear.case"] == str(case)
            assert json.loads(meta["cranewear.parameters"]) == params[case]
            assert json.loads(meta["cranewear.seeds"]) == {"motion.seed": case + 1, "crane.irr_seed": 1.0, "wear.seed": 1}
            assert json.loads(meta["cranewear.fmus"]) == guids and set(guids) == {"motion", "crane", "contact", "wear"}
            assert {"python", "numpy", "pyarrow", "fmpy", "casadi", "cranewear"} <= set(json.loads(meta["cranewear.versions"]))
            config = json.loads(meta["cranewear.config"])
            assert config["motion"]["m_load"] == params[case]["motion.m_load"] and config["study"]["workers"] == 0
            assert meta["cranewear.case_hash"] == manifest["cases"][f"case={case:04d}"]["case_hash"]
        rows = it[it["case"].astype(int) == case]
        assert (rows["wheel.friction"] == params[case]["wheel.friction"]).all()
        entry = manifest["cases"][f"case={case:04d}"]
        assert entry["status"] == "done" and entry["error"] == "" and entry["parameters"] == params[case]
        assert entry["wall_time"] > 0
    assert manifest["tables"] == ["profiles", "iterations"] and manifest["axes"] == list(raw["sweep"]["axes"])
    assert not [p for p in (serial / "dataset").rglob(".tmp-*")]
    # the depth grows with every iteration of each case, as the real cycles do
    for _, g in it.groupby(["case", "wheel"]):
        g = g.sort_values("iteration")
        assert (g["depth_max"].diff().dropna() >= 0).all() and (g["real_cycles"].to_numpy() == [200, 400]).all()


def test_killed_sweep_resumes_to_the_uninterrupted_dataset(serial, tmp_path):
    study = tmp_path / "tiny.toml"
    study.write_text(SWEEP_TOML)
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "orchestrator.cli", "sweep", str(study), "--out", str(out), "--workers", "1",
                             "--quiet"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 90
        while not dataset.finished_cases(out / "dataset") and time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the sweep and its dask workers, midway
        proc.wait()
    done = sorted(dataset.finished_cases(out / "dataset"))
    assert 1 <= len(done) < 4, f"the kill came too late or too early: finished {done}"
    raw = tiny_raw()
    result = run_sweep(parse_sweep_study(raw, str(study), out), progress=False, workers=0)
    assert result.skipped == done and sorted(result.ran + result.skipped) == [0, 1, 2, 3]
    assert_same_dataset(serial, out)
    assert all(e["status"] == "done" for e in json.loads((out / "manifest.json").read_text())["cases"].values())


def test_a_dead_workers_case_runs_again_and_is_written_once(serial, tmp_path):
    """On an existing cluster named by dask's ``scheduler-address`` (DASK_SCHEDULER_ADDRESS), one worker killed mid-case."""
    import logging

    import dask
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.CRITICAL) as cluster, \
            Client(cluster) as client, dask.config.set({"scheduler-address": cluster.scheduler_address}):
        sweep = parse_sweep_study(tiny_raw(), "tiny.toml", tmp_path)
        box = {}
        runner = threading.Thread(target=lambda: box.update(result=run_sweep(sweep, progress=False)))
        runner.start()
        pids = client.run(os.getpid)
        killed = None
        deadline = time.monotonic() + 60
        while killed is None and time.monotonic() < deadline:
            busy = [w for w, tasks in client.processing().items() if tasks]
            if busy and busy[0] in pids:
                killed = pids[busy[0]]
                os.kill(killed, signal.SIGKILL)
            time.sleep(0.05)
        runner.join(120)
    assert killed is not None
    result = box["result"]
    assert result.ran == [0, 1, 2, 3] and not result.failed
    assert_same_dataset(serial, tmp_path)


def test_a_failing_case_is_recorded_and_the_others_go_on(serial, tmp_path, monkeypatch):
    from orchestrator import runner

    real = runner.run_study

    def failing(study, **kw):
        if study.motion["m_load"] == 2500.0:
            raise runner.StudyError("the study stopped: iteration 1, variant update, chunk 0: instance 'crane' diverged")
        return real(study, **kw)

    monkeypatch.setattr(runner, "run_study", failing)
    result = run_sweep(parse_sweep_study(tiny_raw(), "tiny.toml", tmp_path), progress=False, workers=0)
    assert result.failed.keys() == {1} and "instance 'crane' diverged" in result.failed[1]
    assert sorted(dataset.finished_cases(tmp_path / "dataset")) == [0, 2, 3]
    entry = json.loads((tmp_path / "manifest.json").read_text())["cases"]["case=0001"]
    assert entry["status"] == "failed" and "StudyError" in entry["error"]
    monkeypatch.setattr(runner, "run_study", real)
    again = run_sweep(parse_sweep_study(tiny_raw(), "tiny.toml", tmp_path), progress=False, workers=0)
    assert again.ran == [1] and not again.failed
    assert_same_dataset(serial, tmp_path)


def test_a_different_sweep_in_the_same_folder_is_refused(serial):
    raw = tiny_raw()
    raw["sweep"]["axes"]["motion.m_load"][2] = 1750.0
    with pytest.raises(ConfigError, match=r"the dataset holds case 2 of a different sweep"):
        run_sweep(parse_sweep_study(raw, "tiny.toml", serial), progress=False, workers=0)


def test_cli_sweep_reports_bad_specification_readably_and_writes_nothing(tmp_path):
    study = tmp_path / "bad.toml"
    study.write_text(SWEEP_TOML.replace('mode = "zip"', 'mode = "zip"\nsamples = 3').replace("[0.2, 0.3, 0.25, 0.2]", "[0.2, 0.3]"))
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "orchestrator.cli", "sweep", str(study), "--out", str(out)],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "[sweep] samples: only for random and lhs" in proc.stderr
    assert "a zip sweep needs axes of equal length" in proc.stderr
    assert "Traceback" not in proc.stderr and not out.exists()


def test_sweep_report_links_its_plots(serial):
    from orchestrator.sweep_report import write_sweep_report

    report = write_sweep_report(serial)
    text = report.read_text()
    for png in ("maintenance_band.png", "depth_cycles.png", "profiles.png", "sensitivity.png"):
        assert f"]({png})" in text and (serial / png).stat().st_size > 0
    assert "## Maintenance planning" in text and "extrapolated" in text
    assert pq.read_table(serial / "dataset" / "iterations" / "case=0000" / "part-0.parquet").num_rows == 4
