"""Issue 12, what a run leaves behind: the output-folder lock against a second real process, a
stale lock taken over, interrupts by PID (SIGINT, SIGTERM) and a Ctrl-C to the process group
of a run on dask workers, a SIGKILL, --overwrite, the run id of every file, the Braghin warning
beside the progress bar.  Each study runs a few double cycles of the paper crane."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pytest

from orchestrator.outdir import LOCK
from orchestrator.results import read_meta, run_id_of

STUDY = """
[study]
name = "reliability"
output = "{out}"
iterations = {iterations}
cycles_per_iteration = {cycles}
chunks = {chunks}
workers = {workers}
profile_update = true
compare_methods = true

[motion]
mode = "double"

[wear]
amplification = "normal"
N_amp = {n_amp}
"""


@pytest.fixture(scope="module", autouse=True)
def fmus(fmu_path):
    return {name: fmu_path(name) for name in ("motion", "crane", "contact", "wear")}


def _write(tmp: Path, iterations=1, cycles=1, chunks=1, workers=0, n_amp=10, name="study.toml") -> Path:
    p = tmp / name
    p.write_text(STUDY.format(out=tmp / "out", iterations=iterations, cycles=cycles, chunks=chunks, workers=workers, n_amp=n_amp))
    return p


def _command() -> list[str]:
    exe = Path(sys.executable).with_name("cranewear")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "orchestrator.cli"]


def _start(*args, cwd, new_session=False) -> subprocess.Popen:
    return subprocess.Popen([*_command(), *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=new_session)


def _iterations_done(out: Path) -> int:
    import pandas as pd

    try:
        return int(pd.read_parquet(out / "iterations.parquet")["iteration"].max() or 0)
    except Exception:
        return 0


def _wait_for(predicate, timeout=120.0, proc=None):
    t0 = time.monotonic()
    while not predicate():
        if proc is not None and proc.poll() is not None:
            raise AssertionError(f"the run ended early: {proc.communicate()}")
        if time.monotonic() - t0 > timeout:
            raise AssertionError("timed out")
        time.sleep(0.05)


def _descendants(pid: int) -> set[int]:
    out, todo = set(), [pid]
    while todo:
        p = todo.pop()
        try:
            kids = [int(x) for t in os.listdir(f"/proc/{p}/task") for x in Path(f"/proc/{p}/task/{t}/children").read_text().split()]
        except OSError:
            continue
        out.update(kids)
        todo += kids
    return out


def _scratch_of(pids) -> list[str]:
    """TMPDIR folders of these processes (extracted FMUs, grids: orchestrator.outdir.scratch)."""
    names = os.listdir(tempfile.gettempdir())
    return [n for n in names for p in pids if n.startswith("cranewear-") and f"-{p}-" in n]


def _hidden(out: Path) -> list[str]:
    return sorted(p.name for p in out.iterdir() if p.name.startswith("."))


# ---- the lock ----------------------------------------------------------------------------------


def test_a_second_run_into_a_folder_being_written_is_refused_naming_the_first(tmp_path, capsys):
    from orchestrator.cli import main

    path = _write(tmp_path, iterations=8)
    first = _start("run", str(path), "--quiet", cwd=tmp_path)
    try:
        _wait_for(lambda: (tmp_path / "out" / LOCK).exists() and (tmp_path / "out" / LOCK).stat().st_size > 0, proc=first)
        assert main(["run", str(path), "--quiet"]) == 2
        err = capsys.readouterr().err
        assert f"in use by another cranewear run (PID {first.pid} " in err and "started 20" in err, err
    finally:
        out, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    assert read_meta(tmp_path / "out" / "iterations.parquet")["cranewear.complete"] == "true"
    assert _iterations_done(tmp_path / "out") == 8
    assert not (tmp_path / "out" / LOCK).exists()


def test_a_stale_lock_of_a_dead_process_is_taken_over_with_a_note(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    out = tmp_path / "out"
    out.mkdir()
    (out / LOCK).write_text(json.dumps({"pid": dead.pid, "started": "2026-01-01T00:00:00+00:00", "host": "h", "command": "run"}))
    done = subprocess.run([*_command(), "run", str(_write(tmp_path)), "--quiet"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0, done.stderr
    assert f"note: took over the lock of {out} from run (PID {dead.pid} on h, started 2026-01-01T00:00:00+00:00)" in done.stderr
    assert not (out / LOCK).exists()


# ---- interrupts --------------------------------------------------------------------------------


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_an_interrupt_by_pid_ends_the_run_quietly_with_the_finished_iterations_marked(tmp_path, sig):
    out = tmp_path / "out"
    proc = _start("run", str(_write(tmp_path, iterations=40)), "--quiet", cwd=tmp_path)
    _wait_for(lambda: _iterations_done(out) >= 1, proc=proc)
    os.kill(proc.pid, sig)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and stdout == "", stderr
    m = re.fullmatch(r"interrupted: interrupted at iteration (\d+) \((\d+) iterations? finished before, kept in .*\)", lines[0])
    assert m, lines[0]
    k, finished = int(m.group(1)), int(m.group(2))
    assert k == finished + 1
    for table in ("iterations.parquet", "profiles.parquet"):
        meta = read_meta(out / table)
        assert meta["cranewear.complete"] == "false" and meta["cranewear.error"] == f"interrupted at iteration {k}"
    assert _iterations_done(out) == finished
    assert _hidden(out) == []  # no temporaries, no lock
    assert _scratch_of([proc.pid]) == []


def test_ctrl_c_to_a_run_on_dask_workers_leaves_no_process_semaphore_or_noise(tmp_path):
    out = tmp_path / "out"
    proc = _start("run", str(_write(tmp_path, iterations=40, cycles=2, chunks=2, workers=2)), "--quiet", cwd=tmp_path,
                  new_session=True)
    _wait_for(lambda: _iterations_done(out) >= 1, proc=proc)
    family = _descendants(proc.pid)
    assert len(family) >= 2  # the worker processes
    os.killpg(proc.pid, signal.SIGINT)  # as a terminal's Ctrl-C: to every process of the group
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert len(stderr.strip().splitlines()) == 1 and "interrupted at iteration" in stderr, stderr

    def running(pid):
        try:
            return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
        except OSError:
            return False

    _wait_for(lambda: not any(running(p) for p in family), timeout=20.0)  # the workers end with the run
    # a leaked semaphore would be reported by multiprocessing's resource tracker, which writes to
    # the same stderr until it ends (communicate() reads to the end): there is the one line only
    assert "leaked" not in stderr
    assert _hidden(out) == [] and _scratch_of([proc.pid, *family]) == []
    assert read_meta(out / "iterations.parquet")["cranewear.error"].startswith("interrupted at iteration")


def test_a_signal_that_comes_while_a_finalizer_runs_still_interrupts_a_run_on_dask(tmp_path, monkeypatch):
    """Issue 18, item 17: a SIGINT raised while the main thread runs a finalizer (dask's run
    there now and then) was swallowed ("Exception ignored in ...") and the run went on to its
    end; recorded by the handler, it acts where the run next waits for its chunks."""
    import orchestrator.results as results_io
    from orchestrator.runner import StudyInterrupted, run_study
    from orchestrator.study import load_study

    class Finalized:
        def __del__(self):
            signal.raise_signal(signal.SIGINT)

    real = results_io.write_state

    def write_state(*args):
        real(*args)
        Finalized()  # dropped at once: the signal comes inside its finalizer

    monkeypatch.setattr(results_io, "write_state", write_state)
    with pytest.raises(StudyInterrupted, match="interrupted at iteration 2"):
        run_study(load_study(_write(tmp_path, iterations=3, workers=1)), progress=False)
    assert read_meta(tmp_path / "out" / "iterations.parquet")["cranewear.error"] == "interrupted at iteration 2"


@pytest.mark.parametrize("how", ["SIGINT", "SIGTERM", "SIGINT to the group"])
def test_an_interrupt_in_the_first_iteration_on_dask_workers_is_quiet_and_leaves_no_temporary(tmp_path, how):
    """Issue 18, item 14: signalled while the first chunk's worker writes the time series (a
    chunk long enough to be stopped with the cluster), the run ends with its one line and
    leaves neither a dask traceback nor the series' temporary."""
    out = tmp_path / "out"
    proc = _start("run", str(_write(tmp_path, iterations=40, cycles=20, chunks=2, workers=2)), "--quiet", cwd=tmp_path,
                  new_session=True)
    _wait_for(lambda: out.is_dir() and any(p.name.startswith(".timeseries.") for p in out.iterdir()), proc=proc)
    time.sleep(0.5)
    if how == "SIGINT to the group":
        os.killpg(proc.pid, signal.SIGINT)
    else:
        os.kill(proc.pid, getattr(signal, how))
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    assert re.fullmatch(r"interrupted: interrupted at iteration 1 \(0 iterations finished before, kept in .*\)\n",
                        stderr), stderr
    assert _hidden(out) == []
    assert read_meta(out / "iterations.parquet")["cranewear.error"] == "interrupted at iteration 1"


