"""Tangential contact integrated exactly along each strip: the continuous limit of FASTSIM's
strip march (Kalker 1982, "A fast algorithm for the simplified theory of rolling contact",
Vehicle System Dynamics 11), solved zone by zone in closed form as in Kalker's strip theory and
in FaStrip (Sichani, Enblom and Berg 2016, "An alternative to FASTSIM for tangential solution of
the wheel-rail contact", Vehicle System Dynamics 54).

A patch is a set of lateral strips (issue 9's strip contract: y, w, xl, p_peak, q_peak); strip j covers
-xl..xl in the rolling direction x, leading edge at +xl.  Write xi_ = xl - x for the distance
rolled from the leading edge and use the angle psi with x = xl cos(psi) (psi = 0 at the leading
edge, pi at the trailing edge).

Simplified theory (Kalker 1982).  The surface displacement is L p (L1, L2 along x, y; spin
flexibility L3); FASTSIM marches p from the leading edge by the trial p + g d xi_ with the rigid
slip divided by the flexibilities, g(xi_) = -(xi/L1 - phi y/L3, eta/L2 + phi x/L3) =
(gx, gy0 + k xi_), k = phi / L3, gy0 = -(eta/L2 + phi xl/L3); a trial above the traction bound
B is scaled back onto it.  In the limit d xi_ -> 0:

- adhesion: dp/d xi_ = g, so p = p_r + (gx u, gy_r u + k u^2 / 2), u = xi_ - xi_r (quadratic in x
  with spin, linear without);
- slip: p = B e, |e| = 1.  The projection of p + g d xi_ onto the bound turns e by
  de/d xi_ = (g - (g.e) e) / B (the part of g perpendicular to e); the element slides while the
  trial pushes outward, g.e > dB/d xi_, and re-adheres where g.e < dB/d xi_;
- local slip s = L (p_trial - p) / dx -> (L1 ex, L2 ey) (g.e - dB/d xi_) in slip, 0 in adhesion.

Bounds: "elliptic" B = mu p_peak sqrt(1 - x^2/xl^2) = mu p_peak sin(psi) (the Hertzian pressure
of the strip), "parabolic" B = mu q_peak (1 - x^2/xl^2) = mu q_peak sin^2(psi) (Kalker's FASTSIM
parabola).  Slip onset, |p| = B, is |p|^2 - B^2 = 0, a polynomial of degree <= 4 in u whose known
root u = 0 (or double root at the leading edge) is divided out; its first upward crossing is
isolated between the critical points and closed by safeguarded Newton.  Without spin (g constant,
p parallel to g) it is explicit: with r = |g| xl / (mu p_peak), the elliptic bound gives slip
from x_s / xl = (r^2 - 1)/(r^2 + 1) to the trailing edge; with r = |g| xl / (mu q_peak) the
parabolic gives x_s / xl = r - 1 (slip from the leading edge when r >= 2); the slip zone keeps
e = g/|g| and its integrals (traction, moment, friction work) are elementary.

With spin the direction turns along the slip zone and has no closed form.  In psi,
d theta/d psi = J (g . e_perp), J = (d xi_/d psi) / B, which is xl / (mu p_peak) (elliptic) or
xl / (mu q_peak sin psi) (parabolic): regular for the elliptic bound, singular at the parabolic
bound's edges, and stiff deep in slip (e relaxes onto g/|g| at the rate J |g|).  With the half
angle z = (cos, sin)(theta/2) the equation is LINEAR, z' = (J/2) [[gx, gy], [gy, -gx]] z (a
Riccati equation for tan(theta/2)), so each step is a fourth-order Magnus step (two Gauss nodes,
commutator term; Blanes, Casas, Oteo and Ros 2009) with the 2 x 2 exponential in closed form:
exact without spin, stable for any creepage (the commutator term is dropped where it would
outgrow the relaxation, leaving exponential midpoint).  A slip zone from psi_s takes
ceil(SLIP_SUBSTEPS (pi - psi_s) / pi) Simpson pairs of such steps (parabolic: at least 2); the
bound, pressure and moment weights are smooth in psi (sin^n psi), so Simpson on them is
accurate.  Re-adhesion is tested at
the nodes and located by regula falsi on the Magnus dense output.  Measured convergence (Hertz
patch, 12 strips, fourteen spin and combined cases from xi = 1e-4 with phi = 0.05 1/m to
spin-dominated full slip, against 256 pairs per pi; worst of Fx, Fy, Mz, P_fric): 8 pairs per pi
(the default) 1.1e-3 (elliptic) and 1.2e-3 (parabolic), 12 pairs 4e-5 and 7e-4, 6 pairs 1.6e-3
and 6e-3, 4 pairs 2.5e-2 and 2.1e-2 (tests/unit/contact/test_strip_tangential.py keeps 2e-3).

Outputs per strip (N/m unless stated): work = integral of p_bound |s| dx (p_bound the pressure
of the bound, so that P_fric = mu |V| sum_j work_j w_j exactly), vs (m/s) the traction-weighted
mean sliding speed |V| integral |p| |s| dx / integral |p| dx, slip_length (m), fx, fy (traction
integrated along the strip) and traction = integral |p| dx.  Conventions as fastsim.py: forces of
the rail on the wheel, creepages normalised by |V|, the patch solved in the frame of the rolling
direction (rotated by pi about z for V < 0: xi, eta, x, y change sign, phi does not), Mz about
the patch reference point, sum of (x py - y px) dA.

The Jacobian d(Fx, Fy, Mz)/d(xi, eta) (``jacobian=True``) is the derivative of this discrete
solution, carried alongside it in forward mode (tangent-linear code; Griewank and Walther 2008,
"Evaluating Derivatives", ch. 3): every quantity q of the strip carries dq/d(gx, gy0), the two
directions the creepages move (xi moves gx by -1/L1, eta moves gy0 by -1/L2).  Without spin it is
closed form: the integrand is continuous at the slip onset (|g| xi_s = B there), so the onset's
motion drops out (Leibniz's rule) and d(fx, fy)/dg = (xi_s^2/2) I + b_int (I - e e^T)/|g|.  With
spin the zone boundaries are differentiated too: the onset root by the implicit function theorem
(dU = -(df/dq)/(df/du) at the root), the psi grid of a slip zone through its start (node psi moves
by (pi - psi)/(pi - psi_s) of dpsi_s), the Magnus steps, the Simpson sums and the regula falsi of
re-adhesion step by step; the branches (zone counts, pair counts, clamps) are held, so the result
is the exact derivative of the solution wherever the solution is smooth, equal to its central
differences to their own truncation error.  In full slip without spin it is
b_int (I - e e^T)/|g|: zero along the slip direction, |F|/|s| across it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from components.contact.fastsim import FastsimResult
from components.variables import STRIPS_PER_PATCH

#: Simpson pairs of Magnus steps per pi of psi in a slip zone with spin (see the module docstring).
SLIP_SUBSTEPS = 8
#: Largest number of adhesion/slip zones per strip (spin can alternate them); past it, slip.
MAX_ZONES = 8
BOUNDS = ("elliptic", "parabolic")
#: Gauss-Legendre nodes on [0, 1] of the 2- and 4-point rules and the 4-point weights.
GL2 = (0.5 - 0.5 / math.sqrt(3.0), 0.5 + 0.5 / math.sqrt(3.0))
GL4_NODES = (0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
             0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526)
GL4_WEIGHTS = (0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461,
               0.5 * 0.6521451548625461, 0.5 * 0.3478548451374538)
NEWTON_ITERATIONS = 60
#: Slip onsets are located to this fraction of the bracket (m: 1e-12 of the strip length).
ROOT_TOLERANCE = 1e-12
#: sqrt(3)/6: the commutator weight of fourth-order Magnus with two Gauss nodes (Blanes et al.).
MAGNUS_COMMUTATOR = math.sqrt(3.0) / 6.0
READHESION_ITERATIONS = 4


@dataclass(frozen=True)
class StripTangentialResult(FastsimResult):
    """FastsimResult's patch totals and strips (strip_p: the strip's peak pressure p_peak), and
    per strip the slip length (m), the traction integrated along it, fx, fy (N/m), and
    integral |p| dx (N/m); strip arrays in the order of the input strips."""

    strip_slip_length: np.ndarray
    strip_fx: np.ndarray
    strip_fy: np.ndarray
    strip_traction: np.ndarray
    #: d(Fx, Fy, Mz)/d(xi, eta), rows Fx, Fy, Mz, columns xi, eta (None unless asked for)
    jacobian: np.ndarray | None = None


@dataclass
class _Strip:
    """Integrals along one strip, in the frame of the rolling direction."""

    fx: float = 0.0
    fy: float = 0.0
    mz: float = 0.0
    work: float = 0.0
    traction: float = 0.0
    power: float = 0.0  # integral of |p| |s| dx (per unit |V|)
    slip_length: float = 0.0


class _StripTangent:
    """d(fx, fy, mz)/d(gx, gy0) of one strip's integrals, in the frame of the rolling direction."""

    def __init__(self):
        self.fx = [0.0, 0.0]
        self.fy = [0.0, 0.0]
        self.mz = [0.0, 0.0]


