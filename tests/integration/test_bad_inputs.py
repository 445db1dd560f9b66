"""Every kind of bad input of issues 12 and 18, tried through the command line (``orchestrator.cli.main``
in this process; a second process holds the lock where one is needed): exit code 2, one
``error:`` message naming the place or file, no traceback, and nothing written into the test's
folder.  The four broken FMUs go through ``orchestrator.engine.master.simulate`` (the master's check
before the first step), whose ConfigError is the CLI's exit 2.

``python tests/integration/test_bad_inputs.py`` prints the table and the count.
"""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import textwrap
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import pytest

ROOT = Path(__file__).resolve().parents[2]

BASE = """
[study]
name = "tiny"
output = "{out}"
iterations = 1
cycles_per_iteration = 1
chunks = 1
workers = 0
profile_update = true

[motion]
mode = "double"

[wheel]
R0 = 0.25

[contact]
E = 2.1e11

[wear]
amplification = "normal"
N_amp = 10
"""

SWEEP = BASE + """
[sweep]
mode = "grid"
workers = 0
[sweep.axes]
"motion.m_load" = [1000.0]
"""


@dataclass
class Outcome:
    code: int
    out: str
    err: str


@dataclass
class Case:
    """One kind of bad input: ``make(tmp)`` prepares it and returns the CLI's arguments (or a
    callable to run instead); ``expect`` must appear in the message."""

    kind: str
    make: Callable[[Path], list[str] | Callable[[], None]]
    expect: str


def _file(tmp: Path, text: str | bytes, name: str = "study.toml") -> str:
    p = tmp / name
    p.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(p)


def _study(tmp: Path, replace: tuple[str, str] | None = None, extra: str = "", name: str = "study.toml") -> str:
    text = BASE.format(out=tmp / "out")
    if replace:
        assert replace[0] in text
        text = text.replace(*replace)
    return _file(tmp, text + extra, name)


def _with_crane_file(tmp: Path, text: str | None) -> str:
    """A study whose [crane] parameters are mycrane.toml beside it, holding ``text`` (None: no file)."""
    if text is not None:
        _file(tmp, text, "mycrane.toml")
    return _study(tmp, extra='[crane]\nparameters = "mycrane.toml"\n')


def _with_duty_log(tmp: Path, text: str | None) -> str:
    """A study of placement = "log" whose [motion] log is logs/moves.csv beside it, holding ``text`` (None: no file)."""
    if text is not None:
        (tmp / "logs").mkdir()
        _file(tmp, text, "logs/moves.csv")
    return _study(tmp, ('mode = "double"', 'mode = "double"\nplacement = "log"\nlog = "logs/moves.csv"'))


def _with_start_profile(tmp: Path, text: str | None) -> str:
    """A study whose [wheel] start_profile is measured.csv beside it, holding ``text`` (None: no file)."""
    if text is not None:
        _file(tmp, text, "measured.csv")
    return _study(tmp, ("R0 = 0.25", 'R0 = 0.25\nstart_profile = "measured.csv"'))


