"""Recorded signals streamed into a Parquet file as pyarrow record batches.

Each column in its type: float64, int64, uint64, bool, string (Parquet UTF-8 text: an FMU's
String) and binary (Parquet bytes: an FMI 3 Binary, zero bytes and all).

Memory stays bounded for long runs: rows arrive in blocks from the master and are written as
they come.  The resolved configuration goes into the file's key-value metadata when the file
is opened; whether the run completed (and its error, or why it ended early) is added when it is
closed, so the rows of a failed run are kept and marked incomplete.  The file is written under a
temporary name and renamed into place when closed: a reader never sees half a file (``abort``
drops it).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq


class ParquetRecorder:
    """``open(columns)``, ``write(rows)`` any number of times, ``close(complete, error)``."""

    def __init__(self, path: str | Path, metadata: dict | None = None, batch_rows: int = 65536,
                 key_values: dict[str, str] | None = None):
        self.path = Path(path)
        self.metadata = dict(metadata or {})
        self.key_values = dict(key_values or {})  # further ``cranewear.*`` entries (the run id)
        self.batch_rows = batch_rows
        self._writer: pq.ParquetWriter | None = None
        self._pending: list[np.ndarray] = []
        self._n_pending = 0
        self.rows = 0

    def open(self, columns: list[str], types: list[str] | None = None) -> None:
        """Columns and their types (float64 by default; int64, uint64, bool, string, binary)."""
        self.columns = list(columns)
        from .files import temporary

        self.types = list(types or ["float64"] * len(columns))
        meta = {b"cranewear.config": json.dumps(self.metadata, default=str).encode()}
        meta.update({k.encode(): v.encode() for k, v in self.key_values.items()})
        arrow = {"float64": pa.float64(), "int64": pa.int64(), "uint64": pa.uint64(), "bool": pa.bool_(),
                 "string": pa.string(), "binary": pa.binary()}
        self.schema = pa.schema([pa.field(c, arrow[t]) for c, t in zip(columns, self.types)], metadata=meta)
        self._typed = any(t != "float64" for t in self.types)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._tmp = temporary(self.path)
        self._writer = pq.ParquetWriter(str(self._tmp), self.schema, compression="zstd")

    def write(self, rows) -> None:
        """Rows [time, values...]: a float array, or (with typed columns) lists of values."""
        if self._typed:
            rows = [list(r) for r in rows]
        else:
            rows = np.asarray(rows, dtype=float)
            if rows.ndim == 1:
                rows = rows[None, :]
        self._pending.append(rows)
        self._n_pending += len(rows)
        if self._n_pending >= self.batch_rows:
            self._flush()

    def _flush(self) -> None:
        if not self._pending:
            return
        if self._typed:
            block = [r for rows in self._pending for r in rows]
            arrays = [pa.array([r[k] for r in block], type=f.type) for k, f in enumerate(self.schema)]
        else:
            block = np.concatenate(self._pending)
            arrays = [pa.array(block[:, k]) for k in range(block.shape[1])]
        self._pending, self._n_pending = [], 0
        self._writer.write_batch(pa.RecordBatch.from_arrays(arrays, schema=self.schema))
        self.rows += len(block)

    def close(self, complete: bool = True, error: str | None = None, ended: str | None = None) -> None:
        """Flush and mark the file: complete or not, the error, or why the run ended early
        (``ended``: an FMU's termination request)."""
        if self._writer is None:
            return
        self._flush()
        status = {"cranewear.complete": "true" if complete else "false"}
        if error:
            status["cranewear.error"] = error
        if ended:
            status["cranewear.ended"] = ended
        self._writer.add_key_value_metadata(status)
        self._writer.close()
        self._writer = None
        try:
            os.replace(self._tmp, self.path)
        except OSError:  # the place became a folder meanwhile: no temporary left beside it
            self._tmp.unlink(missing_ok=True)
            raise

    def abort(self) -> None:
        """Drop the file being written (an interrupted run)."""
        if self._writer is None:
            return
        try:
            self._writer.close()
        finally:
            self._writer = None
            self._tmp.unlink(missing_ok=True)


def read_metadata(path: str | Path) -> dict[str, str]:
    """The cranewear key-value metadata of a Parquet file (config JSON, complete flag, error)."""
    md = pq.read_metadata(str(path)).metadata or {}
    return {k.decode(): v.decode() for k, v in md.items() if k.startswith(b"cranewear.")}
