"""SSP 1.0 in and out: a system as a System Structure Package, and an .ssp back as a system.

The archive (Modelica Association, "System Structure and Parameterization" 1.0, 2019):
``SystemStructure.ssd`` (section 5) names each instance as a Component whose source is its FMU
under ``resources/``, with the connected inputs and the connected or recorded outputs as
Connectors, and the Connections; the parameters are one parameter set
``resources/parameters.ssv`` (section 6) bound to the system, each named ``instance.variable``;
the start and stop time are the DefaultExperiment.  What SSP 1.0 has no element for (the
communication step, the scheme, the recorded signals) travels in an annotation of type
``org.cranewear.master`` on the DefaultExperiment, which other tools ignore.

Reading takes flat systems of FMU components (no nested systems, no connections to the
system's own connectors, no transformations), parameter sets bound to the system or to a
component (inline or as .ssv files in the archive), and the annotation if present.  A source
that resolves outside the extracted archive is refused, and so is an archive with a member
that would be extracted elsewhere than its name says.  Every problem is reported at once,
before anything runs.
"""

from __future__ import annotations

import atexit
import hashlib
import math
import os
import shutil
import stat
import tempfile
import zipfile
from pathlib import Path, PureWindowsPath
from xml.etree import ElementTree as ET

from .errors import ConfigError
from .files import scratch
from .system import System, load_system

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
CW = "https://github.com/cranewear/ssp-annotation"
ANNOTATION = "org.cranewear.master"
NS = {"ssd": SSD, "ssc": SSC, "ssv": SSV, "cw": CW}
PARAMETERS = "resources/parameters.ssv"

for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)

#: SSP 1.0 connector / parameter type of each master type (FMI 3 types map onto these)
_SSP_TYPE = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "String": "String"}


def _q(ns: str, tag: str) -> str:
    return f"{{{NS[ns]}}}{tag}"