def _t_unit(vx, vy, dvx, dvy, norm):
    """Tangent of v / |v| (norm = |v|): (dv - e (e . dv)) / |v|."""
    ex, ey = vx / norm, vy / norm
    dex, dey = [0.0, 0.0], [0.0, 0.0]
    for t in range(2):
        along = ex * dvx[t] + ey * dvy[t]
        dex[t] = (dvx[t] - ex * along) / norm
        dey[t] = (dvy[t] - ey * along) / norm
    return dex, dey


def _horner(c, u):
    value = 0.0
    for coefficient in reversed(c):
        value = value * u + coefficient
    return value


def _newton_root(c, lo, hi):
    """The root of the polynomial c (ascending) in [lo, hi], c(lo) <= 0 < c(hi), monotone
    between: Newton steps kept inside the shrinking bracket (bisection otherwise)."""
    dc = [i * c[i] for i in range(1, len(c))]
    scale = hi
    u = 0.5 * (lo + hi)
    for _ in range(NEWTON_ITERATIONS):
        f = _horner(c, u)
        if f == 0.0:
            return u
        if f > 0.0:
            hi = u
        else:
            lo = u
        d = _horner(dc, u)
        step_ok = d != 0.0
        u_new = u - f / d if step_ok else 0.5 * (lo + hi)
        if not (lo < u_new < hi):
            u_new = 0.5 * (lo + hi)
        if abs(u_new - u) <= ROOT_TOLERANCE * scale or hi - lo <= ROOT_TOLERANCE * scale:
            return u_new
        u = u_new
    return u


def _first_upward_root(c, upper):
    """First u in [0, upper] where the cubic c (4 coefficients, ascending) crosses from <= 0
    to > 0; 0 if c(0) > 0; upper if it never does.  Monotone pieces between the critical points
    (roots of the quadratic derivative) each hold at most one crossing."""
    if c[0] > 0.0 or (c[0] == 0.0 and (c[1] > 0.0 or (c[1] == 0.0 and c[2] > 0.0))):
        return 0.0
    breaks = []
    d1, d2, d3 = c[1], 2.0 * c[2], 3.0 * c[3]
    if d3 != 0.0:
        disc = d2 * d2 - 4.0 * d3 * d1
        if disc > 0.0:
            q = -0.5 * (d2 + math.copysign(math.sqrt(disc), d2))
            r1, r2 = q / d3, d1 / q
            breaks = sorted(r for r in (r1, r2) if 0.0 < r < upper)
    elif d2 != 0.0:
        r = -d1 / d2
        if 0.0 < r < upper:
            breaks = [r]
    lo, f_lo = 0.0, _horner(c, 0.0)
    for hi in breaks + [upper]:
        f_hi = _horner(c, hi)
        if f_lo <= 0.0 < f_hi:
            return _newton_root(c, lo, hi)
        lo, f_lo = hi, f_hi
    return upper


def _half_angle(ex, ey):
    """(cos, sin) of half the angle of the unit vector e."""
    if ex > -0.5:
        c = math.sqrt(0.5 * (1.0 + ex))
        return c, ey / (2.0 * c)
    s = math.sqrt(0.5 * (1.0 - ex))
    s = s if ey >= 0.0 else -s
    return ey / (2.0 * s), s


def _norm(a, b):
    return math.sqrt(a * a + b * b)


def _rotate(c, s, rot):
    """(cos, sin) of psi + eps from those of psi and rot = (cos, sin)(eps)."""
    return c * rot[0] - s * rot[1], s * rot[0] + c * rot[1]


