"""Stacker-crane dynamics as CasADi functions: the FMU ``crane`` (DESIGN 5).

Plane of travel (x along the rail, z up), wheels at x_ref +- wheelbase/2 (front = +x, driven;
rear idle):

* The bottom traverse follows the motion profile x_ref(t) kinematically (as in the paper).
* The mast is an Euler-Bernoulli cantilever clamped in the traverse at height ``h_base``,
  described by ``N_MODES`` assumed modes: the clamped-free beam eigenfunctions phi_i(z/L)
  (Rayleigh-Ritz).  The top traverse is a tip mass; the lift carriage with payload is a point
  mass moving along the mast at z_ref(t), so the mass matrix varies with time.  Lagrange's
  equations for a mass sliding on the beam (absolute horizontal acceleration of the carriage
  a_c = a_ref + d2/dt2 u(z_c(t), t)) give
      M(z_c) q'' + (C + G(z_c, vz)) q' + (K + H(z_c, vz, az) - K_g(z_c, az)) q = -Gamma(z_c) a_ref
  with M = m_mast I + m_top phi(1) phi(1)^T + m_c phi(xi_c) phi(xi_c)^T,
  K = EI beta_i^4 / L^3, G = 2 m_c phi(xi_c) phi'(xi_c)^T vz / L,
  H = m_c phi(xi_c) (phi''(xi_c) vz^2 / L^2 + phi'(xi_c) az / L)^T.
  Gravity softens the mast (P-delta): the geometric stiffness K_g of the weights above each
  section (self-weight, top traverse, carriage below z_c) enters as K + H - K_g; for the paper
  crane it lowers the first frequency by 0.4 % (carriage at the clamp) to 1 % (loaded, at the top).
* Wheel loads from vertical and moment equilibrium of all bodies (d'Alembert, moments about the
  rail point under the traverse centre): N_front + N_rear = sum m (g + az),
  (wheelbase/2)(N_front - N_rear) = sum m [e (g + az) - h a_x]; the mast part is the base
  moment about the clamp, so N = static split +- base moment / wheelbase.
* Tangential force demand: the driven front wheel carries the inertia of all bodies plus the
  rolling resistance of the whole crane (drive sizing practice); the idle rear wheel carries its
  own rolling resistance only.
* Lateral: the crane as one rigid body on the bottom traverse, lateral displacement y and yaw
  psi (A: lateral mast bending and a top guide rail are not modelled).  Guide rollers at the
  wheel stations act on the rail with clearance (a dead-zone spring, zero inside the clearance,
  rounded C1 corners); lateral creep force
  -f22 eta at each wheel (Kalker's linear theory), saturated smoothly at mu N by tanh; eta is
  the lateral slip velocity y'_w - V psi over sqrt(V^2 + v_eps^2) (regularised at standstill).
  Lateral mass: all bodies; yaw inertia: bottom and top traverse as slender bars of the
  wheelbase's length, mast and carriage as point masses at x_mast (A).  The rail's lateral
  alignment y_irr(x) is a sum of ``N_IRR`` seeded sinusoids.

Integration over one step h (inputs held): the mast by the trapezoidal rule, solved exactly
(the mast equations are linear in q), which keeps the energy of a free undamped vibration; the
lateral states by a linearly implicit Euler step (a W-method: x1 = x0 + (I - h W)^-1 h f(x0))
whose matrix W holds the guide rollers' exact Jacobian and the creep forces' secant damping
(see ``_Crane.lateral``), in SECANT_PASSES passes that update the secants to the new state
(a Picard iteration towards implicit Euler).  It is L-stable for the stiff creep damping
f22/v_eps at standstill and never reverses a sliding wheel's slip within a step.
"""

from __future__ import annotations

import math
from functools import lru_cache

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from components.casadi_model import CasadiModel, first_violation
from components.contact import nominal_creep_coefficients
from components.crane_params import PAPER_CRANE, WHEEL_MATERIAL, resolve_parameters
from components.motion import MotionParameters
from components.variables import Variable, table

