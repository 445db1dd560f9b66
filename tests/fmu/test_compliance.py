"""FMI 2.0 compliance of every FMU the project builds (issue: foundation, part 3).

For each FMU: fmpy's validator finds no problem, the full life cycle works, two instances in
one process are independent, bad calls return an error status instead of crashing, and
building twice gives the same GUID.
"""

from __future__ import annotations

import zipfile

import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from fmus.build import build_fmu
from fmus.examples import LAG
from fmus.examples.oscillator import OSC_COUPLING, OSC_MASS
from fmus.registry import FMUS

ALL = [*FMUS, LAG, OSC_MASS, OSC_COUPLING]
IDS = [s if isinstance(s, str) else s.name for s in ALL]
H = 0.005


def _open(path: str, name: str) -> FMU2Slave:
    md = read_model_description(path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=_unzip(path), modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName=name)
    fmu.instantiate()
    return fmu


_DIRS: dict[str, str] = {}


def _unzip(path: str) -> str:
    from fmpy import extract

    if path not in _DIRS:
        _DIRS[path] = extract(path)
    return _DIRS[path]


def _outputs(path: str) -> list[int]:
    md = read_model_description(path)
    return [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]


def _run(fmu: FMU2Slave, n: int, vrs: list[int]) -> list[list[float]]:
    rows = []
    for k in range(n):
        fmu.doStep(k * H, H)
        rows.append(fmu.getReal(vrs))
    return rows


@pytest.mark.parametrize("which", ALL, ids=IDS)
def test_validate_fmu_reports_no_problem(which, fmu_path):
    assert validate_fmu(fmu_path(which)) == []


@pytest.mark.parametrize("which", ALL, ids=IDS)
def test_full_life_cycle_and_reset(which, fmu_path):
    path = fmu_path(which)
    vrs = _outputs(path)
    fmu = _open(path, "a")
    first = None
    for _ in range(2):  # the second round after fmi2Reset must repeat the first exactly
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        rows = _run(fmu, 20, vrs)
        assert all(x == x for row in rows for x in row), "no NaN output with default parameters"
        if first is None:
            first = rows
            fmu.reset()
        else:
            assert rows == first
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("which", ALL, ids=IDS)
def test_two_instances_are_independent(which, fmu_path):
    path = fmu_path(which)
    md = read_model_description(path)
    vrs = _outputs(path)
    inputs = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    solo = _open(path, "solo")
    solo.setupExperiment(startTime=0.0)
    solo.enterInitializationMode()
    solo.exitInitializationMode()
    reference = _run(solo, 10, vrs)
    solo.terminate()
    solo.freeInstance()

    a, b = _open(path, "a"), _open(path, "b")
    for f in (a, b):
        f.setupExperiment(startTime=0.0)
        f.enterInitializationMode()
        f.exitInitializationMode()
    rows = []
    for k in range(10):
        # b gets other inputs and steps in between; a must not notice
        if inputs:
            b.setReal([v.valueReference for v in inputs], [float(v.start or 0.0) * 1.01 + 1e-3 for v in inputs])
        b.doStep(k * H, H)
        a.doStep(k * H, H)
        rows.append(a.getReal(vrs))
    assert rows == reference
    for f in (a, b):
        f.terminate()
        f.freeInstance()


@pytest.mark.parametrize("which", ALL, ids=IDS)
def test_bad_calls_return_an_error_and_do_not_crash(which, fmu_path):
    path = fmu_path(which)
    md = read_model_description(path)
    n_vars = len(md.modelVariables)
    params = [v for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"]
    outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    fmu = _open(path, "bad")
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        fmu.setReal([n_vars + 1000], [1.0])  # unknown value reference
    fmu.exitInitializationMode()
    with pytest.raises(FMICallException):
        fmu.getReal([n_vars + 1000])
    if params:
        with pytest.raises(FMICallException):  # a fixed parameter after initialization
            fmu.setReal([params[0].valueReference], [float(params[0].start or 0.0)])
    if outputs:
        with pytest.raises(FMICallException):  # outputs cannot be set
            fmu.setReal([outputs[0].valueReference], [0.0])
    with pytest.raises(FMICallException):
        fmu.getFMUstate()  # not supported: an error status with a message, no crash
    with pytest.raises(FMICallException):
        fmu.doStep(0.0, -1.0)
    fmu.doStep(0.0, H)  # still usable
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("which", [LAG, OSC_MASS], ids=["lag", "osc_mass"])
def test_building_twice_gives_the_same_guid(which, tmp_path):
    a = build_fmu(which, tmp_path / "a", force=True)
    b = build_fmu(which, tmp_path / "b", force=True)
    ga = read_model_description(str(a)).guid
    assert ga == read_model_description(str(b)).guid
    with zipfile.ZipFile(a) as za, zipfile.ZipFile(b) as zb:
        assert za.read("modelDescription.xml") == zb.read("modelDescription.xml")
