"""Stacker-crane dynamics and travel drive as CasADi functions: the FMU ``crane`` (DESIGN 5).

Plane of travel (x along the rail, z up), wheels at x +- wheelbase/2 (front = +x, driven by the
travel motor; rear idle):

* The bottom traverse's position x and speed v are states driven by the rail's tangential
  forces on the two wheels; the motion profile x_ref(t), v_ref(t), a_ref(t) is the drive's
  reference (DESIGN 5.1).
* The mast is an Euler-Bernoulli cantilever clamped in the traverse at height ``h_base``,
  described by ``N_MODES`` assumed modes: the clamped-free beam eigenfunctions phi_i(z/L)
  (Rayleigh-Ritz).  The top traverse is a tip mass; the lift carriage with payload is a point
  mass moving along the mast at z_ref(t), so the mass matrix varies with time.  Lagrange's
  equations for a mass sliding on the beam (absolute horizontal acceleration of the carriage
  a_c = a + d2/dt2 u(z_c(t), t)) give the mast and the traverse as one system,
      m_tot a + Gamma^T q'' + m_c e_c(q, q') = Fx_front + Fx_rear
      Gamma a + M(z_c) q'' + (C + G(z_c, vz)) q' + (K + H(z_c, vz, az) - K_g(z_c, az)) q = 0
  with M = m_mast I + m_top phi(1) phi(1)^T + m_c phi(xi_c) phi(xi_c)^T,
  Gamma = m_mast int phi + m_top phi(1) + m_c phi(xi_c), K = EI beta_i^4 / L^3,
  G = 2 m_c phi(xi_c) phi'(xi_c)^T vz / L, H = m_c phi(xi_c) (phi''(xi_c) vz^2 / L^2 + phi'(xi_c) az / L)^T,
  e_c = 2 vz/L phi'(xi_c).q' + (phi''(xi_c) vz^2/L^2 + phi'(xi_c) az/L).q.
  Gravity softens the mast (P-delta): the geometric stiffness K_g of the weights above each
  section (self-weight, top traverse, carriage below z_c) enters as K + H - K_g; for the paper
  crane it lowers the first frequency by 0.4 % (carriage at the clamp) to 1 % (loaded, at the top).
* Wheel loads from vertical and moment equilibrium of all bodies (d'Alembert, moments about the
  rail point under the traverse centre) at the traverse acceleration a of the last step:
  N_front + N_rear = sum m (g + az), (wheelbase/2)(N_front - N_rear) = sum m [e (g + az) - h a_x].
* Wheel rotation (DESIGN 5.3): each wheel turns with its own speed omega_w; the front wheel
  carries the reflected inertia of motor and gearbox, J_f = J_wheel + i^2 J_motor, the rear its
  own, J_r = J_wheel.  J_w omega_w' = T_w - r_w Fx_w - T_res,w with the rolling resistance
  c_roll N r and the bearing friction mu_b N d_b / 2 (SKF's M = 0.5 mu P d) as the resisting
  torque T_res,w (smoothed sign, v_eps); r_w is the contact's rolling radius.
* Travel drive (DESIGN 5.4): a frequency-converter drive, motor speed controlled by a PI
  controller with acceleration feed-forward from the motion profile and a position loop
  (laser positioning): omega_m,ref = i (v_ref + k_x (x_ref - x)) / R0,
  T_cmd = T_ff + K_p (e + e_I / T_I), e = omega_m,ref - i omega_f, T_ff = a_ref (m R0^2 + J_f +
  J_r) / (R0 i eta); the torque limit T_max (and, optionally, a traction control at a share of
  mu N_front R0 / (i eta)) clips T_cmd; anti-windup by back-calculation,
  e_I' = e + (T_m - T_cmd) / K_p (Astrom and Hagglund 2006, sec. 3.5).  The gearbox passes
  i T_m and loses (1 - eta) i |T_m| against the rotation (Coulomb-type tooth friction).
* Creep forces (DESIGN 5.5): xi_w = (v - omega_w r_w) / |v|_eps and
  eta_w = (y'_w - v psi) / |v|_eps with |v|_eps = sqrt(v^2 + v_eps^2).  The crane integrates a
  local creep-force law whose parameters the contact FMU gives once per communication step:
  the strip-exact forces F0 at the creepage s0 it evaluated, their Jacobian J = dF/ds and
  F_max = mu N.  The law F(s) = F_max tanh(|u|) u / |u|, u = u0 + A (s - s0), matches F0 and J at
  s0 and saturates at F_max (``local_creep_law``); the spin moment Mz of the contact acts on the
  yaw as given.
* Lateral: the crane as one rigid body on the bottom traverse, lateral displacement y and yaw
  psi (A: lateral mast bending and a top guide rail are not modelled).  Guide rollers at the
  wheel stations act on the rail with clearance (a dead-zone spring, zero inside the clearance,
  rounded C1 corners); the lateral creep force is the law's Fy, from the same solution as Fx
  (combined slip).  The rail's lateral alignment y_irr(x) is a sum of ``N_IRR`` seeded sinusoids.

Integration over one step h (inputs held, DESIGN 5.7): velocities by implicit Euler, the mast's
displacements by the trapezoidal rule (which keeps the energy of a free undamped vibration), the
travel position and the wheel angles by the trapezoidal rule of their speeds, the lateral
displacements by implicit Euler.  The implicit equations are solved by SECANT_PASSES passes in
which each law's secant F_max tanh(|u|)/|u| is frozen at the previous pass (a Picard iteration
on the saturation, exact Newton on everything else, which never reverses a sliding wheel's
slip), then NEWTON_PASSES exact Newton passes, each kept only if no wheel's u reverses (in gross
slip the secant converges slowly, Newton at once): L-stable for the stiff creep (time constant
~70 us at 1 m/s against a 5 ms step).
"""