def _magnus_step(zc, zs, h, c1, s1, c2, s2, elliptic, xl, m, gx, gy0, k):
    """Half-angle vector z = (cos, sin)(theta/2) advanced over a psi step h by fourth-order
    Magnus (Gauss nodes with cos, sin = c1, s1 and c2, s2) on z' = (J/2) [[gx, gy], [gy, -gx]] z,
    J = (d xi_/d psi) / B; the commutator term is dropped where it would outgrow the relaxation
    (stiff: second order, still stable)."""
    if h <= 0.0:
        return zc, zs
    if elliptic:
        j1 = j2 = xl / m
    else:
        j1, j2 = xl / (m * s1), xl / (m * s2)
    a1, a2 = 0.5 * j1 * gx, 0.5 * j2 * gx
    b1, b2 = 0.5 * j1 * (gy0 + k * xl * (1.0 - c1)), 0.5 * j2 * (gy0 + k * xl * (1.0 - c2))
    alpha, beta = 0.5 * h * (a1 + a2), 0.5 * h * (b1 + b2)
    gamma = MAGNUS_COMMUTATOR * h * h * (a2 * b1 - b2 * a1)
    sigma2 = alpha * alpha + beta * beta
    if gamma * gamma > 0.25 * sigma2:
        gamma = 0.0
    r = math.sqrt(sigma2 - gamma * gamma)
    decay = math.exp(-2.0 * r)
    even = 0.5 * (1.0 + decay)
    odd = (1.0 - decay) / (2.0 * r) if r > 1e-3 else 1.0 - r + (2.0 / 3.0) * r * r - r * r * r / 3.0
    nc = even * zc + odd * (alpha * zc + (beta + gamma) * zs)
    ns = even * zs + odd * ((beta - gamma) * zc - alpha * zs)
    norm = 1.0 / _norm(nc, ns)
    return nc * norm, ns * norm


def _magnus_step_t(zc, zs, dz, h, dh, c1, s1, dp1, c2, s2, dp2, elliptic, xl, m, gx, gy0, k, dgx, dgy0):
    """_magnus_step with its tangent: dz = d(zc, zs)/d(gx, gy0) (dz[t] = (dzc, dzs)) carried
    through a step whose length h and Gauss-node angles move by dh, dp1, dp2.  Returns
    (zc, zs, dz)."""
    if h <= 0.0:
        return zc, zs, dz
    if elliptic:
        j1 = j2 = xl / m
        dj1 = dj2 = (0.0, 0.0)
    else:
        j1, j2 = xl / (m * s1), xl / (m * s2)
        dj1 = tuple(-j1 * c1 * dp1[t] / s1 for t in range(2))
        dj2 = tuple(-j2 * c2 * dp2[t] / s2 for t in range(2))
    G1, G2 = gy0 + k * xl * (1.0 - c1), gy0 + k * xl * (1.0 - c2)
    a1, a2 = 0.5 * j1 * gx, 0.5 * j2 * gx
    b1, b2 = 0.5 * j1 * G1, 0.5 * j2 * G2
    alpha, beta = 0.5 * h * (a1 + a2), 0.5 * h * (b1 + b2)
    gamma = MAGNUS_COMMUTATOR * h * h * (a2 * b1 - b2 * a1)
    sigma2 = alpha * alpha + beta * beta
    kept = not (gamma * gamma > 0.25 * sigma2)
    if not kept:
        gamma = 0.0
    r = math.sqrt(sigma2 - gamma * gamma)
    decay = math.exp(-2.0 * r)
    even = 0.5 * (1.0 + decay)
    series = not r > 1e-3
    odd = (1.0 - decay) / (2.0 * r) if not series else 1.0 - r + (2.0 / 3.0) * r * r - r * r * r / 3.0
    P = alpha * zc + (beta + gamma) * zs
    Q = (beta - gamma) * zc - alpha * zs
    nc = even * zc + odd * P
    ns = even * zs + odd * Q
    norm = 1.0 / _norm(nc, ns)
    zc_new, zs_new = nc * norm, ns * norm
    dz_new = []
    for t in range(2):
        da1 = 0.5 * (dj1[t] * gx + j1 * dgx[t])
        da2 = 0.5 * (dj2[t] * gx + j2 * dgx[t])
        db1 = 0.5 * (dj1[t] * G1 + j1 * (dgy0[t] + k * xl * s1 * dp1[t]))
        db2 = 0.5 * (dj2[t] * G2 + j2 * (dgy0[t] + k * xl * s2 * dp2[t]))
        dalpha = 0.5 * (dh[t] * (a1 + a2) + h * (da1 + da2))
        dbeta = 0.5 * (dh[t] * (b1 + b2) + h * (db1 + db2))
        dgamma = (MAGNUS_COMMUTATOR * (2.0 * h * dh[t] * (a2 * b1 - b2 * a1)
                                       + h * h * (da2 * b1 + a2 * db1 - db2 * a1 - b2 * da1)) if kept else 0.0)
        dr = (alpha * dalpha + beta * dbeta - gamma * dgamma) / r if r > 0.0 else 0.0
        ddecay = -2.0 * decay * dr
        deven = 0.5 * ddecay
        dodd = (-ddecay - 2.0 * odd * dr) / (2.0 * r) if not series else (-1.0 + (4.0 / 3.0) * r - r * r) * dr
        dzc, dzs = dz[t]
        dP = dalpha * zc + alpha * dzc + (dbeta + dgamma) * zs + (beta + gamma) * dzs
        dQ = (dbeta - dgamma) * zc + (beta - gamma) * dzc - dalpha * zs - alpha * dzs
        dnc = deven * zc + even * dzc + dodd * P + odd * dP
        dns = deven * zs + even * dzs + dodd * Q + odd * dQ
        along = zc_new * dnc + zs_new * dns
        dz_new.append(((dnc - zc_new * along) * norm, (dns - zs_new * along) * norm))
    return zc_new, zs_new, dz_new


def _node_t(elliptic, y, xl, m, gx, gy0, k, c, s, dpsi, zc, zs, dz, dgx, dgy0):
    """Tangents of _node's fx, fy, mz integrands and of the sliding test (indices 0, 1, 2, 5),
    at an angle that moves by dpsi with a direction that moves by dz: four pairs."""
    ex, ey = zc * zc - zs * zs, 2.0 * zc * zs
    bd = m * s * xl * s if elliptic else m * s * s * xl * s
    gy = gy0 + k * xl * (1.0 - c)
    out = ([0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])
    for t in range(2):
        dc, ds = -s * dpsi[t], c * dpsi[t]
        dzc, dzs = dz[t]
        dex, dey = 2.0 * (zc * dzc - zs * dzs), 2.0 * (dzc * zs + zc * dzs)
        dbd = 2.0 * m * xl * s * ds if elliptic else 3.0 * m * xl * s * s * ds
        dbbd = m * m * (ds * c + s * dc) if elliptic else 2.0 * m * m * (3.0 * s * s * ds * c + s * s * s * dc)
        dgy = dgy0[t] - k * xl * dc
        out[0][t] = dbd * ex + bd * dex
        out[1][t] = dbd * ey + bd * dey
        out[2][t] = dbd * (xl * c * ey - y * ex) + bd * (xl * dc * ey + xl * c * dey - y * dex)
        out[3][t] = dbd * (gx * ex + gy * ey) + bd * (dgx[t] * ex + gx * dex + dgy * ey + gy * dey) - dbbd
    return out


