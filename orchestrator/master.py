"""Fixed-step co-simulation master on fmpy.

Two layers, after FMPy's own: :class:`FmuInstance` is the thin typed layer over one FMU's C
calls (every bad status becomes a :class:`SimulationError`); :class:`Master` steps a validated
:class:`~orchestrator.system.System` at the communication step H, Gauss-Seidel along the data
flow (default) or Jacobi.  Initial values are exchanged in initialization mode before the first
step, along the same order.  The hot loop calls the FMI 2 functions through ctypes with
preallocated arrays: an upstream ``fmi2GetReal`` writes straight into the array that the
downstream ``fmi2SetReal`` reads, so no value is copied in Python.  FMI 3.0 FMUs and non-Real
connections take a general path through fmpy's methods.
"""

from __future__ import annotations

import ctypes
import math
import platform
import re
import struct
import sys
import time as _time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Sequence

import numpy as np

from .errors import SimulationError
from .system import FmuInfo, System, load_system

_UNZIPPED: dict[tuple[str, float], str] = {}
_SCRATCH: list[Path] = []  # this process's folder of extracted FMUs (orchestrator.outdir.scratch)


def _unzip(path: Path) -> str:
    """Extract each FMU once per process (instances of one FMU share the folder) into this
    process's scratch folder, removed by ``remove_extracted`` at the end of the run (or at
    exit; a killed process's folder by the next run: outdir.remove_stale_scratch)."""
    from fmpy import extract

    from .outdir import scratch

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


# ---- FMI 2 log messages: printf format + variadic arguments ---------------------------------
# fmi2CallbackLogger is variadic (FMI 2.0.4, 2.1.2: "message" is a printf format) and ctypes
# callbacks see no variadic arguments.  fmpy's C proxy formats them but forwards to one
# process-wide target, so it cannot serve several instances.  On x86-64 System V (Linux,
# macOS) a variadic argument travels exactly like a fixed one: the sixth integer-class argument
# in r9, the first eight doubles in xmm0-7, the rest on the stack in order.  The callback below
# declares those slots as parameters and the formatter consumes them as the format says.