def _holder(tmp: Path, what: str) -> list[str]:
    """A second process holding the lock of tmp/out until the test ends (killed by PID)."""
    code = textwrap.dedent(f"""
        import sys, time
        from orchestrator.outdir import OutputLock
        lock = OutputLock({str(tmp / 'out')!r}, {what!r}).acquire()
        print("locked", flush=True)
        time.sleep(120)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    _HOLDERS.append(proc)
    return []


_HOLDERS: list[subprocess.Popen] = []


def _locked_run(tmp: Path) -> list[str]:
    _holder(tmp, "run")
    return ["run", _study(tmp), "--quiet"]


def _locked_sweep(tmp: Path) -> list[str]:
    _holder(tmp, "sweep")
    return ["sweep", _file(tmp, SWEEP.format(out=tmp / "out")), "--quiet"]


def _earlier(tmp: Path) -> list[str]:
    out = tmp / "out"
    out.mkdir()
    (out / "iterations.parquet").write_bytes(b"an earlier study")
    (out / "report.md").write_text("# an earlier study")
    return ["run", _study(tmp), "--quiet"]


def _unwritable(tmp: Path, name: str) -> str:
    """A path in a folder that cannot be written."""
    if os.geteuid() == 0:  # root writes through file modes: a folder of a read-only file system
        return f"/sys/cranewear-{name}"
    ro = tmp / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    return str(ro / name)


def _read_only(tmp: Path) -> list[str]:
    return ["run", _study(tmp), "--out", _unwritable(tmp, "out"), "--quiet"]


def _lag() -> dict:
    """A system of one lag FMU (fmus.examples.LAG)."""
    from fmus.build import build_fmu
    from fmus.examples import LAG

    return {"instances": {"lag": {"fmu": str(build_fmu(LAG)), "parameters": {"tau": 0.05, "u": 1.0}}},
            "step": 0.01, "stop": 0.1}


def _system(tmp: Path, system: object = None) -> str:
    """A JSON system file: ``system``, by default ``_lag()``."""
    return _file(tmp, json.dumps(_lag() if system is None else system), "system.json")


def _ssp(tmp: Path, member: str, edit: Callable[[bytes], bytes]) -> str:
    """``_lag()`` as an SSP 1.0 archive, its ``member`` edited."""
    from orchestrator.engine.ssp import export_ssp

    good = export_ssp(_lag(), tmp / "good.ssp")
    with zipfile.ZipFile(good) as zin, zipfile.ZipFile(tmp / "system.ssp", "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            zout.writestr(item, edit(data) if item.filename == member else data)
    return str(tmp / "system.ssp")


#: Output files that cannot be written (issue 18, item 10): how to make one, what the message says.
BAD_OUTPUT_FILES = {
    "in a read-only folder": (lambda t, name: _unwritable(t, name), "is not writable"),
    "under a file": (lambda t, name: _file(t, "x", "a_file") + "/" + name, "lies under the file"),
    "an existing folder": (lambda t, name: str(t), "is a folder, not a file"),
    '""': (lambda t, name: "", "the output file is an empty path"),
    "in /proc": (lambda t, name: f"/proc/{name}", "/proc is not writable (No such file or directory)"),
}
QUICK = ROOT / "studies" / "quick.toml"
LAG_FMU = ROOT / "fmus" / "build" / "lag.fmu"  # fmus.build.build_fmu(LAG), as _lag() builds it


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _broken_fmu(tmp: Path, how: str) -> Callable[[], None]:
    """The built motion FMU, broken in one way, as the only instance of a system."""
    from fmus.build import build_fmu

    src = build_fmu("motion")
    dst = tmp / f"broken_{how}.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item)
            if item.filename.startswith("binaries/"):
                if how == "no_binary":
                    continue
                if how == "garbage":
                    data = b"\x7fELF garbage, not a shared library"
            if item.filename == "modelDescription.xml":
                if how == "identifier":
                    data = data.replace(b'modelIdentifier="motion"', b'modelIdentifier="motion_other"')
                if how == "fmi1":
                    data = data.replace(b'fmiVersion="2.0"', b'fmiVersion="1.0"')
            zout.writestr(item, data)

    def simulate():
        from orchestrator.engine.master import simulate as run

        run({"instances": {"drive": {"fmu": str(dst)}}, "step": 0.01, "stop": 0.1})

    return simulate


def _truncated_results(tmp: Path) -> list[str]:
    """A study's results folder whose iterations.parquet lost its second half."""
    from support import synthetic_results

    out = synthetic_results(tmp / "out", {"update": [0.0, 1e-4, 2e-4]}, [0, 100, 200])
    table = out / "iterations.parquet"
    table.write_bytes(table.read_bytes()[: table.stat().st_size // 2])
    return ["report", str(out)]


def _results_configured(tmp: Path, config: str | None) -> list[str]:
    """A study's results folder whose iterations.parquet holds ``config`` as its study
    configuration (None: none, a table that no study wrote)."""
    import pyarrow.parquet as pq
    from support import synthetic_results

    out = synthetic_results(tmp / "out", {"update": [0.0, 1e-4, 2e-4]}, [0, 100, 200])
    table = pq.read_table(out / "iterations.parquet")
    meta = {k: v for k, v in table.schema.metadata.items() if k != b"cranewear.config"}
    if config is not None:
        meta[b"cranewear.config"] = config.encode()
    pq.write_table(table.replace_schema_metadata(meta), out / "iterations.parquet")
    return ["report", str(out)]


def _corrupt_partition(tmp: Path) -> list[str]:
    out = tmp / "out"
    for table in ("profiles", "iterations"):
        part = out / "dataset" / table / "case=0000"
        part.mkdir(parents=True)
        (part / "part-0.parquet").write_bytes(b"PAR1 truncated")
    (out / "manifest.json").write_text("{}")
    return ["sweep", _file(tmp, SWEEP.format(out=out)), "--quiet"]


CASES = [
    Case("1 second `run` into a folder a run writes", _locked_run, "in use by another cranewear run (PID"),
    Case("1 second `sweep` into a folder a sweep writes", _locked_sweep, "in use by another cranewear sweep (PID"),
    Case("2 `run` into a folder holding an earlier study", _earlier, "use --overwrite"),
    Case("3 [wheel] R0 = inf", lambda t: ["run", _study(t, ("R0 = 0.25", "R0 = inf"))], "[wheel] R0"),
    Case("3 [wear] hardness = inf", lambda t: ["run", _study(t, extra="hardness = inf\n")], "[wear] hardness"),
    Case("3 [wear] sigma = inf", lambda t: ["run", _study(t, extra="sigma = inf\n")], "[wear] sigma"),
    Case("3 [contact] E = inf", lambda t: ["run", _study(t, ("E = 2.1e11", "E = inf"))], "[contact] E"),
    Case("3 [study] wear_limit = inf", lambda t: ["run", _study(t, ("iterations = 1", "iterations = 1\nwear_limit = inf"))],
         "[study] wear_limit"),
    Case("3 [wear] cell wider than the tread", lambda t: ["run", _study(t, extra="cell = 0.1\n")], "[wear] cell"),
    Case("3 [wheel] R0 = 1e-6 (circumference below one cell)", lambda t: ["run", _study(t, ("R0 = 0.25", "R0 = 1e-6"))],
         "[wheel] R0"),
    Case("3 [wear] N_amp = 1e12 (beyond a 32-bit Integer)", lambda t: ["run", _study(t, ("N_amp = 10", "N_amp = 1000000000000"))],
         "[wear] N_amp"),
    Case("3 [study] cycles_per_iteration = 1e9", lambda t: ["run", _study(t, ("cycles_per_iteration = 1", "cycles_per_iteration = 1000000000"))],
         "[study] cycles_per_iteration"),
    Case("3 [study] iterations = true", lambda t: ["run", _study(t, ("iterations = 1", "iterations = true"))], "[study] iterations"),
    Case('3 [study] profile_update = "yes"', lambda t: ["run", _study(t, ("profile_update = true", 'profile_update = "yes"'))],
         "[study] profile_update"),
    Case("5 study file not UTF-8", lambda t: ["run", _file(t, BASE.format(out=t / "out").encode() + b"# Gr\xfc\xdfe\n")], "study.toml"),
    Case("5 study file binary", lambda t: ["run", _file(t, b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR\x00\x01")], "study.toml"),
    Case("5 study file UTF-16", lambda t: ["run", _file(t, BASE.format(out=t / "out").encode("utf-16"))], "UTF-16"),
    Case("5 study path is a folder", lambda t: ["run", str(t)], "is a folder"),
    Case("5 study file starts with a BOM", lambda t: ["run", _file(t, b"\xef\xbb\xbf" + BASE.format(out=t / "out").encode())],
         "byte-order mark"),
    Case("6 --out an existing file", lambda t: ["run", _study(t), "--out", _file(t, "x", "a_file")], "is a file"),
    Case("6 --out a path under a file", lambda t: ["run", _study(t), "--out", _file(t, "x", "a_file") + "/out"], "lies under the file"),
    Case("6 --out a read-only folder", _read_only, "not writable"),
    Case('6 --out ""', lambda t: ["run", _study(t), "--out", ""], "empty path"),
    Case("6 --scheduler nobody answers", lambda t: ["run", _study(t), "--scheduler", f"tcp://127.0.0.1:{_free_port()}"],
         "--scheduler tcp://127.0.0.1"),
    Case("8 FMU without a binary", lambda t: _broken_fmu(t, "no_binary"), "instances.drive.fmu: broken_no_binary.fmu has no binary"),
    Case("8 FMU with a garbage binary", lambda t: _broken_fmu(t, "garbage"), "instances.drive.fmu: the binary binaries/linux64/motion.so of broken_garbage.fmu does not load"),
    Case("8 FMU with a wrong modelIdentifier", lambda t: _broken_fmu(t, "identifier"), "instances.drive.fmu: broken_identifier.fmu has no binary binaries/linux64/motion_other.so"),
    Case("8 FMI 1.0 FMU", lambda t: _broken_fmu(t, "fmi1"), "FMI 1.0 is not supported"),
    Case("10 corrupt sweep partition", _corrupt_partition, "case=0000/part-0.parquet: not a readable Parquet file"),
    Case("10 `build` / `validate` an unknown FMU", lambda t: ["build", "nosuch"], "unknown FMU 'nosuch'"),
    Case("10 `run` on a sweep file", lambda t: ["run", _file(t, SWEEP.format(out=t / "out"))], "cranewear sweep"),
    *(Case(f"18.10 `simulate --out` {what}", lambda t, make=make: ["simulate", _system(t), "--quiet", "--out", make(t, "r.parquet")],
           expect) for what, (make, expect) in BAD_OUTPUT_FILES.items()),
    Case("18.11 `simulate --stop inf`", lambda t: ["simulate", _system(t), "--stop", "inf"], "--stop: inf is not a finite number"),
    Case("18.11 `stop = inf` in a system file",
         lambda t: ["simulate", _file(t, f'step = 0.01\nstop = inf\n[instances.lag]\nfmu = "{_lag()["instances"]["lag"]["fmu"]}"\n',
                                      "system.toml")],
         "system.toml: 1 problem:\n  - stop: Input should be a finite number"),
    Case('18.11 `stopTime="inf"` in an .ssp',
         lambda t: ["simulate", _ssp(t, "SystemStructure.ssd", lambda d: d.replace(b'stopTime="0.1"', b'stopTime="inf"'))],
         "system.ssp: DefaultExperiment stopTime: 'inf' is not a finite number"),
    Case("18.11 a system file that is a JSON list", lambda t: ["simulate", _system(t, [_lag()])],
         "system.json: a system file holds one JSON object"),
    Case("18.11 a broken parameters.ssv in an .ssp",
         lambda t: ["simulate", _ssp(t, "resources/parameters.ssv", lambda d: d[:len(d) // 2])],
         "system.ssp: parameter binding of the system: parameter source 'resources/parameters.ssv' is not well-formed XML"),
    Case("18.11 a parameters.ssv in an .ssp that is no parameter set",
         lambda t: ["simulate", _ssp(t, "resources/parameters.ssv", lambda d: d.replace(b"ssv:ParameterSet", b"ssv:Parameterset"))],
         "system.ssp: parameter binding of the system: parameter source 'resources/parameters.ssv' is no SSV ParameterSet "
         "(its root is Parameterset)"),
    Case("18.11 a parameter source outside an .ssp",
         lambda t: ["simulate", _ssp(t, "SystemStructure.ssd",
                                     lambda d: d.replace(b'source="resources/parameters.ssv"', b'source="../../etc/passwd"'))],
         "system.ssp: parameter binding of the system: parameter source '../../etc/passwd' lies outside the archive"),
    Case("18.11 a component source outside an .ssp (the FMU the archive was made of)",
         lambda t: ["simulate", _ssp(t, "SystemStructure.ssd",
                                     lambda d: d.replace(b'source="resources/lag.fmu"', f'source="{LAG_FMU}"'.encode()))],
         f"system.ssp: component 'lag': source '{LAG_FMU}' lies outside the archive"),
    Case("17.3 a crane parameters file with an unknown parameter",
         lambda t: ["run", _with_crane_file(t, 'm_tp = { value = 1.0, unit = "kg" }\n')],
         "mycrane.toml: m_tp: unknown crane parameter (did you mean 'm_top'?)"),
    Case("17.3 a crane parameters file that is not there", lambda t: ["run", _with_crane_file(t, None)],
         "[crane] parameters: no crane parameters file at"),
    Case("17.3 `crane show` with a crane parameter in the wrong unit",
         lambda t: ["crane", "show", _with_crane_file(t, 'm_mast = { value = 6.0, unit = "t" }\n')],
         "mycrane.toml: m_mast: unit 't', but m_mast is in 'kg'"),
    Case("17.4 a duty log with a value that is no number",
         lambda t: ["run", _with_duty_log(t, "x0_m,z0_m,x1_m,z1_m\n16,18,53,5.6\n16,eighteen,53,5.6\n")],
         "logs/moves.csv: line 3: z0_m: 'eighteen' is not a finite number"),
    Case("17.4 a duty log with a position outside the rack",
         lambda t: ["run", _with_duty_log(t, "x0_m,z0_m,x1_m,z1_m\n16,18,81,5.6\n")],
         "logs/moves.csv: line 2: x1_m: 81 m lies outside the rack (0 to [motion] rack_length = 80 m)"),
    Case("17.4 a duty log with a negative payload",
         lambda t: ["run", _with_duty_log(t, "x0_m,z0_m,x1_m,z1_m,payload_kg\n16,18,53,5.6,-2000\n")],
         "logs/moves.csv: line 2: payload_kg: -2000 kg is negative"),
    Case("17.4 an empty duty log", lambda t: ["run", _with_duty_log(t, "x0_m,z0_m,x1_m,z1_m\n")],
         "logs/moves.csv: the duty log holds no cycle (only its header at line 1)"),
    Case("17.4 a duty log that is not there", lambda t: ["run", _with_duty_log(t, None)],
         "[motion] log: no duty log at"),
    Case("17.2 a start profile whose y does not increase",
         lambda t: ["run", _with_start_profile(t, "y_mm,radius_loss_mm\n0,0\n30,0.01\n20,0.01\n60,0\n")],
         "measured.csv: line 4: y_mm = 20 does not increase (line 3: 30)"),
    Case("17.2 a start profile short of the tread and a cell not a number",
         lambda t: ["run", _with_start_profile(t, "y_mm,radius_loss_mm\n5,0\n30,0.0x\n50,0\n")],
         "study.toml: 2 problems:\n  - "),
    Case("17.2 a start profile with a negative radius loss",
         lambda t: ["run", _with_start_profile(t, "y_mm,radius_loss_mm\n0,0\n30,-0.01\n60,0\n")],
         "measured.csv: line 3: a negative radius loss (-0.01 mm)"),
    Case("17.2 a start profile file that is not there", lambda t: ["show", _with_start_profile(t, None)],
         "[wheel] start_profile: no start profile file at"),
    Case("18.16 an empty study file", lambda t: ["run", _file(t, "")], "study.toml: 1 problem:\n  - the file sets nothing"),
    Case("18.16 a study file of empty sections", lambda t: ["run", _file(t, "# a study\n[study]\n\n[wear]\n")],
         "study.toml: 1 problem:\n  - the file sets nothing"),
    Case("18.15 `report` on a truncated iterations.parquet", _truncated_results,
         "out/iterations.parquet: not a readable Parquet file"),
    Case("18.15 `report` on an iterations.parquet that no study wrote", lambda t: _results_configured(t, None),
         "out/iterations.parquet: holds no readable study configuration (no cranewear.config in its metadata)"),
    Case("18.15 `report` on an iterations.parquet of a damaged configuration", lambda t: _results_configured(t, '{"study": '),
         "out/iterations.parquet: holds no readable study configuration (cranewear.config: Expecting value"),
    *(Case(f"18.10 `export-ssp` {what}", lambda t, make=make: ["export-ssp", str(QUICK), make(t, "x.ssp")], expect)
      for what, (make, expect) in BAD_OUTPUT_FILES.items()),
]


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns) if p.is_file() else (-1, 0)
            for p in folder.rglob("*")}


def attempt(case: Case, tmp: Path, capsys) -> tuple[Outcome, bool]:
    """Run one case; return what the user saw and whether the folder stayed as prepared."""
    from orchestrator.cli import main
    from orchestrator.engine.errors import ConfigError

    made = case.make(tmp)
    before = _snapshot(tmp)
    capsys.readouterr()
    if callable(made):
        try:
            made()
            code = 0
        except ConfigError as e:
            print(f"error: {e}", file=sys.stderr)
            code = 2
    else:
        code = main(made)
    seen = capsys.readouterr()
    for proc in _HOLDERS:
        proc.kill()
        proc.wait()
    _HOLDERS.clear()
    return Outcome(code, seen.out, seen.err), _snapshot(tmp) == before


def verdict(case: Case, outcome: Outcome, untouched: bool) -> list[str]:
    """What is wrong with how a bad input was handled (empty: exit 2, one clear message, nothing written)."""
    wrong = []
    if outcome.code != 2:
        wrong.append(f"exit {outcome.code}")
    if len(re.findall(r"^error:", outcome.err, re.M)) != 1:
        wrong.append("not one error message")
    if "Traceback" in outcome.err or "warning" in outcome.err.lower():
        wrong.append("traceback or warning")
    if case.expect not in outcome.err:
        wrong.append(f"message lacks {case.expect!r}")
    if not untouched:
        wrong.append("something written")
    return wrong


@pytest.mark.parametrize("case", CASES, ids=[c.kind for c in CASES])
def test_a_bad_input_exits_2_with_one_message_and_writes_nothing(case, tmp_path, capsys, monkeypatch, fmu_path):
    monkeypatch.chdir(tmp_path)
    outcome, untouched = attempt(case, tmp_path, capsys)
    assert verdict(case, outcome, untouched) == [], outcome.err


def test_validate_refuses_an_unknown_fmu_name_too(capsys):
    from orchestrator.cli import main

    assert main(["validate", "motion", "nosuch", "other"]) == 2
    err = capsys.readouterr().err
    assert "unknown FMU 'nosuch'" in err and "unknown FMU 'other'" in err and "known: motion" in err


if __name__ == "__main__":  # the table of issue 12's measure
    import tempfile

    class _Capture:
        def readouterr(self):
            import io

            out, err = sys.stdout.getvalue(), sys.stderr.getvalue()
            sys.stdout, sys.stderr = io.StringIO(), io.StringIO()
            return Outcome(0, out, err)

    import io

    real = sys.stdout, sys.stderr
    good = 0
    rows = []
    for case in CASES:
        with tempfile.TemporaryDirectory() as d:
            os.chdir(d)
            sys.stdout, sys.stderr = io.StringIO(), io.StringIO()
            outcome, untouched = attempt(case, Path(d), _Capture())
            sys.stdout, sys.stderr = real
            wrong = verdict(case, outcome, untouched)
            good += not wrong
            rows.append(f"| {case.kind} | {outcome.code} | {'ok' if not wrong else '; '.join(wrong)} |")
    print("| bad input (issue 12 item) | exit | verdict |\n|---|---|---|\n" + "\n".join(rows))
    print(f"\n{good} of {len(CASES)} kinds: exit 2, one clear message, nothing written")