#: Standard gravity (m/s2, CGPM 1901).
GRAVITY = 9.80665
#: Assumed modes of the mast (clamped-free beam eigenfunctions).
N_MODES = 3
#: Sinusoids of the lateral rail irregularity, log-spaced wavelengths.
N_IRR = 8
#: Width of the rounded corners of the guide roller dead zone, as a share of the clearance.
GUIDE_ROUNDING = 0.05
#: Longest sub-step of the FMU host (s).  The scheme is stable beyond it; this bounds its error
#: and keeps the paper mast's third mode (22 Hz) resolved (omega h = 0.7): the trapezoidal rule
#: does not damp modes it cannot resolve.
MAX_STEP = 0.005
#: Passes of the lateral step, each with the creep secants at the previous pass's new state
#: (a Picard iteration towards implicit Euler that keeps the sign of a sliding wheel's slip).
SECANT_PASSES = 3
#: Gauss-Legendre points for the modal integrals, and for the carriage's share of the
#: geometric stiffness (integral over 0..z_c, evaluated in the model; 6 points: 1 % on the
#: third mode's entries of a 1 % effect, exact to 1e-4 on the first).
_QUADRATURE_POINTS = 48
_CARRIAGE_POINTS = 6


def cantilever_wavenumbers(n: int = N_MODES) -> np.ndarray:
    """Roots beta_i L of 1 + cos(b) cosh(b) = 0: clamped-free Euler-Bernoulli beam (Blevins 1979)."""
    f = lambda b: 1.0 + math.cos(b) * math.cosh(b)
    return np.array([brentq(f, (i + 0.5) * math.pi - 1.0, (i + 0.5) * math.pi + 1.0, xtol=1e-15)
                     for i in range(n)])


def cantilever_tip_mass_wavenumber(tip_mass_ratio: float) -> float:
    """First root beta L of the cantilever with a tip point mass (ratio m_tip / m_beam):
    1 + cos b cosh b + r b (cos b sinh b - sin b cosh b) = 0 (Blevins 1979, table 8-8)."""
    r = tip_mass_ratio
    f = lambda b: 1.0 + math.cos(b) * math.cosh(b) + r * b * (math.cos(b) * math.sinh(b) - math.sin(b) * math.cosh(b))
    return brentq(f, 1e-3, 1.8751041, xtol=1e-15) if r > 0 else float(cantilever_wavenumbers(1)[0])


_BETA = cantilever_wavenumbers()
_SIGMA = (np.sinh(_BETA) - np.sin(_BETA)) / (np.cosh(_BETA) + np.cos(_BETA))


def mode_shapes(xi, lib=np):
    """phi_i, phi_i', phi_i'' (derivatives in xi = z/L) of the clamped-free beam modes, mass
    normalised to int_0^1 phi_i^2 dxi = 1 (phi_i(1) = +-2)."""
    phi, d1, d2 = [], [], []
    for b, s in zip(_BETA, _SIGMA):
        ch, sh, c, sn = lib.cosh(b * xi), lib.sinh(b * xi), lib.cos(b * xi), lib.sin(b * xi)
        phi.append(ch - c - s * (sh - sn))
        d1.append(b * (sh + sn - s * (ch - c)))
        d2.append(b * b * (ch + c - s * (sh + sn)))
    return phi, d1, d2


def _modal_integrals() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """int phi_i dxi, int xi phi_i dxi and the tip values phi_i(1) (Gauss-Legendre)."""
    nodes, weights = np.polynomial.legendre.leggauss(_QUADRATURE_POINTS)
    xi, w = 0.5 * (nodes + 1.0), 0.5 * weights
    phi = np.array(mode_shapes(xi)[0])
    tip = np.array(mode_shapes(np.array([1.0]))[0])[:, 0]
    return phi @ w, phi @ (w * xi), tip


_INT_PHI, _INT_XI_PHI, _PHI_TIP = _modal_integrals()


def _slope_products() -> tuple[np.ndarray, np.ndarray]:
    """int_0^1 phi_i' phi_j' dxi and int_0^1 (1 - xi) phi_i' phi_j' dxi (Gauss-Legendre): the
    geometric stiffness of a tip load and of the self-weight, per unit load."""
    nodes, weights = np.polynomial.legendre.leggauss(_QUADRATURE_POINTS)
    xi, w = 0.5 * (nodes + 1.0), 0.5 * weights
    d1 = np.array(mode_shapes(xi)[1])
    return (d1 * w) @ d1.T, (d1 * (w * (1.0 - xi))) @ d1.T


_SLOPE_PRODUCTS, _SELF_WEIGHT_PRODUCTS = _slope_products()


