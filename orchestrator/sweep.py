"""Parameter sweeps: a ``[sweep]`` section turns one study file into many cases run on dask.

The section (docs/SWEEPS.md)::

    [sweep]
    mode = "grid"        # "grid" (product), "zip" (side by side), "random" or "lhs" (Latin hypercube)
    samples = 16         # random, lhs: number of cases
    seed = 7             # random, lhs: seed of the sample
    workers = 2          # local dask worker processes (default: one per core; 0: in this process)
    [sweep.axes]
    "motion.m_load" = [1000.0, 2000.0]                  # grid, zip: the values
    "crane.irr_seed" = { low = 1, high = 1000, integer = true }   # random, lhs: a range (or a list to pick from)

Each axis addresses one field of the study as ``section.field`` (any of [study], [crane],
[motion], [wheel], [contact], [wear]).  Every case is a full study, checked with
``parse_study`` before anything runs, then run serially (``workers = 0`` inside) as one dask
task described by a picklable :class:`CaseSpec`; the worker loads the FMUs itself.  Results go
to the Parquet dataset of ``orchestrator.dataset``; a case already in the dataset is skipped,
so running the same sweep again completes what is missing.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import json
import math
import os
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from . import dataset
from .engine.errors import ConfigError
from .study import Study, parse_study, read_toml

SWEEP_MODES = ("grid", "zip", "random", "lhs")
SECTIONS = ("study", "crane", "motion", "wheel", "contact", "wear")
#: Fields the sweep sets itself in every case.
RESERVED = {"study.output": "each case's results go to the sweep's dataset",
            "study.workers": "a case runs serially inside; the cases run in parallel",
            "study.name": "a case is named after the sweep and its number"}
#: Seeds of a case's stochastic inputs (rack placement, rail irregularity, amplification shifts).
SEED_FIELDS = (("motion", "seed", 0), ("crane", "irr_seed", 1.0), ("wear", "seed", 1))
_SPEC_KEYS = {"mode", "axes", "samples", "seed", "workers"}
MAX_CASES = 100_000


@dataclass(frozen=True)
class Axis:
    """One swept field: a list of values (grid, zip; choices in random, lhs) or a range [low, high]."""

    name: str
    values: tuple = ()
    low: float | None = None
    high: float | None = None
    integer: bool = False

    def pick(self, u: float) -> Any:
        """The value at quantile ``u`` in [0, 1) of this axis (random and Latin hypercube sampling)."""
        if self.values:
            return self.values[min(int(u * len(self.values)), len(self.values) - 1)]
        if self.integer:
            lo, hi = int(self.low), int(self.high)
            return min(lo + int(math.floor(u * (hi - lo + 1))), hi)
        return float(self.low + u * (self.high - self.low))


@dataclass(frozen=True)
class SweepSpec:
    mode: str
    axes: tuple[Axis, ...]
    samples: int | None = None
    seed: int = 0
    workers: int | None = None


def _scalar_problem(v: Any) -> str | None:
    if isinstance(v, bool) or isinstance(v, str):
        return None
    if isinstance(v, (int, float)):
        return None if math.isfinite(v) else f"must be finite, got {v!r}"
    return f"must be a number, string or boolean, got {v!r}"


def _uniform(values: list) -> tuple:
    """An axis's values with one type: integers become floats when any value is a float."""
    if any(isinstance(v, float) for v in values) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        return tuple(float(v) for v in values)
    return tuple(values)


