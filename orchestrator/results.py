"""Study results on disk: Parquet tables with the resolved configuration in their metadata.

``iterations.parquet``: one row per variant, iteration and wheel (real cycles, accumulated
maximum depth and its lateral position, volume, wear rate, out-of-roundness).
``profiles.parquet``: variant, iteration, wheel, y, wheel_dr (the profile the next iteration
starts from; iteration 0 the study's start profile) and wear (accumulated mean wear, counted
from the start profile).  ``first_iteration.parquet``: the unamplified
transverse wear of the first iteration per wear instance (Table 1, Fig. 6) and its amplified
and linear forms (Fig. 7).  Each table's metadata says whether the study completed and the
run it belongs to (``cranewear.run_id``; the grids file holds it as ``run_id``): a report
uses only files of the run of ``iterations.parquet``.  Every file is written under a
temporary name and renamed into place.
"""

from __future__ import annotations

import json
import platform
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from components.wear.grid import profile_positions

from .outdir import atomic
from .engine.recorder import read_metadata as read_meta  # noqa: F401  (re-exported for the readers of study folders)


def json_default(o):
    """JSON for the numpy values of a configuration (arrays as lists, scalars as numbers)."""
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    return str(o)


def versions() -> dict[str, str]:
    import casadi
    import fmpy

    out = {"python": platform.python_version(), "numpy": np.__version__, "pandas": pd.__version__,
           "pyarrow": pa.__version__, "fmpy": fmpy.__version__, "casadi": casadi.__version__}
    try:
        from importlib.metadata import version

        out["cranewear"] = version("cranewear")
    except Exception:
        out["cranewear"] = "unknown"
    return out


def fmu_guids() -> dict[str, str]:
    from fmpy import read_model_description

    from fmus.build import DEFAULT_OUT

    out = {}
    for name in ("motion", "crane", "contact", "wear"):
        p = DEFAULT_OUT / f"{name}.fmu"
        if p.exists():
            out[name] = read_model_description(str(p), validate=False).guid
    return out


def _write(frame: pd.DataFrame, path: Path, meta: dict[str, str]) -> None:
    table = pa.Table.from_pandas(frame, preserve_index=False)
    merged = dict(table.schema.metadata or {})
    merged.update({k.encode(): v.encode() for k, v in meta.items()})
    table = table.replace_schema_metadata(merged)
    with atomic(path) as tmp:  # readers never see a half-written table
        pq.write_table(table, tmp)


def metadata(study, complete: bool, error: str, run_id: str = "", stopped: dict[str, str] | None = None) -> dict[str, str]:
    return {
        "cranewear.stopped": json.dumps(stopped or {}),
        "cranewear.config": json.dumps(study.resolved(), default=json_default),
        "cranewear.versions": json.dumps(versions()),
        "cranewear.fmus": json.dumps(fmu_guids()),
        "cranewear.complete": "true" if complete else "false",
        "cranewear.error": error,
        "cranewear.run_id": run_id,
    }


#: What the contact did while the wheel wore, per iteration (results.contact_statistics).
CONTACT_COLUMNS = ("p0_max_MPa", "p0_mean_MPa", "a_mean_mm", "b_mean_mm", "multi_patch_share",
                   *(f"jendel_{k}_share" for k in range(1, 5)), "yc_mean_mm", "yc_std_mm", "gross_slip_time_share",
                   "gross_slip_volume_share")


#: Per accepted step of a fixed or adaptive life (orchestrator.life), or per iteration of the paper scheme.
EVOLUTION_COLUMNS = ("scheme", "step_cycles", "error_estimate_m", "rejected", "evaluation", "cycle_difference",
                     "multirate_mismatch", "resimulate_depth_m", "wall_s")


def _share(part: float, whole: float) -> float:
    return part / whole if whole > 0.0 else 0.0


def contact_statistics(comb: dict[str, Any]) -> dict[str, float]:
    """What the contact did while the wheel wore in one iteration (the wear FMU's statistics):
    peak and mean peak pressure, mean patch semi-axes, the share of the Archard volume worn with
    two or more patches and in each of Jendel's regions, the mean and spread of the wear-weighted
    contact position (the measured sigma), the shares of the wearing time spent and of the
    Archard volume worn in gross slip."""
    total = sum(comb["volume_region"])
    return {
        "p0_max_MPa": comb["p0_max"] * 1e-6, "p0_mean_MPa": comb["p0_mean"] * 1e-6,
        "a_mean_mm": comb["a_mean"] * 1e3, "b_mean_mm": comb["b_mean"] * 1e3,
        "multi_patch_share": comb["multi_patch_share"],
        "yc_mean_mm": comb["yc_mean"] * 1e3, "yc_std_mm": comb["yc_std"] * 1e3,
        "gross_slip_time_share": _share(comb["gross_slip_time"], comb["wearing_time"]),
        "gross_slip_volume_share": _share(comb["volume_gross_slip"], comb["volume_archard"]),
        **{f"jendel_{k + 1}_share": (v / total if total > 0.0 else 0.0) for k, v in enumerate(comb["volume_region"])},
    }