def nominal_creep_start(params: dict[str, float] | None = None) -> tuple[float, float]:
    """(f11, f22) in N of a new wheel under half the total weight with the start payload: Hertz on
    the R300 crown and Kalker's C11, C22 (``components.contact.nominal_creep_coefficients``)."""
    p = params or resolve_parameters("paper_crane")
    weight = GRAVITY * (p["m_traverse"] + p["m_mast"] + p["m_top"] + p["m_carriage"] + PAYLOAD_START)
    return nominal_creep_coefficients(0.5 * weight, p["R0"], WHEEL_MATERIAL["E"].value, WHEEL_MATERIAL["nu"].value)


#: Payload at the start (kg): one unit load of the motion FMU, the paper's average load capacity (paper, section 4).
PAYLOAD_START = MotionParameters.m_load

_UNITS = {
    "m_traverse": "kg", "m_mast": "kg", "m_top": "kg", "m_carriage": "kg", "L_mast": "m",
    "EI_mast": "N.m2", "zeta_mast": "", "h_base": "m", "h_traverse": "m", "x_mast": "m",
    "x_traverse": "m", "wheelbase": "m", "z_carriage_max": "m", "R0": "m", "c_roll": "", "mu": "",
    "k_guide": "N/m", "guide_clearance": "m", "v_eps": "m/s", "irr_rms": "m",
    "irr_wavelength_min": "m", "irr_wavelength_max": "m", "irr_seed": "",
}
_DESCRIPTIONS = {
    "m_traverse": "mass of the bottom traverse with drives and wheels",
    "m_mast": "mass of the mast (uniform beam)",
    "m_top": "mass of the top traverse (tip mass of the mast)",
    "m_carriage": "mass of the lift carriage without payload",
    "L_mast": "mast length from the clamp to the top traverse",
    "EI_mast": "bending stiffness of the mast in the plane of travel",
    "zeta_mast": "modal damping ratio of the mast",
    "h_base": "height of the mast clamp above the rail top",
    "h_traverse": "height of the bottom traverse's centre of gravity above the rail top",
    "x_mast": "position of the mast axis from the middle of the wheelbase, + towards the front wheel",
    "x_traverse": "position of the bottom traverse's centre of gravity from the middle of the wheelbase",
    "wheelbase": "distance between front and rear wheel (guide rollers at the same stations)",
    "z_carriage_max": "highest carriage position above the clamp (end stop; z_ref is clamped to 0..this)",
    "R0": "nominal wheel radius (the creep coefficients' start values)",
    "c_roll": "rolling resistance coefficient (force / normal force)",
    "mu": "wheel-rail friction coefficient (saturation of the lateral creep force)",
    "k_guide": "stiffness of one guide roller on the rail head",
    "guide_clearance": "lateral clearance of the guide rollers on each side",
    "v_eps": "regularisation speed of the creepage at standstill",
    "irr_rms": "rms of the lateral rail irregularity (alignment)",
    "irr_wavelength_min": "shortest wavelength of the lateral rail irregularity",
    "irr_wavelength_max": "longest wavelength of the lateral rail irregularity",
    "irr_seed": "seed of the irregularity's phases",
}

_F11_START, _F22_START = nominal_creep_start()

_INPUTS = (
    Variable("x_ref", "input", unit="m", start=0.0, description="travel position of the traverse centre"),
    Variable("v_ref", "input", unit="m/s", start=0.0, description="travel speed"),
    Variable("a_ref", "input", unit="m/s2", start=0.0, description="travel acceleration"),
    Variable("z_ref", "input", unit="m", start=0.0, description="lift carriage height above the mast clamp"),
    Variable("vz_ref", "input", unit="m/s", start=0.0, description="hoist speed"),
    Variable("az_ref", "input", unit="m/s2", start=0.0, description="hoist acceleration"),
    Variable("m_payload", "input", unit="kg", start=PAYLOAD_START, description="payload on the lift carriage"),
    Variable("f11_front", "input", unit="N", start=_F11_START,
             description="longitudinal creep coefficient of the front wheel (start: new wheel, static load)"),
    Variable("f22_front", "input", unit="N", start=_F22_START,
             description="lateral creep coefficient of the front wheel (start: new wheel, static load)"),
    Variable("f11_rear", "input", unit="N", start=_F11_START,
             description="longitudinal creep coefficient of the rear wheel (start: new wheel, static load)"),
    Variable("f22_rear", "input", unit="N", start=_F22_START,
             description="lateral creep coefficient of the rear wheel (start: new wheel, static load)"),
)

WHEELS = ("front", "rear")


