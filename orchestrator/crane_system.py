"""The co-simulated system of DESIGN 2.1: six instances of four FMUs and their wiring.

::

    motion --(x_ref, v_ref, a_ref, z_ref, vz_ref, az_ref, m_payload)--> crane
    crane --(per wheel: N, V, omega, dy, yaw, eta)--> contact_front, contact_rear
    contact_w --(the local creep law: Fx_c, Fy_c, Mz, dFx_dxi, dFx_deta, dFy_dxi, dFy_deta,
                 F_max, r_roll, xi, eta_c)--> crane      (the one delayed feedback)
    contact_w --(per patch: patch_N, patch_yc, patch_a, patch_b, patch_p0, patch_v_slide;
                 per strip slot: strip_y, strip_w, strip_work, strip_p, strip_vs; gross_slip)--> wear_w
    crane --(s_roll_w, V_w)--> wear_w

Extra wear instances (``wear_<w>_<tag>``) may listen to the same contact, for example the other
wear method of the paper's Table 1, at no cost to the dynamics.
"""

from __future__ import annotations

from components.crane import CONTACT_LAW
from components.variables import MAX_PATCHES, MAX_STRIPS

WHEELS = ("front", "rear")
MOTION_TO_CRANE = ("x_ref", "v_ref", "a_ref", "z_ref", "vz_ref", "az_ref", "m_payload")
CRANE_TO_CONTACT = ("N", "V", "omega", "dy", "yaw", "eta")
#: (contact output, crane input base): the crane's input is ``<base>_<wheel>`` (components.crane).
CONTACT_TO_CRANE = tuple((output, base) for output, base, _, _, _ in CONTACT_LAW)
#: Per contact patch (MAX_PATCHES slots) and per strip (MAX_STRIPS slots), same names on both sides.
PATCH_ARRAYS = ("patch_N", "patch_yc", "patch_a", "patch_b", "patch_p0", "patch_v_slide")
STRIP_ARRAYS = ("strip_y", "strip_w", "strip_work", "strip_p", "strip_vs")
#: Scalars of the contact the wear FMU counts with (gross_slip: a Boolean, carried by the native loop).
CONTACT_TO_WEAR = ("gross_slip",)
CRANE_TO_WEAR = ("s_roll", "V")


def _c(src: str, dst: str) -> dict:
    return {"src": src, "dst": dst}


def wear_connections(wheel: str, contact: str, wear: str) -> list[dict]:
    out = [_c(f"{contact}.{a}[{i}]", f"{wear}.{a}[{i}]") for a in PATCH_ARRAYS for i in range(MAX_PATCHES)]
    out += [_c(f"{contact}.{a}[{j}]", f"{wear}.{a}[{j}]") for a in STRIP_ARRAYS for j in range(MAX_STRIPS)]
    out += [_c(f"{contact}.{v}", f"{wear}.{v}") for v in CONTACT_TO_WEAR]
    out += [_c(f"crane.{v}_{wheel}", f"{wear}.{v}") for v in CRANE_TO_WEAR]
    return out


def crane_system(
    motion: dict,
    crane: dict,
    contact: dict[str, dict],
    wear: dict[str, dict],
    stop: float,
    step: float = 0.005,
    scheme: str = "gauss-seidel",
    extra_wear: dict[str, dict] | None = None,
    record: list[str] | None = None,
    every: int = 1,
    fmu_dir: str | None = None,
) -> dict:
    """A system description (orchestrator.engine.system) of the crane co-simulation.

    ``contact`` and ``wear`` map a wheel name to that instance's parameters; ``extra_wear`` maps
    an instance name ``wear_<wheel>_<tag>`` to its parameters.
    """
    def fmu(name: str) -> str:
        return f"{fmu_dir}/{name}.fmu" if fmu_dir else name

    instances = {"motion": {"fmu": fmu("motion"), "parameters": motion}, "crane": {"fmu": fmu("crane"), "parameters": crane}}
    connections = [_c(f"motion.{v}", f"crane.{v}") for v in MOTION_TO_CRANE]
    for w in WHEELS:
        instances[f"contact_{w}"] = {"fmu": fmu("contact"), "parameters": contact[w]}
        connections += [_c(f"crane.{v}_{w}", f"contact_{w}.{v}") for v in CRANE_TO_CONTACT]
        connections += [_c(f"contact_{w}.{v}", f"crane.{base}_{w}") for v, base in CONTACT_TO_CRANE]
    for w in WHEELS:
        instances[f"wear_{w}"] = {"fmu": fmu("wear"), "parameters": wear[w]}
        connections += wear_connections(w, f"contact_{w}", f"wear_{w}")
    for name, params in (extra_wear or {}).items():
        w = name.split("_")[1]
        instances[name] = {"fmu": fmu("wear"), "parameters": params}
        connections += wear_connections(w, f"contact_{w}", name)
    return {
        "instances": instances,
        "connections": connections,
        "step": step,
        "stop": stop,
        "scheme": scheme,
        "record": {"signals": list(record or []), "every": every},
    }