def _axis(name: str, raw: Any, mode: str, problems: list[str]) -> Axis | None:
    where = f"[sweep.axes] {name}"
    section, dot, fld = name.partition(".")
    if not dot or not fld or "." in fld:
        problems.append(f"{where}: address a field as \"section.field\", e.g. \"motion.m_load\"")
        return None
    if section not in SECTIONS:
        problems.append(f"{where}: unknown section {section!r} (known: {', '.join(SECTIONS)})")
        return None
    if name in RESERVED:
        problems.append(f"{where}: cannot be swept ({RESERVED[name]})")
        return None
    if isinstance(raw, list):
        if not raw:
            problems.append(f"{where}: needs at least one value")
            return None
        bad = [(k, p) for k, v in enumerate(raw) if (p := _scalar_problem(v))]
        for k, p in bad:
            problems.append(f"{where}[{k}]: {p}")
        kinds = {type(v) if not isinstance(v, (int, float)) or isinstance(v, bool) else float for v in raw}
        if len(kinds) > 1:
            problems.append(f"{where}: values must be of one kind, got {raw!r}")
        return None if bad or len(kinds) > 1 else Axis(name, _uniform(raw))
    if isinstance(raw, dict):
        if mode in ("grid", "zip"):
            problems.append(f"{where}: a {mode} sweep needs a list of values, got a range {raw!r}")
            return None
        unknown = sorted(set(raw) - {"low", "high", "integer"})
        if unknown:
            problems.append(f"{where}: unknown keys {unknown} (a range has low, high and optionally integer)")
        missing = [k for k in ("low", "high") if k not in raw]
        if missing:
            problems.append(f"{where}: a range needs {' and '.join(missing)}")
            return None
        integer = raw.get("integer", False)
        if not isinstance(integer, bool):
            problems.append(f"{where}: integer must be true or false, got {integer!r}")
            integer = False
        ok = True
        for k in ("low", "high"):
            v = raw[k]
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                problems.append(f"{where}: {k} must be a finite number, got {v!r}")
                ok = False
            elif integer and float(v) != int(v):
                problems.append(f"{where}: {k} must be a whole number for an integer range, got {v!r}")
                ok = False
        if ok and not raw["low"] < raw["high"]:
            problems.append(f"{where}: low ({raw['low']!r}) must be below high ({raw['high']!r})")
            ok = False
        return Axis(name, low=float(raw["low"]), high=float(raw["high"]), integer=integer) if ok and not unknown else None
    problems.append(f"{where}: must be a list of values or a range {{ low = ..., high = ... }}, got {raw!r}")
    return None


def parse_sweep(raw: Any, source: str = "<study>") -> SweepSpec:
    """Check a ``[sweep]`` table; raise one ConfigError listing every problem."""
    problems: list[str] = []
    if raw is None:
        raise ConfigError(["[sweep]: missing (a sweep file needs a [sweep] section; `cranewear run` runs a single study)"], source)
    if not isinstance(raw, dict):
        raise ConfigError([f"[sweep]: must be a table, got {raw!r}"], source)
    for key in sorted(set(raw) - _SPEC_KEYS):
        problems.append(f"[sweep] {key}: unknown key (known: {', '.join(sorted(_SPEC_KEYS))})")
    mode = raw.get("mode", "grid")
    if mode not in SWEEP_MODES:
        problems.append(f"[sweep] mode: {mode!r} is not one of {', '.join(SWEEP_MODES)}")
        mode = None
    samples = raw.get("samples")
    if mode in ("random", "lhs"):
        if samples is None:
            problems.append(f"[sweep] samples: a {mode} sweep needs the number of samples")
        elif isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
            problems.append(f"[sweep] samples: must be a positive integer, got {samples!r}")
    elif samples is not None and mode is not None:
        problems.append(f"[sweep] samples: only for random and lhs sweeps (a {mode} sweep takes its cases from the axes)")
    seed = raw.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        problems.append(f"[sweep] seed: must be a non-negative integer, got {seed!r}")
    workers = raw.get("workers")
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or not 0 <= workers <= 256):
        problems.append(f"[sweep] workers: must be an integer from 0 to 256, got {workers!r}")
    axes_raw = raw.get("axes")
    axes: list[Axis] = []
    if not isinstance(axes_raw, dict) or not axes_raw:
        problems.append("[sweep] axes: needs at least one axis, e.g. \"motion.m_load\" = [1000.0, 2000.0]")
    else:
        for name, value in axes_raw.items():
            axis = _axis(name, value, mode or "grid", problems)
            if axis is not None:
                axes.append(axis)
        if mode == "zip" and len(axes) == len(axes_raw):
            lengths = {a.name: len(a.values) for a in axes}
            if len(set(lengths.values())) > 1:
                problems.append("[sweep] axes: a zip sweep needs axes of equal length, got "
                                + ", ".join(f"{k} {n}" for k, n in lengths.items()))
    if mode == "grid" and axes and len(axes) == len(axes_raw):
        n = math.prod(len(a.values) for a in axes)
        if n > MAX_CASES:
            problems.append(f"[sweep] axes: the grid has {n:,} cases, more than {MAX_CASES:,}; sample it (mode \"lhs\") instead")
    if isinstance(samples, int) and samples > MAX_CASES:
        problems.append(f"[sweep] samples: at most {MAX_CASES:,}, got {samples:,}")
    if problems:
        raise ConfigError(problems, source)
    return SweepSpec(mode, tuple(axes), samples, seed, workers)


