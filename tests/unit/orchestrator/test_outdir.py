"""orchestrator.outdir and the runner's signal guards in one process: the lock's re-entrancy and
the folders it made, the holder named to a second process, atomic writes, stale temporaries and
scratch folders, an interrupt that waits for a write."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap

import pytest

from orchestrator.engine.errors import ConfigError
from orchestrator.outdir import (LOCK, OutputLock, atomic, check_output_folder, prepare_folder, remove_stale_scratch,
                                 remove_temporaries, scratch, temporary)
from orchestrator.runner import signals_deferred


def test_the_lock_is_reentrant_in_a_process_and_removes_the_folders_it_made(tmp_path):
    out = tmp_path / "a" / "b"
    with OutputLock(out, "run") as outer:
        assert (out / LOCK).exists() and outer.note == ""
        with OutputLock(out, "run"):  # the runner inside the CLI's lock
            pass
        assert (out / LOCK).exists()
    assert not (tmp_path / "a").exists()


def test_a_second_process_is_refused_while_the_lock_is_held_and_gets_it_after(tmp_path):
    out = tmp_path / "out"
    code = textwrap.dedent(f"""
        from orchestrator.engine.errors import ConfigError
        from orchestrator.outdir import OutputLock
        try:
            with OutputLock({str(out)!r}, "sweep"):
                print("got it")
        except ConfigError as e:
            print(e)
    """)

    def other():
        return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60).stdout

    with OutputLock(out, "run"):
        said = other()
        assert f"in use by another cranewear run (PID {os.getpid()} " in said, said
    assert other().strip() == "got it"


def test_atomic_leaves_the_old_file_when_the_write_fails_and_no_temporary(tmp_path):
    p = tmp_path / "table.parquet"
    p.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic(p) as tmp:
            assert tmp.parent == tmp_path and tmp.name.startswith(".") and tmp.suffix == ".parquet"
            tmp.write_text("half")
            raise RuntimeError("killed")
    assert p.read_text() == "old" and sorted(x.name for x in tmp_path.iterdir()) == ["table.parquet"]


def test_a_killed_runs_temporaries_and_scratch_folders_are_removed(tmp_path):
    stale = temporary(tmp_path / "iterations.parquet")
    stale.write_text("half")
    (tmp_path / "notes.txt").write_text("kept")
    assert remove_temporaries(tmp_path) == [stale]
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    mine = scratch("fmus")
    theirs = mine.with_name(mine.name.replace(f"-{os.getpid()}-", f"-{dead.pid}-"))
    theirs.mkdir()
    remove_stale_scratch()
    assert mine.is_dir() and not theirs.exists()
    mine.rmdir()


def test_prepare_folder_refuses_or_removes_only_cranewears_files(tmp_path):
    (tmp_path / "iterations.parquet").write_text("x")
    (tmp_path / "fig8_iterations.png").write_text("x")
    (tmp_path / "mine.csv").write_text("user")
    with pytest.raises(ConfigError, match=r"earlier run \(iterations.parquet, fig8_iterations.png\); use --overwrite"):
        prepare_folder(tmp_path, overwrite=False)
    assert prepare_folder(tmp_path, overwrite=True) == ["iterations.parquet", "fig8_iterations.png"]
    assert sorted(x.name for x in tmp_path.iterdir()) == ["mine.csv"]


def test_check_output_folder_writes_nothing(tmp_path):
    check_output_folder(tmp_path / "new" / "out")
    assert list(tmp_path.iterdir()) == []


def test_an_interrupt_during_a_deferred_write_comes_after_it():
    done = []
    with pytest.raises(KeyboardInterrupt):
        with signals_deferred():
            os.kill(os.getpid(), signal.SIGINT)
            done.append("written")
    assert done == ["written"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