from __future__ import annotations

import math
from functools import lru_cache

import casadi as ca
import numpy as np
from scipy.optimize import brentq

from components.casadi_model import CasadiModel, first_violation
from components.contact import nominal_creep_coefficients
from components.crane_params import PAPER_CRANE, PARAMETERS, WHEEL_MATERIAL, resolve_parameters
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
#: Passes of a step's implicit equations with the creep laws' secants frozen at the previous
#: pass (robust: they never reverse a slip), then Newton passes with the exact tangent (fast in
#: gross slip, where the secant converges slowly); a Newton pass that would reverse some
#: wheel's slip direction is not taken.
SECANT_PASSES = 2
NEWTON_PASSES = 2
#: Largest |F0| / F_max the local law is matched at: beyond it (deep in gross slip) the law is
#: matched at this share, where its slope is still finite (tanh^-1 0.99 = 2.65).
LAW_SATURATION = 0.99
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
    return nominal_creep_coefficients(0.5 * _start_weight(p), p["R0"], WHEEL_MATERIAL["E"].value, WHEEL_MATERIAL["nu"].value)


def _start_weight(p: dict[str, float]) -> float:
    return GRAVITY * (p["m_traverse"] + p["m_mast"] + p["m_top"] + p["m_carriage"] + PAYLOAD_START)


#: Payload at the start (kg): one unit load of the motion FMU, the paper's average load capacity (paper, section 4).
PAYLOAD_START = MotionParameters.m_load

_F11_START, _F22_START = nominal_creep_start()
_F_MAX_START = PAPER_CRANE["mu"].value * 0.5 * _start_weight(resolve_parameters("paper_crane"))

WHEELS = ("front", "rear")

#: The contact FMU's outputs the crane takes per wheel: (contact output, crane input base, unit,
#: start value, description).  The crane input is ``<base>_<wheel>``.
CONTACT_LAW = (
    ("Fx_c", "Fx_c", "N", 0.0, "longitudinal force of the contact's tangential solution at (xi_c, eta_c)"),
    ("Fy_c", "Fy_c", "N", 0.0, "lateral force of the contact's tangential solution at (xi_c, eta_c)"),
    ("Mz", "Mz_c", "N.m", 0.0, "spin moment of the contact's tangential solution (acts on the yaw)"),
    ("dFx_dxi", "dFx_dxi", "N", -_F11_START, "d Fx / d xi of the contact at (xi_c, eta_c) (start: -f11 of a new wheel)"),
    ("dFx_deta", "dFx_deta", "N", 0.0, "d Fx / d eta of the contact at (xi_c, eta_c)"),
    ("dFy_dxi", "dFy_dxi", "N", 0.0, "d Fy / d xi of the contact at (xi_c, eta_c)"),
    ("dFy_deta", "dFy_deta", "N", -_F22_START, "d Fy / d eta of the contact at (xi_c, eta_c) (start: -f22 of a new wheel)"),
    ("F_max", "F_max", "N", _F_MAX_START, "mu N of the contact: the law's saturation (start: half the start weight)"),
    ("r_roll", "r_roll", "m", PAPER_CRANE["R0"].value, "rolling radius of the contact's reference patch"),
    ("xi", "xi_c", "", 0.0, "longitudinal creepage the contact evaluated (the law's matching point)"),
    ("eta_c", "eta_c", "", 0.0, "lateral creepage the contact evaluated (the law's matching point)"),
)

_INPUTS = (
    Variable("x_ref", "input", unit="m", start=0.0, description="travel position reference of the traverse centre"),
    Variable("v_ref", "input", unit="m/s", start=0.0, description="travel speed reference"),
    Variable("a_ref", "input", unit="m/s2", start=0.0, description="travel acceleration reference (the drive's feed-forward)"),
    Variable("z_ref", "input", unit="m", start=0.0, description="lift carriage height above the mast clamp"),
    Variable("vz_ref", "input", unit="m/s", start=0.0, description="hoist speed"),
    Variable("az_ref", "input", unit="m/s2", start=0.0, description="hoist acceleration"),
    Variable("m_payload", "input", unit="kg", start=PAYLOAD_START, description="payload on the lift carriage"),
    *(Variable(f"{base}_{w}", "input", unit=unit, start=start, description=f"{w} wheel: {text}")
      for w in WHEELS for _, base, unit, start, text in CONTACT_LAW),
)


