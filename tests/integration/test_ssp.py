"""SSP 1.0 out and in, and ``cranewear simulate`` on any system file.

The exported study system is checked against the SSP 1.0 schema (fmpy's copy), read back by
our master to the same parameters and the same co-simulation, and a chain of lags exported the
same way runs in fmpy.ssp, whose scheme is Jacobi (every component steps with the inputs of
the last exchange, then all connections are applied; inputs start at 0, there is no
initial-value exchange, and each row is labelled with the start time of its step), to the
values of our master's Jacobi scheme."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fmus.examples import LAG
from orchestrator.engine.errors import ConfigError
from orchestrator.engine.master import Master, simulate
from orchestrator.engine.recorder import read_metadata
from orchestrator.runner import study_system
from orchestrator.engine.ssp import export_ssp, read_ssp
from orchestrator.study import load_study
from orchestrator.engine.system import load_system
from support import cranewear

H = 1 / 64  # s: a binary fraction, so fmpy.ssp's accumulated time hits the stop time exactly
QUICK = Path(__file__).resolve().parents[2] / "studies" / "quick.toml"


@pytest.fixture(scope="module")
def quick_ssp(tmp_path_factory):
    from fmus.build import build_all

    build_all()
    out = tmp_path_factory.mktemp("ssp") / "quick.ssp"
    done = cranewear("export-ssp", str(QUICK), str(out), cwd=out.parent)
    assert done.returncode == 0, done.stderr
    return out


def test_the_exported_study_is_valid_ssp_1_0(quick_ssp):
    from fmpy.ssp.ssd import read_ssd

    ssd = read_ssd(str(quick_ssp), validate=True)  # SystemStructureDescription.xsd of SSP 1.0
    names = [c.name for c in ssd.system.elements]
    assert names[:2] == ["motion", "crane"] and {"wear_front", "wear_rear", "contact_front"} <= set(names)
    with zipfile.ZipFile(quick_ssp) as z:
        assert {"SystemStructure.ssd", "resources/parameters.ssv", "resources/crane.fmu", "resources/wear.fmu"} <= set(z.namelist())
    bound = ssd.system.parameterBindings[0].parameterValues[0].parameters  # read by fmpy from the .ssv
    original = study_system(load_study(QUICK))
    assert sorted(p.name for p in bound) == sorted(f"{i}.{n}" for i, inst in original["instances"].items()
                                                    for n in inst["parameters"])


def test_the_exported_study_reads_back_to_the_same_system(quick_ssp):
    original = load_system(study_system(load_study(QUICK)))
    back = load_system(read_ssp(quick_ssp))
    assert back.order == original.order
    assert {n: f.guid for n, f in back.fmus.items()} == {n: f.guid for n, f in original.fmus.items()}
    for name, inst in original.spec.instances.items():
        assert back.spec.instances[name].parameters == inst.parameters, name
    keep = original.spec.model_dump(exclude={"instances"})
    assert back.spec.model_dump(exclude={"instances"}) == keep


def test_our_master_runs_the_ssp_like_the_study_system(quick_ssp):
    """100 s: the warm-up cycle and the start of the first counted one."""
    signals = ["crane.V_front", "contact_front.N", "wear_front.volume", "wear_rear_strip.depth_max"]
    raw = study_system(load_study(QUICK))
    from_ssp = read_ssp(quick_ssp)
    results = []
    for system in (raw, from_ssp):
        m = Master({**system, "record": {"signals": signals, "every": 100}})
        try:
            m.initialize()
            results.append(m.run(stop=20000 * 0.005).frame())
        finally:
            m.free()
    pd.testing.assert_frame_equal(results[0], results[1], check_exact=True)
    last = results[0].iloc[-1]
    assert last["crane.V_front"] != 0.0 and last["wear_front.volume"] > 0.0  # it moves and wears


def _lag_chain(fmu, scheme="jacobi", stop=0.5):
    """l0 driven by its input set to 1, l0 -> l1 -> l2; every output starts at 0."""
    return {
        "instances": {"l0": {"fmu": fmu, "parameters": {"tau": 0.05, "u": 1.0}},
                      "l1": {"fmu": fmu, "parameters": {"tau": 0.1}},
                      "l2": {"fmu": fmu, "parameters": {"tau": 0.2}}},
        "connections": [{"src": "l0.y", "dst": "l1.u"}, {"src": "l1.y", "dst": "l2.u"}],
        "step": H, "stop": stop, "scheme": scheme, "record": {"signals": ["l0.y", "l1.y", "l2.y"]},
    }


def test_fmpy_ssp_runs_the_export_like_our_jacobi_scheme(fmu_path, tmp_path):
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import read_ssd

    fmu = fmu_path(LAG)
    path = export_ssp(_lag_chain(fmu), tmp_path / "chain.ssp")
    bound = read_ssd(str(path)).system.parameterBindings[0].parameterValues[0]
    theirs = simulate_ssp(str(path), stop_time=0.5, step_size=H, parameter_set=bound)
    ours = simulate(path).frame()
    assert len(theirs) == 32 and len(ours) == 33
    np.testing.assert_array_equal(theirs["time"], ours["time"][:-1])  # fmpy labels a row by its step's start
    for name in ("l0.y", "l1.y", "l2.y"):
        np.testing.assert_allclose(theirs[name], ours[name][1:], rtol=1e-14, atol=0)
    gauss_seidel = simulate({**_lag_chain(fmu, "gauss-seidel")}).frame()
    assert np.abs(theirs["l2.y"] - gauss_seidel["l2.y"][1:]).max() > 1e-3  # the scheme is not Gauss-Seidel


def _refused(tmp_path, lag: str, system: str, name: str = "bad") -> list[str]:
    """The problems ``read_ssp`` refuses an archive with, sorted: its SystemStructure.ssd holds
    ``system`` (the ssd:System element), resources/lag.fmu is ``lag``."""
    ssd = f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="{name}">
{system}
</ssd:SystemStructureDescription>"""
    path = tmp_path / f"{name}.ssp"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(lag, "resources/lag.fmu")
    with pytest.raises(ConfigError) as info:
        read_ssp(path)
    return sorted(info.value.problems)