def case_parameters(spec: SweepSpec) -> list[dict[str, Any]]:
    """The swept values of each case, in case order (grid: last axis fastest)."""
    names = [a.name for a in spec.axes]
    if spec.mode == "grid":
        import itertools

        return [dict(zip(names, combo)) for combo in itertools.product(*(a.values for a in spec.axes))]
    if spec.mode == "zip":
        return [dict(zip(names, combo)) for combo in zip(*(a.values for a in spec.axes))]
    if spec.mode == "random":
        u = np.random.default_rng(spec.seed).random((spec.samples, len(spec.axes)))
    else:
        from scipy.stats import qmc

        u = qmc.LatinHypercube(d=len(spec.axes), seed=np.random.default_rng(spec.seed)).random(spec.samples)
    return [{a.name: a.pick(float(u[i, j])) for j, a in enumerate(spec.axes)} for i in range(spec.samples)]


@dataclass(frozen=True)
class CaseSpec:
    """Everything a worker needs for one case, as plain data."""

    case: int
    parameters: dict
    raw: dict
    source: str
    case_hash: str
    fmu_guids: dict = field(default_factory=dict)


@dataclass
class CaseResult:
    case: int
    iterations: list[dict] = field(default_factory=list)
    profiles: list[dict] = field(default_factory=list)
    wall_time: float = 0.0
    sim_time: float = 0.0
    error: str = ""
    warnings: list[str] = field(default_factory=list)
    versions: dict = field(default_factory=dict)
    fmus: dict = field(default_factory=dict)


def _worker_fmus(expected: dict) -> dict:
    """The FMU GUIDs this worker will load, built here when missing; they must be the driver's."""
    from fmus.build import build_all

    from .results import fmu_guids

    found = fmu_guids()
    if expected and found != expected:
        build_all()
        found = fmu_guids()
        if found != expected:
            raise RuntimeError(f"this worker's FMUs {found} differ from the driver's {expected}; install the same cranewear on every worker")
    return found


def run_case(spec: CaseSpec) -> CaseResult:
    """Run one case's study serially in this process (a dask task); errors come back as text."""
    from .results import versions
    from .runner import run_study

    result = CaseResult(spec.case)
    t0 = time.perf_counter()
    try:
        result.fmus = _worker_fmus(spec.fmu_guids)
        result.versions = versions()
        study = parse_study(spec.raw, spec.source)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            out = run_study(study, progress=False, write=False)
        result.warnings = [str(w.message) for w in caught]
        result.iterations, result.profiles, result.sim_time = out.iterations, out.profiles, out.sim_time
    except Exception as e:  # recorded in the manifest; the other cases go on
        result.error = f"{type(e).__name__}: {e}"
        result.warnings.append(traceback.format_exc(limit=6))
    result.wall_time = time.perf_counter() - t0
    return result


@dataclass
class Sweep:
    """A checked sweep: the base study, its spec and every case (each already a valid study)."""

    source: str
    name: str
    out: Path
    spec: SweepSpec
    base: Study
    cases: list[CaseSpec]
    studies: list[Study] = field(repr=False, default_factory=list)


