"""The wheel as it is (issue 17 item 2): ``[wheel] start_profile = "measured.csv"``, a measured
transverse profile (y_mm and radius_loss_mm or radius_mm), resampled onto the profile points by
linear interpolation; a bad file refused with every problem at its line before anything runs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from components.crane_params import R0, TREAD_WIDTH
from components.variables import TREAD_POINTS
from components.wear.grid import profile_positions
from orchestrator.engine.errors import ConfigError
from orchestrator.study import load_study, parse_study
from orchestrator.wheel_profile import write_profile

#: A Gaussian groove: depth (mm), centre and width (mm on the tread).
DEPTH, CENTRE, SIGMA = 0.2, 33.0, 4.0


def _groove(y_mm: np.ndarray) -> np.ndarray:
    return DEPTH * np.exp(-0.5 * ((y_mm - CENTRE) / SIGMA) ** 2)


def _csv(folder: Path, text: str, name: str = "measured.csv") -> Path:
    """A profile file written here as text, independently of cranewear's own writer."""
    path = folder / name
    path.write_text(text)
    return path


def _rows(y_mm, values, header: str = "y_mm,radius_loss_mm") -> str:
    return f"{header}\n" + "".join(f"{float(y)!r},{float(v)!r}\n" for y, v in zip(y_mm, values))


def _study(folder: Path, start: str = '"measured.csv"', name: str = "study.toml") -> Path:
    path = folder / name
    path.write_text(f'[study]\noutput = "{folder / "out"}"\n\n[wheel]\nstart_profile = {start}\n')
    return path


def _points_mm() -> np.ndarray:
    """The profile points, mm, as profiles.parquet holds them (in m): y_k = k tread_width /
    (TREAD_POINTS - 1)."""
    y = profile_positions(TREAD_WIDTH)
    assert np.allclose(y, np.arange(TREAD_POINTS) * TREAD_WIDTH / (TREAD_POINTS - 1), rtol=1e-15, atol=0)
    return y * 1e3


def test_a_gaussian_groove_is_resampled_within_the_linear_interpolation_bound(tmp_path):
    """Sampled every h = 0.37 mm (no profile point on a sample), linear interpolation errs by at
    most h^2 / 8 max|f''| = h^2 / 8 DEPTH / SIGMA^2 (f'' is largest at the groove's bottom)."""
    h = 0.37
    y = np.arange(-1.3, TREAD_WIDTH * 1e3 + 1.0, h)
    _csv(tmp_path, "# MiniProf export, wheel 1\n" + _rows(y, _groove(y)))
    got = load_study(_study(tmp_path)).start_profile("front") * 1e3
    bound = h**2 / 8 * DEPTH / SIGMA**2
    error = np.abs(got - _groove(_points_mm()))
    assert error.max() <= bound and error.max() > bound / 50  # the bound is met, and not trivially
    assert got.shape == (TREAD_POINTS,)


def test_a_radius_column_is_the_radius_loss_against_r0(tmp_path):
    y = np.linspace(0.0, TREAD_WIDTH * 1e3, 101)
    _csv(tmp_path, _rows(y, _groove(y)), "loss.csv")
    _csv(tmp_path, _rows(y, R0 * 1e3 - _groove(y), "y_mm,radius_mm"), "radius.csv")
    loss = load_study(_study(tmp_path, '"loss.csv"')).start_profile("rear")
    radius = load_study(_study(tmp_path, '"radius.csv"', "radius.toml")).start_profile("rear")
    np.testing.assert_allclose(radius, loss, rtol=0, atol=1e-15)  # 250 mm - 0.2 mm rounds in the 13th digit