def _simpson_t(dst, width, dwidth, fa, dfa, fm, dfm, fb, dfb):
    """Tangent of _simpson's fx, fy, mz sums (the width moving by dwidth)."""
    w = width / 6.0
    for t in range(2):
        dw = dwidth[t] / 6.0
        dst.fx[t] += dw * (fa[0] + 4.0 * fm[0] + fb[0]) + w * (dfa[0][t] + 4.0 * dfm[0][t] + dfb[0][t])
        dst.fy[t] += dw * (fa[1] + 4.0 * fm[1] + fb[1]) + w * (dfa[1][t] + 4.0 * dfm[1][t] + dfb[1][t])
        dst.mz[t] += dw * (fa[2] + 4.0 * fm[2] + fb[2]) + w * (dfa[2][t] + 4.0 * dfm[2][t] + dfb[2][t])


def _node(elliptic, y, xl, m, L1, L2, gx, gy0, k, c, s, zc, zs):
    """Integrands (per d psi) at the psi of cos, sin = c, s with half-angle direction z:
    traction components, moment, |p|, |p| |s| (per |V|), and the sliding test
    B (g.e - dB/d xi_) d xi_/d psi (< 0: the element adheres)."""
    ex, ey = zc * zc - zs * zs, 2.0 * zc * zs
    bd = m * s * xl * s if elliptic else m * s * s * xl * s
    bbd = m * m * s * c if elliptic else 2.0 * m * m * s * s * s * c
    gy = gy0 + k * xl * (1.0 - c)
    slide = bd * (gx * ex + gy * ey) - bbd
    power = (slide if slide > 0.0 else 0.0) * _norm(L1 * ex, L2 * ey)
    return (bd * ex, bd * ey, bd * (xl * c * ey - y * ex), bd, power, slide)


def _simpson(st, mu, width, fa, fm, fb):
    w = width / 6.0
    st.fx += w * (fa[0] + 4.0 * fm[0] + fb[0])
    st.fy += w * (fa[1] + 4.0 * fm[1] + fb[1])
    st.mz += w * (fa[2] + 4.0 * fm[2] + fb[2])
    st.traction += w * (fa[3] + 4.0 * fm[3] + fb[3])
    power = w * (fa[4] + 4.0 * fm[4] + fb[4])
    st.power += power
    st.work += power / mu


def _pair(args, za, ca, sa, width):
    """Magnus from psi_a over width/2 to the midpoint and on to psi_a + width, with direct
    trigonometry (the re-adhesion path): (cm, sm, zm), (cb, sb, zb)."""
    half = 0.5 * width
    out, z, c, s = [], za, ca, sa
    for _ in range(2):
        psi = math.atan2(s, c)
        p1, p2 = psi + GL2[0] * half, psi + GL2[1] * half
        z = _magnus_step(*z, half, math.cos(p1), math.sin(p1), math.cos(p2), math.sin(p2), *args)
        c, s = math.cos(psi + half), math.sin(psi + half)
        out.append((c, s, z))
    return out


def _pair_t(args, za, dza, ca, sa, dpsi_a, width, dwidth, dgx, dgy0):
    """_pair with tangents: ((cm, sm, zm, dzm, dpsi_m), (cb, sb, zb, dzb, dpsi_b))."""
    half = 0.5 * width
    dhalf = [0.5 * dwidth[t] for t in range(2)]
    out, z, dz, c, s, dpsi = [], za, dza, ca, sa, dpsi_a
    for _ in range(2):
        psi = math.atan2(s, c)
        p1, p2 = psi + GL2[0] * half, psi + GL2[1] * half
        dp1 = [dpsi[t] + GL2[0] * dhalf[t] for t in range(2)]
        dp2 = [dpsi[t] + GL2[1] * dhalf[t] for t in range(2)]
        zc, zs, dz = _magnus_step_t(*z, dz, half, dhalf, math.cos(p1), math.sin(p1), dp1, math.cos(p2), math.sin(p2),
                                    dp2, *args, dgx, dgy0)
        z = (zc, zs)
        c, s = math.cos(psi + half), math.sin(psi + half)
        dpsi = [dpsi[t] + dhalf[t] for t in range(2)]
        out.append((c, s, z, dz, dpsi))
    return out