def _wheel_outputs(w: str) -> tuple[Variable, ...]:
    return (
        Variable(f"N_{w}", "output", unit="N", description=f"normal force on the {w} wheel"),
        Variable(f"V_{w}", "output", unit="m/s", description=f"travel speed of the {w} wheel's axle (signed)"),
        Variable(f"omega_{w}", "output", unit="rad/s", description=f"angular speed of the {w} wheel (+ rolling towards +x)"),
        Variable(f"s_roll_{w}", "output", unit="m",
                 description=f"R0 times the rotation angle of the {w} wheel: its circumferential position, creep and slip included"),
        Variable(f"dy_{w}", "output", unit="m", description=f"lateral offset of the {w} wheel from the rail centre line"),
        Variable(f"yaw_{w}", "output", unit="rad", description=f"yaw angle of the {w} wheel relative to the rail"),
        Variable(f"xi_{w}", "output", description=f"longitudinal creepage (V - omega r_roll) / |V|_eps of the {w} wheel"),
        Variable(f"eta_{w}", "output", description=f"lateral creepage of the {w} wheel"),
        Variable(f"Fx_law_{w}", "output", unit="N",
                 description=f"longitudinal force of the local creep law the crane integrates, {w} wheel"),
        Variable(f"Fy_law_{w}", "output", unit="N",
                 description=f"lateral force of the local creep law the crane integrates, {w} wheel"),
    )


VARIABLES = table(
    *(Variable(name, "parameter", unit=PARAMETERS[name].unit, start=entry.value, description=PARAMETERS[name].description)
      for name, entry in PAPER_CRANE.items()),
    *_INPUTS,
    *_wheel_outputs("front"),
    *_wheel_outputs("rear"),
    Variable("x", "output", unit="m", description="travel position of the traverse centre"),
    Variable("tracking_error", "output", unit="m", description="x_ref - x: the drive's position error"),
    Variable("T_motor", "output", unit="N.m", description="motor torque after the torque limit"),
    Variable("omega_motor", "output", unit="rad/s", description="motor speed, gear_ratio times the front wheel's"),
    Variable("torque_limited", "output", description="1 while the torque limit clips the controller's command, else 0"),
    Variable("mast_tip_dx", "output", unit="m", description="deflection of the mast top relative to the clamp, +x"),
    Variable("mast_base_moment", "output", unit="N.m",
             description="moment of the mast, top traverse and carriage loads about the clamp (+ loads the front wheel)"),
)

PARAMETER_NAMES = tuple(v.name for v in VARIABLES if v.causality == "parameter")
INPUT_NAMES = tuple(v.name for v in VARIABLES if v.causality == "input")
OUTPUT_NAMES = tuple(v.name for v in VARIABLES if v.causality == "output")

#: State: mast modal coordinates q (m), their rates, lateral y (m), yaw psi (rad), their rates,
#: travel position x (m) and speed v (m/s), the traverse acceleration of the last step (m/s2,
#: for the wheel loads), wheel speeds (rad/s), wheel angles (rad), the speed controller's
#: integral (rad).
STATE_NAMES = (*(f"q{i}" for i in range(N_MODES)), *(f"qd{i}" for i in range(N_MODES)),
               "y", "psi", "vy", "psi_rate", "x", "v", "a_last", "omega_front", "omega_rear",
               "theta_front", "theta_rear", "e_speed")
_NX = len(STATE_NAMES)
_I = {name: k for k, name in enumerate(STATE_NAMES)}
_IQ, _IQD = slice(0, N_MODES), slice(N_MODES, 2 * N_MODES)
#: The unknowns of a step's implicit equations: the velocities and the controller integral.
_IMPLICIT = ("v", *(f"qd{i}" for i in range(N_MODES)), "omega_front", "omega_rear", "vy", "psi_rate", "e_speed")


def _bounded(P: dict, name: str) -> tuple[ca.SX, str]:
    """The rule of a parameter's bounds in components.crane_params.PARAMETERS, and its message."""
    bounds = PARAMETERS[name].bounds
    flags = []
    if bounds.low is not None:
        flags.append(P[name] > bounds.low if bounds.low_open else P[name] >= bounds.low)
    if bounds.high is not None:
        flags.append(P[name] < bounds.high if bounds.high_open else P[name] <= bounds.high)
    return (flags[0] if len(flags) == 1 else ca.logic_and(*flags)), PARAMETERS[name].rule(name)