def _wheel_outputs(w: str) -> tuple[Variable, ...]:
    return (
        Variable(f"N_{w}", "output", unit="N", description=f"normal force on the {w} wheel"),
        Variable(f"V_{w}", "output", unit="m/s", description=f"rolling speed of the {w} wheel (signed)"),
        Variable(f"s_roll_{w}", "output", unit="m", description=f"rolled distance of the {w} wheel (signed integral of V)"),
        Variable(f"dy_{w}", "output", unit="m", description=f"lateral offset of the {w} wheel from the rail centre line"),
        Variable(f"yaw_{w}", "output", unit="rad", description=f"yaw angle of the {w} wheel relative to the rail"),
        Variable(f"Fx_{w}", "output", unit="N", description=f"tangential force demand of the rail on the {w} wheel, +x"),
        Variable(f"eta_{w}", "output", description=f"lateral creepage of the {w} wheel"),
    )


VARIABLES = table(
    *(Variable(name, "parameter", unit=_UNITS[name], start=entry.value, description=_DESCRIPTIONS[name])
      for name, entry in PAPER_CRANE.items()),
    *_INPUTS,
    *_wheel_outputs("front"),
    *_wheel_outputs("rear"),
    Variable("mast_tip_dx", "output", unit="m", description="deflection of the mast top relative to the clamp, +x"),
    Variable("mast_base_moment", "output", unit="N.m",
             description="moment of the mast, top traverse and carriage loads about the clamp (+ loads the front wheel)"),
)

PARAMETER_NAMES = tuple(v.name for v in VARIABLES if v.causality == "parameter")
INPUT_NAMES = tuple(v.name for v in VARIABLES if v.causality == "input")
OUTPUT_NAMES = tuple(v.name for v in VARIABLES if v.causality == "output")

#: State: mast modal coordinates q (m), their rates, lateral y (m), yaw psi (rad), their rates,
#: rolled distance (m) and the travel speed held over the last step (m/s, trapezoidal s_roll).
STATE_NAMES = (*(f"q{i}" for i in range(N_MODES)), *(f"qd{i}" for i in range(N_MODES)),
               "y", "psi", "vy", "psi_rate", "s_roll", "v_last")
_NX = len(STATE_NAMES)
_IQ, _IQD = slice(0, N_MODES), slice(N_MODES, 2 * N_MODES)
_ILAT = slice(2 * N_MODES, 2 * N_MODES + 4)
_IS, _IV = 2 * N_MODES + 4, 2 * N_MODES + 5


def _rules(P: dict) -> list[tuple[ca.SX, str]]:
    """Parameter rules and their messages (the order is the check code)."""
    rules = [(P[n] > 0, f"{n} must be > 0 ({d})") for n, d in (
        ("m_traverse", "a mass"), ("m_mast", "a mass"), ("m_top", "a mass"), ("m_carriage", "a mass"),
        ("L_mast", "a length"), ("EI_mast", "a bending stiffness"), ("wheelbase", "a length"),
        ("z_carriage_max", "a length"), ("R0", "a length"), ("mu", "a friction limit"),
        ("k_guide", "a stiffness"), ("guide_clearance", "a clearance limit"),
        ("v_eps", "a regularisation speed"), ("irr_wavelength_min", "a length"))]
    rules += [
        (P["z_carriage_max"] <= P["L_mast"], "z_carriage_max must be <= L_mast (the carriage cannot go above the mast)"),
        (ca.logic_and(P["zeta_mast"] >= 0, P["zeta_mast"] < 1), "zeta_mast must lie in [0, 1) (a damping ratio)"),
        (P["h_base"] >= 0, "h_base must be >= 0 (a height above the rail)"),
        (P["h_traverse"] >= 0, "h_traverse must be >= 0 (a height above the rail)"),
        (P["c_roll"] >= 0, "c_roll must be >= 0 (a resistance coefficient)"),
        (P["irr_rms"] >= 0, "irr_rms must be >= 0 (an rms)"),
        (P["irr_wavelength_max"] >= P["irr_wavelength_min"], "irr_wavelength_max must be >= irr_wavelength_min"),
        (ca.fabs(P["x_mast"]) < 0.5 * P["wheelbase"], "x_mast must lie inside the wheelbase (|x_mast| < wheelbase/2)"),
        (ca.fabs(P["x_traverse"]) < 0.5 * P["wheelbase"], "x_traverse must lie inside the wheelbase (|x_traverse| < wheelbase/2)"),
    ]
    return rules


