"""One communication step of the contact FMU: geometry table lookup, Hertz, Kalker, FASTSIM and
the inverse creep problem (DESIGN 6).  ``ContactModel.step`` (and ``evaluate``, which does
not advance the warm start) is the oracle of ``components/native/contact.c``'s cw_step (and
cw_outputs).

Choices (documented here once):
- Creepages are normalised by |V|; xi = (V - omega r) / |V| at the primary contact point, so
  Fx_c = -f11 xi in the linear limit for both travel directions.  eta is the crane's lateral
  creepage and already holds the yaw angle; ``yaw`` is not used otherwise (a rimless wheel on a
  straight rail: the yaw's shift of the contact point is negligible).  Spin from the contact
  angle: phi = sign(V) sin(gamma) / r_roll (DESIGN 6.5; Omega_z / |V|).
- Two-point contact: the normal force is shared by the table's load shares; each point has
  its own Hertz patch and FASTSIM solution, with the creepage of its own rolling radius
  (xi_i = sign(V) (1 - r_i/r_1) + xi r_i/r_1); forces, moments and friction power are summed,
  and the inverse problem solves the sum for the demand.  The patch outputs (yc, a, b, p0,
  area, f11, f22) and the strips describe the primary point (largest share).
- N <= 0: no patch, all outputs zero (yc and in_range still from the geometry).
- V = 0 (standstill): the patch with zero creepage; nothing slides; static friction carries the
  demand up to mu N (Fx_c = clipped demand, gross_slip when |Fx| > mu N).
- dy beyond the contact table: in_range = False, the table's end point is used (finite outputs).
- The table's wheel curvature is the equivalent one over the Hertz patch of the reference load
  N_ref (the static wheel load; the table is built once per profile, before N is known), not the
  spline's local value (geometry module docstring; Piotrowski and Kik 2008).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Mapping

import numpy as np

from components.contact import VARIABLES
from components.contact.creep import WarmStart, solve_longitudinal_creepage
from components.contact.fastsim import FastsimResult, fastsim
from components.contact.geometry import ContactPoint, ContactTable, CurvatureWindow
from components.contact.hertz import hertz_patch
from components.contact.kalker import kalker_coefficients
from components.variables import MAX_STRIPS, TREAD_POINTS, start_values

#: The FMU's parameter start values: the defaults of ContactParameters.
_START = start_values(VARIABLES)
#: Load share below which a second contact point is ignored.
MIN_SHARE = 1.0e-9


@dataclass(frozen=True)
class ContactParameters:
    """Parameters of the contact FMU (names and defaults of ``components.contact.VARIABLES``)."""

    R0: float = _START["R0"]
    tread_width: float = _START["tread_width"]
    rail_offset: float = _START["rail_offset"]
    E: float = _START["E"]
    nu: float = _START["nu"]
    mu: float = _START["mu"]
    v_slip_drive: float = _START["v_slip_drive"]
    N_ref: float = _START["N_ref"]
    n_strips: int = _START["n_strips"]
    n_elem: int = _START["n_elem"]
    wheel_dr: tuple[float, ...] = (0.0,) * TREAD_POINTS

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> "ContactParameters":
        """From FMU-style names: ``wheel_dr`` as a sequence or as ``wheel_dr[k]`` entries."""
        known = {f.name for f in fields(cls)}
        kwargs: dict[str, object] = {}
        dr = list(cls.wheel_dr)
        for name, value in values.items():
            if name.startswith("wheel_dr["):
                dr[int(name[len("wheel_dr["):-1])] = float(value)
            elif name == "wheel_dr":
                dr = [float(v) for v in value]
            elif name in known:
                kwargs[name] = value
            else:
                raise ValueError(f"{name}: not a parameter of the contact FMU")
        return cls(**kwargs, wheel_dr=tuple(dr))

    def problems(self) -> list[str]:
        """Every reason these parameters are unusable, each naming the field."""
        out = []
        for name, low in (("R0", 0.0), ("tread_width", 0.0), ("E", 0.0), ("mu", 0.0), ("v_slip_drive", 0.0)):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > low):
                out.append(f"{name}: must be finite and > {low}, got {value!r}")
        if not (math.isfinite(self.N_ref) and self.N_ref >= 0.0):
            out.append(f"N_ref: reference normal force must be finite and >= 0 N, got {self.N_ref!r}")
        if not (math.isfinite(self.nu) and 0.0 <= self.nu <= 0.5):
            out.append(f"nu: Poisson's ratio must lie in [0, 0.5] (Kalker's table), got {self.nu!r}")
        if not (math.isfinite(self.rail_offset) and 0.0 <= self.rail_offset <= self.tread_width):
            out.append(f"rail_offset: must lie on the tread, 0 .. tread_width, got {self.rail_offset!r}")
        if int(self.n_strips) != self.n_strips or not 1 <= self.n_strips <= MAX_STRIPS:
            out.append(f"n_strips: must be an integer in 1..{MAX_STRIPS}, got {self.n_strips!r}")
        if int(self.n_elem) != self.n_elem or self.n_elem < 2:
            out.append(f"n_elem: must be an integer >= 2, got {self.n_elem!r}")
        if len(self.wheel_dr) != TREAD_POINTS:
            out.append(f"wheel_dr: needs {TREAD_POINTS} radius losses, got {len(self.wheel_dr)}")
        else:
            for k, value in enumerate(self.wheel_dr):
                if not (math.isfinite(value) and abs(value) < 0.5 * self.R0):
                    out.append(f"wheel_dr[{k}]: radius loss must be finite and below R0/2, got {value!r}")
                    break
        return out


def output_names() -> list[str]:
    """Names of the FMU outputs in table order."""
    return [v.name for v in VARIABLES if v.causality == "output"]


@dataclass(frozen=True)
class _Patch:
    """Hertz patch and Kalker coefficients of one contact point."""

    point: ContactPoint
    normal_force: float
    a: float
    b: float
    p0: float
    c11: float
    c22: float
    c23: float


class ContactModel:
    """The contact FMU in Python: parameters checked and the contact table built once, then
    ``evaluate`` per communication step."""

    def __init__(self, params: ContactParameters | Mapping[str, object] | None = None, table_nodes: int = 401):
        if params is None:
            params = ContactParameters()
        elif not isinstance(params, ContactParameters):
            params = ContactParameters.from_mapping(params)
        problems = params.problems()
        if problems:
            raise ValueError("contact parameters: " + "; ".join(problems))
        self.params = params
        self.shear_modulus = 0.5 * params.E / (1.0 + params.nu)
        self._warm: WarmStart | None = None
        self.table = ContactTable.build(np.array(params.wheel_dr), params.R0, params.tread_width,
                                        params.rail_offset, n=table_nodes,
                                        window=CurvatureWindow(params.N_ref, params.E, params.nu))

    def _patch(self, point: ContactPoint, normal_force: float) -> _Patch:
        p = self.params
        a, b, p0 = hertz_patch(normal_force, point.A, point.B, p.E, p.nu)
        c11, c22, c23 = kalker_coefficients(a / b, p.nu) if a > 0.0 else (0.0, 0.0, 0.0)
        return _Patch(point, normal_force, a, b, p0, c11, c22, c23)

    def _tangential(self, patches: list[_Patch], xi: float, eta: float, speed: float) -> FastsimResult:
        """FASTSIM on every patch at the primary point's creepage xi, summed (strips: primary)."""
        p = self.params
        r1 = patches[0].point.r_roll
        results = []
        for patch in patches:
            ratio = patch.point.r_roll / r1
            xi_i = math.copysign(1.0, speed) * (1.0 - ratio) + xi * ratio
            phi_i = math.copysign(1.0, speed) * math.sin(patch.point.gamma) / patch.point.r_roll
            results.append(fastsim(patch.a, patch.b, patch.normal_force, p.mu, self.shear_modulus,
                                   patch.c11, patch.c22, patch.c23, xi_i, eta, phi_i, speed,
                                   p.n_strips, p.n_elem))
        if len(results) == 1:
            return results[0]
        first = results[0]
        Fx = sum(r.Fx for r in results)
        Fy = sum(r.Fy for r in results)
        P_fric = sum(r.P_fric for r in results)
        areas = [math.pi * q.a * q.b for q in patches]
        slip = sum(r.slip_fraction * s for r, s in zip(results, areas)) / sum(areas)
        tangential = math.hypot(Fx, Fy)
        return FastsimResult(Fx, Fy, sum(r.Mz for r in results), slip, P_fric,
                             P_fric / tangential if tangential > 0.0 else 0.0,
                             first.strip_y, first.strip_work, first.strip_p, first.strip_vs)

    def evaluate(self, N: float, V: float, dy: float, yaw: float, Fx: float, eta: float) -> dict[str, float]:
        """FMU outputs (name -> value, Booleans as bool) for one set of inputs (DESIGN 3.4), the
        inverse problem warm-started from the last ``step`` (as the FMU's cw_outputs)."""
        return self._evaluate(N, V, dy, yaw, Fx, eta, advance=False)

    def step(self, N: float, V: float, dy: float, yaw: float, Fx: float, eta: float) -> dict[str, float]:
        """``evaluate``, then keep this step's creepage as the next warm start (as cw_step)."""
        return self._evaluate(N, V, dy, yaw, Fx, eta, advance=True)

    def _evaluate(self, N: float, V: float, dy: float, yaw: float, Fx: float, eta: float,
                  advance: bool) -> dict[str, float]:
        for name, value in (("N", N), ("V", V), ("dy", dy), ("yaw", yaw), ("Fx", Fx), ("eta", eta)):
            if not math.isfinite(value):
                raise ValueError(f"{name}: input must be finite, got {value!r}")
        p = self.params
        out = {name: 0.0 for name in output_names()}
        out["gross_slip"] = False
        point = self.table.lookup(dy)
        out["in_range"] = bool(point.in_range)
        out["yc"] = point.yc
        if N <= 0.0:
            return out

        candidates = point.points or (point,)
        primary = max(candidates, key=lambda q: q.share)
        ordered = [primary] + [q for q in candidates if q is not primary and q.share > MIN_SHARE]
        patches = [self._patch(q, N * q.share) for q in ordered]
        first = patches[0]
        G = self.shear_modulus
        f11 = G * first.a * first.b * first.c11
        out.update(yc=primary.yc, a=first.a, b=first.b, p0=first.p0, area=math.pi * first.a * first.b,
                   f11=f11, f22=G * first.a * first.b * first.c22)
        n = p.n_strips
        y_strip = first.b * (-1.0 + (2.0 * np.arange(n) + 1.0) / n)
        strip_y = primary.yc + y_strip * math.cos(primary.gamma)
        strip_p = first.p0 * np.sqrt(np.maximum(1.0 - (y_strip / first.b) ** 2, 0.0))
        for j in range(n):
            out[f"strip_y[{j}]"] = float(strip_y[j])
            out[f"strip_p[{j}]"] = float(strip_p[j])

        if V == 0.0:
            limit = p.mu * N
            out["Fx_c"] = max(-limit, min(limit, Fx))
            out["gross_slip"] = abs(Fx) > limit
            return out

        f11_total = sum(G * q.a * q.b * q.c11 * q.point.r_roll / primary.r_roll for q in patches)
        if not f11_total > 0.0:
            return out
        solution = solve_longitudinal_creepage(
            Fx, lambda xi: self._tangential(patches, xi, eta, V), f11_total, p.mu, N, V,
            p.v_slip_drive, self._warm)
        if advance:
            self._warm = solution.warm_start
        result = solution.result
        out.update(xi=solution.xi, eta_c=eta,
                   phi=math.copysign(1.0, V) * math.sin(primary.gamma) / primary.r_roll,
                   Fx_c=result.Fx, Fy_c=result.Fy, Mz=result.Mz, slip_fraction=result.slip_fraction,
                   P_fric=result.P_fric, v_slide=result.v_slide, gross_slip=solution.gross_slip)
        for j in range(n):
            out[f"strip_work[{j}]"] = float(result.strip_work[j])
            out[f"strip_vs[{j}]"] = float(result.strip_vs[j])
        return out
