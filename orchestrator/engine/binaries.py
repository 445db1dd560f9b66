"""FMU archives: each extracted once per process into its scratch folder (removed at the end of
a run), and what keeps an FMU's binary for this platform from loading."""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the annotation only: system imports this module (lazily) to check binaries
    from .system import FmuInfo

_UNZIPPED: dict[tuple[str, float], str] = {}
_SCRATCH: list[Path] = []  # this process's folder of extracted FMUs (orchestrator.outdir.scratch)


def _unzip(path: Path) -> str:
    """Extract each FMU once per process (instances of one FMU share the folder) into this
    process's scratch folder, removed by ``remove_extracted`` at the end of the run (or at
    exit; a killed process's folder by the next run: outdir.remove_stale_scratch)."""
    from fmpy import extract

    from .files import scratch

    key = (str(path), path.stat().st_mtime)
    if key not in _UNZIPPED:
        if not _SCRATCH:
            import atexit

            _SCRATCH.append(scratch("fmus"))
            atexit.register(remove_extracted)
        _UNZIPPED[key] = extract(str(path), unzipdir=str(_SCRATCH[0] / f"{len(_UNZIPPED)}-{path.stem}"))
    return _UNZIPPED[key]


def remove_extracted() -> None:
    """Remove the FMUs this process extracted (their instances must be freed)."""
    import shutil

    _UNZIPPED.clear()
    while _SCRATCH:
        shutil.rmtree(_SCRATCH.pop(), ignore_errors=True)


#: Functions a co-simulation FMU's binary must export for the master (FMI 2.0.4 / 3.0).
_REQUIRED = {"2": ("fmi2Instantiate", "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
                   "fmi2DoStep", "fmi2GetReal", "fmi2SetReal", "fmi2Terminate", "fmi2FreeInstance"),
             "3": ("fmi3InstantiateCoSimulation", "fmi3EnterInitializationMode", "fmi3ExitInitializationMode",
                   "fmi3DoStep", "fmi3Terminate", "fmi3FreeInstance")}


def binary_problem(info: FmuInfo) -> str | None:
    """What keeps an FMU's binary for this platform from loading (None: it loads and exports
    the FMI functions the master calls)."""
    import fmpy

    major = info.fmi_version.split(".")[0]
    folder = fmpy.platform_tuple if major == "3" else fmpy.platform
    rel = f"binaries/{folder}/{info.model_identifier}{fmpy.sharedLibraryExtension}"
    try:
        lib = Path(_unzip(info.path)) / rel
    except Exception as e:
        return f"cannot extract {info.path}: {e}"
    if not lib.is_file():
        bins = Path(_unzip(info.path)) / "binaries"
        held = sorted(str(p.relative_to(bins.parent)) for p in bins.rglob("*") if p.is_file()) if bins.is_dir() else []
        return (f"{info.path.name} has no binary {rel} for this platform (modelIdentifier {info.model_identifier!r}; "
                f"it holds {', '.join(held) if held else 'no binaries'})")
    try:
        dll = ctypes.CDLL(str(lib))
    except OSError as e:
        return f"the binary {rel} of {info.path.name} does not load: {e}"
    missing = [f for f in _REQUIRED.get(major, ()) if not hasattr(dll, f)]
    if missing:
        return f"the binary {rel} of {info.path.name} lacks {', '.join(missing)}"
    return None
