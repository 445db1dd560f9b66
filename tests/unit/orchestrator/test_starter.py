"""``cranewear init FOLDER`` (issue 17 item 6): the written study loads unchanged and is the
default study, every setting written, the crane's from the parameters file beside it; existing
files are never overwritten."""

from __future__ import annotations

import tomllib
from dataclasses import fields

from components.crane_params import PAPER_CRANE, PARAMETERS
from components.motion import MotionParameters
from orchestrator.cli import main
from orchestrator.study import (ContactSection, EvolutionSection, StudySection, WearSection, WheelSection, load_study,
                                parse_study)

MODELS = {"study": StudySection, "wheel": WheelSection, "contact": ContactSection, "wear": WearSection,
          "evolution": EvolutionSection}
RUNNER_FIELDS = ("first_cycle", "n_cycles", "log_moves")  # log_moves: from [motion] log


def _defaults(model) -> dict:
    """A section model's defaults, read from its fields."""
    return {name: info.get_default(call_default_factory=True) for name, info in model.model_fields.items()}


def test_the_written_study_loads_and_is_the_default_study(tmp_path, capsys):
    assert main(["init", str(tmp_path / "mine")]) == 0
    study = load_study(tmp_path / "mine" / "study.toml")
    for name, model in MODELS.items():
        assert getattr(study, name).model_dump() == _defaults(model), name
    assert study.motion == {f.name: f.default for f in fields(MotionParameters) if f.name not in RUNNER_FIELDS}
    assert study.crane_set == "paper_crane"
    assert study.crane_parameters() == {k: v.value for k, v in PAPER_CRANE.items()}
    resolved = study.resolved()
    assert resolved["crane"].pop("parameters") == "crane.toml"
    assert resolved == parse_study({}).resolved()


def test_every_setting_and_every_crane_parameter_is_written_with_its_default_and_unit(tmp_path, capsys):
    assert main(["init", str(tmp_path)]) == 0
    study_text = (tmp_path / "study.toml").read_text()
    doc = tomllib.loads(study_text)
    for name, model in MODELS.items():
        assert set(doc[name]) == set(model.model_fields), name
    assert set(doc["motion"]) == {f.name for f in fields(MotionParameters)} - set(RUNNER_FIELDS)
    assert doc["crane"] == {"parameter_set": "paper_crane", "parameters": "crane.toml"}
    lines = study_text.splitlines()
    settings = [k for k, line in enumerate(lines) if line and not line.startswith(("#", "["))]
    assert all(lines[k - 1].startswith("# ") and "default " in lines[k - 1] for k in settings)
    crane = tomllib.loads((tmp_path / "crane.toml").read_text())
    assert set(crane) == set(PAPER_CRANE) - {"R0", "mu"}
    for name, entry in crane.items():
        assert entry == {"value": PAPER_CRANE[name].value, "unit": PARAMETERS[name].unit or "1"}, name
    assert "# source: paper: mast height 30 m" in (tmp_path / "crane.toml").read_text()


def test_init_never_overwrites_a_file(tmp_path, capsys):
    (tmp_path / "crane.toml").write_text("mine\n")
    assert main(["init", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'crane.toml'}: exists; cranewear init does not overwrite it" in err
    assert (tmp_path / "crane.toml").read_text() == "mine\n" and not (tmp_path / "study.toml").exists()
    (tmp_path / "crane.toml").unlink()
    (tmp_path / "study.toml").write_text("mine\n")
    assert main(["init", str(tmp_path)]) == 2
    assert (tmp_path / "study.toml").read_text() == "mine\n" and not (tmp_path / "crane.toml").exists()


def test_init_into_a_file_is_refused(tmp_path, capsys):
    (tmp_path / "a_file").write_text("x")
    assert main(["init", str(tmp_path / "a_file")]) == 2
    assert "is a file, not a folder" in capsys.readouterr().err