def irregularity_phases(seed):
    """Phases 2 pi frac(sin(seed 12.9898 + i 78.233) 43758.5453), i = 1..N_IRR: a seeded
    pseudo-random hash evaluated inside the model, so Python and C give the same rail."""
    out = []
    for i in range(1, N_IRR + 1):
        h = ca.sin(seed * 12.9898 + i * 78.233) * 43758.5453
        out.append(2.0 * math.pi * (h - ca.floor(h)))
    return out


def rail_alignment(x, P: dict):
    """Lateral rail position y_irr(x) (m) and slope: N_IRR sinusoids with log-spaced
    wavelengths irr_wavelength_min..max and equal amplitudes irr_rms sqrt(2 / N_IRR)
    (equal power per log band: PSD ~ 1/k)."""
    amplitude = P["irr_rms"] * math.sqrt(2.0 / N_IRR)
    ratio = P["irr_wavelength_max"] / P["irr_wavelength_min"]
    y, slope = 0, 0
    for i, phase in enumerate(irregularity_phases(P["irr_seed"])):
        wavenumber = 2.0 * math.pi / (P["irr_wavelength_min"] * ratio ** (i / (N_IRR - 1)))
        y += amplitude * ca.sin(wavenumber * x + phase)
        slope += amplitude * wavenumber * ca.cos(wavenumber * x + phase)
    return y, slope


def guide_dead_zone(d, clearance):
    """Penetration of a guide roller beyond the clearance: exactly 0 for |d| <= c, then
    (|d| - c)^2 / (2 e) up to |d| = c + e and |d| - c - e/2 beyond (C1 corners of width
    e = GUIDE_ROUNDING c), with the sign of d."""
    e = GUIDE_ROUNDING * clearance
    r = ca.fabs(d) - clearance
    penetration = ca.if_else(r <= 0, 0, ca.if_else(r < e, r * r / (2 * e), r - 0.5 * e))
    return ca.sign(d) * penetration


