"""From one variable table to modelDescription.xml, the C slot header and the name lookup.

Value references are contiguous per type: Reals ``0..NR-1``, then Integers, Booleans and
Strings, so the wrapper maps a reference to its slot with one subtraction.  The GUID is a hash
of everything that goes into the FMU, so building twice gives the same GUID
(FMI 2.0.4 standard, section 2.2.1: the GUID identifies the FMU's content).
"""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass
from xml.sax.saxutils import quoteattr

from components.variables import Variable

from .units import base_exponents

_TYPES = ("Real", "Integer", "Boolean", "String")
_CAUSALITY_CODE = {"parameter": 0, "input": 1, "output": 2, "local": 3}
_C_IDENT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


@dataclass(frozen=True)
class Layout:
    """Where each variable lives: its value reference and its slot in the typed storage."""

    variables: tuple[Variable, ...]
    vr: dict[str, int]
    slot: dict[str, int]
    counts: dict[str, int]

    @classmethod
    def of(cls, variables: tuple[Variable, ...]) -> "Layout":
        vr: dict[str, int] = {}
        slot: dict[str, int] = {}
        counts: dict[str, int] = {}
        offset = 0
        for t in _TYPES:
            # arrays stay contiguous: order by first appearance of the base name, then index
            of_type = [v for v in variables if v.type == t]
            for k, v in enumerate(of_type):
                slot[v.name] = k
                vr[v.name] = offset + k
            counts[t] = len(of_type)
            offset += len(of_type)
        for v in variables:
            if not _C_IDENT.fullmatch(v.base):
                raise ValueError(f"{v.name}: the base name must be a C identifier")
        return cls(tuple(variables), vr, slot, counts)

    def bases(self) -> dict[str, list[Variable]]:
        """Variables grouped by array base, in table order; checks arrays are contiguous."""
        groups: dict[str, list[Variable]] = {}
        for v in self.variables:
            groups.setdefault(v.base, []).append(v)
        for base, group in groups.items():
            slots = [self.slot[v.name] for v in group]
            if slots != list(range(slots[0], slots[0] + len(slots))) or len({v.type for v in group}) > 1:
                raise ValueError(f"array {base} must be consecutive scalars of one type")
        return groups


def _fmt(value, vtype: str) -> str:
    if vtype == "Boolean":
        return "true" if value else "false"
    if vtype == "Integer":
        return str(int(value))
    if vtype == "Real":
        return repr(float(value))
    return str(value)


def model_description_xml(
    name: str,
    description: str,
    layout: Layout,
    guid: str,
    default_step: float = 0.005,
    version: str = "0.1.0",
) -> str:
    """modelDescription.xml of a co-simulation FMU with UnitDefinitions and ModelStructure."""
    variables = layout.variables
    index = {v.name: k + 1 for k, v in enumerate(variables)}
    units = sorted({v.unit for v in variables if v.unit})
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<fmiModelDescription fmiVersion="2.0" modelName={quoteattr(name)} guid={quoteattr(guid)}'
        f" description={quoteattr(description)} generationTool={quoteattr('cranewear ' + version)}"
        ' variableNamingConvention="structured" numberOfEventIndicators="0">',
        f'  <CoSimulation modelIdentifier={quoteattr(name)} needsExecutionTool="false"'
        ' canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false"'
        ' maxOutputDerivativeOrder="0" canRunAsynchronuously="false"'
        ' canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true"'
        ' canGetAndSetFMUstate="false" canSerializeFMUstate="false"'
        ' providesDirectionalDerivative="false"/>',
    ]
    if units:
        lines.append("  <UnitDefinitions>")
        for u in units:
            exps = " ".join(f'{k}="{v}"' for k, v in base_exponents(u).items())
            lines.append(f"    <Unit name={quoteattr(u)}><BaseUnit {exps}/></Unit>")
        lines.append("  </UnitDefinitions>")
    lines.append(f'  <DefaultExperiment startTime="0.0" stepSize="{default_step!r}"/>')
    lines.append("  <ModelVariables>")
    for v in variables:
        attrs = (
            f"name={quoteattr(v.name)} valueReference=\"{layout.vr[v.name]}\""
            f' causality="{v.causality}" variability="{v.variability}"'
        )
        if v.causality == "parameter":
            attrs += ' initial="exact"'
        elif v.causality == "output":
            attrs += ' initial="calculated"'
        if v.description:
            attrs += f" description={quoteattr(v.description)}"
        inner = []
        if v.type == "Real" and v.unit:
            inner.append(f"unit={quoteattr(v.unit)}")
        if v.start is not None:
            inner.append(f"start={quoteattr(_fmt(v.start, v.type))}")
        lines.append(f"    <ScalarVariable {attrs}>")
        lines.append(f"      <{v.type} {' '.join(inner)}/>" if inner else f"      <{v.type}/>")
        lines.append("    </ScalarVariable>")
    lines.append("  </ModelVariables>")
    lines.append("  <ModelStructure>")
    outputs = [v for v in variables if v.causality == "output"]
    inputs = {v.name for v in variables if v.causality == "input"}
    if outputs:
        lines.append("    <Outputs>")
        for v in outputs:
            dep = ""
            if v.depends_on is not None:
                unknown = set(v.depends_on) - inputs
                if unknown:
                    raise ValueError(f"{v.name}: depends on {sorted(unknown)}, which are not inputs")
                dep = f' dependencies="{" ".join(str(index[d]) for d in v.depends_on)}"'
            lines.append(f'      <Unknown index="{index[v.name]}"{dep}/>')
        lines.append("    </Outputs>")
        lines.append("    <InitialUnknowns>")
        for v in outputs:
            lines.append(f'      <Unknown index="{index[v.name]}"/>')
        lines.append("    </InitialUnknowns>")
    lines.append("  </ModelStructure>")
    lines.append("</fmiModelDescription>")
    return "\n".join(lines) + "\n"


