"""Sweep scaling: the same sweep of 4 cases on a local dask cluster of 1 and of 2 worker processes.

Each case is a small study (4 iterations x 8 double cycles, about 5-10 s on one core), long
enough that dask's per-task overhead stays small.  Each cluster is started and its workers
warmed up (imports) before the clock starts; the start-up is printed apart.  The sizes
alternate (1, 2, 1, 2, ...) and the best run of each counts, which keeps other load on the
machine from deciding the result.  Last line:
``sweep speedup: Z (1 worker: X s, 2 workers: Y s)``.
"""

from __future__ import annotations

import logging
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

CASES = {
    "study": {"name": "scaling", "iterations": 4, "cycles_per_iteration": 8, "profile_update": True},
    "motion": {"mode": "double", "placement": "fem"},  # the same cycles in every case: equal work per task
    "sweep": {"mode": "grid", "axes": {"motion.m_load": [1000.0, 1500.0, 2000.0, 2500.0]}},
}


def _warm() -> int:
    import orchestrator.engine.master  # noqa: F401
    import orchestrator.runner  # noqa: F401
    import orchestrator.sweep  # noqa: F401

    return os.getpid()


def timed(workers: int) -> tuple[float, float]:
    from dask.distributed import Client, LocalCluster

    from orchestrator.sweep import parse_sweep_study, run_sweep

    t0 = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        client.run(_warm)
        startup = time.perf_counter() - t0
        with tempfile.TemporaryDirectory(prefix="cranewear-scaling-") as out:
            sweep = parse_sweep_study(CASES, "benchmarks/sweep_scaling.py", out)
            t1 = time.perf_counter()
            result = run_sweep(sweep, progress=False, client=client)
            wall = time.perf_counter() - t1
    if result.failed or len(result.ran) != len(sweep.cases):
        raise SystemExit(f"the sweep did not finish: {result.failed}")
    return wall, startup


def main() -> None:
    import argparse

    from fmus.build import build_all

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2, help="runs of each cluster size, alternating; the best counts")
    args = ap.parse_args()
    build_all()
    times: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(max(1, args.repeat)):
        for workers in (1, 2):
            load = os.getloadavg()[0]
            wall, startup = timed(workers)
            times[workers].append(wall)
            print(f"{workers} worker{'s' if workers > 1 else ''}: {wall:.1f} s for 4 cases, cluster start and warm-up "
                  f"{startup:.1f} s, load average before {load:.2f}", flush=True)
    one, two = min(times[1]), min(times[2])
    print(f"sweep speedup: {one / two:.2f} (1 worker: {one:.1f} s, 2 workers: {two:.1f} s)")


if __name__ == "__main__":
    main()