class _Crane:
    """The symbolic crane: parameters and inputs by name, the mast and lateral equations."""

    def __init__(self, p: ca.SX, u: ca.SX):
        self.P = {n: p[k] for k, n in enumerate(PARAMETER_NAMES)}
        self.U = {n: u[k] for k, n in enumerate(INPUT_NAMES)}
        P, U = self.P, self.U
        self.m_c = P["m_carriage"] + U["m_payload"]
        self.z_c = ca.fmin(ca.fmax(U["z_ref"], 0), P["z_carriage_max"])
        phi, d1, d2 = mode_shapes(self.z_c / P["L_mast"], ca)
        self.phi_c, self.d1_c, self.d2_c = ca.vertcat(*phi), ca.vertcat(*d1), ca.vertcat(*d2)
        self.phi_tip = ca.DM(_PHI_TIP)
        self.int_phi = ca.DM(_INT_PHI)
        self.int_xi_phi = ca.DM(_INT_XI_PHI)

    def mast_parts(self) -> dict:
        """The terms of the mast's modal equations (module docstring): mass M, damping C,
        moving-mass gyroscopic G, elastic K, moving-mass H, geometric (gravity) K_g, load
        vector Gamma of the base acceleration."""
        P, U, L = self.P, self.U, self.P["L_mast"]
        vz, az = U["vz_ref"], U["az_ref"]
        M0 = P["m_mast"] * ca.DM.eye(N_MODES) + P["m_top"] * ca.mtimes(self.phi_tip, self.phi_tip.T)
        k_modal = P["EI_mast"] / L ** 3 * ca.DM(_BETA ** 4)
        return dict(
            M=M0 + self.m_c * ca.mtimes(self.phi_c, self.phi_c.T),
            C=ca.diag(2.0 * P["zeta_mast"] * ca.sqrt(k_modal * ca.diag(M0))),
            G=2.0 * self.m_c * vz / L * ca.mtimes(self.phi_c, self.d1_c.T),
            K=ca.diag(k_modal),
            H=self.m_c * ca.mtimes(self.phi_c, (self.d2_c * vz ** 2 / L ** 2 + self.d1_c * az / L).T),
            K_g=self.geometric_stiffness(),
            Gamma=P["m_mast"] * self.int_phi + P["m_top"] * self.phi_tip + self.m_c * self.phi_c,
        )

    def geometric_stiffness(self):
        """K_g,ij = int_0^L N(z) phi_i' phi_j' dz with the compressive force N(z) of the
        weights above z: mast self-weight, top traverse, carriage (with its hoist acceleration)
        below z_c (Rayleigh-Ritz for an axially loaded beam, Timoshenko & Gere 1961, ch. 2)."""
        P, L = self.P, self.P["L_mast"]
        nodes, weights = np.polynomial.legendre.leggauss(_CARRIAGE_POINTS)
        xi_c = self.z_c / L
        carriage = ca.SX.zeros(N_MODES, N_MODES)
        for node, weight in zip(0.5 * (nodes + 1.0), 0.5 * weights):
            d1 = ca.vertcat(*mode_shapes(node * xi_c, ca)[1])
            carriage += weight * xi_c * ca.mtimes(d1, d1.T)
        return (GRAVITY * (P["m_mast"] * ca.DM(_SELF_WEIGHT_PRODUCTS) + P["m_top"] * ca.DM(_SLOPE_PRODUCTS))
                + self.m_c * (GRAVITY + self.U["az_ref"]) * carriage) / L

    def mast_matrices(self):
        """M, C + G, K + H - K_g, Gamma: the mast's modal equations M q'' + C q' + K q = -Gamma a."""
        m = self.mast_parts()
        return m["M"], m["C"] + m["G"], m["K"] + m["H"] - m["K_g"], m["Gamma"]

    def mast_acceleration(self, q, qd):
        """q'' from the modal equations at (q, q')."""
        M, Cv, Kq, Gamma = self.mast_matrices()
        return ca.solve(M, -ca.mtimes(Cv, qd) - ca.mtimes(Kq, q) - Gamma * self.U["a_ref"])

    def mast_step(self, q, qd, h):
        """Trapezoidal rule for the linear mast equations, solved exactly for q' at t + h:
        (M + h/2 C + h^2/4 K) v1 = (M - h/2 C - h^2/4 K) v0 - h K q0 - h Gamma a."""
        M, Cv, Kq, Gamma = self.mast_matrices()
        lhs = M + 0.5 * h * Cv + 0.25 * h * h * Kq
        rhs = ca.mtimes(M - 0.5 * h * Cv - 0.25 * h * h * Kq, qd) - h * ca.mtimes(Kq, q) - h * Gamma * self.U["a_ref"]
        qd1 = ca.solve(lhs, rhs)
        return q + 0.5 * h * (qd + qd1), qd1

    def loads(self, q, qd, qdd):
        """Wheel loads, traction demand and mast base moment from d'Alembert equilibrium."""
        P, U, L = self.P, self.U, self.P["L_mast"]
        a, vz, az, v = U["a_ref"], U["vz_ref"], U["az_ref"], U["v_ref"]
        u_tip = ca.dot(self.phi_tip, q)
        a_tip = a + ca.dot(self.phi_tip, qdd)
        u_c = ca.dot(self.phi_c, q)
        a_c = a + ca.dot(self.phi_c, qdd) + 2.0 * vz / L * ca.dot(self.d1_c, qd) \
            + ca.dot(self.d2_c * vz ** 2 / L ** 2 + self.d1_c * az / L, q)
        mast_inertia = P["m_mast"] * (a + ca.dot(self.int_phi, qdd)) + P["m_top"] * a_tip + self.m_c * a_c
        base_moment = GRAVITY * (P["m_mast"] * ca.dot(self.int_phi, q) + P["m_top"] * u_tip) \
            + self.m_c * u_c * (GRAVITY + az) \
            - P["m_mast"] * L * (0.5 * a + ca.dot(self.int_xi_phi, qdd)) \
            - P["m_top"] * L * a_tip - self.m_c * self.z_c * a_c
        mast_weight = (P["m_mast"] + P["m_top"]) * GRAVITY + self.m_c * (GRAVITY + az)
        weight = P["m_traverse"] * GRAVITY + mast_weight
        moment = P["m_traverse"] * (P["x_traverse"] * GRAVITY - P["h_traverse"] * a) \
            + P["x_mast"] * mast_weight - P["h_base"] * mast_inertia + base_moment
        n_front = 0.5 * weight + moment / P["wheelbase"]
        n_rear = 0.5 * weight - moment / P["wheelbase"]
        direction = ca.tanh(v / P["v_eps"])
        fx_front = P["m_traverse"] * a + mast_inertia + P["c_roll"] * weight * direction
        fx_rear = -P["c_roll"] * n_rear * direction
        return dict(N_front=n_front, N_rear=n_rear, Fx_front=fx_front, Fx_rear=fx_rear,
                    mast_tip_dx=u_tip, mast_base_moment=base_moment)

    def lateral(self, lat, normal_forces, frozen=None):
        """Per wheel kinematics and the rates of (y, psi, y', psi') (module docstring).

        The creep force is written as -c(s_f) s with the secant damping c(s) = mu N tanh(f22 s /
        (mu N |V|_eps)) / s >= 0 taken at the slip s_f of ``frozen`` (default: ``lat`` itself, the
        exact force).  With c frozen, the force is linear in the new state, so the step damps a
        saturated (sliding) wheel without overshoot, where a tangent linearisation of the flat
        tanh would act like explicit Coulomb friction and chatter."""
        P, U = self.P, self.U
        frozen = lat if frozen is None else frozen
        v = U["v_ref"]
        speed = ca.sqrt(v * v + P["v_eps"] ** 2)
        force, moment, wheels = 0, 0, {}
        for w, sign in (("front", 1.0), ("rear", -1.0)):
            lever = sign * 0.5 * P["wheelbase"]
            y_rail, slope = rail_alignment(U["x_ref"] + lever, P)
            dy = lat[0] + lever * lat[1] - y_rail
            slip = lat[2] + lever * lat[3] - v * lat[1]
            slip_frozen = frozen[2] + lever * frozen[3] - v * frozen[1]
            limit = P["mu"] * ca.fmax(normal_forces[w], 1.0)
            stiffness = ca.fmax(U[f"f22_{w}"], 0) / speed
            creep = -stiffness * tanh_ratio(stiffness * slip_frozen / limit) * slip
            guide = -P["k_guide"] * guide_dead_zone(dy, P["guide_clearance"])
            force += creep + guide
            moment += lever * (creep + guide)
            wheels[w] = dict(dy=dy, yaw=lat[1] - slope, eta=slip / speed)
        m_lat = P["m_traverse"] + P["m_mast"] + P["m_top"] + self.m_c
        j_yaw = (P["m_traverse"] + P["m_top"]) * P["wheelbase"] ** 2 / 12.0 \
            + (P["m_mast"] + self.m_c) * P["x_mast"] ** 2 + P["m_traverse"] * P["x_traverse"] ** 2
        rates = ca.vertcat(lat[2], lat[3], force / m_lat, moment / j_yaw)
        return rates, wheels