def _text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def export_ssp(system: System | dict, out: str | Path, base_dir: str | Path | None = None, name: str = "system") -> Path:
    """Write ``system`` (validated first) as an SSP 1.0 archive at ``out``; returns its path.

    Refused, with every problem listed and nothing written: array parameters or signals (SSP
    1.0 has no arrays) and types SSP 1.0 cannot carry."""
    system = system if isinstance(system, System) else load_system(system, base_dir)
    spec = system.spec
    problems: list[str] = []
    connected_in = {c.dst for c in spec.connections}
    shown_out = {c.src for c in spec.connections} | set(spec.record.signals)
    sources: dict[Path, str] = {}
    for inst in spec.instances:
        path = system.fmus[inst].path.resolve()
        if path not in sources:
            stem, n = path.stem, sum(p.stem == path.stem for p in sources)
            sources[path] = f"resources/{stem}{f'_{n}' if n else ''}.fmu"

    root = ET.Element(_q("ssd", "SystemStructureDescription"), {"version": "1.0", "name": name})
    sys_el = ET.SubElement(root, _q("ssd", "System"), {"name": name})
    ET.SubElement(ET.SubElement(sys_el, _q("ssd", "ParameterBindings")), _q("ssd", "ParameterBinding"), {"source": PARAMETERS})
    elements = ET.SubElement(sys_el, _q("ssd", "Elements"))
    pset = ET.Element(_q("ssv", "ParameterSet"), {"version": "1.0", "name": "parameters"})
    params_el = ET.SubElement(pset, _q("ssv", "Parameters"))
    for inst, ispec in spec.instances.items():
        info = system.fmus[inst]
        comp = ET.SubElement(elements, _q("ssd", "Component"),
                             {"name": inst, "source": sources[info.path.resolve()], "type": "application/x-fmu-sharedlibrary"})
        connectors = ET.SubElement(comp, _q("ssd", "Connectors"))
        for vname, v in info.variables.items():
            ref = f"{inst}.{vname}"
            kind = "input" if ref in connected_in else "output" if ref in shown_out else None
            if kind is None:
                continue
            if v.shape or v.type not in _SSP_TYPE:
                problems.append(f"{ref}: {v.describe() if v.shape else v.type} cannot be an SSP 1.0 connector")
                continue
            c = ET.SubElement(connectors, _q("ssd", "Connector"), {"name": vname, "kind": kind})
            ET.SubElement(c, _q("ssc", _SSP_TYPE[v.type]))
        if not len(connectors):
            comp.remove(connectors)
        for pname, value in ispec.parameters.items():
            v = info.variables[pname]
            if v.shape or v.type not in _SSP_TYPE:
                problems.append(f"instances.{inst}.parameters.{pname}: {v.describe() if v.shape else v.type} "
                                "has no SSP 1.0 parameter type")
                continue
            p = ET.SubElement(params_el, _q("ssv", "Parameter"), {"name": f"{inst}.{pname}"})
            ET.SubElement(p, _q("ssv", _SSP_TYPE[v.type]), {"value": _text(value)})
    connections = ET.SubElement(sys_el, _q("ssd", "Connections"))
    for c in spec.connections:
        (si, sv), (di, dv) = c.src.split(".", 1), c.dst.split(".", 1)
        ET.SubElement(connections, _q("ssd", "Connection"),
                      {"startElement": si, "startConnector": sv, "endElement": di, "endConnector": dv})
    if not len(connections):
        sys_el.remove(connections)
    experiment = ET.SubElement(root, _q("ssd", "DefaultExperiment"),
                               {"startTime": _text(float(spec.start)), "stopTime": _text(float(spec.stop))})
    note = ET.SubElement(ET.SubElement(experiment, _q("ssd", "Annotations")), _q("ssc", "Annotation"), {"type": ANNOTATION})
    master = ET.SubElement(note, _q("cw", "Master"), {
        "stepSize": _text(float(spec.step)), "scheme": spec.scheme, "recordEvery": str(spec.record.every),
        "initTolerance": _text(float(spec.init_tolerance)), "initPasses": str(spec.init_passes)})
    for ref in spec.record.signals:
        ET.SubElement(master, _q("cw", "Record"), {"signal": ref})
    if problems:
        raise ConfigError(problems, source=f"export to {out}")

    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".ssp", dir=out.parent)
    os.close(fd)
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", _xml(root))
            z.writestr(PARAMETERS, _xml(pset))
            for path, arcname in sources.items():
                z.write(path, arcname)
        os.replace(tmp, out)  # never a half-written archive at ``out``
    except BaseException:
        os.unlink(tmp)
        raise
    return out


def _xml(element: ET.Element) -> bytes:
    ET.indent(element)
    return ET.tostring(element, encoding="UTF-8", xml_declaration=True)


# ---- reading ---------------------------------------------------------------------------------

_UNPACKED: dict[str, Path] = {}  # archive digest -> this process's scratch folder of its content


def _unpacked(path: Path) -> Path:
    """The archive extracted once per content and process (instances of one .ssp share the
    folder) into a scratch folder, removed by ``remove_unpacked`` at exit (a killed process's by
    the next run: files.remove_stale_scratch)."""
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    if digest not in _UNPACKED:
        if not _UNPACKED:
            atexit.register(remove_unpacked)
        folder = scratch("ssp")
        try:
            with zipfile.ZipFile(path) as z:
                problems = _unsafe_members(z, f"{path.name}:")
                if problems:
                    raise ConfigError(problems, source=str(path))
                z.extractall(folder)
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
        _UNPACKED[digest] = folder
    return _UNPACKED[digest]


def _unsafe_members(z: zipfile.ZipFile, where: str) -> list[str]:
    """The members that zipfile would not extract as named: a name with ``..`` or an absolute one
    (a zip slip; zipfile drops those parts without a word), a symbolic link (written as a file
    holding its target)."""
    problems = []
    for member in z.infolist():
        name = PureWindowsPath(member.filename)  # either separator, a drive: as any unzip tool reads it
        if name.anchor or ".." in name.parts:
            problems.append(f"{where} member {member.filename!r} names a place outside the archive")
        elif stat.S_ISLNK(member.external_attr >> 16):
            problems.append(f"{where} member {member.filename!r} is a symbolic link")
    return problems


