"""The two-mass oscillator cut into two co-simulation FMUs (the master's accuracy test).

Mass 1 on a wall spring k1 (FMU ``osc_mass``: input the coupling force, outputs x1, v1);
mass 2 tied to mass 1 by the spring-damper k, d (FMU ``osc_coupling``: inputs x1, v1,
output the force on mass 1, which depends directly on its inputs).  Each FMU integrates its
own part with classical RK4 on sub-steps much shorter than the communication step, so the
error that remains is the coupling error of the master's zero-order hold: first order in H
for Gauss-Seidel and Jacobi (Kübler & Schiehlen 2000, "Two methods of simulator coupling").
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from components.casadi_model import CasadiModel, first_violation
from components.variables import Variable, table

from ..registry import CasadiSpec

MAX_STEP = 2.5e-4


def _rk4(f, x, u, p, h):
    k1 = f(x, u, p)
    k2 = f(x + h / 2 * k1, u, p)
    k3 = f(x + h / 2 * k2, u, p)
    k4 = f(x + h * k3, u, p)
    return x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def _model(name, variables, rhs, out, x0) -> CasadiModel:
    np_ = sum(v.causality == "parameter" for v in variables)
    nu = sum(v.causality == "input" for v in variables)
    x, u, p, h = ca.SX.sym("x", 2), ca.SX.sym("u", nu), ca.SX.sym("p", np_), ca.SX.sym("h")
    names = [v.name for v in variables if v.causality == "parameter"]
    masses = [k for k, n in enumerate(names) if n.startswith("m")]
    flags = [p[k] > 0 for k in masses]
    messages = tuple(f"{names[k]} must be > 0" for k in masses)
    return CasadiModel(
        name, variables,
        ca.Function("check", [p], [first_violation(flags)]),
        ca.Function("init", [p, u], [x0(p)]),
        ca.Function("step", [x, u, p, h], [_rk4(rhs, x, u, p, h)]),
        ca.Function("output", [x, u, p], [out(x, u, p)]),
        messages, MAX_STEP,
    )


def mass_model() -> CasadiModel:
    """m1 x1'' = -k1 x1 + F."""
    variables = table(
        Variable("m1", "parameter", unit="kg", start=1.0),
        Variable("k1", "parameter", unit="N/m", start=100.0),
        Variable("x1_0", "parameter", unit="m", start=1.0),
        Variable("F", "input", unit="N", start=0.0, description="coupling force on mass 1"),
        Variable("x1", "output", unit="m"),
        Variable("v1", "output", unit="m/s"),
    )
    return _model(
        "osc_mass", variables,
        lambda x, u, p: ca.vertcat(x[1], (-p[1] * x[0] + u[0]) / p[0]),
        lambda x, u, p: ca.vertcat(x[0], x[1]),
        lambda p: ca.vertcat(p[2], 0),
    )


def coupling_model() -> CasadiModel:
    """m2 x2'' = -k (x2 - x1) - d (v2 - v1); output F = k (x2 - x1) + d (v2 - v1)."""
    variables = table(
        Variable("m2", "parameter", unit="kg", start=1.0),
        Variable("k", "parameter", unit="N/m", start=400.0),
        Variable("d", "parameter", unit="N.s/m", start=1.0),
        Variable("x1", "input", unit="m", start=0.0),
        Variable("v1", "input", unit="m/s", start=0.0),
        Variable("F", "output", unit="N", description="force of the coupling on mass 1"),
        Variable("x2", "output", unit="m"),
    )

    def force(x, u, p):
        return p[1] * (x[0] - u[0]) + p[2] * (x[1] - u[1])

    return _model(
        "osc_coupling", variables,
        lambda x, u, p: ca.vertcat(x[1], -force(x, u, p) / p[0]),
        lambda x, u, p: ca.vertcat(force(x, u, p), x[0]),
        lambda p: ca.vertcat(0, 0),
    )


def analytic(t: float, m1=1.0, k1=100.0, m2=1.0, k=400.0, d=1.0, x1_0=1.0) -> np.ndarray:
    """[x1, v1, x2, v2] at t of the monolithic system, by the matrix exponential."""
    from scipy.linalg import expm

    a = np.array([
        [0, 1, 0, 0],
        [-(k1 + k) / m1, -d / m1, k / m1, d / m1],
        [0, 0, 0, 1],
        [k / m2, d / m2, -k / m2, -d / m2],
    ])
    return expm(a * t) @ np.array([x1_0, 0.0, 0.0, 0.0])


OSC_MASS = CasadiSpec("osc_mass", "Two-mass oscillator, mass 1 (test of the master)", mass_model)
OSC_COUPLING = CasadiSpec("osc_coupling", "Two-mass oscillator, mass 2 and coupling (test of the master)", coupling_model)
