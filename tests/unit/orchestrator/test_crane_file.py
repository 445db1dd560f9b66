"""The crane as it is (issue 17 item 3): ``[crane] parameters = "mycrane.toml"`` gives the crane's
parameters, each with its unit, on top of the study's parameter set; a bad file is refused with
every problem at its place (file and key) before anything runs; ``cranewear crane show`` says
where each value came from."""

from __future__ import annotations

from pathlib import Path

import pytest

from components.crane_params import PAPER_CRANE, PARAMETERS
from orchestrator.cli import main
from orchestrator.engine.errors import ConfigError
from orchestrator.study import load_study

#: Set under [wheel], not in a crane parameters file.
WHEEL_SHARED = ("R0", "mu")


def _unit(name: str) -> str:
    return PARAMETERS[name].unit or "1"


def _crane_file(folder: Path, values: dict[str, float], name: str = "mycrane.toml") -> Path:
    """A crane parameters file written here, independently of cranewear's own writer."""
    path = folder / name
    path.write_text("".join(f'{k} = {{ value = {v!r}, unit = "{_unit(k)}" }}\n' for k, v in values.items()))
    return path


def _study(folder: Path, crane: str = "", name: str = "study.toml") -> Path:
    path = folder / name
    path.write_text(f'[study]\noutput = "{folder / "out"}"\n\n[crane]\n{crane}')
    return path


def _problems(study: Path) -> list[str]:
    with pytest.raises(ConfigError) as info:
        load_study(study)
    assert str(study) in str(info.value) and not (study.parent / "out").exists()
    return info.value.problems


def test_the_paper_crane_written_to_a_file_resolves_as_the_parameter_set(tmp_path):
    """The file holding paper_crane's values gives the same resolved set as parameter_set =
    "paper_crane" alone, and every value is the file's."""
    paper = {k: v.value for k, v in PAPER_CRANE.items() if k not in WHEEL_SHARED}
    _crane_file(tmp_path, paper)
    from_file = load_study(_study(tmp_path, 'parameters = "mycrane.toml"\n'))
    from_set = load_study(_study(tmp_path, 'parameter_set = "paper_crane"\n', "set.toml"))
    assert from_file.crane_parameters() == from_set.crane_parameters()
    assert {k: v for k, v in from_file.resolved()["crane"].items() if k != "parameters"} == from_set.resolved()["crane"]
    assert from_file.resolved()["crane"]["parameters"] == "mycrane.toml"
    assert from_file.crane_sources() == {**dict.fromkeys(paper, "file"), "R0": "wheel", "mu": "wheel"}


def test_a_file_of_other_values_gives_those_values(tmp_path):
    """Every value 1 % above paper_crane's: the resolved set holds the file's values, R0 and mu
    stay those of [wheel]."""
    changed = {k: v.value * 1.01 for k, v in PAPER_CRANE.items() if k not in WHEEL_SHARED}
    _crane_file(tmp_path, changed)
    resolved = load_study(_study(tmp_path, 'parameters = "mycrane.toml"\n')).crane_parameters()
    assert resolved == {**changed, "R0": PAPER_CRANE["R0"].value, "mu": PAPER_CRANE["mu"].value}


def test_a_subset_over_the_set_and_the_study_over_the_file(tmp_path):
    """A file may set some parameters (the rest are the set's); a [crane] override wins over it."""
    _crane_file(tmp_path, {"m_mast": 6500.0, "m_top": 450.0})
    study = load_study(_study(tmp_path, 'parameters = "mycrane.toml"\nm_top = 500.0\n'))
    p = study.crane_parameters()
    assert (p["m_mast"], p["m_top"], p["m_traverse"]) == (6500.0, 500.0, PAPER_CRANE["m_traverse"].value)
    assert study.crane_sources()["m_mast"] == "file" and study.crane_sources()["m_top"] == "set"
    assert study.crane_sources()["m_traverse"] == "default"


def test_a_relative_path_is_read_from_the_study_file_s_folder(tmp_path, monkeypatch):
    folder = tmp_path / "studies"
    folder.mkdir()
    _crane_file(folder, {"m_mast": 6500.0})
    monkeypatch.chdir(tmp_path)
    assert load_study(_study(folder, 'parameters = "mycrane.toml"\n')).crane_parameters()["m_mast"] == 6500.0