#: The parameters with bounds, in the order of the check codes (_rules).
BOUNDED = (("m_traverse", "m_mast", "m_top", "m_carriage", "L_mast", "EI_mast", "wheelbase", "z_carriage_max", "R0",
            "mu", "k_guide", "guide_clearance", "v_eps", "irr_wavelength_min", "J_wheel", "gear_ratio", "T_motor_max",
            "speed_gain", "speed_reset_time"),
           ("zeta_mast", "h_base", "h_traverse", "c_roll", "irr_rms"),
           ("J_motor", "gear_efficiency", "position_gain", "traction_control", "mu_bearing", "d_bearing"))


def _rules(P: dict) -> list[tuple[ca.SX, str]]:
    """Parameter rules and their messages (the order is the check code): each parameter's bounds
    and the rules between parameters (components.crane_params.ParameterInfo.relation)."""
    first, middle, last = BOUNDED
    rules = [_bounded(P, n) for n in first]
    rules.append((P["z_carriage_max"] <= P["L_mast"], "z_carriage_max must be <= L_mast (the carriage cannot go above the mast)"))
    rules += [_bounded(P, n) for n in middle]
    rules += [
        (P["irr_wavelength_max"] >= P["irr_wavelength_min"], "irr_wavelength_max must be >= irr_wavelength_min"),
        (ca.fabs(P["x_mast"]) < 0.5 * P["wheelbase"], "x_mast must lie inside the wheelbase (|x_mast| < wheelbase/2)"),
        (ca.fabs(P["x_traverse"]) < 0.5 * P["wheelbase"], "x_traverse must lie inside the wheelbase (|x_traverse| < wheelbase/2)"),
    ]
    rules += [_bounded(P, n) for n in last]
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


def _series_or(z, small, series, exact):
    """``exact(z)`` with its series below |z| < small (where the quotient loses digits)."""
    tiny = ca.fabs(z) < small
    z_safe = ca.if_else(tiny, 1.0, z)
    return ca.if_else(tiny, series(z), exact(z_safe))


def tanh_ratio_squared(z2):
    """tanh(z) / z as a function of z^2 >= 0, continued by its series 1 - z^2/3 at z -> 0
    (smooth, with finite derivatives at z = 0)."""
    tiny = z2 < 1e-8
    safe = ca.if_else(tiny, 1.0, z2)
    return ca.if_else(tiny, 1.0 - z2 / 3.0, ca.tanh(ca.sqrt(safe)) / ca.sqrt(safe))


def local_creep_law(F0, J, F_max, s0):
    """The local creep-force law the crane integrates over one communication step (DESIGN 5.5).

    Given the contact's tangential solution at the creepage s0 = (xi0, eta0): the forces
    F0 = (Fx0, Fy0), their Jacobian J = dF/ds (2 x 2) and the saturation F_max = mu N, the law is

        F(s) = F_max tanh(|u|) u / |u|,   u = u0 + A (s - s0),

    a combined-slip law of the Shen-Hedrick-Elkins kind (one magnitude saturating at mu N in the
    direction of u: a longitudinal force near mu N leaves little lateral force), fitted at s0:
    u0 = tanh^-1(|F0| / F_max) F0 / |F0| gives F(s0) = F0, and A = D^-1 J / F_max with
    D = tanh(r)/r (I - e e^T) + sech^2(r) e e^T (r = |u0|, e = u0 / r, the Jacobian of
    w -> tanh|w| w/|w| at u0) gives dF/ds(s0) = J.  |F0| is capped at LAW_SATURATION F_max,
    where D is still invertible.  At F0 = 0 and J = -diag(f11, f22) it is Kalker's linear
    theory saturated by tanh.

    Returns (u0, A, F_max): the law's affine argument and scale (``law_force`` evaluates it)."""
    fm = ca.fmax(F_max, 1.0)
    magnitude = ca.sqrt(F0[0] ** 2 + F0[1] ** 2)
    tiny = magnitude < 1e-12 * fm
    e = ca.if_else(tiny, ca.vertcat(1.0, 0.0), F0 / ca.if_else(tiny, 1.0, magnitude))
    r = ca.atanh(ca.fmin(magnitude / fm, LAW_SATURATION))
    inverse_ratio = _series_or(r, 1e-4, lambda t: 1.0 + t * t / 3.0, lambda t: t / ca.tanh(t))
    eeT = ca.mtimes(e, e.T)
    d_inverse = inverse_ratio * (ca.DM.eye(2) - eeT) + ca.cosh(r) ** 2 * eeT
    return r * e, ca.mtimes(d_inverse, J) / fm, fm


def law_force(law, s, secant_at=None):
    """F(s) of ``local_creep_law``'s (u0, A, F_max) law, and the argument u (s - s0 included by
    the caller: ``s`` is s - s0).  With ``secant_at`` (a creepage offset) the secant
    F_max tanh(|u|)/|u| is taken there: linear in ``s``, for the implicit step's passes."""
    u0, A, fm = law
    u = u0 + ca.mtimes(A, s)
    at = u if secant_at is None else u0 + ca.mtimes(A, secant_at)
    return fm * tanh_ratio_squared(at[0] ** 2 + at[1] ** 2) * u, u