def tanh_ratio(z):
    """tanh(z) / z, continued by its series 1 - z^2/3 at z -> 0 (smooth saturation of the
    creep force: F = -f22 eta tanh(z)/z with z = f22 eta / (mu N))."""
    small = ca.fabs(z) < 1e-4
    z_safe = ca.if_else(small, 1.0, z)
    return ca.if_else(small, 1.0 - z * z / 3.0, ca.tanh(z_safe) / z_safe)


def _symbols():
    return (ca.SX.sym("x", _NX), ca.SX.sym("u", len(INPUT_NAMES)), ca.SX.sym("p", len(PARAMETER_NAMES)),
            ca.SX.sym("h"))


@lru_cache(maxsize=1)
def build_casadi_model() -> CasadiModel:
    """The crane as CasadiModel (docs/ARCHITECTURE.md): check, init, step, output."""
    x, u, p, h = _symbols()
    crane = _Crane(p, u)
    P, U = crane.P, crane.U
    rules = _rules(P)
    flags = [r for r, _ in rules]
    check = ca.Function("check", [p], [first_violation(flags)], ["p"], ["code"])
    rule_flags = ca.Function("rules", [p], [ca.vertcat(*[ca.if_else(f, 1, 0) for f in flags])], ["p"], ["ok"])

    # init: mast in quasi-static equilibrium (K + H - K_g) q = -Gamma a, crane centred on the
    # rail and aligned with it, rolling without lateral slip
    _, _, Kq, Gamma = crane.mast_matrices()
    q0 = ca.solve(Kq, -Gamma * U["a_ref"])
    half = 0.5 * P["wheelbase"]
    y_front, _ = rail_alignment(U["x_ref"] + half, P)
    y_rear, _ = rail_alignment(U["x_ref"] - half, P)
    psi0 = (y_front - y_rear) / P["wheelbase"]
    x0 = ca.vertcat(q0, ca.DM.zeros(N_MODES), 0.5 * (y_front + y_rear), psi0, U["v_ref"] * psi0, 0, 0, U["v_ref"])
    init = ca.Function("init", [p, u], [ca.cse(x0)], ["p", "u"], ["x0"])

    q, qd, lat = x[_IQ], x[_IQD], x[_ILAT]
    q1, qd1 = crane.mast_step(q, qd, h)
    loads1 = crane.loads(q1, qd1, crane.mast_acceleration(q1, qd1))
    normal1 = {"front": loads1["N_front"], "rear": loads1["N_rear"]}
    probe = ca.SX.sym("lat_probe", 4)
    lat1 = lat
    for _ in range(SECANT_PASSES):
        rates_frozen, _ = crane.lateral(probe, normal1, frozen=lat1)
        w_matrix = ca.substitute(ca.jacobian(rates_frozen, probe), probe, lat)
        lat1 = lat + ca.solve(ca.DM.eye(4) - h * w_matrix, h * ca.substitute(rates_frozen, probe, lat))
    s1 = x[_IS] + 0.5 * h * (x[_IV] + U["v_ref"])
    step = ca.Function("step", [x, u, p, h], [ca.cse(ca.vertcat(q1, qd1, lat1, s1, U["v_ref"]))],
                       ["x", "u", "p", "h"], ["x_next"])

    loads = crane.loads(q, qd, crane.mast_acceleration(q, qd))
    _, wheels = crane.lateral(lat, {"front": loads["N_front"], "rear": loads["N_rear"]})
    values = dict(loads)
    for w in WHEELS:
        values.update({f"V_{w}": U["v_ref"], f"s_roll_{w}": x[_IS], f"dy_{w}": wheels[w]["dy"],
                       f"yaw_{w}": wheels[w]["yaw"], f"eta_{w}": wheels[w]["eta"]})
    y = ca.vertcat(*[values[n] for n in OUTPUT_NAMES])
    output = ca.Function("output", [x, u, p], [ca.cse(y)], ["x", "u", "p"], ["y"])
    return CasadiModel("crane", VARIABLES, check, init, step, output,
                       tuple(m for _, m in rules), MAX_STEP, rules=rule_flags, input_problems=input_problems)