def _slip_zone(st, elliptic, y, xl, m, mu, L1, L2, gx, gy0, k, xi_start, ex, ey, substeps,
               readhesion=True, tangent=None):
    """Slip zone from xi_start (direction e) towards the trailing edge in Simpson pairs of
    Magnus steps, ceil(substeps (pi - psi_start) / pi) of them and at least 2 for the parabolic
    bound (its rate J ~ 1/sin psi is singular at the trailing edge, where the short slip zones of
    small creepage sit: 1 pair there errs by 5e-3 in power); the psi grid's cos and sin by
    rotation.  Returns the re-adhesion (psi, px, py), or None at the trailing edge.

    ``tangent`` = (dst, dgx, dgy0, dxi_start, dex, dey) carries the derivatives along (module
    docstring): dst takes the zone's d(fx, fy, mz), and the re-adhesion's (dpsi, dpx, dpy) are
    returned after (psi, px, py)."""
    args = (elliptic, xl, m, gx, gy0, k)
    node_args = (elliptic, y, xl, m, L1, L2, gx, gy0, k)
    cos_start = max(-1.0, min(1.0, 1.0 - xi_start / xl))
    sin_start = math.sqrt(max(xi_start * (2.0 * xl - xi_start), 0.0)) / xl
    psi_start = math.acos(cos_start)
    n_pairs = max(1 if elliptic else 2, math.ceil(substeps * (math.pi - psi_start) / math.pi - 1e-9))
    h = (math.pi - psi_start) / n_pairs
    half = 0.5 * h
    rot1 = (math.cos(GL2[0] * half), math.sin(GL2[0] * half))
    rot_half = (math.cos(half), math.sin(half))
    rot2 = (rot_half[0] * rot1[0] + rot_half[1] * rot1[1], rot_half[1] * rot1[0] - rot_half[0] * rot1[1])
    psi_a = psi_start
    ca, sa = cos_start, sin_start
    za = _half_angle(ex, ey)
    fa = _node(*node_args, ca, sa, *za)
    if tangent is not None:
        dst, dgx, dgy0, dxi_start, dex, dey = tangent
        targs = (elliptic, y, xl, m, gx, gy0, k)
        # x = xl cos(psi): d psi_s = d xi_s / (xl sin psi_s); the leading edge (sin 0) only
        # starts a slip zone whose onset does not move
        dpsi_start = [dxi_start[t] / (xl * sin_start) if sin_start > 0.0 else 0.0 for t in range(2)]

        def dpsi_at(fraction):  # node psi_s + fraction (pi - psi_s)
            return [(1.0 - fraction) * dpsi_start[t] for t in range(2)]

        dh = [-dpsi_start[t] / n_pairs for t in range(2)]
        dhalf = [0.5 * dh[t] for t in range(2)]
        # e = (cos, sin)(theta), z = (cos, sin)(theta/2): dz = (d theta / 2) (-zs, zc)
        dza = [(-0.5 * (ex * dey[t] - ey * dex[t]) * za[1], 0.5 * (ex * dey[t] - ey * dex[t]) * za[0]) for t in range(2)]
        dfa = _node_t(*targs, ca, sa, dpsi_start, *za, dza, dgx, dgy0)
        dpsi_a = dpsi_start
    for i in range(n_pairs):
        last = i == n_pairs - 1
        psi_b = math.pi if last else psi_start + (i + 1) * h
        c1, s1 = _rotate(ca, sa, rot1)
        c2, s2 = _rotate(ca, sa, rot2)
        cm, sm = _rotate(ca, sa, rot_half)
        zm = _magnus_step(*za, half, c1, s1, c2, s2, *args)
        c3, s3 = _rotate(cm, sm, rot1)
        c4, s4 = _rotate(cm, sm, rot2)
        cb, sb = (-1.0, 0.0) if last else _rotate(cm, sm, rot_half)
        zb = _magnus_step(*zm, half, c3, s3, c4, s4, *args)
        fm = _node(*node_args, cm, sm, *zm)
        fb = _node(*node_args, cb, sb, *zb)
        if tangent is not None:
            dpsi_m, dpsi_b = dpsi_at((i + 0.5) / n_pairs), dpsi_at((i + 1.0) / n_pairs)
            *_, dzm = _magnus_step_t(*za, dza, half, dhalf, c1, s1, dpsi_at((i + 0.5 * GL2[0]) / n_pairs),
                                     c2, s2, dpsi_at((i + 0.5 * GL2[1]) / n_pairs), *args, dgx, dgy0)
            *_, dzb = _magnus_step_t(*zm, dzm, half, dhalf, c3, s3, dpsi_at((i + 0.5 + 0.5 * GL2[0]) / n_pairs),
                                     c4, s4, dpsi_at((i + 0.5 + 0.5 * GL2[1]) / n_pairs), *args, dgx, dgy0)
            dfm = _node_t(*targs, cm, sm, dpsi_m, *zm, dzm, dgx, dgy0)
            dfb = _node_t(*targs, cb, sb, dpsi_b, *zb, dzb, dgx, dgy0)
        if readhesion and (fm[5] < 0.0 or (not last and fb[5] < 0.0)):
            first = fm[5] < 0.0
            lo, zlo, clo, slo_ = (psi_a, za, ca, sa) if first else (psi_a + half, zm, cm, sm)
            left, right = lo, (psi_a + half if first else psi_b)
            s_left, s_right = max(fa[5] if first else fm[5], 0.0), (fm[5] if first else fb[5])
            if tangent is not None:
                dlo, dzlo = (dpsi_a, dza) if first else (dpsi_m, dzm)
                dleft, dright = dlo, (dpsi_m if first else dpsi_b)
                ds_left = (dfa if first else dfm)[3] if (fa[5] if first else fm[5]) > 0.0 else [0.0, 0.0]
                ds_right = (dfm if first else dfb)[3]
            for _ in range(READHESION_ITERATIONS):  # regula falsi on the Magnus dense output
                trial = left + (right - left) * s_left / (s_left - s_right)
                c_t, s_t = math.cos(trial), math.sin(trial)
                p1, p2 = lo + GL2[0] * (trial - lo), lo + GL2[1] * (trial - lo)
                zt = _magnus_step(*zlo, trial - lo, math.cos(p1), math.sin(p1), math.cos(p2), math.sin(p2), *args)
                s_trial = _node(*node_args, c_t, s_t, *zt)[5]
                if tangent is not None:
                    q, gap = s_left / (s_left - s_right), (s_left - s_right) ** 2
                    dtrial = [dleft[t] + (dright[t] - dleft[t]) * q
                              + (right - left) * (s_left * ds_right[t] - s_right * ds_left[t]) / gap for t in range(2)]
                    dstep = [dtrial[t] - dlo[t] for t in range(2)]
                    *_, dzt = _magnus_step_t(*zlo, dzlo, trial - lo, dstep, math.cos(p1), math.sin(p1),
                                             [dlo[t] + GL2[0] * dstep[t] for t in range(2)], math.cos(p2), math.sin(p2),
                                             [dlo[t] + GL2[1] * dstep[t] for t in range(2)], *args, dgx, dgy0)
                    ds_trial = _node_t(*targs, c_t, s_t, dtrial, *zt, dzt, dgx, dgy0)[3]
                if s_trial < 0.0:
                    right, s_right = trial, s_trial
                    if tangent is not None:
                        dright, ds_right = dtrial, ds_trial
                else:
                    left, s_left = trial, s_trial
                    if tangent is not None:
                        dleft, ds_left = dtrial, ds_trial
            psi_r = left + (right - left) * s_left / (s_left - s_right)
            (cmr, smr, zmr), (cr, sr, zr) = _pair(args, za, ca, sa, psi_r - psi_a)
            fmr, fr = _node(*node_args, cmr, smr, *zmr), _node(*node_args, cr, sr, *zr)
            _simpson(st, mu, psi_r - psi_a, fa, fmr, fr)
            st.slip_length += xl * (ca - cr)
            b_r = m * sr if elliptic else m * sr * sr
            px_r, py_r = b_r * (zr[0] * zr[0] - zr[1] * zr[1]), b_r * 2.0 * zr[0] * zr[1]
            if tangent is None:
                return psi_r, px_r, py_r
            q, gap = s_left / (s_left - s_right), (s_left - s_right) ** 2
            dpsi_r = [dleft[t] + (dright[t] - dleft[t]) * q
                      + (right - left) * (s_left * ds_right[t] - s_right * ds_left[t]) / gap for t in range(2)]
            dwidth = [dpsi_r[t] - dpsi_a[t] for t in range(2)]
            (_, _, _, dzmr, dpsi_mr), (_, _, _, dzr, _) = _pair_t(args, za, dza, ca, sa, dpsi_a, psi_r - psi_a, dwidth,
                                                                   dgx, dgy0)
            _simpson_t(dst, psi_r - psi_a, dwidth, fa, dfa, fmr, _node_t(*targs, cmr, smr, dpsi_mr, *zmr, dzmr, dgx, dgy0),
                       fr, _node_t(*targs, cr, sr, dpsi_r, *zr, dzr, dgx, dgy0))
            dpx, dpy = [0.0, 0.0], [0.0, 0.0]
            for t in range(2):
                dsr = cr * dpsi_r[t]
                db_r = m * dsr if elliptic else 2.0 * m * sr * dsr
                dzc, dzs = dzr[t]
                dpx[t] = db_r * (zr[0] * zr[0] - zr[1] * zr[1]) + b_r * 2.0 * (zr[0] * dzc - zr[1] * dzs)
                dpy[t] = db_r * 2.0 * zr[0] * zr[1] + b_r * 2.0 * (dzc * zr[1] + zr[0] * dzs)
            return psi_r, px_r, py_r, dpsi_r, dpx, dpy
        _simpson(st, mu, h, fa, fm, fb)
        if tangent is not None:
            _simpson_t(dst, h, dh, fa, dfa, fm, dfm, fb, dfb)
            dpsi_a, dza, dfa = dpsi_b, dzb, dfb
        st.slip_length += xl * (ca - cb)
        psi_a, ca, sa, za, fa = psi_b, cb, sb, zb, fb
    return None


