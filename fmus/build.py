"""Build the project's FMUs: FMI 2.0 Co-Simulation, linux64 binary, compiled with gcc.

``build_fmu(name_or_spec, out_dir)`` writes ``<out_dir>/<name>.fmu`` and returns its path.
The GUID hashes the model description, the generated headers, every C source and the compiler
flags, so an unchanged FMU is not rebuilt and two builds give the same GUID.
"""

from __future__ import annotations

import dataclasses
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from components.variables import Variable

from .model_description import Layout, content_guid, model_description_xml, vars_header
from .registry import FMUS, CasadiSpec, NativeSpec, spec as lookup

C_DIR = Path(__file__).resolve().parent / "c"
DEFAULT_OUT = Path(__file__).resolve().parent / "build"
CFLAGS = ("-std=gnu99", "-O2", "-fPIC", "-shared", "-fvisibility=hidden", "-Wall", "-Wno-unused-function")
_EPOCH = (1980, 1, 1, 0, 0, 0)


class BuildError(RuntimeError):
    """An FMU could not be generated or compiled."""


def fmi_include_dir() -> Path:
    import fmpy

    return Path(fmpy.__file__).resolve().parent / "c-code"


def _casadi_parts(model, build_dir: Path) -> tuple[tuple[Variable, ...], list[Path], str]:
    """Generate C for a CasadiModel; return its table (with feedthrough from the Jacobian
    sparsity), the sources to compile and the host's part of cw_vars.h."""
    import casadi as ca

    variables = tuple(model.variables)
    params = [v for v in variables if v.causality == "parameter"]
    inputs = [v for v in variables if v.causality == "input"]
    outputs = [v for v in variables if v.causality == "output"]
    if any(v.type != "Real" for v in variables):
        raise BuildError(f"{model.name}: a CasADi model has Real variables only")

    # direct feedthrough of the outputs, from the structural sparsity of d output / d u
    jac = model.output.sparsity_jac(1, 0)
    rows, cols = jac.get_triplet()
    deps: dict[int, set[int]] = {}
    for r, c in zip(rows, cols):
        deps.setdefault(r, set()).add(c)
    outputs_with_deps = {
        v.name: dataclasses.replace(v, depends_on=tuple(inputs[c].name for c in sorted(deps.get(k, ()))))
        for k, v in enumerate(outputs)
    }
    variables = tuple(outputs_with_deps.get(v.name, v) for v in variables)

    gen = ca.CodeGenerator("casadi_generated.c", {"with_header": True, "casadi_real": "double"})
    for cname, f in (("ca_check", model.check), ("ca_init", model.init), ("ca_step", model.step), ("ca_output", model.output)):
        args = f.mx_in()
        g = ca.Function(cname, args, f.call(args))
        try:
            g = g.expand()
        except RuntimeError:
            pass
        gen.add(g)
    gen.generate(str(build_dir) + "/")

    layout = Layout.of(variables)
    nx = int(model.init.size1_out(0) * model.init.size2_out(0))
    messages = list(model.check_messages)

    def arr(ctype: str, cname: str, items: list[str]) -> str:
        return f"static const {ctype} {cname}[] = {{{', '.join(items) if items else '0'}}};"

    import json

    extra = "\n".join(
        [
            "#ifdef CW_CASADI_HOST",
            f"#define CW_NP {len(params)}",
            f"#define CW_NU {len(inputs)}",
            f"#define CW_NY {len(outputs)}",
            f"#define CW_NX {nx}",
            f"#define CW_MAX_STEP {float(model.max_step or 0.0)!r}",
            f"#define CW_NCHECK {len(messages)}",
            arr("int", "cw_p_slot", [str(layout.slot[v.name]) for v in params]),
            arr("int", "cw_u_slot", [str(layout.slot[v.name]) for v in inputs]),
            arr("int", "cw_y_slot", [str(layout.slot[v.name]) for v in outputs]),
            arr("char *const", "cw_u_name", [json.dumps(v.name) for v in inputs]),
            arr("char *const", "cw_y_name", [json.dumps(v.name) for v in outputs]),
            arr("char *const", "cw_check_messages", [json.dumps(m) for m in messages]),
            "#endif",
        ]
    )
    sources = [C_DIR / "casadi_model.c", build_dir / "casadi_generated.c"]
    return variables, sources, extra