def _case_hash(raw: dict) -> str:
    doc = copy.deepcopy(raw)
    for key in ("output", "workers", "name"):
        doc.get("study", {}).pop(key, None)
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _group(problems: dict[str, list[int]], n: int) -> list[str]:
    out = []
    for text, cases in problems.items():
        which = "every case" if len(cases) == n and n > 1 else ("case " if len(cases) == 1 else "cases ") + ", ".join(map(str, cases[:12]))
        out.append(f"{text} ({which}{', ...' if len(cases) > 12 else ''})")
    return out


def parse_sweep_study(raw: dict, source: str = "<study>", output: str | Path | None = None) -> Sweep:
    """Check a sweep document: its ``[sweep]`` section and the study of every case, all at once."""
    if not isinstance(raw, dict):
        raise ConfigError(["the study must be a TOML table"], source)
    first: list[str] = []
    try:
        spec = parse_sweep(raw.get("sweep"), source)
    except ConfigError as e:
        first += e.problems
    base_raw = copy.deepcopy({k: v for k, v in raw.items() if k != "sweep"})
    base_raw.setdefault("study", {})
    if not isinstance(base_raw["study"], dict):
        raise ConfigError(first + ["[study]: must be a table"], source)
    if output is not None:
        base_raw["study"]["output"] = str(output)
    try:
        base = parse_study(base_raw, source)
    except ConfigError as e:
        first += e.problems
    if first:
        raise ConfigError(first, source)
    out = base.output
    problems: dict[str, list[int]] = {}
    cases, studies = [], []
    params = case_parameters(spec)
    for k, values in enumerate(params):
        doc = copy.deepcopy(base_raw)
        for name, value in values.items():
            section, _, fld = name.partition(".")
            if not isinstance(doc.get(section, {}), dict):
                doc[section] = {}
            doc.setdefault(section, {})[fld] = value
        doc["study"].update(workers=0, output=str(out), name=f"{base.study.name} / case {k}")
        try:
            studies.append(parse_study(doc, f"{source} case {k}"))
        except ConfigError as e:
            for p in e.problems:
                problems.setdefault(p, []).append(k)
        cases.append(CaseSpec(k, values, doc, f"{source} case {k}", _case_hash(doc)))
    if problems:
        raise ConfigError(_group(problems, len(params)), source)
    return Sweep(source, base.study.name, out, spec, base, cases, studies)


def load_sweep(path: str | Path, output: str | Path | None = None) -> Sweep:
    """Read and check a sweep study file (``output`` overrides ``[study] output``)."""
    path = Path(path)
    return parse_sweep_study(read_toml(path), str(path), output)


def seeds_of(study: Study) -> dict[str, Any]:
    """The seeds of a case's stochastic inputs (rack placement, rail irregularity, amplification)."""
    resolved = study.resolved()
    return {f"{s}.{f}": resolved[s].get(f, default) for s, f, default in SEED_FIELDS}


@dataclass
class SweepResult:
    sweep: Sweep
    ran: list[int]
    skipped: list[int]
    failed: dict[int, str]
    wall_time: float
    manifest: dict


def _client(workers: int, scheduler: str | None):
    """A dask client: the given scheduler, the one dask's configuration names, or a local cluster."""
    import dask
    from dask.distributed import Client

    if scheduler:
        from .runner import connect_scheduler

        return connect_scheduler(scheduler), None
    if dask.config.get("scheduler-address", None):  # e.g. DASK_SCHEDULER_ADDRESS
        return Client(), None
    from .runner import local_cluster

    cluster = local_cluster(workers)
    return Client(cluster), cluster


def _frames(case: CaseSpec, result: CaseResult) -> dict[str, pd.DataFrame]:
    frames = {"iterations": pd.DataFrame(result.iterations), "profiles": pd.DataFrame(result.profiles)}
    for frame in frames.values():
        for name, value in case.parameters.items():
            frame[name] = value
    return frames