def _outside(folder: Path, source: str) -> bool:
    """Whether ``source`` resolves outside the extracted archive ``folder`` (``..``, an absolute
    path, a link out of it)."""
    return not (folder / source).resolve().is_relative_to(folder.resolve())


def remove_unpacked() -> None:
    """Remove the archives this process extracted."""
    while _UNPACKED:
        shutil.rmtree(_UNPACKED.popitem()[1], ignore_errors=True)


def _value(el: ET.Element, where: str, problems: list[str]):
    kind = el.tag.split("}")[-1]
    raw = el.get("value")
    try:
        if kind == "Real":
            return float(raw)
        if kind == "Integer":
            return int(raw)
        if kind == "Boolean":
            if raw not in ("true", "false", "1", "0"):
                raise ValueError(raw)
            return raw in ("true", "1")
        if kind == "String":
            return raw or ""
    except (TypeError, ValueError):
        problems.append(f"{where}: {kind} value {raw!r} cannot be read")
        return None
    problems.append(f"{where}: {kind} parameters are not supported")
    return None


def _parameter_sets(binding: ET.Element, folder: Path, where: str, problems: list[str]) -> list[ET.Element]:
    source = binding.get("source")
    if source is None:
        return binding.findall("ssd:ParameterValues/ssv:ParameterSet", NS)
    file = folder / source
    if _outside(folder, source):
        problems.append(f"{where}: parameter source {source!r} lies outside the archive")
        return []
    if not file.is_file():
        problems.append(f"{where}: parameter source {source!r} is not in the archive")
        return []
    try:
        root = ET.parse(file).getroot()
    except ET.ParseError as e:
        problems.append(f"{where}: parameter source {source!r} is not well-formed XML ({e})")
        return []
    if root.tag != _q("ssv", "ParameterSet"):  # its parameters would be ignored without a word
        problems.append(f"{where}: parameter source {source!r} is no SSV ParameterSet (its root is {root.tag.split('}')[-1]})")
        return []
    return [root]


def _number(el: ET.Element, attr: str, kind: type, where: str, problems: list[str]):
    """The attribute ``attr`` of ``el`` as a finite ``kind`` (float or int); None when absent or
    not one (a problem)."""
    raw = el.get(attr)
    if not raw:
        return None
    try:
        value = kind(raw)
    except ValueError:
        value = None
    if value is None or not math.isfinite(value):
        problems.append(f"{where} {el.tag.split('}')[-1]} {attr}: {raw!r} is not a finite number")
        return None
    return value