def build_fmu(which: str | NativeSpec | CasadiSpec, out_dir: str | Path | None = None, force: bool = False) -> Path:
    """Build one FMU into ``out_dir`` (default ``fmus/build``); skip it when up to date."""
    sp = lookup(which) if isinstance(which, str) else which
    out_dir = Path(out_dir) if out_dir is not None else DEFAULT_OUT
    out_dir.mkdir(parents=True, exist_ok=True)
    fmu_path = out_dir / f"{sp.name}.fmu"
    # a private folder per build: parallel test processes may build the same FMU at once
    build_dir = Path(tempfile.mkdtemp(prefix=f".{sp.name}-", dir=out_dir))
    try:
        return _build_in(sp, out_dir, fmu_path, build_dir, force)
    finally:
        shutil.rmtree(build_dir, ignore_errors=True)


def _build_in(sp, out_dir: Path, fmu_path: Path, build_dir: Path, force: bool) -> Path:

    if isinstance(sp, CasadiSpec):
        variables, model_sources, extra = _casadi_parts(sp.model(), build_dir)
        defines = ["-DCW_CASADI_HOST"]
    else:
        variables, model_sources = tuple(sp.variables()), sp.source_paths()
        extra = "\n".join(f"#define CW_CONST_{name} {float(value)!r}" for name, value in sp.constants().items())
        defines = []
    for src in model_sources:
        if not src.exists():
            raise BuildError(f"{sp.name}: source {src} is missing")
    layout = Layout.of(variables)

    sources = [C_DIR / "fmi2_cosim.c", *model_sources]
    headers = sorted(C_DIR.glob("*.h")) + sorted(p for s in model_sources for p in s.parent.glob("*.h"))
    description = sp.description
    xml_no_guid = model_description_xml(sp.name, description, layout, "", sp.default_step)
    header_no_guid = vars_header(sp.name, layout, "", extra)
    guid = content_guid(
        xml_no_guid,
        header_no_guid,
        *(p.read_bytes() for p in sources),
        *(p.read_bytes() for p in dict.fromkeys(headers)),
        " ".join(CFLAGS + tuple(defines)),
    )
    if not force and fmu_path.exists() and _guid_of(fmu_path) == guid:
        return fmu_path

    (build_dir / "cw_vars.h").write_text(vars_header(sp.name, layout, guid, extra))
    xml = model_description_xml(sp.name, description, layout, guid, sp.default_step)
    binary = build_dir / f"{sp.name}.so"
    include = [f"-I{d}" for d in dict.fromkeys([build_dir, C_DIR, fmi_include_dir(), *(s.parent for s in model_sources)])]
    cmd = ["gcc", *CFLAGS, *defines, *include, *map(str, sources), "-o", str(binary), "-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise BuildError(f"compiling {sp.name} failed:\n{' '.join(cmd)}\n{proc.stderr}")

    tmp = build_dir / f"{sp.name}.fmu" 
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
        for arcname, data in (
            ("modelDescription.xml", xml.encode()),
            (f"binaries/linux64/{sp.name}.so", binary.read_bytes()),
        ):
            info = zipfile.ZipInfo(arcname, date_time=_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, data)
    tmp.replace(fmu_path)
    return fmu_path


def _guid_of(fmu_path: Path) -> str | None:
    import re

    try:
        with zipfile.ZipFile(fmu_path) as zf:
            head = zf.read("modelDescription.xml")[:4000].decode()
    except (OSError, KeyError, zipfile.BadZipFile):
        return None
    m = re.search(r'guid="([^"]+)"', head)
    return m.group(1) if m else None


def build_all(out_dir: str | Path | None = None, names: list[str] | None = None, force: bool = False) -> list[Path]:
    """Build every FMU of the registry (or the named ones)."""
    return [build_fmu(n, out_dir, force) for n in (names or list(FMUS))]


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="python -m fmus.build", description=__doc__)
    ap.add_argument("names", nargs="*", help=f"FMUs to build (default all: {', '.join(FMUS)})")
    ap.add_argument("--out", default=None, help="output folder (default fmus/build)")
    ap.add_argument("--force", action="store_true")
    a = ap.parse_args(argv)
    for p in build_all(a.out, a.names or None, a.force):
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
