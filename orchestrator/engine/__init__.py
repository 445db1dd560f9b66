"""The generic FMI co-simulation engine, usable for any FMI 2.0 or 3.0 co-simulation FMU:
system descriptions and their checks (``system``), SSP 1.0 and system files (``ssp``), the
fixed-step master with its native inner loop (``master``, ``native``), the Parquet recorder
(``recorder``), FMU archives and binaries (``binaries``), scratch and atomic files (``files``),
and the errors (``errors``).

It imports nothing of the wear study (orchestrator's other modules: study files, runner,
integrator, sweeps, reports); tests/unit/test_single_source.py keeps it so, and its imports free
of cycles.
"""
