"""``cranewear run STUDY --resume`` (issue 13 item 5): a study interrupted after iteration k
resumes from its last finished iteration and gives the tables of an uninterrupted run, bit for
bit (the runs are deterministic: one seed per iteration); a folder that does not hold the run
of this study is refused with every difference named, before anything is written.

The study: both variants (the first iteration shared), eq. (7) with the measured sigma, three
iterations of one double cycle each, in this process."""

from __future__ import annotations

import dataclasses
import json

import pandas as pd
import pytest

import orchestrator.runner as runner
from fmus.examples import LAG
from orchestrator.engine.errors import ConfigError
from orchestrator.results import STATE_FILE, read_meta, read_state
from orchestrator.runner import StudyInterrupted, resume_point, run_study
from orchestrator.study import parse_study

TABLES = ("iterations.parquet", "profiles.parquet", "first_iteration.parquet")


@pytest.fixture(scope="module", autouse=True)
def fmus(fmu_path):
    return {name: fmu_path(name) for name in ("motion", "crane", "contact", "wear")}


def _study(out, **wear):
    raw = {"study": {"name": "resumable", "output": str(out), "iterations": 3, "cycles_per_iteration": 1, "chunks": 1,
                     "workers": 0, "profile_update": "both"},
           "motion": {"mode": "double"},
           "wear": {"method": "strip", "amplification": "normal", "N_amp": 20, "sigma": "measured", **wear}}
    return parse_study(raw)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "out"
    run_study(_study(out), progress=False)
    return out


def _interrupt_at(monkeypatch, iteration: int):
    """The chunks of ``iteration`` (1-based) end in SIGINT, as a Ctrl-C would."""
    real = runner.run_chunk

    def chunk(spec):
        if spec.iteration + 1 == iteration:
            raise KeyboardInterrupt
        return real(spec)

    monkeypatch.setattr(runner, "run_chunk", chunk)


def test_an_interrupted_study_resumed_gives_the_tables_of_an_uninterrupted_run(monkeypatch, tmp_path, uninterrupted):
    out = tmp_path / "out"
    study = _study(out)
    _interrupt_at(monkeypatch, 3)
    with pytest.raises(StudyInterrupted, match="interrupted at iteration 3"):
        run_study(study, progress=False)
    meta = read_meta(out / "iterations.parquet")
    assert meta["cranewear.complete"] == "false"
    assert read_state(out / STATE_FILE)[1] == 2
    state_after_2 = (out / STATE_FILE).read_bytes()
    assert pd.read_parquet(out / "iterations.parquet")["iteration"].max() == 2
    monkeypatch.undo()

    resumed = run_study(study, progress=False, resume=True)
    assert resumed.complete
    after = read_meta(out / "iterations.parquet")
    assert after["cranewear.complete"] == "true" and after["cranewear.run_id"] == meta["cranewear.run_id"]
    _same_tables(out, uninterrupted)
    it = pd.read_parquet(out / "iterations.parquet")
    assert len(it) == 3 * 2 * 2 and (it["sigma_mm"] == it["yc_std_mm"]).all() and (it["sigma_mm"] > 0).all()

    # killed between the tables of iteration 3 and its state: the state's iteration 2 is run on
    (out / STATE_FILE).write_bytes(state_after_2)
    again = run_study(study, progress=False, resume=True)
    assert again.complete
    _same_tables(out, uninterrupted)


def _fail_update_at(monkeypatch, lag: str, iteration: int):
    """The update variant's chunks of ``iteration`` (1-based) hold a lag FMU that fails at t = 1 s."""
    real = runner.chunk_specs

    def specs(study, variant, it, *args, **kwargs):
        out = real(study, variant, it, *args, **kwargs)
        if variant != "update" or it + 1 != iteration:
            return out
        return [dataclasses.replace(s, system={**s.system, "instances": {
            **s.system["instances"], "probe": {"fmu": lag, "parameters": {"tau": 0.1, "fail_at": 1.0}}}}) for s in out]

    monkeypatch.setattr(runner, "chunk_specs", specs)


def test_a_variant_stopped_by_a_failing_fmu_stays_stopped_when_resumed(monkeypatch, tmp_path, fmu_path, uninterrupted):
    """The update variant's FMU fails in iteration 2, the run is interrupted in iteration 3.
    Resumed (where the FMU would no longer fail), update stays stopped with its reason and its
    rows of iteration 1; no_update runs on to the rows of a run that nothing stopped."""
    out = tmp_path / "out"
    study = _study(out)
    _fail_update_at(monkeypatch, fmu_path(LAG), 2)
    _interrupt_at(monkeypatch, 3)
    with pytest.raises(StudyInterrupted, match=r"interrupted at iteration 3 \(2 iterations finished before"):
        run_study(study, progress=False)
    stopped = json.loads(read_meta(out / "iterations.parquet")["cranewear.stopped"])
    assert list(stopped) == ["update"] and "iteration 2, variant update, chunk 0: instance 'probe'" in stopped["update"]
    assert read_state(out / STATE_FILE)[1] == 2
    tables = {name: pd.read_parquet(out / name) for name in ("iterations.parquet", "profiles.parquet")}
    monkeypatch.undo()
    point = resume_point(study)
    assert point.stopped == stopped and point.cycles == {"update": 20, "no_update": 40}  # update's after iteration 1

    resumed = run_study(study, progress=False, resume=True)
    assert resumed.complete and resumed.stopped == stopped
    assert json.loads(read_meta(out / "iterations.parquet")["cranewear.stopped"]) == stopped
    for name, before in tables.items():
        after = pd.read_parquet(out / name)
        kept = before[before["variant"] == "update"].reset_index(drop=True)
        pd.testing.assert_frame_equal(after[after["variant"] == "update"].reset_index(drop=True), kept, check_exact=True,
                                      obj=name)
        assert sorted(kept["iteration"].unique()) == ([0, 1] if name == "profiles.parquet" else [1])
        whole = pd.read_parquet(uninterrupted / name)
        pd.testing.assert_frame_equal(after[after["variant"] == "no_update"].reset_index(drop=True),
                                      whole[whole["variant"] == "no_update"].reset_index(drop=True), check_exact=True,
                                      obj=name)


