"""The Parquet dataset of a sweep: one hive partition per case, each written atomically.

Layout under the sweep's output folder ``OUT``::

    OUT/dataset/iterations/case=0007/part-0.parquet   rows of orchestrator.results iterations.parquet
    OUT/dataset/profiles/case=0007/part-0.parquet     rows of orchestrator.results profiles.parquet
    OUT/manifest.json                                 every case: parameters, seeds, status, error, wall time

Each file carries in its schema metadata ``cranewear.case`` (id), ``cranewear.case_hash``,
``cranewear.parameters`` (the swept values, JSON), ``cranewear.seeds``, ``cranewear.config``
(the case's resolved study), ``cranewear.versions`` and ``cranewear.fmus`` (FMU GUIDs).  A
partition is written into a hidden temporary folder beside it (readers skip names starting
with ``.``) and renamed into place, profiles first and iterations last: a case is finished
when its iterations partition exists.  Both tables read with ``pandas.read_parquet(folder)``
or ``pyarrow.dataset.dataset(folder, partitioning="hive")``; ``case`` is the partition key.
"""

from __future__ import annotations

import json
import os
import shutil
import uuid
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from .engine.errors import ConfigError
from .engine.recorder import read_metadata as read_meta

TABLES = ("profiles", "iterations")  # write order: the iterations partition marks a finished case
PART = "part-0.parquet"
MANIFEST = "manifest.json"


def case_dir(case: int) -> str:
    return f"case={case:04d}"


def case_of_dir(name: str) -> int | None:
    if not name.startswith("case="):
        return None
    try:
        return int(name[5:])
    except ValueError:
        return None


def write_case(root: str | Path, case: int, tables: dict[str, pd.DataFrame], meta: dict[str, str]) -> None:
    """Write one case's tables into the dataset at ``root``, each partition appearing only complete."""
    root = Path(root)
    for name in TABLES:
        folder = root / name
        folder.mkdir(parents=True, exist_ok=True)
        table = pa.Table.from_pandas(tables[name], preserve_index=False)
        merged = dict(table.schema.metadata or {})
        merged.update({k.encode(): v.encode() for k, v in meta.items()})
        table = table.replace_schema_metadata(merged)
        tmp = folder / f".tmp-{case_dir(case)}-{uuid.uuid4().hex}"
        tmp.mkdir()
        pq.write_table(table, tmp / PART)
        target = folder / case_dir(case)
        if target.exists():  # left by a run killed between the two tables: replace it
            shutil.rmtree(target)
        os.replace(tmp, target)


def finished_cases(root: str | Path) -> dict[int, dict[str, str]]:
    """Cases whose every table is in the dataset, with the metadata of their iterations file."""
    root = Path(root)
    out: dict[int, dict[str, str]] = {}
    folder = root / TABLES[-1]
    if not folder.is_dir():
        return out
    for entry in sorted(folder.iterdir()):
        case = case_of_dir(entry.name)
        if case is None or not (entry / PART).exists():
            continue
        if all((root / t / entry.name / PART).exists() for t in TABLES):
            try:
                out[case] = read_meta(entry / PART)
            except (OSError, ValueError) as e:  # pyarrow's ArrowInvalid is a ValueError
                raise ConfigError([f"{entry / PART}: not a readable Parquet file ({e}); remove the folder "
                                   f"{entry.name} of both tables to run the case again"]) from None
    return out


def remove_temporaries(root: str | Path) -> None:
    """Drop the hidden folders of writes that a killed run left behind."""
    root = Path(root)
    for name in TABLES:
        folder = root / name
        if folder.is_dir():
            for entry in folder.iterdir():
                if entry.name.startswith(".tmp-"):
                    shutil.rmtree(entry, ignore_errors=True)




def read_table(root: str | Path, name: str) -> pd.DataFrame:
    """One table of the dataset as a frame with an integer ``case`` column (empty if none)."""
    import pyarrow.dataset as ds

    folder = Path(root) / name
    if not folder.is_dir() or not any(case_of_dir(p.name) is not None for p in folder.iterdir()):
        return pd.DataFrame()
    frame = ds.dataset(str(folder), format="parquet", partitioning="hive").to_table().to_pandas()
    frame["case"] = frame["case"].astype("int64")
    return frame


def write_manifest(out: str | Path, manifest: dict[str, Any]) -> None:
    """Replace ``OUT/manifest.json`` atomically."""
    path = Path(out) / MANIFEST
    tmp = path.with_name(f".{MANIFEST}.{uuid.uuid4().hex}.tmp")
    tmp.write_text(json.dumps(manifest, indent=1, sort_keys=False))
    os.replace(tmp, path)


def read_manifest(out: str | Path) -> dict[str, Any]:
    path = Path(out) / MANIFEST
    if not path.exists():
        return {}
    return json.loads(path.read_text())


__all__ = ["TABLES", "case_dir", "write_case", "finished_cases", "remove_temporaries", "read_meta", "read_table",
           "write_manifest", "read_manifest"]