def input_problems(p: np.ndarray, u_rows: np.ndarray) -> list[str]:
    """Problems of an input trajectory (rows u at the communication points): a carriage below
    the clamp or above its highest position, a negative payload or creep coefficient."""
    P = dict(zip(PARAMETER_NAMES, p))
    U = {n: u_rows[:, k] for k, n in enumerate(INPUT_NAMES)}
    problems = []
    if np.any(U["z_ref"] > P["z_carriage_max"]):
        problems.append(f"z_ref: carriage at {U['z_ref'].max():g} m, above z_carriage_max = {P['z_carriage_max']:g} m "
                        f"(mast length {P['L_mast']:g} m)")
    if np.any(U["z_ref"] < 0):
        problems.append(f"z_ref: carriage at {U['z_ref'].min():g} m, below the mast clamp (must be >= 0)")
    if np.any(U["m_payload"] < 0):
        problems.append(f"m_payload: {U['m_payload'].min():g} kg, must be >= 0")
    for w in WHEELS:
        for f in (f"f11_{w}", f"f22_{w}"):
            if np.any(U[f] < 0):
                problems.append(f"{f}: {U[f].min():g} N, a creep coefficient must be >= 0")
    for name, values in U.items():
        if not np.all(np.isfinite(values)):
            problems.append(f"{name}: must be finite")
    return problems


@lru_cache(maxsize=1)
def mast_functions() -> ca.Function:
    """mast(p, u) -> (M, C, G, K, H, K_g, Gamma): the terms of the mast's modal equations at the
    carriage position and hoist motion of u (for modal analysis and energy checks)."""
    _, u, p, _ = _symbols()
    parts = _Crane(p, u).mast_parts()
    names = ["M", "C", "G", "K", "H", "K_g", "Gamma"]
    return ca.Function("mast", [p, u], [parts[n] for n in names], ["p", "u"], names)


def validate_crane_parameters(params: dict[str, float]) -> list[str]:
    """Every problem of a full crane parameter dict (empty list when valid)."""
    return build_casadi_model().problems(params)


def crane_parameters(name: str = "paper_crane", overrides: dict[str, float] | None = None) -> dict[str, float]:
    """A named crane parameter set with overrides, checked: raises ParameterError with all problems."""
    params = resolve_parameters(name, overrides)
    build_casadi_model().validate(params)
    return params


__all__ = ["VARIABLES", "STATE_NAMES", "N_MODES", "build_casadi_model", "mast_functions",
           "validate_crane_parameters", "crane_parameters", "input_problems", "cantilever_wavenumbers",
           "cantilever_tip_mass_wavenumber", "rail_alignment", "nominal_creep_start"]