def _adhesion(st, y, xl, xi_r, pxr, pyr, gx, gyr, k, length):
    """Adhesion zone of rolled length ``length`` from xi_r with traction (pxr, pyr) there."""
    U = length
    fx = pxr * U + 0.5 * gx * U * U
    fy = pyr * U + 0.5 * gyr * U * U + k * U ** 3 / 6.0
    u_py = 0.5 * pyr * U * U + gyr * U ** 3 / 3.0 + k * U ** 4 / 8.0
    x_r = xl - xi_r
    st.fx += fx
    st.fy += fy
    st.mz += x_r * fy - u_py - y * fx
    traction = 0.0
    for tau, weight in zip(GL4_NODES, GL4_WEIGHTS):
        u = tau * U
        traction += weight * _norm(pxr + gx * u, pyr + gyr * u + 0.5 * k * u * u)
    st.traction += traction * U


def _adhesion_t(dst, y, xl, xi_r, pxr, pyr, gx, gyr, k, U, dxi_r, dpxr, dpyr, dgx, dgyr, dU):
    """Tangent of _adhesion's fx, fy, mz (every argument moving by its d-pair)."""
    for t in range(2):
        dfx = dpxr[t] * U + pxr * dU[t] + 0.5 * dgx[t] * U * U + gx * U * dU[t]
        dfy = dpyr[t] * U + pyr * dU[t] + 0.5 * dgyr[t] * U * U + gyr * U * dU[t] + 0.5 * k * U * U * dU[t]
        fy = pyr * U + 0.5 * gyr * U * U + k * U ** 3 / 6.0
        du_py = (0.5 * dpyr[t] * U * U + pyr * U * dU[t] + dgyr[t] * U ** 3 / 3.0 + gyr * U * U * dU[t]
                 + 0.5 * k * U ** 3 * dU[t])
        dst.fx[t] += dfx
        dst.fy[t] += dfy
        dst.mz[t] += -dxi_r[t] * fy + (xl - xi_r) * dfy - du_py - y * dfx


def _strip_without_spin(st, elliptic, y, xl, m, mu, L1, L2, gx, gy):
    """g constant: adhesion from the leading edge, then slip along g/|g| to the trailing edge."""
    g_abs = _norm(gx, gy)
    if g_abs == 0.0:
        return
    r = g_abs * xl / m
    if elliptic:
        cos_s = (r * r - 1.0) / (r * r + 1.0)
        sin_s = 2.0 * r / (r * r + 1.0)
    else:
        cos_s = min(r - 1.0, 1.0)
        sin_s = math.sqrt(max(1.0 - cos_s * cos_s, 0.0))
    xi_s = xl * (1.0 - cos_s)
    ghx, ghy = gx / g_abs, gy / g_abs
    st.fx += 0.5 * gx * xi_s * xi_s
    st.fy += 0.5 * gy * xi_s * xi_s
    st.mz += gy * (xl * xi_s * xi_s / 2.0 - xi_s ** 3 / 3.0) - y * 0.5 * gx * xi_s * xi_s
    st.traction += 0.5 * g_abs * xi_s * xi_s
    if elliptic:
        psi_s = math.atan2(sin_s, cos_s)
        b_int = m * xl * 0.5 * (math.pi - psi_s + sin_s * cos_s)
        xb_int = -m * xl * xl * sin_s ** 3 / 3.0
        bb_int = -0.5 * (m * sin_s) ** 2
    else:
        b_int = m * xl * (2.0 / 3.0 + cos_s - cos_s ** 3 / 3.0)
        xb_int = -m * xl * xl * sin_s ** 4 / 4.0
        bb_int = -0.5 * (m * sin_s * sin_s) ** 2
    slip_scale = _norm(L1 * ghx, L2 * ghy)
    st.fx += ghx * b_int
    st.fy += ghy * b_int
    st.mz += ghy * xb_int - y * ghx * b_int
    st.traction += b_int
    st.power += (g_abs * b_int - bb_int) * slip_scale
    st.work += (g_abs * b_int - bb_int) * slip_scale / mu
    st.slip_length += 2.0 * xl - xi_s


def _strip_without_spin_t(dst, elliptic, y, xl, m, gx, gy):
    """d(fx, fy, mz)/d(gx, gy) of _strip_without_spin in closed form.  The integrand is continuous
    at the onset (|g| xi_s = B(xi_s)), so its motion drops out (Leibniz's rule): the adhesion zone
    gives (xi_s^2 / 2) I, the slip zone b_int de/dg with de/dg = (I - e e^T) / |g|; at g = 0 the
    strip adheres whole (xi_s = 2 xl, Kalker's linear theory)."""
    g_abs = _norm(gx, gy)
    if g_abs == 0.0:
        xi_s, b_int, xb_int, de = 2.0 * xl, 0.0, 0.0, ((0.0, 0.0), (0.0, 0.0))
    else:
        r = g_abs * xl / m
        cos_s = (r * r - 1.0) / (r * r + 1.0) if elliptic else min(r - 1.0, 1.0)
        sin_s = 2.0 * r / (r * r + 1.0) if elliptic else math.sqrt(max(1.0 - cos_s * cos_s, 0.0))
        xi_s = xl * (1.0 - cos_s)
        if elliptic:
            b_int = m * xl * 0.5 * (math.pi - math.atan2(sin_s, cos_s) + sin_s * cos_s)
            xb_int = -m * xl * xl * sin_s ** 3 / 3.0
        else:
            b_int = m * xl * (2.0 / 3.0 + cos_s - cos_s ** 3 / 3.0)
            xb_int = -m * xl * xl * sin_s ** 4 / 4.0
        ghx, ghy = gx / g_abs, gy / g_abs
        # de[t] = d(ex, ey)/d(gx, gy)[t]
        de = (((1.0 - ghx * ghx) / g_abs, -ghx * ghy / g_abs), (-ghx * ghy / g_abs, (1.0 - ghy * ghy) / g_abs))
    adhesion = 0.5 * xi_s * xi_s
    for t in range(2):
        dex, dey = de[t]
        dst.fx[t] += (adhesion if t == 0 else 0.0) + dex * b_int
        dst.fy[t] += (adhesion if t == 1 else 0.0) + dey * b_int
        dst.mz[t] += ((xl * xi_s * xi_s / 2.0 - xi_s ** 3 / 3.0) if t == 1 else -y * adhesion) + dey * xb_int - y * dex * b_int


