"""The FMUs of cranewear: where each one's variable table and C code live.

A native spec names a component module (its ``VARIABLES``) and hand-written C kernels in
``components/native``; a CasADi spec names a factory returning a
``components.casadi_model.CasadiModel`` whose functions CasADi turns into C.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

NATIVE_DIR = Path(__file__).resolve().parent.parent / "components" / "native"


@dataclass(frozen=True)
class NativeSpec:
    """An FMU whose model is hand-written C implementing fmus/c/cw_model.h."""

    name: str
    description: str
    module: str
    sources: tuple[str, ...]
    default_step: float = 0.005

    def variables(self):
        return importlib.import_module(self.module).VARIABLES

    def constants(self) -> dict[str, float]:
        """The module's ``C_CONSTANTS``: physics constants the C kernel reads as ``CW_CONST_<name>``
        from cw_vars.h, so that Python and C share one value."""
        return dict(getattr(importlib.import_module(self.module), "C_CONSTANTS", {}))

    def source_paths(self) -> list[Path]:
        return [Path(s) if Path(s).is_absolute() else NATIVE_DIR / s for s in self.sources]


@dataclass(frozen=True)
class CasadiSpec:
    """An FMU whose model is CasADi functions, compiled to C and hosted by casadi_model.c."""

    name: str
    description: str
    factory: Callable[[], object] | str
    default_step: float = 0.005

    def model(self):
        if isinstance(self.factory, str):
            module, _, attr = self.factory.partition(":")
            return getattr(importlib.import_module(module), attr)()
        return self.factory()


FMUS: dict[str, NativeSpec | CasadiSpec] = {
    "motion": NativeSpec(
        "motion",
        "FEM 9.851 work cycles of a stacker crane: jerk-limited travel and hoist references",
        "components.motion",
        ("motion.c",),
    ),
    "crane": CasadiSpec(
        "crane",
        "Stacker crane multibody dynamics (CasADi DAE): wheel loads, traction demand, lateral motion",
        "components.crane:build_casadi_model",
    ),
    "contact": NativeSpec(
        "contact",
        "Wheel-rail contact: 60E1 rail, worn wheel, Hertz or Kik-Piotrowski patches, Kalker, strip-exact FASTSIM",
        "components.contact",
        ("contact.c", "contact_geometry.c", "kalker.c", "normal_table.c", "normal_contact.c",
         "strip_tangential.c"),
    ),
    "wear": NativeSpec(
        "wear",
        "Archard wear on the wheel tread grid, amplification and worn-profile update",
        "components.wear",
        ("wear.c",),
    ),
}


def spec(name: str) -> NativeSpec | CasadiSpec:
    try:
        return FMUS[name]
    except KeyError:
        raise KeyError(f"unknown FMU {name!r}; known: {', '.join(FMUS)}") from None