class _Crane:
    """The symbolic crane: parameters and inputs by name, the mast, drive and lateral equations."""

    def __init__(self, p: ca.SX, u: ca.SX):
        self.P = {n: p[k] for k, n in enumerate(PARAMETER_NAMES)}
        self.U = {n: u[k] for k, n in enumerate(INPUT_NAMES)}
        P, U = self.P, self.U
        self.m_c = P["m_carriage"] + U["m_payload"]
        self.m_total = P["m_traverse"] + P["m_mast"] + P["m_top"] + self.m_c
        self.z_c = ca.fmin(ca.fmax(U["z_ref"], 0), P["z_carriage_max"])
        phi, d1, d2 = mode_shapes(self.z_c / P["L_mast"], ca)
        self.phi_c, self.d1_c, self.d2_c = ca.vertcat(*phi), ca.vertcat(*d1), ca.vertcat(*d2)
        self.phi_tip = ca.DM(_PHI_TIP)
        self.int_phi = ca.DM(_INT_PHI)
        self.int_xi_phi = ca.DM(_INT_XI_PHI)
        # rotational inertia at the wheels: the front carries motor and gearbox, reflected
        self.J = {"front": P["J_wheel"] + P["gear_ratio"] ** 2 * P["J_motor"], "rear": P["J_wheel"]}
        self.m_lat = self.m_total
        self.j_yaw = (P["m_traverse"] + P["m_top"]) * P["wheelbase"] ** 2 / 12.0 \
            + (P["m_mast"] + self.m_c) * P["x_mast"] ** 2 + P["m_traverse"] * P["x_traverse"] ** 2
        self.law = {w: local_creep_law(ca.vertcat(U[f"Fx_c_{w}"], U[f"Fy_c_{w}"]),
                                       ca.vertcat(ca.horzcat(U[f"dFx_dxi_{w}"], U[f"dFx_deta_{w}"]),
                                                  ca.horzcat(U[f"dFy_dxi_{w}"], U[f"dFy_deta_{w}"])),
                                       U[f"F_max_{w}"], None) for w in WHEELS}
        self.s0 = {w: ca.vertcat(U[f"xi_c_{w}"], U[f"eta_c_{w}"]) for w in WHEELS}

    # --- mast -----------------------------------------------------------------------------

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

    def mast_acceleration(self, q, qd, a):
        """q'' from the modal equations at (q, q') and the traverse acceleration a."""
        M, Cv, Kq, Gamma = self.mast_matrices()
        return ca.solve(M, -ca.mtimes(Cv, qd) - ca.mtimes(Kq, q) - Gamma * a)

    def carriage_transport(self, q, qd):
        """e_c: the carriage's horizontal acceleration beyond a + phi(xi_c).q'' from its motion
        along the deflected mast (Coriolis and transport terms)."""
        U, L = self.U, self.P["L_mast"]
        vz, az = U["vz_ref"], U["az_ref"]
        return 2.0 * vz / L * ca.dot(self.d1_c, qd) + ca.dot(self.d2_c * vz ** 2 / L ** 2 + self.d1_c * az / L, q)

    def loads(self, q, qd, a):
        """Wheel loads and mast base moment from d'Alembert equilibrium at traverse acceleration a."""
        P, U, L = self.P, self.U, self.P["L_mast"]
        qdd = self.mast_acceleration(q, qd, a)
        az = U["az_ref"]
        u_tip = ca.dot(self.phi_tip, q)
        a_tip = a + ca.dot(self.phi_tip, qdd)
        u_c = ca.dot(self.phi_c, q)
        a_c = a + ca.dot(self.phi_c, qdd) + self.carriage_transport(q, qd)
        mast_inertia = P["m_mast"] * (a + ca.dot(self.int_phi, qdd)) + P["m_top"] * a_tip + self.m_c * a_c
        base_moment = GRAVITY * (P["m_mast"] * ca.dot(self.int_phi, q) + P["m_top"] * u_tip) \
            + self.m_c * u_c * (GRAVITY + az) \
            - P["m_mast"] * L * (0.5 * a + ca.dot(self.int_xi_phi, qdd)) \
            - P["m_top"] * L * a_tip - self.m_c * self.z_c * a_c
        mast_weight = (P["m_mast"] + P["m_top"]) * GRAVITY + self.m_c * (GRAVITY + az)
        weight = P["m_traverse"] * GRAVITY + mast_weight
        moment = P["m_traverse"] * (P["x_traverse"] * GRAVITY - P["h_traverse"] * a) \
            + P["x_mast"] * mast_weight - P["h_base"] * mast_inertia + base_moment
        return dict(N_front=0.5 * weight + moment / P["wheelbase"], N_rear=0.5 * weight - moment / P["wheelbase"],
                    mast_tip_dx=u_tip, mast_base_moment=base_moment, mast_inertia=mast_inertia)

    # --- drive -------------------------------------------------------------------------------

    def drive(self, x, omega_front, e_speed, n_front):
        """Motor torque (after the limit), the controller's command and the torque the gearbox
        passes to the front wheel (module docstring, DESIGN 5.4)."""
        P, U = self.P, self.U
        i, eta, R0 = P["gear_ratio"], P["gear_efficiency"], P["R0"]
        omega_ref = i * (U["v_ref"] + P["position_gain"] * (U["x_ref"] - x)) / R0
        error = omega_ref - i * omega_front
        feed_forward = U["a_ref"] * (self.m_total * R0 ** 2 + self.J["front"] + self.J["rear"]) / (R0 * i * eta)
        command = feed_forward + P["speed_gain"] * (error + e_speed / P["speed_reset_time"])
        traction = P["traction_control"] * P["mu"] * ca.fmax(n_front, 0) * R0 / (i * eta)
        limit = ca.if_else(P["traction_control"] > 0, ca.fmin(P["T_motor_max"], traction), P["T_motor_max"])
        torque = ca.fmax(-limit, ca.fmin(limit, command))
        gear_loss = (1.0 - eta) * i * ca.fabs(torque) * ca.tanh(omega_front * R0 / P["v_eps"])
        return dict(torque=torque, command=command, error=error, wheel_torque=i * torque - gear_loss,
                    gear_loss=gear_loss, limited=ca.if_else(ca.fabs(command) > limit, 1.0, 0.0))

    def resisting_torque(self, w, omega, normal_force):
        """Rolling resistance c_roll N r and bearing friction mu_b N d_b / 2 against the rotation."""
        P = self.P
        r = self.U[f"r_roll_{w}"]
        lever = P["c_roll"] * r + 0.5 * P["mu_bearing"] * P["d_bearing"]
        return lever * ca.fmax(normal_force, 0) * ca.tanh(omega * r / P["v_eps"])

    # --- wheels on the rail ------------------------------------------------------------------

    def wheel_kinematics(self, w, x, v, omega, lat, speed=None):
        """dy, the rail's slope, and the creepages (xi, eta) of wheel w; ``speed`` is |v|_eps
        (default from v)."""
        P = self.P
        lever = (1.0 if w == "front" else -1.0) * 0.5 * P["wheelbase"]
        y_rail, slope = rail_alignment(x + lever, P)
        speed = ca.sqrt(v * v + P["v_eps"] ** 2) if speed is None else speed
        dy = lat[0] + lever * lat[1] - y_rail
        xi = (v - omega * self.U[f"r_roll_{w}"]) / speed
        eta = (lat[2] + lever * lat[3] - v * lat[1]) / speed
        return dict(lever=lever, dy=dy, slope=slope, s=ca.vertcat(xi, eta), slip_speed=speed)

    def creep_force(self, w, s, secant_at=None):
        """The local law's (Fx, Fy) of wheel w at creepage s (secant frozen at ``secant_at``)
        and its argument u."""
        return law_force(self.law[w], s - self.s0[w], None if secant_at is None else secant_at - self.s0[w])

    def guide_force(self, dy):
        return -self.P["k_guide"] * guide_dead_zone(dy, self.P["guide_clearance"])