def _onset_polynomial_t(elliptic, xl, m, xi_r, pxr, pyr, gx, gyr, k, leading, dxi_r, dpxr, dpyr, dgx, dgyr):
    """Tangents of _onset_polynomial's coefficients: two lists of the same length."""
    beta0, beta1 = xi_r * (2.0 * xl - xi_r), 2.0 * (xl - xi_r)
    scale = m / (xl * xl)
    out = []
    for t in range(2):
        dc = [2.0 * (pxr * dpxr[t] + pyr * dpyr[t]), 2.0 * (dpxr[t] * gx + pxr * dgx[t] + dpyr[t] * gyr + pyr * dgyr[t]),
              2.0 * (gx * dgx[t] + gyr * dgyr[t]) + dpyr[t] * k, dgyr[t] * k, 0.0]
        dbeta0, dbeta1 = (2.0 * xl - 2.0 * xi_r) * dxi_r[t], -2.0 * dxi_r[t]
        if elliptic:
            db = [scale * m * dbeta0, scale * m * dbeta1, 0.0, 0.0, 0.0]
        else:
            s2 = scale * scale
            db = [2.0 * s2 * beta0 * dbeta0, s2 * 2.0 * (dbeta0 * beta1 + beta0 * dbeta1),
                  s2 * (2.0 * beta1 * dbeta1 - 2.0 * dbeta0), -2.0 * s2 * dbeta1, 0.0]
        df = [ci - bi for ci, bi in zip(dc, db)]
        out.append(df[2:] + [0.0] if leading and not elliptic else df[1:])
    return out


def _onset_polynomial(elliptic, xl, m, xi_r, pxr, pyr, gx, gyr, k, leading):
    """Coefficients (ascending in u = xi_ - xi_r) of (|p|^2 - B^2) with the known root divided
    out: / u after re-adhesion and at the elliptic leading edge, / u^2 at the parabolic one."""
    c = [pxr * pxr + pyr * pyr, 2.0 * (pxr * gx + pyr * gyr), gx * gx + gyr * gyr + pyr * k,
         gyr * k, 0.25 * k * k]
    beta0, beta1 = xi_r * (2.0 * xl - xi_r), 2.0 * (xl - xi_r)
    scale = m / (xl * xl)
    if elliptic:
        b = [scale * m * beta0, scale * m * beta1, -scale * m, 0.0, 0.0]
    else:
        s2 = scale * scale
        b = [s2 * beta0 * beta0, s2 * 2.0 * beta0 * beta1, s2 * (beta1 * beta1 - 2.0 * beta0),
             -2.0 * s2 * beta1, s2]
    f = [ci - bi for ci, bi in zip(c, b)]
    if leading and not elliptic:
        return f[2:] + [0.0]
    return f[1:]


def _root_tangent(poly, dpoly, U, upper, dupper, clamped):
    """dU of U = _first_upward_root(poly, upper): 0 at u = 0 (an onset held at the zone's start),
    dupper without a crossing, else -(d poly / d q)(U) / poly'(U) (implicit function theorem);
    ``clamped``: poly[0] was cut to 0, whose tangent is then 0."""
    if U == 0.0:
        return [0.0, 0.0]
    if U == upper:
        return list(dupper)
    slope = _horner([i * poly[i] for i in range(1, len(poly))], U)
    out = []
    for t in range(2):
        d = list(dpoly[t])
        if clamped:
            d[0] = 0.0
        out.append(-_horner(d, U) / slope if slope != 0.0 else 0.0)
    return out


def _strip_with_spin(st, elliptic, y, xl, m, mu, L1, L2, gx, gy0, k, substeps, dst=None):
    """Alternating adhesion (closed form) and slip zones (direction equation) along the strip;
    with ``dst`` its d(fx, fy, mz)/d(gx, gy0) as well (module docstring)."""
    xi_r, pxr, pyr = 0.0, 0.0, 0.0
    leading = True
    dgx, dgy0 = (1.0, 0.0), (0.0, 1.0)
    zero = (0.0, 0.0)
    dxi_r, dpxr, dpyr = zero, zero, zero
    for _ in range(MAX_ZONES):
        gyr = gy0 + k * xi_r
        poly = _onset_polynomial(elliptic, xl, m, xi_r, pxr, pyr, gx, gyr, k, leading)
        clamped = False
        if not leading:  # at re-adhesion d|p|/dxi_ <= dB/dxi_: the trial does not push out
            clamped = poly[0] > 0.0
            poly[0] = min(poly[0], 0.0)
        U = _first_upward_root(poly, 2.0 * xl - xi_r)
        if dst is not None:
            dgyr = [dgy0[t] + k * dxi_r[t] for t in range(2)]
            dpoly = _onset_polynomial_t(elliptic, xl, m, xi_r, pxr, pyr, gx, gyr, k, leading, dxi_r, dpxr, dpyr, dgx, dgyr)
            dU = _root_tangent(poly, dpoly, U, 2.0 * xl - xi_r, [-dxi_r[t] for t in range(2)], clamped)
            if U > 0.0:
                _adhesion_t(dst, y, xl, xi_r, pxr, pyr, gx, gyr, k, U, dxi_r, dpxr, dpyr, dgx, dgyr, dU)
        if U > 0.0:
            _adhesion(st, y, xl, xi_r, pxr, pyr, gx, gyr, k, U)
        xi_s = xi_r + U
        if xi_s >= 2.0 * xl:
            return
        px, py = pxr + gx * U, pyr + gyr * U + 0.5 * k * U * U
        p_abs = _norm(px, py)
        if p_abs > 0.0:
            ex, ey = px / p_abs, py / p_abs
        else:
            gys = gy0 + k * xi_s
            g_abs = _norm(gx, gys)
            ex, ey = (gx / g_abs, gys / g_abs) if g_abs > 0.0 else (1.0, 0.0)
        tangent = None
        if dst is not None:
            dxi_s = [dxi_r[t] + dU[t] for t in range(2)]
            if p_abs > 0.0:
                dpx = [dpxr[t] + dgx[t] * U + gx * dU[t] for t in range(2)]
                dpy = [dpyr[t] + dgyr[t] * U + gyr * dU[t] + k * U * dU[t] for t in range(2)]
                dex, dey = _t_unit(px, py, dpx, dpy, p_abs)
            elif g_abs > 0.0:
                dex, dey = _t_unit(gx, gys, dgx, [dgy0[t] + k * dxi_s[t] for t in range(2)], g_abs)
            else:
                dex, dey = [0.0, 0.0], [0.0, 0.0]
            tangent = (dst, dgx, dgy0, dxi_s, dex, dey)
        readhesion = _slip_zone(st, elliptic, y, xl, m, mu, L1, L2, gx, gy0, k, xi_s, ex, ey, substeps, tangent=tangent)
        if readhesion is None:
            return
        psi_r, pxr, pyr = readhesion[:3]
        xi_r = xl * (1.0 - math.cos(psi_r))
        if dst is not None:
            dpsi_r, dpxr, dpyr = readhesion[3:]
            dxi_r = [xl * math.sin(psi_r) * dpsi_r[t] for t in range(2)]
        leading = False
    # zone budget spent: slide from the last re-adhesion point to the trailing edge
    p_abs = _norm(pxr, pyr)
    ex, ey = (pxr / p_abs, pyr / p_abs) if p_abs > 0.0 else (1.0, 0.0)
    tangent = None
    if dst is not None:
        dex, dey = _t_unit(pxr, pyr, dpxr, dpyr, p_abs) if p_abs > 0.0 else ([0.0, 0.0], [0.0, 0.0])
        tangent = (dst, dgx, dgy0, dxi_r, dex, dey)
    _slip_zone(st, elliptic, y, xl, m, mu, L1, L2, gx, gy0, k, xi_r, ex, ey, substeps, readhesion=False, tangent=tangent)