def write_tables(study, iterations: list[dict], profiles: list[dict], complete: bool, error: str, run_id: str = "",
                 stopped: dict[str, str] | None = None) -> None:
    """iterations.parquet and profiles.parquet; ``stopped`` names the variants a failing FMU
    stopped before the end, with why (``cranewear.stopped``)."""
    out = study.output
    out.mkdir(parents=True, exist_ok=True)
    meta = metadata(study, complete, error, run_id, stopped)
    cols = ["variant", "iteration", "wheel", "real_cycles", "simulated_cycles", "amplification", "depth_max", "depth_max_mm", "depth_max_y",
            "depth_increment_max", "wear_rate_mm_per_1e4", "volume", "volume_unamplified", "volume_archard", "volume_lost",
            "out_of_roundness", "update_exceeds_0_1mm", "sigma_mm", *CONTACT_COLUMNS, *EVOLUTION_COLUMNS]
    _write(pd.DataFrame(iterations, columns=cols), out / "iterations.parquet", meta)
    _write(pd.DataFrame(profiles, columns=["variant", "iteration", "wheel", "real_cycles", "y", "wheel_dr", "wear"]),
           out / "profiles.parquet", meta)


def write_first_iteration(study, first: dict, run_id: str = "") -> None:
    y = profile_positions(study.wheel.tread_width)
    rows = []
    n = study.wear.N_amp
    for name, comb in first.items():
        for k, yk in enumerate(y):
            rows.append({"instance": name, "y": float(yk), "depth": float(comb["depth_profile"][k]),
                         "amplified": float(comb["amplified_n_amp"][k]), "linear": float(n * comb["depth_profile"][k]),
                         "volume": comb["volume"], "volume_archard": comb["volume_archard"]})
    _write(pd.DataFrame(rows), study.output / "first_iteration.parquet", metadata(study, True, "", run_id))
    with atomic(study.output / "first_iteration_grids.npz") as tmp:
        np.savez_compressed(tmp, run_id=np.array(run_id), **{k: v["grid"] for k, v in first.items()})


#: What ``cranewear run --resume`` continues from besides the tables: the accumulated amplified
#: tread grid of each variant and wheel (for the out-of-roundness), after iteration ``iteration``.
STATE_FILE = "resume_state.npz"


def write_state(study, grids: dict[tuple[str, str], np.ndarray], iteration: int, run_id: str) -> None:
    """The resume state after ``iteration`` (written after that iteration's tables: a run killed
    between the two resumes from the iteration before)."""
    arrays = {f"grid__{v}__{w}": g for (v, w), g in grids.items() if g is not None}
    with atomic(study.output / STATE_FILE) as tmp:
        with open(tmp, "wb") as f:
            np.savez(f, run_id=np.array(run_id), iteration=np.array(iteration), **arrays)


def read_state(path: str | Path) -> tuple[str, int, dict[tuple[str, str], np.ndarray]]:
    """(run id, iteration, grids by (variant, wheel)) of a resume state file; a ValueError for an
    entry that ``write_state`` does not write (a damaged name: the CRC-32s do not cover them)."""
    with np.load(path) as f:
        grids = {}
        for name in f.files:
            kind, *key = name.split("__")
            if kind == "grid" and len(key) == 2:
                grids[tuple(key)] = f[name]
            elif name not in ("run_id", "iteration"):
                raise ValueError(f"an entry {name!r} that no resume state holds")
        return str(f["run_id"]), int(f["iteration"]), grids


def life_state_file(variant: str) -> str:
    """The file a life's state goes to in the study folder, replaced after each accepted step
    (orchestrator.life.LifeState): what ``cranewear run --resume`` goes on from."""
    return f"life_state_{variant}.npz"


def run_id_of(path: str | Path) -> str | None:
    """The run a results file belongs to (None: the file is missing, unreadable or older than run ids)."""
    path = Path(path)
    try:
        if path.suffix == ".npz":
            with np.load(path) as f:
                return str(f["run_id"]) if "run_id" in f.files else None
        return read_meta(path).get("cranewear.run_id")
    except (OSError, ValueError, KeyError):
        return None