def test_an_ssp_the_master_cannot_run_is_refused_with_every_problem(fmu_path, tmp_path):
    system = """  <ssd:System name="bad">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/lag.fmu"/>
      <ssd:Component name="b" source="resources/missing.fmu"/>
      <ssd:System name="inner"/>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startConnector="in" endElement="a" endConnector="u"/>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u">
        <ssc:LinearTransformation factor="2"/>
      </ssd:Connection>
    </ssd:Connections>
  </ssd:System>"""
    assert _refused(tmp_path, fmu_path(LAG), system) == sorted([
        "bad.ssp: nested systems are not supported (a flat system of components only)",
        "bad.ssp: component 'b': source 'resources/missing.fmu' is not in the archive",
        "bad.ssp: connection 0: connections to the system's own connectors are not supported",
        "bad.ssp: connection 1: transformations are not supported",
    ])


def test_sources_outside_the_archive_are_refused_naming_each(fmu_path, tmp_path):
    """A component's or a parameter binding's source that resolves outside the extracted archive
    (an absolute path, ``..`` also after resources/) is refused, though a file is there."""
    import os
    import shutil
    import tempfile

    outside = shutil.copy(fmu_path(LAG), tmp_path / "x.fmu")
    up = "resources/../../" + os.path.relpath(outside, tempfile.gettempdir())  # the archive is extracted in TMPDIR
    system = f"""  <ssd:System name="out">
    <ssd:ParameterBindings><ssd:ParameterBinding source="../parameters.ssv"/></ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="a" source="{outside}"/>
      <ssd:Component name="b" source="{up}"/>
      <ssd:Component name="c" source="resources/lag.fmu">
        <ssd:ParameterBindings><ssd:ParameterBinding source="/etc/passwd"/></ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>"""
    assert _refused(tmp_path, fmu_path(LAG), system, "out") == sorted([
        f"out.ssp: component 'a': source {str(outside)!r} lies outside the archive",
        f"out.ssp: component 'b': source {up!r} lies outside the archive",
        "out.ssp: parameter binding of the system: parameter source '../parameters.ssv' lies outside the archive",
        "out.ssp: parameter binding of c: parameter source '/etc/passwd' lies outside the archive",
    ])


def test_an_archive_with_members_outside_it_or_links_is_refused_before_extracting(fmu_path, tmp_path, monkeypatch):
    """Zip slip: members named with ``..`` or absolutely, and symbolic links, are refused, every
    one named, and nothing is extracted."""
    import stat
    import tempfile

    good = export_ssp(_lag_chain(fmu_path(LAG)), tmp_path / "good.ssp")
    path = tmp_path / "slip.ssp"
    link = zipfile.ZipInfo("resources/link.fmu")
    link.external_attr = (stat.S_IFLNK | 0o777) << 16
    with zipfile.ZipFile(good) as zin, zipfile.ZipFile(path, "w") as zout:
        for item in zin.infolist():
            zout.writestr(item, zin.read(item))
        zout.writestr("resources/../../up.txt", "x")
        zout.writestr("/abs.txt", "x")
        zout.writestr("C:/drive.txt", "x")
        zout.writestr(link, "/etc/passwd")
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmpdir"))  # where it would be extracted
    (tmp_path / "tmpdir").mkdir()
    with pytest.raises(ConfigError) as info:
        read_ssp(path)
    assert info.value.problems == [
        "slip.ssp: member 'resources/../../up.txt' names a place outside the archive",
        "slip.ssp: member '/abs.txt' names a place outside the archive",
        "slip.ssp: member 'C:/drive.txt' names a place outside the archive",
        "slip.ssp: member 'resources/link.fmu' is a symbolic link",
    ]
    assert list((tmp_path / "tmpdir").iterdir()) == []