def validate(y, w, xl, p_peak, q_peak, L1, L2, L3, mu, xi, eta, phi, speed, bound) -> list[str]:
    """Every problem of the input, with its place (empty: fine)."""
    problems = []
    if not 1 <= np.asarray(y).size <= STRIPS_PER_PATCH:
        problems.append(f"strips: 1 .. STRIPS_PER_PATCH = {STRIPS_PER_PATCH} of them, got {np.asarray(y).size}")
    arrays = {"y": y, "w": w, "xl": xl, "p_peak": p_peak, "q_peak": q_peak}
    sizes = {name: np.asarray(a, dtype=float).shape for name, a in arrays.items()}
    if len({s for s in sizes.values()}) != 1 or len(next(iter(sizes.values()))) != 1:
        problems.append(f"strips: y, w, xl, p_peak, q_peak must be 1-D arrays of one length, got shapes {sizes}")
    else:
        for name, a in arrays.items():
            a = np.asarray(a, dtype=float)
            for j in np.flatnonzero(~np.isfinite(a)):
                problems.append(f"{name}[{j}]: not finite ({a[j]})")
            if name != "y":
                for j in np.flatnonzero(np.isfinite(a) & (a < 0.0)):
                    problems.append(f"{name}[{j}]: must be >= 0, got {a[j]}")
    for name, value in (("L1", L1), ("L2", L2), ("L3", L3), ("mu", mu)):
        if not (math.isfinite(value) and value > 0.0):
            problems.append(f"{name}: must be finite and > 0, got {value}")
    for name, value in (("xi", xi), ("eta", eta), ("phi", phi), ("speed", speed)):
        if not math.isfinite(value):
            problems.append(f"{name}: not finite ({value})")
    if bound not in BOUNDS:
        problems.append(f"bound: one of {BOUNDS}, got {bound!r}")
    return problems


def strip_tangential(y, w, xl, p_peak, q_peak, L1: float, L2: float, L3: float, mu: float,
                     xi: float, eta: float, phi: float, speed: float, bound: str = "elliptic",
                     substeps: int = SLIP_SUBSTEPS, jacobian: bool = False) -> StripTangentialResult:
    """Forces Fx, Fy (N), spin moment Mz (N m), slip fraction, friction power (W), mean sliding
    speed and per-strip loads of a strip patch by exact integration along each strip (module
    docstring), and with ``jacobian`` d(Fx, Fy, Mz)/d(xi, eta) of this solution (forward mode,
    module docstring).  Raises ValueError listing every bad input."""
    problems = validate(y, w, xl, p_peak, q_peak, L1, L2, L3, mu, xi, eta, phi, speed, bound)
    if not (isinstance(substeps, int) and substeps >= 1):
        problems.append(f"substeps: an integer >= 1, got {substeps!r}")
    if problems:
        raise ValueError("strip_tangential: " + "; ".join(problems))
    y, w, xl, p_peak, q_peak = (np.asarray(a, dtype=float) for a in (y, w, xl, p_peak, q_peak))
    n = y.size
    forward = speed >= 0.0
    sign = 1.0 if forward else -1.0
    xi_f, eta_f = sign * xi, sign * eta
    elliptic = bound == "elliptic"
    v_abs = abs(speed)
    out = {name: np.zeros(n) for name in ("work", "vs", "slip", "fx", "fy", "traction")}
    Fx = Fy = Mz = area = slip_area = P = 0.0
    dF = np.zeros((3, 2))  # d(Fx, Fy, Mz)/d(gx, gy0) in the frame of the rolling direction
    for j in range(n):
        yj = sign * y[j]
        peak = p_peak[j] if elliptic else q_peak[j]
        area += 2.0 * xl[j] * w[j]
        if not (xl[j] > 0.0 and peak > 0.0 and w[j] > 0.0):
            continue
        m = mu * peak
        st = _Strip()
        dst = _StripTangent() if jacobian else None
        gx = -(xi_f / L1 - phi * yj / L3)
        if phi == 0.0:
            _strip_without_spin(st, elliptic, yj, xl[j], m, mu, L1, L2, gx, -eta_f / L2)
            if jacobian:
                _strip_without_spin_t(dst, elliptic, yj, xl[j], m, gx, -eta_f / L2)
        else:
            gy0 = -(eta_f / L2 + phi * xl[j] / L3)
            _strip_with_spin(st, elliptic, yj, xl[j], m, mu, L1, L2, gx, gy0, phi / L3, substeps, dst)
        if jacobian:
            dF += np.array([dst.fx, dst.fy, dst.mz]) * w[j]
        Fx += st.fx * w[j]
        Fy += st.fy * w[j]
        Mz += st.mz * w[j]
        slip_area += st.slip_length * w[j]
        P += mu * v_abs * st.work * w[j]
        out["work"][j] = st.work
        out["vs"][j] = v_abs * st.power / st.traction if st.traction > 0.0 else 0.0
        out["slip"][j] = st.slip_length
        out["fx"][j] = sign * st.fx
        out["fy"][j] = sign * st.fy
        out["traction"][j] = st.traction
    Fx, Fy = sign * Fx, sign * Fy
    traction = float(np.sum(out["traction"] * w))
    J = None
    if jacobian:
        # gx = -(sign xi / L1 - ...), gy0 = -(sign eta / L2 + ...); Fx, Fy = sign (rolling frame's)
        J = dF * np.array([-1.0 / L1, -1.0 / L2])
        J[2] *= sign
    return StripTangentialResult(Fx, Fy, Mz, slip_area / area if area > 0.0 else 0.0, P,
                                 P / traction if traction > 0.0 else 0.0, y.copy(),
                                 out["work"], p_peak.copy(), out["vs"], out["slip"], out["fx"],
                                 out["fy"], out["traction"], J)