def test_a_profile_written_at_the_profile_points_reads_back_as_it_was(tmp_path):
    """file -> profile -> file: what write_profile writes (the profile points, as profiles.parquet
    holds them) reads back to the same radius losses."""
    dr = _groove(_points_mm()) * 1e-3
    write_profile(tmp_path / "measured.csv", _points_mm(), dr * 1e3)
    got = load_study(_study(tmp_path)).start_profile("front")
    np.testing.assert_allclose(got, dr, rtol=1e-15, atol=0)
    write_profile(tmp_path / "again.csv", _points_mm(), got * 1e3)
    assert (tmp_path / "again.csv").read_text().splitlines()[0] == "y_mm,radius_loss_mm"
    np.testing.assert_allclose(load_study(_study(tmp_path, '"again.csv"', "again.toml")).start_profile("front"), dr,
                               rtol=1e-15, atol=0)


def test_one_file_per_wheel_and_a_path_relative_to_the_study_file_s_folder(tmp_path, monkeypatch):
    folder = tmp_path / "studies"
    folder.mkdir()
    y = _points_mm()
    _csv(folder, _rows(y, _groove(y)), "front.csv")
    _csv(folder, _rows(y, np.full_like(y, 0.01)), "rear.csv")
    monkeypatch.chdir(tmp_path)
    study = load_study(_study(folder, '{ front = "front.csv", rear = "rear.csv" }'))
    np.testing.assert_allclose(study.start_profile("front"), _groove(y) * 1e-3, rtol=1e-15)
    np.testing.assert_allclose(study.start_profile("rear"), 1e-5, rtol=1e-15)
    wheel = study.resolved()["wheel"]
    assert wheel["start_profile"] == {"front": "front.csv", "rear": "rear.csv"}
    assert wheel["start_wheel_dr"]["rear"] == list(study.start_profile("rear"))


def test_without_a_start_profile_the_wheel_is_new_and_the_configuration_as_before():
    study = parse_study({})
    assert all(np.array_equal(study.start_profile(w), np.zeros(TREAD_POINTS)) for w in ("front", "rear"))
    assert set(study.resolved()["wheel"]) == {"R0", "tread_width", "rail_offset", "friction"}


TREAD_MM = TREAD_WIDTH * 1e3
GOOD = f"0.0,0.0\n{TREAD_MM / 2!r},0.01\n{TREAD_MM!r},0.0\n"
BAD = {
    "a cell not a number": ("y_mm,radius_loss_mm\n0.0,0.0\n30.0,0.0l\n60.0,0.0\n", ["line 3: radius_loss_mm: '0.0l' is not a number"]),
    "y not a number": ("y_mm,radius_loss_mm\n0.0,0.0\nthirty,0.0\n60.0,0.0\n", ["line 3: y_mm: 'thirty' is not a number"]),
    "y not increasing": ("y_mm,radius_loss_mm\n0.0,0.0\n30.0,0.0\n29.0,0.0\n60.0,0.0\n",
                         ["line 4: y_mm = 29 does not increase (line 3: 30)"]),
    "y repeated": ("y_mm,radius_loss_mm\n0.0,0.0\n30.0,0.0\n30.0,0.0\n60.0,0.0\n", ["line 4: y_mm = 30 does not increase"]),
    "the tread not covered": ("y_mm,radius_loss_mm\n2.0,0.0\n50.0,0.0\n", ["y_mm covers [2, 50] mm, but the tread is [0, 60] mm"]),
    "a negative radius loss": ("y_mm,radius_loss_mm\n0.0,0.0\n30.0,-0.01\n60.0,0.0\n", ["line 3: a negative radius loss (-0.01 mm)"]),
    "a radius above R0": ("y_mm,radius_mm\n0.0,250.0\n30.0,250.5\n60.0,250.0\n", ["line 3: a negative radius loss (radius 250.5 mm"]),
    "a radius loss not finite": ("y_mm,radius_loss_mm\n0.0,0.0\n30.0,nan\n60.0,inf\n",
                                 ["line 3: radius_loss_mm: 'nan' is not a finite number",
                                  "line 4: radius_loss_mm: 'inf' is not a finite number"]),
    "a radius loss of half R0": ("y_mm,radius_loss_mm\n0.0,0.0\n30.0,125.0\n60.0,0.0\n",
                                 ["line 3: a radius loss of 125 mm, at least half the wheel's R0 = 250 mm"]),
    "three cells": ("y_mm,radius_loss_mm\n0.0,0.0,1\n60.0,0.0\n", ["line 2: 3 cells"]),
    "no header": (GOOD, ["line 1: the header must be y_mm,radius_loss_mm or y_mm,radius_mm, got '0.0,0.0'"]),
    "a header in other units": ("y_in,radius_loss_in\n" + GOOD, ["line 1: the header must be"]),
    "one row": ("y_mm,radius_loss_mm\n0.0,0.0\n", ["holds 1 row under its header, at least 2 are needed"]),
    "only comments": ("# nothing measured\n", ["holds no profile"]),
    "not UTF-8": (b"y_mm,radius_loss_mm\n# Gr\xfc\xdfe\n", ["line 2: not UTF-8"]),
}


