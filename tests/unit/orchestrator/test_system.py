"""Bad system descriptions are refused before the first step, with every problem listed and
its place, and nothing is written (issue: foundation, part 4)."""

from __future__ import annotations

import copy
import math

import pytest

from fmus.examples import LAG
from fmus.examples.oscillator import OSC_COUPLING, OSC_MASS
from orchestrator.engine.errors import ConfigError
from orchestrator.engine.master import simulate
from orchestrator.engine.recorder import ParquetRecorder
from orchestrator.engine.system import gauss_seidel_order, load_system


@pytest.fixture(scope="module")
def paths(fmu_path):
    return {"lag": fmu_path(LAG), "mass": fmu_path(OSC_MASS), "coupling": fmu_path(OSC_COUPLING), "motion": fmu_path("motion")}


@pytest.fixture()
def base(paths):
    return {
        "instances": {
            "a": {"fmu": paths["lag"], "parameters": {"tau": 0.2}},
            "b": {"fmu": paths["lag"]},
            "m": {"fmu": paths["mass"]},
            "c": {"fmu": paths["coupling"]},
        },
        "connections": [
            {"src": "a.y", "dst": "b.u"},
            {"src": "m.x1", "dst": "c.x1"},
            {"src": "m.v1", "dst": "c.v1"},
            {"src": "c.F", "dst": "m.F"},
        ],
        "step": 0.01,
        "stop": 0.1,
        "record": {"signals": ["b.y", "m.x1"]},
    }


def test_the_base_system_is_valid(base):
    system = load_system(base)
    assert set(system.order) == {"a", "b", "m", "c"}
    assert system.order.index("a") < system.order.index("b")
    assert system.order.index("m") < system.order.index("c")


def _problems(raw) -> list[str]:
    with pytest.raises(ConfigError) as info:
        load_system(raw)
    return info.value.problems


def _mutate(base, paths, kind):
    raw = copy.deepcopy(base)
    if kind == "unknown top-level field":
        raw["stepsize"] = 0.01
    elif kind == "missing stop":
        del raw["stop"]
    elif kind == "non-positive step":
        raw["step"] = 0.0
    elif kind == "step of the wrong type":
        raw["step"] = "fast"
    elif kind == "unknown field of an instance":
        raw["instances"]["a"]["params"] = {}
    elif kind == "record every zero":
        raw["record"]["every"] = 0
    elif kind == "unknown scheme":
        raw["scheme"] = "newton"
    elif kind == "no FMU file":
        raw["instances"]["b"]["fmu"] = "/nonexistent/lag.fmu"
    elif kind == "unknown instance":
        raw["connections"].append({"src": "zz.y", "dst": "a.u"})
    elif kind == "unknown variable":
        raw["connections"].append({"src": "a.yy", "dst": "a.u"})
    elif kind == "src is an input":
        raw["connections"][0] = {"src": "a.u", "dst": "b.u"}
    elif kind == "dst is an output":
        raw["connections"].append({"src": "b.y", "dst": "a.y"})
    elif kind == "type mismatch":
        raw["instances"]["mo"] = {"fmu": paths["motion"]}
        raw["connections"].append({"src": "mo.cycle", "dst": "a.u"})
    elif kind == "unit mismatch":
        raw["connections"][2] = {"src": "m.x1", "dst": "c.v1"}
        raw["connections"][1] = {"src": "m.v1", "dst": "c.x1"}
    elif kind == "input connected twice":
        raw["connections"].append({"src": "m.x1", "dst": "b.u"})
    elif kind == "algebraic loop":
        raw["instances"]["c2"] = {"fmu": paths["coupling"]}
        raw["connections"] = [{"src": "c.F", "dst": "c2.x1"}, {"src": "c2.F", "dst": "c.x1"}]
    elif kind == "unknown parameter":
        raw["instances"]["a"]["parameters"]["tauu"] = 1.0
    elif kind == "parameter of the wrong type":
        raw["instances"]["a"]["parameters"]["tau"] = "slow"
    elif kind == "an output set as parameter":
        raw["instances"]["a"]["parameters"]["y"] = 1.0
    elif kind == "unknown recorded signal":
        raw["record"]["signals"].append("b.z")
    elif kind == "stop before start":
        raw["start"] = 1.0
    elif kind == "infinite stop":
        raw["stop"] = math.inf
    elif kind == "start not a number":
        raw["start"] = math.nan
    elif kind == "more steps than a double counts":
        raw["start"], raw["stop"], raw["step"] = -1e308, 1e308, 1e-300
    elif kind == "reference without a dot":
        raw["connections"].append({"src": "ay", "dst": "b.u"})
    elif kind == "connected input also set":
        raw["instances"]["b"]["parameters"] = {"u": 1.0}
    return raw


KINDS = {
    "unknown top-level field": "stepsize",
    "missing stop": "stop",
    "non-positive step": "step",
    "step of the wrong type": "step",
    "unknown field of an instance": "instances.a.params",
    "record every zero": "record.every",
    "unknown scheme": "scheme",
    "no FMU file": "instances.b.fmu",
    "unknown instance": "connections[4].src",
    "unknown variable": "connections[4].src",
    "src is an input": "connections[0].src",
    "dst is an output": "connections[4].dst",
    "type mismatch": "connections[4]: type mismatch",
    "unit mismatch": "unit mismatch",
    "input connected twice": "connections[4].dst",
    "algebraic loop": "algebraic loop",
    "unknown parameter": "instances.a.parameters.tauu",
    "parameter of the wrong type": "instances.a.parameters.tau",
    "an output set as parameter": "instances.a.parameters.y",
    "unknown recorded signal": "record.signals[2]",
    "stop before start": "stop",
    "infinite stop": "stop: Input should be a finite number",
    "start not a number": "start: Input should be a finite number",
    "more steps than a double counts": "step: 1e-300 s makes more than 2^53 steps",
    "reference without a dot": "connections[4].src",
    "connected input also set": "connections[0].dst",
}


@pytest.mark.parametrize("kind", list(KINDS))
def test_each_kind_of_problem_is_named_with_its_place(kind, base, paths):
    problems = _problems(_mutate(base, paths, kind))
    assert any(KINDS[kind] in p for p in problems), problems


def test_all_problems_are_reported_at_once(base, paths):
    raw = copy.deepcopy(base)
    for kind in ("unknown instance", "src is an input", "unknown parameter", "parameter of the wrong type",
                 "unknown recorded signal", "unit mismatch"):
        raw = _mutate(raw, paths, kind)
    problems = _problems(raw)
    for needle in ("connections[4].src", "connections[0].src", "tauu", "parameters.tau:", "record.signals[2]", "unit mismatch"):
        assert any(needle in p for p in problems), (needle, problems)
    assert len(problems) >= 6


def test_nothing_is_written_for_a_bad_system(base, paths, tmp_path):
    raw = _mutate(base, paths, "unknown variable")
    out = tmp_path / "out" / "run.parquet"
    with pytest.raises(ConfigError):
        simulate(raw, ParquetRecorder(out))
    assert not out.exists() and not out.parent.exists()


def test_gauss_seidel_order_follows_the_data_flow():
    assert gauss_seidel_order(["c", "b", "a"], {("a", "b"), ("b", "c")}) == ["a", "b", "c"]
    # a cycle is broken at the first declared instance; the rest follows the flow
    assert gauss_seidel_order(["x", "y", "z"], {("x", "y"), ("y", "x"), ("z", "x")}) == ["z", "x", "y"]