def _same_tables(a, b):
    for name in TABLES:
        pd.testing.assert_frame_equal(pd.read_parquet(a / name), pd.read_parquet(b / name), check_exact=True, obj=name)


def test_refused_resumes_name_every_difference_and_write_nothing(tmp_path, uninterrupted):
    before = {p.name: p.stat().st_mtime_ns for p in uninterrupted.iterdir()}
    cases = [
        (_study(uninterrupted), ["has finished 3 of [study] iterations = 3: nothing to resume"]),
        (_study(uninterrupted, N_amp=10, seed=4),
         ["[wear] N_amp: 20 in the run, 10 now", "[wear] seed: 1 in the run, 4 now"]),
        (_study(tmp_path / "empty"), ["holds no finished iteration of a study to resume (missing iterations.parquet, "
                                      f"profiles.parquet, {STATE_FILE})"]),
    ]
    for study, expected in cases:
        with pytest.raises(ConfigError) as info:
            run_study(study, progress=False, resume=True)
        assert len(info.value.problems) == len(expected), info.value.problems
        for problem, text in zip(info.value.problems, expected):
            assert text in problem
    assert {p.name: p.stat().st_mtime_ns for p in uninterrupted.iterdir()} == before
    assert not (tmp_path / "empty" / "iterations.parquet").exists()


def test_more_iterations_continue_a_finished_run(uninterrupted):
    """[study] iterations may grow: the resume point of a finished run with one more iteration
    is its last iteration, with the state of every variant and wheel."""
    study = _study(uninterrupted)
    study.study = study.study.model_copy(update={"iterations": 4})
    point = resume_point(study)
    assert point.done == 3 and point.cycles == {"update": 60, "no_update": 60}
    assert all(point.states[v][w].grid is not None for v in ("update", "no_update") for w in ("front", "rear"))
    assert len(point.iterations) == 12


def test_cranewear_run_resume_of_a_folder_without_a_run_is_a_bad_input(tmp_path):
    from support import cranewear

    path = tmp_path / "study.toml"
    path.write_text(f'[study]\noutput = "{tmp_path / "nothing"}"\nworkers = 0\n')
    done = cranewear("run", str(path), "--resume", "--quiet", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    assert "--resume:" in done.stderr and "holds no finished iteration" in done.stderr
    assert not (tmp_path / "nothing" / "iterations.parquet").exists()
    both = cranewear("run", str(path), "--resume", "--overwrite", cwd=tmp_path)
    assert both.returncode == 2 and "not allowed with argument" in both.stderr


@pytest.mark.parametrize("damage", ["truncated", "bit-flipped", "a grid's name bit-flipped", "a grid's entry hidden"])
def test_a_damaged_resume_state_is_a_bad_input_naming_the_file(damage, tmp_path, uninterrupted, capsys):
    """Issue 18, item 13: exit 2, the file named as damaged and what to do; nothing written.  A
    grid's name and the length of an entry's comment in the ZIP's directory are outside every
    CRC-32: damaged, they left a grid out of the resume without a word."""
    import re
    import shutil
    import zipfile

    from orchestrator.cli import main

    out = tmp_path / "out"
    shutil.copytree(uninterrupted, out)
    state = out / STATE_FILE
    data = bytearray(state.read_bytes())
    if damage == "truncated":
        del data[len(data) // 2:]
    elif damage == "a grid's name bit-flipped":
        with zipfile.ZipFile(state) as f:
            data[data.index(b"grid__", f.start_dir)] ^= 0x01  # "frid__...": no longer a grid's name
    elif damage == "a grid's entry hidden":
        with zipfile.ZipFile(state) as f:
            records = [f.start_dir + m.start() for m in re.finditer(b"PK\x01\x02", data[f.start_dir:])]
        data[records[-2] + 33] ^= 0x01  # the comment of the last record but one: 256 bytes long, the last record in it
    else:
        data[len(data) // 2] ^= 0x10  # inside a grid: its CRC-32 no longer matches
    state.write_bytes(data)
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    path = tmp_path / "study.toml"
    path.write_text(f'[study]\nname = "resumable"\noutput = "{out}"\niterations = 4\ncycles_per_iteration = 1\nchunks = 1\n'
                    'workers = 0\nprofile_update = "both"\n[motion]\nmode = "double"\n[wear]\nmethod = "strip"\n'
                    'amplification = "normal"\nN_amp = 20\nsigma = "measured"\n')
    assert main(["run", str(path), "--resume", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"--resume: {state} is damaged and cannot be read (" in err, err
    assert "run without --resume into a fresh folder (--out), or with --overwrite instead of --resume" in err
    assert "Traceback" not in err
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
