"""Master overhead per FMU instance and macro step, against fmpy.ssp.simulate_ssp.

Chains of 4 and 8 trivial native FMUs (the first-order lag of fmus.examples), each one's
output feeding the next one's input and the last one's the first (fmpy.ssp needs every input
connected), stepped by our master and by fmpy's SSP runner on the
same system in the same run.  The lag's own doStep costs a few ns, so what is timed is the
master.  The same chains of the hand-written FMI 3.0 lag (tests/fmu/third_party) time the
native loop on FMI 3 FMUs.  Prints ``master overhead fmi3: X us per instance-step``, then as
its last line ``master overhead: X us per instance-step; fmpy.ssp: Y us; speedup Z``.
"""

from __future__ import annotations

import sys
import tempfile
import time
import zipfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from fmus.build import build_fmu  # noqa: E402
from fmus.examples import LAG  # noqa: E402
from orchestrator.engine.master import simulate  # noqa: E402

H = 0.001
THIRD_PARTY = Path(__file__).resolve().parent.parent / "tests" / "fmu" / "third_party"


def fmi3_lag(folder: Path) -> str:
    """The hand-written FMI 3.0 lag of the tests, built into ``folder``."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("third_party_build", THIRD_PARTY / "build.py")
    build = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(build)
    return str(build.build_vendor_fmu("vendor_lag3", folder))


def chain(fmu: str, n: int, stop: float, parameters: dict | None = None) -> dict:
    return {
        "instances": {f"l{i}": {"fmu": fmu, "parameters": parameters or {"tau": 0.05}} for i in range(n)},
        "connections": [{"src": f"l{i}.y", "dst": f"l{(i + 1) % n}.u"} for i in range(n)],
        "step": H, "stop": stop, "record": {"signals": [f"l{n - 1}.y"], "every": 100},
    }


def write_ssp(fmu: str, n: int, folder: Path) -> Path:
    comps = "\n".join(
        f'''      <ssd:Component name="l{i}" source="resources/lag.fmu" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
          <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>'''
        for i in range(n)
    )
    conns = "\n".join(
        f'      <ssd:Connection startElement="l{i}" startConnector="y" endElement="l{i + 1}" endConnector="u"/>'
        for i in range(n - 1)
    ) + f'\n      <ssd:Connection startElement="l{n - 1}" startConnector="y" endElement="l0" endConnector="u"/>'
    ssd = f'''<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" version="1.0" name="chain{n}">
  <ssd:System name="chain{n}">
    <ssd:Elements>
{comps}
    </ssd:Elements>
    <ssd:Connections>
{conns}
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
'''
    path = folder / f"chain{n}.ssp"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        z.write(fmu, "resources/lag.fmu")
    return path


def time_ours(fmu: str, n: int, steps: int, native: bool = True, parameters: dict | None = None) -> float:
    simulate(chain(fmu, n, 100 * H, parameters), native=native)  # warm up: extraction, library load
    best = float("inf")
    for _ in range(3):
        r = simulate(chain(fmu, n, steps * H, parameters), native=native)
        best = min(best, r.wall_time)
    return best / (steps * n) * 1e6


def time_ssp(ssp: Path, n: int, steps: int) -> float:
    from fmpy.ssp.simulation import simulate_ssp

    t0 = time.perf_counter()
    simulate_ssp(str(ssp), stop_time=steps * H, step_size=H)
    return (time.perf_counter() - t0) / (steps * n) * 1e6


def main() -> None:
    fmu = str(build_fmu(LAG))
    ours_all, ssp_all = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for n in (4, 8):
            ours = time_ours(fmu, n, 200_000)
            py = time_ours(fmu, n, 20_000, native=False)
            ssp = time_ssp(write_ssp(fmu, n, Path(tmp)), n, 5_000)
            ours_all.append(ours)
            ssp_all.append(ssp)
            print(f"chain of {n}: native loop {ours:.3f} us, python loop {py:.3f} us, fmpy.ssp {ssp:.2f} us per instance-step")
        lag3 = fmi3_lag(Path(tmp))
        fmi3 = max(time_ours(lag3, n, 200_000, parameters={"T": 0.05}) for n in (4, 8))
        print(f"master overhead fmi3: {fmi3:.3f} us per instance-step")
    x, y = max(ours_all), min(ssp_all)
    print(f"master overhead: {x:.3f} us per instance-step; fmpy.ssp: {y:.2f} us; speedup {y / x:.0f}")


if __name__ == "__main__":
    main()