def _split(x):
    """The state vector by name."""
    return {name: x[k] for name, k in _I.items()}


def _step_residual(crane: _Crane, x0, w1, frozen, h):
    """The step's implicit equations R(w1) = 0 (module docstring) for the unknowns ``_IMPLICIT``
    at the end of the step, the creep laws' secants and |v|_eps frozen at ``frozen`` (same layout
    as w1); also the new full state."""
    P, U = crane.P, crane.U
    s0 = _split(x0)
    new = dict(zip(_IMPLICIT, ca.vertsplit(w1)))
    fz = dict(zip(_IMPLICIT, ca.vertsplit(frozen)))
    q0, qd0 = x0[_IQ], x0[_IQD]
    qd1 = ca.vertcat(*[new[f"qd{i}"] for i in range(N_MODES)])
    q1 = q0 + 0.5 * h * (qd0 + qd1)
    q_mid, qd_mid = 0.5 * (q0 + q1), 0.5 * (qd0 + qd1)
    x1 = s0["x"] + 0.5 * h * (s0["v"] + new["v"])
    lat1 = ca.vertcat(s0["y"] + h * new["vy"], s0["psi"] + h * new["psi_rate"], new["vy"], new["psi_rate"])
    lat_f = ca.vertcat(s0["y"] + h * fz["vy"], s0["psi"] + h * fz["psi_rate"], fz["vy"], fz["psi_rate"])
    x_f = s0["x"] + 0.5 * h * (s0["v"] + fz["v"])
    loads0 = crane.loads(q0, qd0, s0["a_last"])
    normal = {"front": loads0["N_front"], "rear": loads0["N_rear"]}
    speed_f = ca.sqrt(fz["v"] ** 2 + P["v_eps"] ** 2)

    force_x = force_y = moment = 0
    wheel_eq, u = {}, {}
    for w in WHEELS:
        kin = crane.wheel_kinematics(w, x1, new["v"], new[f"omega_{w}"], lat1, speed_f)
        kin_f = crane.wheel_kinematics(w, x_f, fz["v"], fz[f"omega_{w}"], lat_f, speed_f)
        F, u[w] = crane.creep_force(w, kin["s"], secant_at=kin_f["s"])
        guide = crane.guide_force(kin["dy"])
        force_x += F[0]
        force_y += F[1] + guide
        moment += kin["lever"] * (F[1] + guide) + U[f"Mz_c_{w}"]
        wheel_eq[w] = (F[0], crane.resisting_torque(w, new[f"omega_{w}"], normal[w]))
    drive = crane.drive(x1, new["omega_front"], new["e_speed"], normal["front"])

    M, Cv, Kq, Gamma = crane.mast_matrices()
    dv = new["v"] - s0["v"]
    residual = ca.vertcat(
        crane.m_total * dv + ca.dot(Gamma, qd1 - qd0) + h * crane.m_c * crane.carriage_transport(q_mid, qd_mid) - h * force_x,
        Gamma * dv + ca.mtimes(M, qd1 - qd0) + h * ca.mtimes(Cv, qd_mid) + h * ca.mtimes(Kq, q_mid),
        crane.J["front"] * (new["omega_front"] - s0["omega_front"])
        - h * (drive["wheel_torque"] - U["r_roll_front"] * wheel_eq["front"][0] - wheel_eq["front"][1]),
        crane.J["rear"] * (new["omega_rear"] - s0["omega_rear"])
        - h * (-U["r_roll_rear"] * wheel_eq["rear"][0] - wheel_eq["rear"][1]),
        crane.m_lat * (new["vy"] - s0["vy"]) - h * force_y,
        crane.j_yaw * (new["psi_rate"] - s0["psi_rate"]) - h * moment,
        new["e_speed"] - s0["e_speed"] - h * (drive["error"] + (drive["torque"] - drive["command"]) / P["speed_gain"]),
    )
    state = dict(s0)
    state.update({f"q{i}": q1[i] for i in range(N_MODES)})
    state.update({f"qd{i}": qd1[i] for i in range(N_MODES)})
    state.update(y=lat1[0], psi=lat1[1], vy=new["vy"], psi_rate=new["psi_rate"], x=x1, v=new["v"], a_last=dv / h,
                 omega_front=new["omega_front"], omega_rear=new["omega_rear"], e_speed=new["e_speed"],
                 theta_front=s0["theta_front"] + 0.5 * h * (s0["omega_front"] + new["omega_front"]),
                 theta_rear=s0["theta_rear"] + 0.5 * h * (s0["omega_rear"] + new["omega_rear"]))
    return residual, ca.vertcat(*[state[n] for n in STATE_NAMES]), u