_VARIADIC_SYSV = platform.machine().lower() in ("x86_64", "amd64") and sys.platform != "win32"
_STACK_SLOTS = 32
_LOGGER2_ARGS = (ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
if _VARIADIC_SYSV:
    _LOGGER2_ARGS += (ctypes.c_uint64,) + (ctypes.c_double,) * 8 + (ctypes.c_uint64,) * _STACK_SLOTS
_Logger2Variadic = ctypes.CFUNCTYPE(None, *_LOGGER2_ARGS)

_CONVERSION = re.compile(rb"%([-+ #0]*)(\*|\d+)?(?:\.(\*|\d*))?(hh|h|ll|l|j|z|t|q|L)?([diouxXeEfFgGaAcspn%])")


class _VaArgs:
    """The variadic arguments of one call, in the order the format asks for them."""

    def __init__(self, int_regs: Sequence[int], float_regs: Sequence[float], stack: Sequence[int]):
        self.ints, self.floats, self.stack = list(int_regs), list(float_regs), list(stack)

    def _slot(self) -> int:
        if not self.stack:
            raise IndexError("more arguments than the logger can see")
        return self.stack.pop(0)

    def integer(self, bits: int, signed: bool) -> int:
        v = (self.ints.pop(0) if self.ints else self._slot()) & ((1 << bits) - 1)
        return v - (1 << bits) if signed and v >> (bits - 1) else v

    def real(self) -> float:
        return self.floats.pop(0) if self.floats else struct.unpack("<d", struct.pack("<Q", self._slot()))[0]


def format_printf(fmt: bytes, args: _VaArgs) -> str:
    """C printf formatting of ``fmt`` with the arguments in ``args``; what cannot be formatted
    (long double, more arguments than seen) is left as written."""
    out: list[str] = []
    pos = 0
    for m in _CONVERSION.finditer(fmt):
        out.append(fmt[pos:m.start()].decode("utf-8", "replace"))
        pos = m.end()
        flags, width, prec, length, conv = (g.decode() if g is not None else None for g in m.groups())
        if conv == "%":
            out.append("%")
            continue
        try:
            if width == "*":
                width = str(args.integer(32, True))
            if prec == "*":
                prec = str(args.integer(32, True))
            bits = 64 if length in ("l", "ll", "j", "z", "t", "q") else {"h": 16, "hh": 8}.get(length, 32)
            if conv in "di":
                value, conv = args.integer(bits, True), "d"
            elif conv in "ouxX":
                value, conv = args.integer(bits, False), ("d" if conv == "u" else conv)
            elif conv == "c":
                value = chr(args.integer(32, False) & 0xFF)
            elif conv in "eEfFgGaA":
                if length == "L":
                    raise IndexError("long double")
                value = args.real()
                if conv in "aA":
                    value, conv = value.hex(), "s"
            elif conv == "s":
                ptr = args.integer(64, False)
                value = ctypes.string_at(ptr).decode("utf-8", "replace") if ptr else "(null)"
            elif conv == "p":
                value, conv = hex(args.integer(64, False)), "s"
            else:  # %n writes, nothing to show
                args.integer(64, False)
                continue
        except IndexError:
            out.append(fmt[m.start():].decode("utf-8", "replace"))
            return "".join(out)
        spec = "%" + (flags or "") + (width or "") + ("." + prec if prec is not None else "") + conv
        out.append(spec % value)
    out.append(fmt[pos:].decode("utf-8", "replace"))
    return "".join(out)


class FmuInstance:
    """One FMU instance: instantiate, set and get by name or value reference, step, log."""

    def __init__(self, name: str, info: FmuInfo, logging_on: bool = False):
        self.name = name
        self.info = info
        self.log: list[str] = []
        self.fmi3 = info.fmi_version.startswith("3.")
        unzipdir = _unzip(info.path)
        if self.fmi3:
            from fmpy.fmi3 import FMU3Slave

            self.fmu = FMU3Slave(guid=info.guid, unzipDirectory=unzipdir,
                                 modelIdentifier=info.model_identifier, instanceName=name)

            def log3(env, status, category, message):
                self._record_log(status, category, message)

            self._call("instantiate", lambda: self.fmu.instantiate(loggingOn=logging_on, logMessage=log3))
        else:
            from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
            from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
            from fmpy import calloc, free

            self.fmu = FMU2Slave(guid=info.guid, unzipDirectory=unzipdir,
                                 modelIdentifier=info.model_identifier, instanceName=name)

            def log2(env, instance_name, status, category, message, *variadic):
                if _VARIADIC_SYSV and b"%" in (message or b""):
                    message = format_printf(message, _VaArgs(variadic[:1], variadic[1:9], variadic[9:]))
                self._record_log(status, category, message)

            self._logger = _Logger2Variadic(log2)
            cb = fmi2CallbackFunctions()
            cb.logger = ctypes.cast(self._logger, fmi2CallbackLoggerTYPE)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._callbacks = cb
            self._call("instantiate", lambda: self.fmu.instantiate(callbacks=cb, loggingOn=logging_on))
            f = self.fmu._functions
            self.c_do_step = f["fmi2DoStep"]
            self.c_get_real = f["fmi2GetReal"]
            self.c_set_real = f["fmi2SetReal"]
        self.component = self.fmu.component

    def _record_log(self, status, category, message) -> None:
        def text(x):
            return x.decode("utf-8", "replace") if isinstance(x, bytes) else str(x)

        self.log.append(f"[{SimulationError.STATUS.get(status, status)}] {text(category)}: {text(message)}")

    def _call(self, what: str, fn: Callable, *args, time: float = math.nan):
        try:
            return fn(*args)
        except Exception as e:
            status = getattr(e, "status", 3)
            raise SimulationError(self.name, time, status, self.log, what=what) from e

    def vr(self, name: str) -> int:
        return self.info.variables[name].vr

    def _accessor_type(self, name: str) -> str:
        """The suffix of fmpy's get/set method for a variable: FMI 2 Real, Integer, Boolean,
        String; FMI 3 the declared type (Float64, Int64, UInt8, ...; an Enumeration is an Int64)."""
        var = self.info.variables[name]
        if not self.fmi3:
            return var.type
        t = var.fmi_type or {"Real": "Float64", "Integer": "Int32"}.get(var.type, var.type)
        return "Int64" if t == "Enumeration" else t

    def set_values(self, values: dict[str, float | int | bool | str], time: float = math.nan) -> None:
        """Set variables by name, grouped by type."""
        by_type: dict[str, tuple[list[int], list]] = {}
        for n, v in values.items():
            t = self._accessor_type(n)
            by_type.setdefault(t, ([], []))
            by_type[t][0].append(self.info.variables[n].vr)
            by_type[t][1].append(v)
        for t, (vrs, vals) in by_type.items():
            self._call(f"set{t}", self._setter(t), vrs, vals, time=time)

    def get_values(self, names: Sequence[str], time: float = math.nan) -> list:
        out = []
        for n in names:
            t = self._accessor_type(n)
            out.append(self._call(f"get{t}", self._getter(t), [self.info.variables[n].vr], time=time)[0])
        return out

    def _setter(self, t: str):
        return getattr(self.fmu, f"set{t}")

    def _getter(self, t: str):
        return getattr(self.fmu, f"get{t}")

    def setup(self, start: float, stop: float) -> None:
        if self.fmi3:
            self._call("enterInitializationMode", lambda: self.fmu.enterInitializationMode(startTime=start, stopTime=stop),
                       time=start)
        else:
            self._call("setupExperiment", self.fmu.setupExperiment, None, start, stop, time=start)
            self._call("enterInitializationMode", self.fmu.enterInitializationMode, time=start)

    def exit_init(self, time: float) -> None:
        self._call("exitInitializationMode", self.fmu.exitInitializationMode, time=time)

    def do_step(self, t: float, h: float) -> None:
        """A doStep by fmpy's layer (the general path)."""
        if self.fmi3:
            _, terminate, _, _ = self._call("doStep", self.fmu.doStep, t, h, time=t)
            if terminate:
                raise SimulationError(self.name, t, "terminateSimulation", self.log)
        else:
            self._call("doStep", self.fmu.doStep, t, h, time=t)

    def reset(self) -> None:
        self._call("reset", self.fmu.reset)

    def terminate(self) -> None:
        self._call("terminate", self.fmu.terminate)

    def free(self) -> None:
        try:
            self.fmu.freeInstance()
        finally:
            self.component = None


@dataclass
class RunResult:
    """How a run ended: stop time reached (complete) or an error, and what it cost."""

    complete: bool
    time: float
    steps: int
    wall_time: float
    error: SimulationError | None = None
    columns: list[str] = field(default_factory=list)
    data: np.ndarray | None = None  # rows of [time, signals...] when recorded in memory
    step_times: dict[str, np.ndarray] | None = None  # wall time of each doStep, by instance

    def frame(self):
        import pandas as pd

        return pd.DataFrame(self.data, columns=self.columns)


class Master:
    """Fixed-step master over a validated system (see ``orchestrator.system.load_system``)."""

    def __init__(self, system: System | dict, base_dir: str | Path | None = None, logging_on: bool = False,
                 native: bool = True):
        self.native = native
        #: time every doStep of the native loop (``RunResult.step_times``), for benchmarks
        self.time_steps = False
        self.system = system if isinstance(system, System) else load_system(system, base_dir)
        self.spec = self.system.spec
        self.logging_on = logging_on
        self.instances: dict[str, FmuInstance] = {}
        self.time = self.spec.start
        self._initialized = False

    # ---- life cycle -----------------------------------------------------------------------

    def instantiate(self) -> None:
        for name in self.system.order:
            self.instances[name] = FmuInstance(name, self.system.fmus[name], self.logging_on)

    def initialize(self, parameters: dict[str, dict] | None = None) -> None:
        """Set parameters, enter initialization, exchange initial values along the order, exit."""
        if not self.instances:
            self.instantiate()
        spec = self.spec
        for name in self.system.order:
            inst = self.instances[name]
            inst.setup(spec.start, spec.stop)
            values = dict(spec.instances[name].parameters)
            values.update((parameters or {}).get(name, {}))
            if values:
                inst.set_values(values, time=spec.start)
        incoming: dict[str, list] = {}
        for c in spec.connections:
            si, sv = c.src.split(".", 1)
            di, dv = c.dst.split(".", 1)
            incoming.setdefault(di, []).append((si, sv, dv))
        for name in self.system.order:
            for si, sv, dv in incoming.get(name, []):
                value = self.instances[si].get_values([sv], time=spec.start)[0]
                self.instances[name].set_values({dv: value}, time=spec.start)
        for name in self.system.order:
            self.instances[name].exit_init(spec.start)
        self.time = spec.start
        self._initialized = True

    def terminate(self) -> None:
        for inst in self.instances.values():
            if inst.component is not None:
                inst.terminate()

    def free(self) -> None:
        for inst in self.instances.values():
            if inst.component is not None:
                try:
                    inst.free()
                except Exception:
                    pass
        self.instances.clear()

    def reset(self) -> None:
        """Back to the instantiated state, for another case with the same instances."""
        for inst in self.instances.values():
            inst.reset()
        self._initialized = False

    def get(self, ref: str):
        inst, var = ref.split(".", 1)
        return self.instances[inst].get_values([var], time=self.time)[0]

    def get_array(self, instance: str, base: str, n: int) -> np.ndarray:
        """Real array variable ``base[0..n-1]`` of an instance."""
        inst = self.instances[instance]
        names = [f"{base}[{k}]" for k in range(n)]
        t = inst._accessor_type(names[0])
        return np.array(inst._call(f"get{t}", inst._getter(t), [inst.vr(x) for x in names], time=self.time), float)

    # ---- stepping ---------------------------------------------------------------------------

    def _fast_path_ok(self) -> bool:
        if any(i.fmi3 for i in self.instances.values()):
            return False
        fmus = self.system.fmus
        for c in self.spec.connections:
            si, sv = c.src.split(".", 1)
            if fmus[si].variables[sv].type != "Real":
                return False
        for ref in self.spec.record.signals:
            i, v = ref.split(".", 1)
            if fmus[i].variables[v].type != "Real":
                return False
        return True

    def run(self, recorder=None, stop: float | None = None, progress: Callable[[float], None] | None = None) -> RunResult:
        """Step from the current time to ``stop`` (default: the spec's stop time).

        The recorder receives rows ``[time, signals...]``; on failure its rows so far are kept
        and it is closed as incomplete, then the SimulationError is raised.
        """
        if not self._initialized:
            self.initialize()
        spec = self.spec
        stop = spec.stop if stop is None else stop
        h = spec.step
        n_steps = int(round((stop - self.time) / h))
        if n_steps < 0 or abs(self.time + n_steps * h - stop) > 1e-9 * max(1.0, abs(stop)):
            raise ValueError(f"stop {stop} is not a whole number of steps {h} from t = {self.time}")
        wall0 = _time.perf_counter()
        if self._fast_path_ok():
            loop = _NativeLoop(self) if self.native else _FastLoop(self)
            if self.native and self.time_steps:
                loop.timing = np.zeros((n_steps, len(loop.seq)))
        else:
            loop = _GeneralLoop(self)
        columns = loop.record_columns
        memory = recorder is None
        rec = _MemoryRecorder(columns) if memory else recorder
        if hasattr(rec, "open"):
            rec.open(columns)
        if self.time == spec.start:
            rec.write(loop.record_row(self.time))
        error: SimulationError | None = None
        steps = 0
        try:
            steps = loop.run(self.time, h, n_steps, spec.record.every, rec, progress)
        except SimulationError as e:
            error = e
            steps = loop.steps_done
        except BaseException:  # an interrupt: no half-written recording is left
            if hasattr(rec, "abort"):
                rec.abort()
            raise
        self.time = self.time + steps * h
        wall = _time.perf_counter() - wall0
        if hasattr(rec, "close"):
            rec.close(complete=error is None, error=str(error) if error else None)
        result = RunResult(error is None, self.time, steps, wall, error, columns,
                           rec.array() if memory else None)
        if getattr(loop, "timing", None) is not None:
            result.step_times = {name: loop.timing[:steps, k] for k, name in enumerate(loop.names)}
        if error is not None:
            error.result = result
            raise error
        return result


class _MemoryRecorder:
    def __init__(self, columns):
        self.columns = columns
        self.blocks: list[np.ndarray] = []

    def write(self, rows: np.ndarray) -> None:
        self.blocks.append(np.array(rows, dtype=float, ndmin=2))

    def array(self) -> np.ndarray:
        return np.concatenate(self.blocks) if self.blocks else np.empty((0, len(self.columns)))


class _GeneralLoop:
    """Any FMI 2.0 / 3.0 FMU and any variable type, through fmpy's methods."""

    def __init__(self, master: Master):
        self.m = master
        spec = master.spec
        self.order = [master.instances[n] for n in master.system.order]
        self.links: dict[str, list[tuple[str, str, str]]] = {}
        for c in spec.connections:
            si, sv = c.src.split(".", 1)
            di, dv = c.dst.split(".", 1)
            self.links.setdefault(si, []).append((sv, di, dv))
        self.signals = [r.split(".", 1) for r in spec.record.signals]
        self.record_columns = ["time", *spec.record.signals]
        self.jacobi = spec.scheme == "jacobi"
        self.steps_done = 0

    def record_row(self, t: float) -> np.ndarray:
        row = [t]
        for i, v in self.signals:
            row.append(float(self.m.instances[i].get_values([v], time=t)[0]))
        return np.array([row])

    def _exchange(self, inst: FmuInstance, t: float) -> None:
        for sv, di, dv in self.links.get(inst.name, []):
            value = inst.get_values([sv], time=t)[0]
            if isinstance(value, float) and not math.isfinite(value):
                raise SimulationError(inst.name, t, f"non-finite output {sv} = {value}", inst.log, what="output")
            self.m.instances[di].set_values({dv: value}, time=t)

    def run(self, t0, h, n, every, rec, progress) -> int:
        for k in range(n):
            t = t0 + k * h
            for inst in self.order:
                inst.do_step(t, h)
                if not self.jacobi:
                    self._exchange(inst, t + h)
            if self.jacobi:
                for inst in self.order:
                    self._exchange(inst, t + h)
            self.steps_done = k + 1
            if (k + 1) % every == 0:
                rec.write(self.record_row(t0 + (k + 1) * h))
            if progress is not None and (k + 1) % 1000 == 0:
                progress(t0 + (k + 1) * h)
        return n


class _FastLoop:
    """FMI 2.0 FMUs with Real connections: raw ctypes calls on preallocated arrays."""

    BLOCK = 4096

    def __init__(self, master: Master):
        self.m = master
        spec = master.spec
        instances = master.instances
        order = master.system.order
        pairs: dict[tuple[str, str], list[tuple[int, int, str]]] = {}
        for c in spec.connections:
            si, sv = c.src.split(".", 1)
            di, dv = c.dst.split(".", 1)
            pairs.setdefault((si, di), []).append((instances[si].vr(sv), instances[di].vr(dv), sv))
        total = sum(len(v) for v in pairs.values())
        self.exchange = (ctypes.c_double * max(total, 1))()
        self.exchange_np = np.frombuffer(self.exchange, dtype=float)
        self.pair_info: list[tuple[str, list[str], int]] = []  # source, variable names, offset
        out_of: dict[str, list] = {n: [] for n in order}
        offset = 0
        for (si, di), links in pairs.items():
            n = len(links)
            src_vr = (ctypes.c_uint * n)(*[a for a, _, _ in links])
            dst_vr = (ctypes.c_uint * n)(*[b for _, b, _ in links])
            buf = (ctypes.c_double * n).from_buffer(self.exchange, offset * 8)
            a, b = instances[si], instances[di]
            out_of[si].append((a.c_get_real, a.component, src_vr, n, buf, b.c_set_real, b.component, dst_vr, di))
            self.pair_info.append((si, [s for _, _, s in links], offset))
            offset += n
        self.seq = [(n, instances[n].c_do_step, instances[n].component, out_of[n]) for n in order]
        self.jacobi = spec.scheme == "jacobi"
        # recorded signals, grouped by instance, written straight into one row buffer
        signals = [r.split(".", 1) for r in spec.record.signals]
        self.row = (ctypes.c_double * (len(signals) + 1))()
        self.row_np = np.frombuffer(self.row, dtype=float)
        self.rec_calls = []
        col = 1
        groups: dict[str, list[int]] = {}
        for i, v in signals:
            groups.setdefault(i, []).append(instances[i].vr(v))
        # columns in the order of the row buffer: grouped by instance, in order of appearance
        self.record_columns = ["time"] + [f"{i}.{v}" for i in dict.fromkeys(i for i, _ in signals) for j, v in signals if j == i]
        for i, vrs in groups.items():
            n = len(vrs)
            self.rec_calls.append((instances[i].c_get_real, instances[i].component, (ctypes.c_uint * n)(*vrs), n,
                                   (ctypes.c_double * n).from_buffer(self.row, col * 8), i))
            col += n
        self.steps_done = 0

    def record_row(self, t: float) -> np.ndarray:
        for get, comp, vrs, n, buf, name in self.rec_calls:
            st = get(comp, vrs, n, buf)
            if st > 1:
                raise SimulationError(name, t, st, self.m.instances[name].log, what="fmi2GetReal")
        self.row_np[0] = t
        return self.row_np.copy()[None, :]

    def _fail(self, name: str, t: float, status: int, what: str):
        raise SimulationError(name, t, status, self.m.instances[name].log, what=what)

    def _check_pair(self, si: str, buf, t: float) -> None:
        for j in range(len(buf)):
            if not math.isfinite(buf[j]):
                self._nan_source(t)

    def _nan_source(self, t: float):
        for si, names, offset in self.pair_info:
            for j, n in enumerate(names):
                v = self.exchange_np[offset + j]
                if not math.isfinite(v):
                    raise SimulationError(si, t, f"non-finite output {n} = {v}", self.m.instances[si].log, what="output")

    def run(self, t0, h, n_steps, every, rec, progress) -> int:
        seq = self.seq
        jacobi = self.jacobi
        reduce = np.add.reduce
        ex = self.exchange_np
        block = np.empty((self.BLOCK, len(self.row_np)))
        filled = 0
        rec_calls = self.rec_calls
        row_np = self.row_np
        def exchange(name, outs, t_next):
            """Each output group of ``name`` into its destination, checked for NaN first
            (as the native loop does); values not yet updated this step were checked before."""
            for get, cs, vs, n, buf, put, cd, vd, dname in outs:
                if get(cs, vs, n, buf) > 1:
                    self._fail(name, t_next, 3, "fmi2GetReal")
                v = reduce(ex)
                if v != v:
                    self._nan_source(t_next)
                if put(cd, vd, n, buf) > 1:
                    self._fail(dname, t_next, 3, "fmi2SetReal")

        try:
            for k in range(n_steps):
                t = t0 + k * h
                for name, do, comp, outs in seq:
                    st = do(comp, t, h, 1)
                    if st > 1:
                        self._fail(name, t, st, "fmi2DoStep")
                    if not jacobi:
                        exchange(name, outs, t + h)
                if jacobi:
                    for name, do, comp, outs in seq:
                        exchange(name, outs, t + h)
                self.steps_done = k + 1
                if (k + 1) % every == 0:
                    for get, comp, vrs, n, buf, name in rec_calls:
                        if get(comp, vrs, n, buf) > 1:
                            self._fail(name, t + h, 3, "fmi2GetReal")
                    row_np[0] = t0 + (k + 1) * h
                    block[filled] = row_np
                    filled += 1
                    if filled == self.BLOCK:
                        rec.write(block)
                        block = np.empty_like(block)
                        filled = 0
                if progress is not None and (k + 1) % 2000 == 0:
                    progress(t0 + (k + 1) * h)
        finally:
            if filled:
                rec.write(block[:filled])
        return n_steps


class _NativeLoop(_FastLoop):
    """The same loop in C (orchestrator/native/master_loop.c) over the FMUs' own functions."""

    def __init__(self, master: Master):
        super().__init__(master)
        from . import native

        self.lib = native.library()
        addr = lambda f: ctypes.cast(f, ctypes.c_void_p).value  # noqa: E731
        index = {name: k for k, (name, *_rest) in enumerate(self.seq)}
        pairs, insts = [], []
        for name, do, comp, outs in self.seq:
            first = len(pairs)
            for get, cs, vs, n, buf, put, cd, vd, dname in outs:
                pairs.append(native.MlPair(cs, addr(get), cd, addr(put), ctypes.addressof(vs), ctypes.addressof(vd),
                                           ctypes.addressof(buf), n, index[name], index[dname]))
            insts.append(native.MlInst(comp, addr(do), first, len(outs)))
        self.c_insts = (native.MlInst * len(insts))(*insts)
        self.c_pairs = (native.MlPair * max(len(pairs), 1))(*pairs)
        recs = [native.MlRec(comp, addr(get), ctypes.addressof(vrs), ctypes.addressof(buf), n, index[name])
                for get, comp, vrs, n, buf, name in self.rec_calls]
        self.c_recs = (native.MlRec * max(len(recs), 1))(*recs)
        self.n_recs = len(recs)
        self.names = [name for name, *_rest in self.seq]
        self.timing = None  # set to an (n_steps, n_instances) array to time every doStep

    def run(self, t0, h, n_steps, every, rec, progress) -> int:
        width = len(self.row_np)
        block_rows = max(1, min(self.BLOCK, n_steps // every + 1))
        block = np.zeros((block_rows, width))
        block_p = block.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        rows, done = ctypes.c_long(0), ctypes.c_long(0)
        fi, fs, fk = ctypes.c_int(0), ctypes.c_int(0), ctypes.c_int(0)
        chunk = max(every, 20000 // every * every) if progress is not None else n_steps
        k = 0
        while k < n_steps:
            todo = min(chunk, n_steps - k)
            rc = self.lib.ml_run(self.c_insts, len(self.seq), self.c_pairs, self.c_recs, self.n_recs,
                                 ctypes.cast(self.row, ctypes.POINTER(ctypes.c_double)), width, t0, h, k, todo, every,
                                 1 if self.jacobi else 0, block_p, block_rows, ctypes.byref(rows), ctypes.byref(done),
                                 ctypes.byref(fi), ctypes.byref(fs), ctypes.byref(fk),
                                 self._timing_slice(k, todo))
            if rows.value:
                rec.write(block[: rows.value].copy())
            k += done.value
            self.steps_done = k
            if rc == 2:
                self._native_failure(fi.value, fs.value, fk.value, t0 + k * h, h)
            if progress is not None:
                progress(t0 + k * h)
        return n_steps

    def _timing_slice(self, k: int, todo: int):
        if self.timing is None:
            return None
        return self.timing[k:k + todo].ctypes.data_as(ctypes.POINTER(ctypes.c_double))

    def _native_failure(self, i: int, status: int, kind: int, t: float, h: float):
        name = self.names[i]
        log = self.m.instances[name].log
        if kind == 1:
            raise SimulationError(name, t, status, log, what="fmi2DoStep")
        if kind == 4:
            self._nan_source(t + h)
            raise SimulationError(name, t + h, "non-finite output", log, what="output")
        what = {2: "fmi2GetReal", 3: "fmi2SetReal", 5: "fmi2GetReal (recording)"}.get(kind, "call")
        raise SimulationError(name, t + h, status, log, what=what)


def simulate(system: dict | System, recorder=None, base_dir=None, parameters=None, native: bool = True) -> RunResult:
    """Instantiate, initialize, run to the stop time, terminate and free: one call."""
    m = Master(system, base_dir, native=native)
    try:
        m.initialize(parameters)
        result = m.run(recorder)
        m.terminate()
        return result
    finally:
        m.free()