def test_export_refuses_what_ssp_1_0_cannot_carry(vendor, tmp_path):
    raw = {"instances": {"f": {"fmu": vendor["vendor_lag3"], "parameters": {"gains": [1.0, 1.0, 1.0]}},
                         "g": {"fmu": vendor["vendor_lag3"]}},
           "connections": [{"src": "f.y_vec", "dst": "g.u_vec"}], "step": 0.01, "stop": 0.1}
    with pytest.raises(ConfigError) as info:
        export_ssp(raw, tmp_path / "arrays.ssp")
    assert sorted(info.value.problems) == sorted([
        "f.y_vec: an array of shape (3,) cannot be an SSP 1.0 connector",
        "g.u_vec: an array of shape (3,) cannot be an SSP 1.0 connector",
        "instances.f.parameters.gains: an array of shape (3,) has no SSP 1.0 parameter type",
    ])
    assert not (tmp_path / "arrays.ssp").exists() and list(tmp_path.iterdir()) == []


# ---- cranewear simulate ---------------------------------------------------------------------------

def test_cranewear_simulate_runs_a_toml_system_into_parquet(fmu_path, tmp_path):
    fmu = fmu_path(LAG)
    system = _lag_chain(fmu, "gauss-seidel", stop=1.0)
    lines = [f'step = {H}', 'stop = 1.0', 'scheme = "gauss-seidel"', "connections = [" +
             ", ".join(f'{{src = "{c["src"]}", dst = "{c["dst"]}"}}' for c in system["connections"]) + "]"]
    for name, inst in system["instances"].items():
        params = ", ".join(f"{k} = {v}" for k, v in inst["parameters"].items())
        lines += [f"[instances.{name}]", f'fmu = "{fmu}"', f"parameters = {{{params}}}"]
    (tmp_path / "chain.toml").write_text("\n".join(lines) + "\n")
    done = cranewear("simulate", "chain.toml", "--stop", "0.5", "--scheme", "jacobi", "--out", "r.parquet", "--quiet",
                     cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    frame = pd.read_parquet(tmp_path / "r.parquet")
    expected = simulate(_lag_chain(fmu, "jacobi", stop=0.5)).frame()
    assert list(frame.columns) == ["time", "l0.y", "l1.y", "l2.y"]  # every output when none is named
    pd.testing.assert_frame_equal(frame, expected)
    meta = read_metadata(tmp_path / "r.parquet")
    assert meta["cranewear.complete"] == "true" and json.loads(meta["cranewear.config"])["spec"]["scheme"] == "jacobi"


def test_cranewear_simulate_runs_an_ssp(fmu_path, tmp_path):
    export_ssp(_lag_chain(fmu_path(LAG)), tmp_path / "chain.ssp")
    done = cranewear("simulate", "chain.ssp", "--step", str(H / 2), "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    frame = pd.read_parquet(tmp_path / "chain.parquet")
    assert len(frame) == 65 and frame["time"].iloc[-1] == 0.5
    assert frame["l2.y"].iloc[-1] == pytest.approx(simulate({**_lag_chain(fmu_path(LAG)), "step": H / 2}).frame()["l2.y"].iloc[-1], rel=1e-14)


def test_cranewear_simulate_lists_every_problem_and_writes_nothing(fmu_path, tmp_path):
    (tmp_path / "bad.json").write_text(json.dumps({
        "instances": {"a": {"fmu": fmu_path(LAG), "parameters": {"nope": 1.0}}, "b": {"fmu": "missing.fmu"}},
        "connections": [{"src": "a.y", "dst": "a.y"}], "step": 0.01, "stop": 1.0}))
    done = cranewear("simulate", "bad.json", "--scheme", "jacobi", cwd=tmp_path)
    assert done.returncode == 2
    assert "instances.a.parameters.nope: unknown variable" in done.stderr
    assert "instances.b.fmu: no FMU file at" in done.stderr and "connections[0].dst: a.y is a output" in done.stderr
    assert not (tmp_path / "bad.parquet").exists()


def test_simulate_on_an_ssp_leaves_tmpdir_empty_and_removes_a_killed_runs_folder(fmu_path, tmp_path, monkeypatch):
    """The archive's FMUs go into a scratch folder of the process, removed at its end, also
    after a bad input; a killed process's (one that skipped its exit) is removed by the next run
    (issue 18, item 12)."""
    import os
    import subprocess
    import sys

    path = export_ssp(_lag_chain(fmu_path(LAG)), tmp_path / "chain.ssp")
    tmpdir = tmp_path / "tmpdir"
    tmpdir.mkdir()
    monkeypatch.setenv("TMPDIR", str(tmpdir))
    done = cranewear("simulate", "chain.ssp", "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert list(tmpdir.iterdir()) == []
    done = cranewear("simulate", "chain.ssp", "--step", "10", cwd=tmp_path)
    assert done.returncode == 2 and "step: 10.0 s is longer than the run" in done.stderr, done.stderr
    assert list(tmpdir.iterdir()) == []
    killed = f"import os; from orchestrator.engine.ssp import read_ssp; read_ssp({str(path)!r}); os._exit(0)"
    subprocess.run([sys.executable, "-c", killed], check=True, env=os.environ)
    assert [p.name.split("-")[:2] for p in tmpdir.iterdir()] == [["cranewear", "ssp"]]
    done = cranewear("simulate", "chain.ssp", "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert list(tmpdir.iterdir()) == []