@pytest.mark.parametrize("workers", [0, 2])
def test_a_run_says_nothing_on_stderr_and_leaves_its_tmpdir_empty(tmp_path, workers):
    """Extracted FMUs, wear grids and dask's scratch space (of the driver and every worker) are
    gone at the end of a run, and closing the cluster logs nothing."""
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir()
    done = subprocess.run([*_command(), "run", str(_write(tmp_path, cycles=2, chunks=2, workers=workers)), "--quiet"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300, env={**os.environ, "TMPDIR": str(tmpdir)})
    assert done.returncode == 0 and done.stderr == "", done.stderr
    assert list(tmpdir.iterdir()) == []


def test_a_killed_run_leaves_readable_marked_tables_and_the_next_run_cleans_up(tmp_path):
    out = tmp_path / "out"
    path = _write(tmp_path, iterations=40)
    proc = _start("run", str(path), "--quiet", cwd=tmp_path)
    _wait_for(lambda: (out / "iterations.parquet").exists(), proc=proc)
    time.sleep(0.3)  # inside the first iterations
    proc.kill()
    proc.wait()
    meta = read_meta(out / "iterations.parquet")  # never half a file: written by rename
    assert meta["cranewear.complete"] == "false"
    for table in out.glob("[!.]*.parquet"):  # timeseries.parquet too, if it got that far (a hidden
        # temporary one a kill left behind is no table; the next run removes it, asserted below)
        read_meta(table)
    report = subprocess.run([*_command(), "report", str(out)], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert report.returncode == 0 and report.stderr == "", report.stderr  # no matplotlib legend warnings either
    again = subprocess.run([*_command(), "run", str(path), "--quiet"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert again.returncode == 2 and "use --overwrite" in again.stderr
    assert f"note: took over the lock of {out} from run (PID {proc.pid} " in again.stderr  # the killed run's lock
    path.write_text(path.read_text().replace("iterations = 40", "iterations = 1"))
    again = subprocess.run([*_command(), "run", str(path), "--quiet", "--overwrite"], cwd=tmp_path, capture_output=True,
                           text=True, timeout=300)
    assert again.returncode == 0 and again.stderr == "", again.stderr
    assert _hidden(out) == [] and _scratch_of([proc.pid]) == []
    assert read_meta(out / "iterations.parquet")["cranewear.complete"] == "true"


# ---- one run's files -----------------------------------------------------------------------------


def test_overwrite_replaces_an_earlier_study_and_every_file_carries_one_run_id(tmp_path):
    from orchestrator.cli import main

    out = tmp_path / "out"
    out.mkdir()
    for name in ("iterations.parquet", "tread_map.png", "first_iteration_grids.npz"):
        (out / name).write_bytes(b"an earlier study's")
    (out / "notes.txt").write_text("the user's own")
    assert main(["run", str(_write(tmp_path)), "--quiet", "--overwrite"]) == 0
    assert (out / "notes.txt").read_text() == "the user's own"
    ids = {name: run_id_of(out / name) for name in ("iterations.parquet", "profiles.parquet", "first_iteration.parquet",
                                                    "timeseries.parquet", "first_iteration_grids.npz")}
    assert len(set(ids.values())) == 1 and re.fullmatch(r"[0-9a-f]{32}", ids["iterations.parquet"]), ids
    with np.load(out / "first_iteration_grids.npz") as grids:
        assert grids["wear_front"].ndim == 2


def test_the_report_leaves_out_a_file_of_another_run(tmp_path):
    """A first_iteration.parquet of another run (an older study's, copied in) is not reported
    as this run's Table 1."""
    import shutil

    from orchestrator.report import write_report

    from orchestrator.cli import main

    other = tmp_path / "other"
    other.mkdir()
    assert main(["run", str(_write(other)), "--quiet"]) == 0
    assert main(["run", str(_write(tmp_path)), "--quiet"]) == 0
    out = tmp_path / "out"
    assert "## Table 1" in (out / "report.md").read_text()
    for name in ("first_iteration.parquet", "first_iteration_grids.npz"):
        shutil.copy(other / "out" / name, out / name)
    text = write_report(out).read_text()
    assert "## Table 1" not in text and "## Wear on the unrolled tread" not in text


def test_the_braghin_warning_is_one_line_beside_the_progress_bar(tmp_path):
    """N = 5000 on one cycle updates the profile by more than 0.1 mm: the warning stands on its own
    line, without the source line of cli.py or runner.py."""
    done = subprocess.run([*_command(), "run", str(_write(tmp_path, n_amp=5000))], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    lines = [ln for ln in re.split(r"[\r\n]", done.stderr) if "Braghin" in ln]
    assert lines and all(ln.startswith("warning: update, wheel ") for ln in lines), done.stderr
    assert ".py" not in done.stderr


def test_ctrl_c_to_a_sweep_keeps_the_finished_cases_and_says_so_in_one_line(tmp_path):
    path = _write(tmp_path, iterations=8)
    path.write_text(path.read_text() + '\n[sweep]\nmode = "grid"\nworkers = 2\n[sweep.axes]\n"motion.m_load" = [1000.0, 1500.0, 2000.0, 2500.0]\n')
    cases = tmp_path / "out" / "dataset" / "iterations"
    proc = _start("sweep", str(path), "--quiet", cwd=tmp_path, new_session=True)
    _wait_for(lambda: cases.is_dir() and any(p.name.startswith("case=") for p in cases.iterdir()), proc=proc)
    os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr
    m = re.fullmatch(r"interrupted: (\d) of 4 cases done in .*; run the sweep again to resume", stderr.strip())
    assert m, stderr
    manifest = json.loads((tmp_path / "out" / "manifest.json").read_text())
    done = [c for c in manifest["cases"].values() if c["status"] == "done"]
    assert 1 <= len(done) == int(m.group(1)) < 4, manifest  # the manifest agrees with the dataset
    assert _hidden(tmp_path / "out") == []