def _case_meta(sweep: Sweep, case: CaseSpec, result: CaseResult) -> dict[str, str]:
    from .results import json_default

    study = sweep.studies[case.case]
    return {
        "cranewear.sweep": sweep.name, "cranewear.sweep_source": sweep.source,
        "cranewear.case": str(case.case), "cranewear.case_hash": case.case_hash,
        "cranewear.parameters": json.dumps(case.parameters, default=json_default),
        "cranewear.seeds": json.dumps(seeds_of(study), default=json_default),
        "cranewear.config": json.dumps(study.resolved(), default=json_default),
        "cranewear.versions": json.dumps(result.versions), "cranewear.fmus": json.dumps(result.fmus),
        "cranewear.complete": "true", "cranewear.wall_time": f"{result.wall_time:.3f}",
    }


def _entry(sweep: Sweep, case: CaseSpec, status: str, error: str = "", wall: float | None = None,
           sim: float | None = None, notes: list[str] | None = None) -> dict[str, Any]:
    from .results import json_default

    return json.loads(json.dumps({
        "case": case.case, "partition": dataset.case_dir(case.case), "case_hash": case.case_hash,
        "parameters": case.parameters, "seeds": seeds_of(sweep.studies[case.case]), "status": status,
        "error": error, "wall_time": wall, "sim_time": sim, "warnings": notes or [],
    }, default=json_default))


def dataset_root(out: str | Path) -> Path:
    return Path(out) / "dataset"


def run_sweep(sweep: Sweep, progress: bool = True, scheduler: str | None = None, workers: int | None = None,
              client=None, overwrite: bool = False) -> SweepResult:
    """Run every case not yet in the dataset (resume); record failures and go on.

    ``workers``: local dask worker processes (default ``[sweep] workers``, else one per core;
    0 runs the cases in this process).  ``scheduler`` (or dask's ``scheduler-address``
    setting) runs them on an existing cluster instead, and ``client`` on a dask client the
    caller owns (left open).  The output folder is locked meanwhile; a study's results there
    (or another sweep's dataset) are refused, or removed first with ``overwrite`` (which also
    starts this sweep afresh).
    """
    from .outdir import OutputLock

    with OutputLock(sweep.out, "sweep"):
        return _run_sweep(sweep, progress, scheduler, workers, client, overwrite)


def _run_sweep(sweep: Sweep, progress: bool, scheduler: str | None, workers: int | None, client, overwrite: bool) -> SweepResult:
    t0 = time.perf_counter()
    out = sweep.out
    root = dataset_root(out)
    own = client is None
    if own and scheduler:  # before anything is written: an address nobody answers is a bad input
        from .runner import connect_scheduler

        client = connect_scheduler(scheduler, sweep.source)
    try:
        return _run_cases(sweep, progress, scheduler, workers, client, own, overwrite, t0)
    except BaseException:
        if own and client is not None and scheduler:
            from .runner import quiet_dask

            with quiet_dask():
                client.close()
        raise