def read_ssp(path: str | Path) -> dict:
    """The system description (as for ``load_system``) of an SSP 1.0 archive."""
    path = Path(path)
    problems: list[str] = []
    where = f"{path.name}:"
    try:
        folder = _unpacked(path)
        root = ET.parse(folder / "SystemStructure.ssd").getroot()
    except (OSError, zipfile.BadZipFile, ET.ParseError, KeyError) as e:
        raise ConfigError([f"{path}: not a readable SSP archive: {e}"]) from e
    system = root.find("ssd:System", NS)
    if system is None:
        raise ConfigError([f"{where} SystemStructure.ssd has no System"])
    raw: dict = {"instances": {}, "connections": []}
    if system.find("ssd:Elements/ssd:System", NS) is not None:
        problems.append(f"{where} nested systems are not supported (a flat system of components only)")
    for comp in system.findall("ssd:Elements/ssd:Component", NS):
        name, source = comp.get("name"), comp.get("source", "")
        if comp.get("type", "application/x-fmu-sharedlibrary") != "application/x-fmu-sharedlibrary":
            problems.append(f"{where} component {name!r}: type {comp.get('type')!r} is not an FMU")
            continue
        fmu = folder / source
        if _outside(folder, source):
            problems.append(f"{where} component {name!r}: source {source!r} lies outside the archive")
        elif not fmu.is_file():
            problems.append(f"{where} component {name!r}: source {source!r} is not in the archive")
        raw["instances"][name] = {"fmu": str(fmu), "parameters": {}}
    for owner, prefix_owner in [(system, "")] + [(c, c.get("name")) for c in system.findall("ssd:Elements/ssd:Component", NS)]:
        for b in owner.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
            place = f"{where} parameter binding of {prefix_owner or 'the system'}"
            strip = b.get("prefix", "")
            for pset in _parameter_sets(b, folder, place, problems):
                for p in pset.findall("ssv:Parameters/ssv:Parameter", NS):
                    pname = p.get("name", "")
                    if strip and pname.startswith(strip):
                        pname = pname[len(strip):]
                    full = f"{prefix_owner}.{pname}" if prefix_owner else pname
                    inst, dot, var = full.partition(".")
                    if not dot or inst not in raw["instances"]:
                        problems.append(f"{place}: parameter {p.get('name')!r} names no component")
                        continue
                    typed = [e for e in p if e.tag.startswith(f"{{{SSV}}}")]
                    value = _value(typed[0], f"{place}: {full}", problems) if typed else None
                    if value is not None:
                        raw["instances"][inst]["parameters"][var] = value
    for k, c in enumerate(system.findall("ssd:Connections/ssd:Connection", NS)):
        if c.get("startElement") is None or c.get("endElement") is None:
            problems.append(f"{where} connection {k}: connections to the system's own connectors are not supported")
            continue
        if len(c.findall("ssc:LinearTransformation", NS) + c.findall("ssd:LinearTransformation", NS)):
            problems.append(f"{where} connection {k}: transformations are not supported")
            continue
        raw["connections"].append({"src": f"{c.get('startElement')}.{c.get('startConnector')}",
                                   "dst": f"{c.get('endElement')}.{c.get('endConnector')}"})
    experiment = root.find("ssd:DefaultExperiment", NS)
    if experiment is not None:
        master = experiment.find(f"ssd:Annotations/ssc:Annotation[@type='{ANNOTATION}']/cw:Master", NS)
        numbers = [(experiment, "startTime", "start", float), (experiment, "stopTime", "stop", float)]
        if master is not None:
            numbers += [(master, "stepSize", "step", float), (master, "initTolerance", "init_tolerance", float),
                        (master, "initPasses", "init_passes", int)]
            if master.get("scheme"):
                raw["scheme"] = master.get("scheme")
            every = _number(master, "recordEvery", int, where, problems)
            raw["record"] = {"signals": [r.get("signal") for r in master.findall("cw:Record", NS)],
                             "every": 1 if every is None else every}
        for el, attr, key, kind in numbers:
            value = _number(el, attr, kind, where, problems)
            if value is not None:
                raw[key] = value
    if problems:
        raise ConfigError(problems, source=str(path))
    return raw


def read_system_file(path: str | Path) -> tuple[dict, Path]:
    """The system description in a .toml, .json or .ssp (SSP 1.0) file, and the folder its
    relative FMU paths start from."""
    path = Path(path)
    if not path.is_file():
        raise ConfigError([f"{path}: no such file"])
    suffix = path.suffix.lower()
    try:
        if suffix == ".ssp":
            return read_ssp(path), path.parent
        if suffix == ".toml":
            import tomllib

            return tomllib.loads(path.read_text()), path.parent
        if suffix == ".json":
            import json

            raw = json.loads(path.read_text())
            if not isinstance(raw, dict):
                raise ConfigError([f"{path}: a system file holds one JSON object (instances, connections, step, "
                                   f"stop, ...), not {'an array' if isinstance(raw, list) else 'a single value'}"])
            return raw, path.parent
    except (ValueError, UnicodeDecodeError) as e:  # tomllib and json errors are ValueErrors
        if isinstance(e, ConfigError):
            raise
        raise ConfigError([f"{path}: cannot read it: {e}"]) from e
    raise ConfigError([f"{path}: a system file is .toml, .json or .ssp, not {suffix or 'without suffix'}"])