def _problems(study: Path) -> list[str]:
    with pytest.raises(ConfigError) as info:
        load_study(study)
    assert str(study) in str(info.value) and not (study.parent / "out").exists()
    return info.value.problems


@pytest.mark.parametrize("kind", sorted(BAD))
def test_each_bad_file_is_refused_at_its_place(kind, tmp_path):
    text, expected = BAD[kind]
    path = tmp_path / "measured.csv"
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    problems = _problems(_study(tmp_path))
    assert len(problems) == len(expected), problems
    for problem, words in zip(problems, expected):
        assert problem.startswith(f"{path}: {words}"), problems


def test_every_problem_of_a_file_is_told_at_once(tmp_path):
    """Five bad rows and a short range: six problems in one message, each at its line, and the
    file read once though both wheels start from it."""
    _csv(tmp_path, "y_mm,radius_loss_mm\n1.0,0.0\n0.5,0.0\n2.0,x\n3.0,-1\n4.0,inf\n5.0,200\n")
    problems = _problems(_study(tmp_path))
    assert [p.split(": ")[1] for p in problems] == ["line 3", "line 4", "line 5", "line 6", "line 7", "y_mm covers [0.5, 5] mm, but the tread is [0, 60] mm ([wheel] tread_width); the profile must cover it"]


BAD_SETTINGS = {
    "missing file": ('"nosuch.csv"', "[wheel] start_profile: no start profile file at"),
    "a folder": ('"."', "[wheel] start_profile: "),
    "a number": ("3", "[wheel] start_profile: must be the path of a measured profile file (CSV)"),
    "an empty path": ('""', "[wheel] start_profile: must be the path"),
    "a table without rear": ('{ front = "a.csv" }', "[wheel] start_profile: must be the path"),
}


@pytest.mark.parametrize("kind", sorted(BAD_SETTINGS))
def test_a_bad_setting_is_refused_naming_it(kind, tmp_path):
    start, words = BAD_SETTINGS[kind]
    problems = _problems(_study(tmp_path, start))
    assert len(problems) == 1 and problems[0].startswith(words), problems


def test_a_start_profile_and_other_problems_are_told_together(tmp_path):
    """The file is read for a valid wheel; a bad R0 beside it is told, the file's check waits for it."""
    _csv(tmp_path, "y_mm,radius_loss_mm\n0.0,-1\n60.0,0.0\n")
    path = tmp_path / "study.toml"
    path.write_text(f'[study]\noutput = "{tmp_path / "out"}"\n\n[wheel]\nstart_profile = "measured.csv"\n'
                    'friction = 2.0\n')
    problems = _problems(path)
    assert any(p.startswith("[wheel] friction") for p in problems)
    assert any(p.startswith(f"{tmp_path / 'measured.csv'}: line 2: a negative radius loss") for p in problems)