def _symbols():
    return (ca.SX.sym("x", _NX), ca.SX.sym("u", len(INPUT_NAMES)), ca.SX.sym("p", len(PARAMETER_NAMES)),
            ca.SX.sym("h"))


def _outputs(crane: _Crane, x) -> dict:
    """The output values at state x (module docstring)."""
    P, U = crane.P, crane.U
    s = _split(x)
    q, qd = x[_IQ], x[_IQD]
    lat = ca.vertcat(s["y"], s["psi"], s["vy"], s["psi_rate"])
    values = crane.loads(q, qd, s["a_last"])
    drive = crane.drive(s["x"], s["omega_front"], s["e_speed"], values["N_front"])
    values.update(x=s["x"], tracking_error=U["x_ref"] - s["x"], T_motor=drive["torque"],
                  omega_motor=P["gear_ratio"] * s["omega_front"], torque_limited=drive["limited"])
    for w in WHEELS:
        kin = crane.wheel_kinematics(w, s["x"], s["v"], s[f"omega_{w}"], lat)
        F, _ = crane.creep_force(w, kin["s"])
        values.update({f"V_{w}": s["v"], f"omega_{w}": s[f"omega_{w}"], f"s_roll_{w}": P["R0"] * s[f"theta_{w}"],
                       f"dy_{w}": kin["dy"], f"yaw_{w}": s["psi"] - kin["slope"], f"xi_{w}": kin["s"][0],
                       f"eta_{w}": kin["s"][1], f"Fx_law_{w}": F[0], f"Fy_law_{w}": F[1]})
    return values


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

    # init: at the reference position and speed, mast in quasi-static equilibrium
    # (K + H - K_g) q = -Gamma a_ref, crane centred on the rail and aligned with it, the
    # wheels rolling at their rolling radii without slip
    _, _, Kq, Gamma = crane.mast_matrices()
    q0 = ca.solve(Kq, -Gamma * U["a_ref"])
    half = 0.5 * P["wheelbase"]
    y_front, _ = rail_alignment(U["x_ref"] + half, P)
    y_rear, _ = rail_alignment(U["x_ref"] - half, P)
    psi0 = (y_front - y_rear) / P["wheelbase"]
    start = {f"q{i}": q0[i] for i in range(N_MODES)}
    start.update({name: 0 for name in STATE_NAMES if name not in start})
    start.update(y=0.5 * (y_front + y_rear), psi=psi0, vy=U["v_ref"] * psi0, x=U["x_ref"], v=U["v_ref"],
                 a_last=U["a_ref"], omega_front=U["v_ref"] / U["r_roll_front"], omega_rear=U["v_ref"] / U["r_roll_rear"])
    x0 = ca.vertcat(*[start[n] for n in STATE_NAMES])
    init = ca.Function("init", [p, u], [ca.cse(x0)], ["p", "u"], ["x0"])

    # step: passes on the implicit equations, first with the secants frozen at the last pass,
    # then exact Newton passes that are kept only where no wheel's slip reverses
    probe, frozen = ca.SX.sym("w_probe", len(_IMPLICIT)), ca.SX.sym("w_frozen", len(_IMPLICIT))
    residual, _, _ = _step_residual(crane, x, probe, frozen, h)
    jac = ca.jacobian(residual, probe)
    exact, _, law_args = _step_residual(crane, x, probe, probe, h)
    exact_jac = ca.jacobian(exact, probe)
    w = ca.vertcat(*[x[_I[n]] for n in _IMPLICIT])
    for _ in range(SECANT_PASSES):
        r_k = ca.substitute(residual, ca.vertcat(probe, frozen), ca.vertcat(w, w))
        j_k = ca.substitute(jac, ca.vertcat(probe, frozen), ca.vertcat(w, w))
        w = w - ca.solve(j_k, r_k)
    for _ in range(NEWTON_PASSES):
        candidate = w - ca.solve(ca.substitute(exact_jac, probe, w), ca.substitute(exact, probe, w))
        keeps = 1
        for wheel in WHEELS:
            before = ca.substitute(law_args[wheel], probe, w)
            after = ca.substitute(law_args[wheel], probe, candidate)
            keeps = ca.logic_and(keeps, ca.dot(before, after) >= 0)
        w = ca.if_else(keeps, candidate, w)
    _, x1, _ = _step_residual(crane, x, w, w, h)
    step = ca.Function("step", [x, u, p, h], [ca.cse(x1)], ["x", "u", "p", "h"], ["x_next"])

    values = _outputs(crane, x)
    y = ca.vertcat(*[values[n] for n in OUTPUT_NAMES])
    output = ca.Function("output", [x, u, p], [ca.cse(y)], ["x", "u", "p"], ["y"])
    return CasadiModel("crane", VARIABLES, check, init, step, output,
                       tuple(m for _, m in rules), MAX_STEP, rules=rule_flags, input_problems=input_problems)