def _c_string(s: str) -> str:
    return json.dumps(s)  # a JSON string literal is a valid C string literal for ASCII text


def vars_header(name: str, layout: Layout, guid: str, extra: str = "") -> str:
    """cw_vars.h: slot macros for the model, tables of start values for the wrapper."""
    n = layout.counts
    out = [
        f"/* generated by cranewear fmus.model_description for {name}: do not edit */",
        "#ifndef CW_VARS_H",
        "#define CW_VARS_H",
        f"#define CW_MODEL_IDENTIFIER {_c_string(name)}",
        f"#define CW_GUID {_c_string(guid)}",
        f"#define CW_NR {n['Real']}",
        f"#define CW_NI {n['Integer']}",
        f"#define CW_NB {n['Boolean']}",
        f"#define CW_NS {n['String']}",
    ]
    prefix = {"Real": "R", "Integer": "I", "Boolean": "B", "String": "S"}
    for base, group in layout.bases().items():
        first = group[0]
        out.append(f"#define CW_{prefix[first.type]}_{base} {layout.slot[first.name]}")
        out.append(f"#define CW_N_{base} {len(group)}")
        out.append(f"#define CW_VR_{base} {layout.vr[first.name]}u")
    out.append("#ifdef CW_WRAPPER")
    by_type = {t: [v for v in layout.variables if v.type == t] for t in _TYPES}
    ordered = sorted(layout.variables, key=lambda v: layout.vr[v.name])

    def c_array(ctype: str, cname: str, values: list[str]) -> str:
        body = ", ".join(values) if values else "0"
        return f"static const {ctype} {cname}[] = {{{body}}};"

    out.append(c_array("double", "cw_start_r", [repr(float(v.start or 0.0)) for v in by_type["Real"]]))
    out.append(c_array("int", "cw_start_i", [str(int(v.start or 0)) for v in by_type["Integer"]]))
    out.append(c_array("int", "cw_start_b", ["1" if v.start else "0" for v in by_type["Boolean"]]))
    strings = [_c_string(str(v.start or "")) for v in by_type["String"]]
    out.append(f"static const char *const cw_start_s[] = {{{', '.join(strings) if strings else '0'}}};")
    out.append(c_array("unsigned char", "cw_causality", [str(_CAUSALITY_CODE[v.causality]) for v in ordered]))
    out.append("#endif")
    if extra:
        out.append(extra)
    out.append("#endif")
    return "\n".join(out) + "\n"


def content_guid(*parts: bytes | str) -> str:
    """A GUID derived from the FMU's content (sha256), formatted as FMI tools expect."""
    h = hashlib.sha256()
    for p in parts:
        h.update(p.encode() if isinstance(p, str) else p)
        h.update(b"\0")
    d = h.hexdigest()
    return "{" + f"{d[:8]}-{d[8:12]}-{d[12:16]}-{d[16:20]}-{d[20:32]}" + "}"
