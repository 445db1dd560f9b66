"""Typed system description of a co-simulation and its validation before the first step.

The description names FMU instances with their parameters, the connections between their
variables, the communication step, start and stop time, the scheme (Gauss-Seidel or Jacobi) and
the recorded signals.  ``load_system`` checks the structure (pydantic, unknown fields refused)
and the semantics against each FMU's modelDescription.xml, and reports every problem at once
with its place, after mosaik's scenario checks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from .errors import ConfigError

Scalar = float | int | bool | str


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class InstanceSpec(_Strict):
    """One FMU instance: the FMU file (or the name of one of the project's FMUs) and parameters."""

    fmu: str
    parameters: dict[str, Scalar | list[Scalar]] = Field(default_factory=dict)  # a list for an FMI 3 array


class Connection(_Strict):
    """``src`` output -> ``dst`` input, both written ``instance.variable``."""

    src: str
    dst: str


class RecordSpec(_Strict):
    """Signals (``instance.variable``) recorded every ``every`` communication steps."""

    signals: list[str] = Field(default_factory=list)
    every: int = Field(1, ge=1)


class SystemSpec(_Strict):
    instances: dict[str, InstanceSpec]
    connections: list[Connection] = Field(default_factory=list)
    step: float = Field(gt=0, allow_inf_nan=False, description="communication step H, s")
    start: float = Field(0.0, allow_inf_nan=False)
    stop: float = Field(allow_inf_nan=False)
    scheme: Literal["gauss-seidel", "jacobi"] = "gauss-seidel"
    record: RecordSpec = Field(default_factory=RecordSpec)
    init_tolerance: float = Field(1e-10, gt=0, allow_inf_nan=False, description="initial values settled: relative change per pass at most this")
    init_passes: int = Field(100, ge=1, description="passes of the initial-value exchange at most (with feedback); 1: one pass in order, unchecked")

    @field_validator("instances")
    @classmethod
    def _names(cls, v: dict[str, InstanceSpec]) -> dict[str, InstanceSpec]:
        bad = [k for k in v if not k or "." in k]
        if bad:
            raise ValueError(f"instance names must be non-empty and contain no '.': {bad}")
        if not v:
            raise ValueError("at least one instance is needed")
        return v


_TYPE_OF = {
    "Real": "Real", "Float64": "Real", "Float32": "Real",
    "Integer": "Integer", "Enumeration": "Integer", "Int8": "Integer", "UInt8": "Integer", "Int16": "Integer",
    "UInt16": "Integer", "Int32": "Integer", "UInt32": "Integer", "Int64": "Integer", "UInt64": "Integer",
    "Boolean": "Boolean", "String": "String",
}


@dataclass
class VarInfo:
    name: str
    vr: int
    type: str  # Real, Integer, Boolean, String, Binary (FMI 3)
    causality: str
    variability: str
    unit: str
    depends_on: tuple[str, ...] | None  # direct feedthrough inputs (None: all inputs)
    fmi_type: str = ""  # the declared type (FMI 3: Float32, Int8, UInt64, ...), which picks the accessor
    shape: tuple[int, ...] = ()  # FMI 3 array dimensions (row-major); () for a scalar

    @property
    def size(self) -> int:
        """Number of elements: 1 for a scalar."""
        return math.prod(self.shape)

    def describe(self) -> str:
        return "a scalar" if not self.shape else f"an array of shape {self.shape}"


def column_type(var: VarInfo) -> str:
    """The type a recorded variable's column has: float64, int64 (uint64 for an FMI 3 UInt64,
    which int64 cannot hold), bool, string (UTF-8 text), binary (an FMI 3 Binary's bytes)."""
    if var.type in ("String", "Binary"):
        return var.type.lower()
    if var.type == "Boolean":
        return "bool"
    if var.type == "Integer":
        return "uint64" if var.fmi_type == "UInt64" else "int64"
    return "float64"


@dataclass
class FmuInfo:
    path: Path
    fmi_version: str
    model_identifier: str
    guid: str
    variables: dict[str, VarInfo]
    default_step: float | None
    description: Any = field(repr=False, default=None)


def resolve_fmu_path(fmu: str, base_dir: Path | None = None) -> Path:
    """A path to an .fmu file, or the name of one of the project's FMUs (fmus/build/<name>.fmu)."""
    p = Path(fmu)
    if p.suffix == ".fmu":
        return p if p.is_absolute() or base_dir is None else (base_dir / p)
    from fmus.build import DEFAULT_OUT

    return DEFAULT_OUT / f"{fmu}.fmu"


_INFO_CACHE: dict[tuple[str, float], FmuInfo] = {}


def _fmi_version(path: Path) -> str:
    """The fmiVersion attribute of an FMU's modelDescription.xml, read before fmpy parses it."""
    import zipfile
    from xml.etree import ElementTree

    try:
        with zipfile.ZipFile(path) as zf:
            root = ElementTree.fromstring(zf.read("modelDescription.xml"))
    except zipfile.BadZipFile:
        raise ValueError("not an FMU (not a ZIP archive)") from None
    except KeyError:
        raise ValueError("not an FMU (no modelDescription.xml)") from None
    except ElementTree.ParseError as e:
        raise ValueError(f"modelDescription.xml is not well-formed XML ({e})") from None
    return root.get("fmiVersion", "(none)")


def read_fmu_info(path: Path) -> FmuInfo:
    """Variables, causalities, units and direct feedthrough from modelDescription.xml."""
    from fmpy import read_model_description

    key = (str(path), path.stat().st_mtime)
    if key in _INFO_CACHE:
        return _INFO_CACHE[key]
    version = _fmi_version(path)
    if not version.startswith(("2.", "3.")):
        raise ValueError(f"FMI {version} is not supported (2.0 or 3.0)")
    md = read_model_description(str(path), validate=False)
    if md.coSimulation is None:
        raise ValueError("not a co-simulation FMU")
    variables: dict[str, VarInfo] = {}
    deps: dict[str, tuple[str, ...] | None] = {}
    for unknown in md.outputs:
        d = unknown.dependencies
        deps[unknown.variable.name] = None if d is None else tuple(v.name for v in d)
    for v in md.modelVariables:
        unit = v.unit or (v.declaredType.unit if v.declaredType is not None else None) or ""
        variables[v.name] = VarInfo(
            v.name, v.valueReference, _TYPE_OF.get(v.type, v.type), v.causality, v.variability, unit, deps.get(v.name),
            v.type, tuple(getattr(v, "shape", None) or ()),
        )
    de = md.defaultExperiment
    info = FmuInfo(
        path, md.fmiVersion, md.coSimulation.modelIdentifier, md.guid, variables,
        de.stepSize if de is not None and de.stepSize else None, md,
    )
    _INFO_CACHE[key] = info
    return info


@dataclass
class System:
    """A validated system: the spec, each instance's FMU info, and the stepping order."""

    spec: SystemSpec
    fmus: dict[str, FmuInfo]
    order: list[str]


def record_columns(system: "System", signals: list[str]) -> list[str]:
    """``time``, then each signal; an FMI 3 array signal as one column per element,
    ``instance.variable[k]`` in row-major order."""
    columns = ["time"]
    for ref in signals:
        inst, var = ref.split(".", 1)
        v = system.fmus[inst].variables[var]
        columns += [f"{ref}[{k}]" for k in range(v.size)] if v.shape else [ref]
    return columns


def record_types(system: "System", columns: list[str]) -> list[str]:
    """The column type of each recorded column (``time`` first, then ``instance.variable``
    or an element ``instance.variable[k]`` of an array)."""
    types = ["float64"]
    for ref in columns[1:]:
        inst, var = ref.split(".", 1)
        variables = system.fmus[inst].variables
        types.append(column_type(variables[var] if var in variables else variables[var.rsplit("[", 1)[0]]))
    return types


def _loc(err: dict) -> str:
    return ".".join(str(x) for x in err["loc"]) or "(top)"


def _check_structure(raw: dict, where: str, problems: list[str]) -> SystemSpec | None:
    try:
        return SystemSpec.model_validate(raw)
    except ValidationError as e:
        for err in e.errors():
            problems.append(f"{where}{_loc(err)}: {err['msg']}")
    return None


def _split(ref: str) -> tuple[str, str] | None:
    inst, dot, var = ref.partition(".")
    return (inst, var) if dot and inst and var else None


def _same_unit(a: str, b: str) -> bool:
    if a == b or not a or not b:
        return True
    try:
        from fmus.units import base_exponents

        return base_exponents(a) == base_exponents(b)
    except ValueError:
        return False


def _param_type_ok(value: Any, vtype: str) -> bool:
    if vtype == "Real":
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(float(value))
    if vtype == "Integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if vtype == "Boolean":
        return isinstance(value, bool)
    return isinstance(value, str)


def gauss_seidel_order(names: list[str], edges: set[tuple[str, str]]) -> list[str]:
    """Instances along the data flow (topological order, ties and cycles broken by the
    declared order): every connection but the feedback ones then carries this step's value."""
    remaining = list(names)
    order: list[str] = []
    while remaining:
        ready = [n for n in remaining if not any(a in remaining and a != n for a, b in edges if b == n)]
        pick = ready[0] if ready else remaining[0]
        order.append(pick)
        remaining.remove(pick)
    return order


def _algebraic_loops(spec: SystemSpec, fmus: dict[str, FmuInfo]) -> list[list[str]]:
    """Cycles through direct-feedthrough variables (output <- input inside an FMU, input <-
    output along a connection)."""
    graph: dict[str, set[str]] = {}
    for c in spec.connections:
        graph.setdefault(c.src, set()).add(c.dst)
    for inst, info in fmus.items():
        inputs = [n for n, v in info.variables.items() if v.causality == "input"]
        for n, v in info.variables.items():
            if v.causality != "output":
                continue
            for i in inputs if v.depends_on is None else v.depends_on:
                graph.setdefault(f"{inst}.{i}", set()).add(f"{inst}.{n}")
    loops: list[list[str]] = []
    color: dict[str, int] = {}
    stack: list[str] = []

    def visit(u: str) -> None:
        color[u] = 1
        stack.append(u)
        for w in sorted(graph.get(u, ())):
            if color.get(w, 0) == 0:
                visit(w)
            elif color.get(w) == 1:
                loops.append(stack[stack.index(w):] + [w])
        stack.pop()
        color[u] = 2

    for node in sorted(graph):
        if color.get(node, 0) == 0:
            visit(node)
    return loops


def load_system(raw: dict | SystemSpec, base_dir: str | Path | None = None, where: str = "",
                check_binaries: bool = True, source: str = "") -> System:
    """Validate a system description; raise one ConfigError listing every problem (with
    ``check_binaries``, also each FMU's binary: present for this platform, loadable, exporting
    the FMI functions), headed by ``source`` (the file it came from)."""
    problems: list[str] = []
    base = Path(base_dir) if base_dir is not None else None
    if isinstance(raw, SystemSpec):
        spec: SystemSpec | None = raw
    else:
        spec = _check_structure(raw, where, problems)
    if spec is None:
        raise ConfigError(problems, source)

    fmus: dict[str, FmuInfo] = {}
    for name, inst in spec.instances.items():
        place = f"{where}instances.{name}"
        path = resolve_fmu_path(inst.fmu, base)
        if not path.exists():
            problems.append(f"{place}.fmu: no FMU file at {path}")
            continue
        try:
            info = read_fmu_info(path)
        except Exception as e:  # a broken or foreign file: report it like any other problem
            problems.append(f"{place}.fmu: cannot read {path}: {e}")
            continue
        if not (info.fmi_version.startswith("2.") or info.fmi_version.startswith("3.")):
            problems.append(f"{place}.fmu: FMI {info.fmi_version} is not supported (2.0 or 3.0)")
            continue
        if check_binaries:
            from .binaries import binary_problem

            why = binary_problem(info)
            if why is not None:
                problems.append(f"{place}.fmu: {why}")
                continue
        fmus[name] = info
        for pname, value in inst.parameters.items():
            v = info.variables.get(pname)
            if v is None:
                problems.append(f"{place}.parameters.{pname}: unknown variable of {path.name}")
            elif v.causality not in ("parameter", "input") or v.variability == "constant":
                problems.append(f"{place}.parameters.{pname}: is a {v.causality}, not a parameter")
            elif v.type == "Binary":
                problems.append(f"{place}.parameters.{pname}: Binary parameters are not supported")
            elif v.shape and not (isinstance(value, list) and len(value) == v.size):
                problems.append(f"{place}.parameters.{pname}: is {v.describe()}, expects a list of {v.size} values, "
                                f"got {value!r}")
            elif not v.shape and isinstance(value, list):
                problems.append(f"{place}.parameters.{pname}: is a scalar, got a list {value!r}")
            elif not all(_param_type_ok(x, v.type) for x in (value if v.shape else [value])):
                problems.append(f"{place}.parameters.{pname}: expects {v.type}, got {type(value).__name__} {value!r}")

    connected: dict[str, int] = {}
    edges: set[tuple[str, str]] = set()
    for k, c in enumerate(spec.connections):
        place = f"{where}connections[{k}]"
        ends = {}
        for role, ref, want in (("src", c.src, "output"), ("dst", c.dst, "input")):
            parts = _split(ref)
            if parts is None:
                problems.append(f"{place}.{role}: {ref!r} is not 'instance.variable'")
                continue
            inst, var = parts
            if inst not in spec.instances:
                problems.append(f"{place}.{role}: unknown instance {inst!r}")
                continue
            if inst not in fmus:
                continue  # its FMU is already reported
            v = fmus[inst].variables.get(var)
            if v is None:
                problems.append(f"{place}.{role}: unknown variable {var!r} of instance {inst!r}")
                continue
            if v.causality != want:
                problems.append(f"{place}.{role}: {ref} is a {v.causality}, a connection {role} must be an {want}")
                continue
            ends[role] = (inst, v)
        if len(ends) != 2:
            continue
        (si, sv), (di, dv) = ends["src"], ends["dst"]
        if sv.type != dv.type:
            problems.append(f"{place}: type mismatch: {c.src} is {sv.type}, {c.dst} is {dv.type}")
        if sv.shape != dv.shape:
            problems.append(f"{place}: shape mismatch: {c.src} is {sv.describe()}, {c.dst} is {dv.describe()}")
        if not _same_unit(sv.unit, dv.unit):
            problems.append(f"{place}: unit mismatch: {c.src} in {sv.unit!r}, {c.dst} in {dv.unit!r}")
        if c.dst in connected:
            problems.append(f"{place}.dst: input {c.dst} is already connected by connections[{connected[c.dst]}]")
        else:
            connected[c.dst] = k
        if c.dst.split(".")[0] in spec.instances and dv.name in spec.instances[di].parameters:
            problems.append(f"{place}.dst: input {c.dst} is connected and also set under parameters")
        if si == di:
            problems.append(f"{place}: connects instance {si!r} to itself")
        edges.add((si, di))

    for k, ref in enumerate(spec.record.signals):
        place = f"{where}record.signals[{k}]"
        parts = _split(ref)
        if parts is None:
            problems.append(f"{place}: {ref!r} is not 'instance.variable'")
        elif parts[0] not in spec.instances:
            problems.append(f"{place}: unknown instance {parts[0]!r}")
        elif parts[0] in fmus and parts[1] not in fmus[parts[0]].variables:
            problems.append(f"{place}: unknown variable {parts[1]!r} of instance {parts[0]!r}")
    dup = {s for s in spec.record.signals if spec.record.signals.count(s) > 1}
    if dup:
        problems.append(f"{where}record.signals: recorded twice: {sorted(dup)}")

    if not spec.stop > spec.start:
        problems.append(f"{where}stop: {spec.stop} must be greater than start {spec.start}")
    elif spec.step > spec.stop - spec.start:
        problems.append(f"{where}step: {spec.step} s is longer than the run ({spec.stop - spec.start} s)")
    elif not (spec.stop - spec.start) / spec.step < 2 ** 53:
        problems.append(f"{where}step: {spec.step} s makes more than 2^53 steps of the run ({spec.stop - spec.start} s)")

    if len(fmus) == len(spec.instances):
        for loop in _algebraic_loops(spec, fmus):
            problems.append(f"{where}connections: algebraic loop through direct feedthrough: {' -> '.join(loop)}")

    if problems:
        raise ConfigError(problems, source)
    order = gauss_seidel_order(list(spec.instances), edges)
    return System(spec, fmus, order)

