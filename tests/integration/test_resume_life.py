"""``cranewear run STUDY --resume`` of a study with lives ([evolution] scheme "adaptive"): a life
interrupted part-way goes on from its last accepted step, a finished one is not run again, and
the resumed tables are those of an uninterrupted run, with no row twice.

The study: the paper scheme's one iteration beside (paper_update, paper_no_update) and the
lives update and no_update, 400 real cycles each in four adaptive steps (50, 100, 200 and the
last 50), the crane co-simulated from rest (warm_probe = 0) at the first evaluation and then
every 100 cycles on the updated profile, replayed in between; in this process (workers = 0:
the lives run one after the other, update first)."""

from __future__ import annotations

import pandas as pd
import pytest

import orchestrator.life as life
from orchestrator.results import life_state_file
from orchestrator.runner import StudyInterrupted, run_study
from orchestrator.study import parse_study

TABLES = ("iterations.parquet", "profiles.parquet")
#: Wall-clock seconds: the one column a second run cannot repeat.
UNREPEATABLE = ["wall_s"]


@pytest.fixture(scope="module", autouse=True)
def fmus(fmu_path):
    return {name: fmu_path(name) for name in ("motion", "crane", "contact", "wear")}


def _study(out, study=None, **evolution):
    raw = {"study": {"name": "resumable life", "output": str(out), "iterations": 1, "cycles_per_iteration": 1,
                     "chunks": 1, "workers": 0, "profile_update": "both", "warmup": True, **(study or {})},
           "motion": {"mode": "double", "placement": "fem"},
           "wear": {"method": "strip", "amplification": "normal", "N_amp": 20, "smoothing": 0.006},
           "evolution": {"scheme": "adaptive", "cycles": 400.0, "step": 50.0, "tolerance": 1e-3, "max_step": 400.0,
                         "resimulate": 100.0, "probe": 2, "paper_beside": True, **evolution}}
    return parse_study(raw)


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("whole") / "out"
    run_study(_study(out), progress=False)
    return out


def _interrupt_at(monkeypatch, variant: str, cycles: float):
    """The life ``variant``'s first step from ``cycles`` real cycles or more ends in SIGINT at
    its first evaluation, as a Ctrl-C during that step would; returns the evaluations made,
    (variant, n, stage)."""
    real = life._Rates.__call__
    seen = []

    def rate(self, p, n, stage):
        if self.spec.variant == variant and n >= cycles and stage == 1:
            raise KeyboardInterrupt
        seen.append((self.spec.variant, n, stage))
        return real(self, p, n, stage)

    monkeypatch.setattr(life._Rates, "__call__", rate)
    return seen


def _rows(folder, name):
    return pd.read_parquet(folder / name).drop(columns=UNREPEATABLE if name == "iterations.parquet" else [])


def _same_tables(a, b):
    for name in TABLES:
        pd.testing.assert_frame_equal(_rows(a, name), _rows(b, name), check_exact=True, obj=name)


def test_an_interrupted_life_resumed_goes_on_from_its_last_step(monkeypatch, tmp_path, uninterrupted):
    """Interrupted in update's third step (at 150 cycles, where the crane is due again), then in
    no_update's third step: each resume goes on from the life's last accepted step, update not
    run again once finished, and the tables are the uninterrupted run's, bit for bit (but the
    wall-clock times)."""
    whole = pd.read_parquet(uninterrupted / "iterations.parquet")
    steps = whole[whole["wheel"] == "front"].groupby("variant")["step_cycles"].apply(list).to_dict()
    assert steps["update"] == steps["no_update"] == [50.0, 100.0, 200.0, 50.0]
    out = tmp_path / "out"
    study = _study(out)

    _interrupt_at(monkeypatch, "update", 150.0)
    with pytest.raises(StudyInterrupted):
        run_study(study, progress=False)
    monkeypatch.undo()

    seen = _interrupt_at(monkeypatch, "no_update", 150.0)
    with pytest.raises(StudyInterrupted):
        run_study(study, progress=False, resume=True)
    monkeypatch.undo()
    assert min(n for v, n, _ in seen if v == "update") == 150.0  # update went on from its second step
    assert [n for v, n, _ in seen if v == "no_update"][0] == 0.0
    finished = (out / life_state_file("update")).read_bytes()

    seen = _interrupt_at(monkeypatch, "none", 0.0)
    resumed = run_study(study, progress=False, resume=True)
    assert resumed.complete
    assert {v for v, _, _ in seen} == {"no_update"}  # update finished: not run again, its state as it was
    assert (out / life_state_file("update")).read_bytes() == finished
    assert min(n for _, n, _ in seen) == 150.0
    _same_tables(out, uninterrupted)
    it = pd.read_parquet(out / "iterations.parquet")
    assert not it.duplicated(["variant", "iteration", "wheel"]).any()


def test_a_life_on_a_crane_kept_running_is_refused_to_resume(monkeypatch, tmp_path):
    """With warm_probe > 0 each co-simulation goes on from the crane's state at the end of the
    one before, which no file keeps: an unfinished life cannot go on exactly, and --resume says
    so before anything runs."""
    from orchestrator.engine.errors import ConfigError

    out = tmp_path / "out"
    study = _study(out, {"profile_update": True}, paper_beside=False, warm_probe=2)
    _interrupt_at(monkeypatch, "update", 50.0)
    with pytest.raises(StudyInterrupted):
        run_study(study, progress=False)
    monkeypatch.undo()
    before = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    with pytest.raises(ConfigError) as info:
        run_study(study, progress=False, resume=True)
    assert len(info.value.problems) == 1
    assert "life update stopped after 1 steps, and with [evolution] warm_probe = 2" in info.value.problems[0]
    assert "which no file keeps" in info.value.problems[0]
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == before
