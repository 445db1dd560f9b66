"""Files of the engine: the temporary name a rename puts in place (a file appears complete or
not at all), and this process's scratch folders in TMPDIR, named so that the next run removes a
killed process's."""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile
import uuid
from pathlib import Path


def temporary(path: str | Path) -> Path:
    """A hidden name beside ``path`` for writing it before ``os.replace`` (same suffix, so that
    writers that pick the format by the suffix still do)."""
    path = Path(path)
    return path.with_name(f".{path.stem}.{uuid.uuid4().hex[:12]}.tmp{path.suffix}")


@contextlib.contextmanager
def atomic(path: str | Path):
    """``with atomic(p) as tmp: write tmp``: ``p`` appears complete or not at all."""
    path = Path(path)
    tmp = temporary(path)
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def alive(pid: int) -> bool:
    """Whether a process with this PID exists."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


#: Scratch folders are TMPDIR/cranewear-<kind>-<pid>-<random>.
SCRATCH_PREFIX = "cranewear-"


def scratch(kind: str) -> Path:
    """A new private folder in TMPDIR named after its kind and this process."""
    return Path(tempfile.mkdtemp(prefix=f"{SCRATCH_PREFIX}{kind}-{os.getpid()}-"))


def remove_stale_scratch() -> list[Path]:
    """Remove the scratch folders of processes that no longer run (a killed run's)."""
    gone = []
    for p in Path(tempfile.gettempdir()).glob(f"{SCRATCH_PREFIX}*-*-*"):
        parts = p.name[len(SCRATCH_PREFIX):].split("-")
        if len(parts) >= 3 and parts[1].isdigit() and p.is_dir() and not alive(int(parts[1])):
            shutil.rmtree(p, ignore_errors=True)
            gone.append(p)
    return gone