def _run_cases(sweep: Sweep, progress: bool, scheduler: str | None, workers: int | None, client, own: bool,
               overwrite: bool, t0: float) -> SweepResult:
    from fmus.build import build_all

    from .outdir import SWEEP_FILES, prepare_folder

    out = sweep.out
    root = dataset_root(out)
    finished = dataset.finished_cases(root)
    stale = [c for c, meta in finished.items() if c >= len(sweep.cases) or meta.get("cranewear.case_hash") != sweep.cases[c].case_hash]
    if stale and not overwrite:
        raise ConfigError([f"{out}: the dataset holds case{'s' if len(stale) > 1 else ''} {', '.join(map(str, stale[:10]))} "
                           "of a different sweep (other parameters); use --overwrite to replace it or choose another --out"],
                          sweep.source)
    if overwrite and stale:
        prepare_folder(out, overwrite=True)
        finished = {}
    else:  # its own dataset is resumed; a study's results are not mixed in
        prepare_folder(out, overwrite, keep=SWEEP_FILES if (out / dataset.MANIFEST).exists() else ())
        if overwrite:
            finished = {}
    dataset.remove_temporaries(root)
    old = dataset.read_manifest(out).get("cases", {})
    entries: dict[str, dict] = {}
    for case in sweep.cases:
        key = dataset.case_dir(case.case)
        if case.case in finished:
            prev = old.get(key, {})
            entries[key] = _entry(sweep, case, "done", wall=prev.get("wall_time") or float(finished[case.case].get("cranewear.wall_time", "nan")),
                                  sim=prev.get("sim_time"), notes=prev.get("warnings"))
        else:
            entries[key] = _entry(sweep, case, "pending")
    manifest = {"sweep": sweep.name, "source": sweep.source, "mode": sweep.spec.mode,
                "axes": [a.name for a in sweep.spec.axes], "samples": sweep.spec.samples, "seed": sweep.spec.seed,
                "dataset": "dataset", "tables": list(dataset.TABLES), "cases": entries}
    dataset.write_manifest(out, manifest)
    todo = [c for c in sweep.cases if c.case not in finished]
    ran: list[int] = []
    failed: dict[int, str] = {}

    def record(case: CaseSpec, result: CaseResult) -> None:
        """A case's partitions and its manifest entry, both or neither (an interrupt waits meanwhile)."""
        from .runner import signals_deferred

        key = dataset.case_dir(case.case)
        with signals_deferred():
            if result.error:
                failed[case.case] = result.error
                entries[key] = _entry(sweep, case, "failed", result.error, result.wall_time, result.sim_time, result.warnings)
            else:
                dataset.write_case(root, case.case, _frames(case, result), _case_meta(sweep, case, result))
                entries[key] = _entry(sweep, case, "done", "", result.wall_time, result.sim_time, result.warnings)
            ran.append(case.case)
            dataset.write_manifest(out, manifest)

    bar = None
    if progress and todo:
        from tqdm import tqdm

        bar = tqdm(total=len(todo), desc=f"{sweep.name}: cases", unit="case")
    n_workers = workers if workers is not None else (sweep.spec.workers if sweep.spec.workers is not None else (os.cpu_count() or 1))
    cluster = None
    try:
        if todo:
            from .results import fmu_guids

            build_all()
            guids = fmu_guids()
            todo = [dataclasses.replace(c, fmu_guids=guids) for c in todo]
            other = [c for c, meta in finished.items() if json.loads(meta.get("cranewear.fmus", "{}")) != guids]
            if other:
                warnings.warn(f"{out}: finished cases {', '.join(map(str, other[:10]))} ran with other FMUs than the cases "
                              "run now (their GUIDs are in each file's metadata); remove them to rerun them", stacklevel=2)
        if todo and (not own or scheduler or n_workers > 0 or _configured_scheduler()):
            if client is None:
                client, cluster = _client(max(1, min(n_workers, len(todo))), scheduler)
            from dask.distributed import as_completed

            futures = {client.submit(run_case, c, pure=False, retries=2): c for c in todo}
            for fut in as_completed(futures):
                case = futures[fut]
                try:
                    result = fut.result()
                except Exception as e:  # the task's worker died on every try
                    result = CaseResult(case.case, error=f"{type(e).__name__}: {e}")
                record(case, result)
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(failed=len(failed))
        else:
            for case in todo:
                record(case, run_case(case))
                if bar is not None:
                    bar.update(1)
                    bar.set_postfix(failed=len(failed))
    finally:
        from .runner import shut_down, sigint_ignored

        with sigint_ignored():
            if bar is not None:
                bar.close()
            shut_down(client if own else None, cluster)
    return SweepResult(sweep, sorted(ran), sorted(finished), failed, time.perf_counter() - t0, manifest)


def _configured_scheduler() -> bool:
    try:
        import dask

        return bool(dask.config.get("scheduler-address", None))
    except ImportError:
        return False


__all__ = ["SWEEP_MODES", "Axis", "SweepSpec", "parse_sweep", "case_parameters", "CaseSpec", "CaseResult", "run_case",
           "Sweep", "parse_sweep_study", "load_sweep", "run_sweep", "SweepResult", "seeds_of", "dataset_root"]
