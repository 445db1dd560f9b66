"""One table of FMU variables per component: the single source of the FMU interface.

Each component module declares ``VARIABLES``, a tuple of :class:`Variable`, next to the physics
it describes (after PythonFMU's ``register_variable``).  ``fmus`` turns a table into
modelDescription.xml, the C slot header and the orchestrator's name lookup; nothing here
imports FMI tooling.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Sequence

Causality = Literal["parameter", "input", "output", "local"]
VarType = Literal["Real", "Integer", "Boolean", "String"]

#: Points of the transverse wheel profile handed between contact and wear FMUs (y_k, k = 0..M-1,
#: evenly spaced over the tread width; 1 mm apart on the default 60 mm tread).
TREAD_POINTS = 61
#: Largest number of separate contact patches of one wheel (separate interpenetration regions of
#: the worn tread and the rail head, e.g. a two-point contact on a grooved tread).
MAX_PATCHES = 3
#: Largest number of lateral strips per patch (the contact FMU's n_strips <= this).
STRIPS_PER_PATCH = 16
#: Strip slots the contact FMU publishes: STRIPS_PER_PATCH for each of MAX_PATCHES patches, patch
#: i in slots i * STRIPS_PER_PATCH .. (i+1) * STRIPS_PER_PATCH - 1 (unused slots are all zero).
MAX_STRIPS = MAX_PATCHES * STRIPS_PER_PATCH
#: An event time (a motion phase start, the end of the wear's warm-up) this close to a
#: communication point, as a fraction of the step that reaches the point, counts as that point:
#: an event computed one rounding unit off the grid, or a master's time one rounding unit off
#: it (accumulated t += H, integer nanoseconds), gives the same decision.  Far above the drift
#: of t += H over 1e6 steps (below 1e-8 of a step), far below anything the FMUs resolve.
EVENT_TOLERANCE = 1e-6


@dataclass(frozen=True)
class Variable:
    """One scalar FMU variable; arrays are consecutive scalars named ``base[i]``."""

    name: str
    causality: Causality
    type: VarType = "Real"
    unit: str = ""
    start: float | int | bool | str | None = None
    description: str = ""
    #: Names of the inputs this output depends on directly (direct feedthrough at a
    #: communication point).  ``None`` means: all inputs (the FMI default, conservative).
    depends_on: tuple[str, ...] | None = None

    @property
    def base(self) -> str:
        """Array base name (``wheel_dr`` for ``wheel_dr[3]``), or the name itself."""
        return self.name.split("[", 1)[0]

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "fixed"
        return "continuous" if self.type == "Real" else "discrete"


def array(base: str, n: int, causality: Causality, **kw) -> tuple[Variable, ...]:
    """``n`` scalars ``base[0] .. base[n-1]`` sharing type, unit and description."""
    return tuple(Variable(f"{base}[{i}]", causality, **kw) for i in range(n))


def table(*items: Variable | Sequence[Variable]) -> tuple[Variable, ...]:
    """Flatten scalars and arrays into one table and reject duplicate names."""
    out: list[Variable] = []
    for item in items:
        out.extend([item] if isinstance(item, Variable) else item)
    names = [v.name for v in out]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise ValueError(f"duplicate variable names: {sorted(dup)}")
    for v in out:
        if v.causality in ("parameter", "input") and v.start is None:
            raise ValueError(f"{v.name}: {v.causality} needs a start value")
        if v.causality == "output" and v.start is not None:
            raise ValueError(f"{v.name}: outputs are calculated and take no start value")
    return tuple(out)


def start_values(variables: Sequence[Variable]) -> dict[str, float | int | bool | str]:
    """Start values of the scalar parameters of a table (arrays left out): the defaults that the
    Python models and the study file take from the FMU interface, so that each is written once."""
    return {v.name: v.start for v in variables if v.causality == "parameter" and "[" not in v.name}