def input_problems(p: np.ndarray, u_rows: np.ndarray) -> list[str]:
    """Problems of an input trajectory (rows u at the communication points): a carriage below
    the clamp or above its highest position, a negative payload, saturation or rolling radius."""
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
        if np.any(U[f"F_max_{w}"] < 0):
            problems.append(f"F_max_{w}: {U[f'F_max_{w}'].min():g} N, a friction limit must be >= 0")
        if np.any(U[f"r_roll_{w}"] <= 0):
            problems.append(f"r_roll_{w}: {U[f'r_roll_{w}'].min():g} m, a rolling radius must be > 0")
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


@lru_cache(maxsize=1)
def creep_law_function() -> ca.Function:
    """law(F0, J, F_max, s0, s) -> F: the local creep-force law of ``local_creep_law`` as a
    function (for tests and the DESIGN's figures)."""
    F0, s0, s = ca.SX.sym("F0", 2), ca.SX.sym("s0", 2), ca.SX.sym("s", 2)
    J, F_max = ca.SX.sym("J", 2, 2), ca.SX.sym("F_max")
    force, _ = law_force(local_creep_law(F0, J, F_max, s0), s - s0)
    return ca.Function("law", [F0, J, F_max, s0, s], [force], ["F0", "J", "F_max", "s0", "s"], ["F"])


def validate_crane_parameters(params: dict[str, float]) -> list[str]:
    """Every problem of a full crane parameter dict (empty list when valid)."""
    return build_casadi_model().problems(params)


def crane_parameters(name: str = "paper_crane", overrides: dict[str, float] | None = None) -> dict[str, float]:
    """A named crane parameter set with overrides, checked: raises ParameterError with all problems."""
    params = resolve_parameters(name, overrides)
    build_casadi_model().validate(params)
    return params


__all__ = ["VARIABLES", "STATE_NAMES", "N_MODES", "WHEELS", "CONTACT_LAW", "build_casadi_model", "mast_functions",
           "creep_law_function", "local_creep_law", "validate_crane_parameters", "crane_parameters", "input_problems",
           "cantilever_wavenumbers", "cantilever_tip_mass_wavenumber", "rail_alignment", "nominal_creep_start"]