BAD = {
    "unknown key": ('m_tp = { value = 450.0, unit = "kg" }\n', "m_tp", ("unknown crane parameter", "'m_top'")),
    "wrong unit": ('m_mast = { value = 6.0, unit = "t" }\n', "m_mast", ("unit 't'", "'kg'")),
    "no unit": ("m_mast = { value = 6000.0 }\n", "m_mast", ("no unit",)),
    "a bare number": ("m_mast = 6000.0\n", "m_mast", ('{ value = <number>, unit = "kg" }', "got 6000.0")),
    "value not a number": ('m_mast = { value = "heavy", unit = "kg" }\n', "m_mast", ("must be a number", "'heavy'")),
    "value a boolean": ('zeta_mast = { value = true, unit = "1" }\n', "zeta_mast", ("must be a number",)),
    "value not finite": ('m_mast = { value = inf, unit = "kg" }\n', "m_mast", ("finite",)),
    "out of range": ('m_mast = { value = -10.0, unit = "kg" }\n', "m_mast", ("must be > 0 (a mass)", "got -10")),
    "out of a closed interval": ('zeta_mast = { value = 1.0, unit = "1" }\n', "zeta_mast", ("[0, 1)",)),
    "an extra field": ('m_mast = { value = 6000.0, unit = "kg", note = "x" }\n', "m_mast", ("unknown field 'note'",)),
    "a wheel parameter": ('R0 = { value = 0.3, unit = "m" }\n', "R0", ("[wheel]",)),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_each_bad_entry_is_refused_at_its_file_and_key(kind, tmp_path):
    text, key, words = BAD[kind]
    (tmp_path / "mycrane.toml").write_text(text)
    problems = _problems(_study(tmp_path, 'parameters = "mycrane.toml"\n'))
    place = f"{tmp_path / 'mycrane.toml'}: {key}:"
    assert len(problems) == 1 and problems[0].startswith(place) and all(w in problems[0] for w in words), problems


BAD_FILES = {
    "missing file": (None, "no crane parameters file at"),
    "not TOML": ("m_mast = { value = 6000.0, unit = \n", "not valid TOML"),
    "not UTF-8": (b"# Gr\xfc\xdfe\n", "not UTF-8"),
    "empty": ("# nothing\n", "sets no parameter"),
}


@pytest.mark.parametrize("kind", sorted(BAD_FILES))
def test_a_file_that_cannot_be_read_is_refused_naming_it(kind, tmp_path):
    content, words = BAD_FILES[kind]
    path = tmp_path / "mycrane.toml"
    if content is not None:
        path.write_bytes(content if isinstance(content, bytes) else content.encode())
    problems = _problems(_study(tmp_path, 'parameters = "mycrane.toml"\n'))
    assert len(problems) == 1 and problems[0].startswith("[crane] parameters: ") and str(path) in problems[0], problems
    assert words in problems[0]


def test_a_parameters_path_that_is_no_string_is_refused(tmp_path):
    problems = _problems(_study(tmp_path, "parameters = 3\n"))
    assert problems == ["[crane] parameters: must be the path of a crane parameters file (TOML), got 3"]


def test_every_problem_of_the_file_and_the_study_comes_in_one_error(tmp_path):
    (tmp_path / "mycrane.toml").write_text('m_tp = { value = 1.0, unit = "kg" }\nm_mast = { value = -1.0, unit = "kg" }\n'
                                           'EI_mast = { value = 1e9, unit = "N.m" }\n')
    study = _study(tmp_path, 'parameters = "mycrane.toml"\nzeta_mast = 2.0\n\n[wheel]\nfriction = 1.5\n')
    problems = _problems(study)
    file = tmp_path / "mycrane.toml"
    expected = [f"{file}: m_tp:", f"{file}: m_mast: must be > 0", f"{file}: EI_mast: unit 'N.m'",
                "[crane] zeta_mast: must lie in [0, 1)", "[wheel] friction:"]
    for place in expected:
        assert any(p.startswith(place) for p in problems), (place, problems)
    assert len(problems) == len(expected), problems


def test_crane_show_says_where_each_value_came_from(tmp_path, capsys):
    """One line per parameter: name, value, unit, from (default, file, set, wheel)."""
    _crane_file(tmp_path, {"m_mast": 6500.0, "m_top": 450.0})
    study = _study(tmp_path, 'parameters = "mycrane.toml"\nm_top = 500.0\nEI_mast = 2e9\n\n[wheel]\nR0 = 0.3\n')
    assert main(["crane", "show", str(study)]) == 0
    rows = {line.split()[0]: line.split()[1:] for line in capsys.readouterr().out.splitlines()[2:-1]}
    assert set(rows) == set(PAPER_CRANE)
    assert rows["m_mast"] == ["6500", "kg", "file"]
    assert rows["m_top"] == ["500", "kg", "set"]
    assert rows["EI_mast"] == ["2000000000", "N.m2", "set"]
    assert rows["m_traverse"] == ["4000", "kg", "default"]
    assert rows["zeta_mast"] == ["0.02", "1", "default"]
    assert rows["R0"] == ["0.3", "m", "wheel"]


def test_crane_show_refuses_a_bad_file_with_exit_2(tmp_path, capsys):
    (tmp_path / "mycrane.toml").write_text('m_tp = { value = 1.0, unit = "kg" }\n')
    assert main(["crane", "show", str(_study(tmp_path, 'parameters = "mycrane.toml"\n'))]) == 2
    assert f"{tmp_path / 'mycrane.toml'}: m_tp: unknown crane parameter" in capsys.readouterr().err
