"""The contact's forward problem: forces at the creepages of the wheel's motion and their Jacobian
(DESIGN 6.5), against Kalker's linear theory, the friction bound, the kinematics of the creepage
and a central-difference oracle built here from the patches and strip_tangential directly."""

import math
from pathlib import Path

import numpy as np
import pytest

from components.contact.fastsim import flexibilities
from components.contact.model import ContactModel
from components.contact.strip_tangential import strip_tangential
from components.crane_params import PAPER_CRANE

N = 68000.0
MU = 0.2
R0 = 0.25
WORN_PROFILE = Path(__file__).resolve().parents[3] / "benchmarks" / "data" / "worn_profile_iteration2.csv"
#: linear theory's full-slip limit sqrt((f11 xi)^2 + (f22 eta)^2) = 3 mu N (Vermeulen and Johnson 1964)
FULL_SLIP_PSI = 3.0


def worn_profile() -> np.ndarray:
    """The paper study's second-iteration tread (m), two patches near dy = 0."""
    rows = [line.split(",") for line in WORN_PROFILE.read_text().splitlines() if line and line[0] not in "#y"]
    return np.array([float(r[1]) for r in rows])


@pytest.fixture(scope="module")
def hertz():
    return ContactModel({"normal": 0})


@pytest.fixture(scope="module")
def worn():
    return ContactModel({"wheel_dr": worn_profile(), "normal": 1})


def omega_for(model, V, xi, dy=0.0):
    """omega (rad/s) that gives the primary patch the creepage xi at speed V (m/s)."""
    r1 = model.evaluate(N, V, V / R0, dy, 0.0, 0.0)["r_roll"]
    return (V - xi * math.hypot(V, model.params.v_eps)) / r1


def oracle_forces(model, V, omega, dy, eta, d_xi=0.0):
    """(Fx, Fy, Mz) summed over the patches from strip_tangential itself, every patch i at
    xi_i = (V - omega r_i) / |V|_eps + d_xi r_i / r_1, spin omega sin(gamma_i) / |V|_eps."""
    v_norm = math.hypot(V, model.params.v_eps)
    patches = model.patches(N, dy)
    total = np.zeros(3)
    for q in patches:
        L = flexibilities(q.a, q.b, model.shear_modulus, q.c11, q.c22, q.c23)
        xi = (V - omega * q.r_roll) / v_norm + d_xi * q.r_roll / patches[0].r_roll
        r = strip_tangential(q.y, q.w, q.xl, q.p_peak, q.q_peak, *L, MU, xi, eta, omega * math.sin(q.gamma) / v_norm,
                             math.copysign(v_norm, V), model.bound)
        total += (r.Fx, r.Fy, r.Mz)
    return total


def central_jacobian(model, V, omega, dy, eta):
    """d(Fx, Fy, Mz) / d(xi_1, eta) by central differences of step 1e-8 + 1e-5 |s|, columns xi,
    eta: truncation (h / xi_sat)^2 ~ 1e-10 with the full-slip creepage xi_sat ~ 3e-3."""
    xi1 = model.evaluate(N, V, omega, dy, 0.0, eta)["xi"]
    h_xi, h_eta = 1e-8 + 1e-5 * abs(xi1), 1e-8 + 1e-5 * abs(eta)
    d_dxi = (oracle_forces(model, V, omega, dy, eta, h_xi) - oracle_forces(model, V, omega, dy, eta, -h_xi)) / (2 * h_xi)
    d_deta = (oracle_forces(model, V, omega, dy, eta + h_eta) - oracle_forces(model, V, omega, dy, eta - h_eta)) / (2 * h_eta)
    return np.column_stack([d_dxi, d_deta])


def jacobian(out):
    return np.array([[out["dFx_dxi"], out["dFx_deta"]], [out["dFy_dxi"], out["dFy_deta"]],
                     [out["dMz_dxi"], out["dMz_deta"]]])


def lateral_quadrature_error(out, n):
    """|sum_j w_j (1 - y_j^2 / b^2) / (4 b / 3) - 1|: the error of the strips' lateral rule on
    linear theory's integral of xl^2 (the strip integrals are exact; see test_strip_tangential)."""
    y = np.array([out[f"strip_y[{j}]"] for j in range(n)]) - out["yc"]
    w = np.array([out[f"strip_w[{j}]"] for j in range(n)])
    return abs(np.sum(w * (1.0 - (y / out["b"]) ** 2)) / (4.0 * out["b"] / 3.0) - 1.0)


@pytest.mark.parametrize("bound", [0, 1])
@pytest.mark.parametrize("V", [3.0, -1.5])
def test_small_creepage_gives_kalkers_linear_theory(bound, V):
    """At |xi|, |eta| = 1e-6: Fx = -f11 xi, Fy = -f22 eta (no spin on the crown) and
    J = -diag(f11, f22) (Kalker 1990), within the lateral quadrature error of the strips plus the
    first nonlinear term of the creep curve, psi = f |s| / (mu N) (Vermeulen and Johnson:
    F = mu N (1 - (1 - psi/3)^3), slope 1 - 2 psi / 3)."""
    model = ContactModel({"normal": 0, "bound": bound})
    for xi, eta in ((1e-6, 0.0), (-1e-6, 0.0), (0.0, 1e-6), (0.0, -1e-6)):
        out = model.evaluate(N, V, omega_for(model, V, xi), 0.0, 0.0, eta)
        assert out["phi"] == 0.0 and out["xi"] == pytest.approx(xi, rel=1e-9, abs=1e-15)
        f11, f22 = out["f11"], out["f22"]
        psi = math.hypot(f11 * xi, f22 * eta) / (MU * N)
        tolerance = 1.01 * lateral_quadrature_error(out, model.params.n_strips) + psi
        assert out["Fx_c"] == pytest.approx(-f11 * xi, rel=tolerance, abs=1e-6 * f11 * 1e-6)
        assert out["Fy_c"] == pytest.approx(-f22 * eta, rel=tolerance, abs=1e-6 * f22 * 1e-6)
        scale = f11 + f22
        np.testing.assert_allclose(jacobian(out)[:2], -np.diag([f11, f22]), rtol=tolerance + psi, atol=1e-3 * scale)


@pytest.mark.parametrize("bound", [0, 1])
def test_large_creepage_saturates_at_mu_n(bound):
    """|F| <= mu N always, and -> mu N at large creepage in any direction: the parabolic bound
    slides completely (|F| = mu N), the elliptic keeps a leading-edge adhesion zone of relative
    length 1 / (1 + r^2), r ~ |s| / xi_sat (DESIGN 6.5), so |F| reaches mu N only in the limit."""
    model = ContactModel({"normal": 0, "bound": bound})
    limit = MU * N
    for xi, eta in ((0.05, 0.0), (-0.05, 0.0), (0.0, 0.05), (0.03, -0.04), (-0.5, 0.0)):
        out = model.evaluate(N, 2.0, omega_for(model, 2.0, xi), 0.0, 0.0, eta)
        force = math.hypot(out["Fx_c"], out["Fy_c"])
        assert out["F_max"] == limit
        assert force <= limit * (1.0 + 1e-12)
        assert force == pytest.approx(limit, rel=1e-9 if bound == 0 else 2e-3)
        assert out["gross_slip"]
        # the force opposes the creepage
        assert out["Fx_c"] * xi <= 0.0 and out["Fy_c"] * eta <= 0.0
    for xi in (1e-4, 1e-3, 3e-3):  # below the parabolic bound's xi_sat = 32 mu N / (3 pi f11) = 5.6e-3
        out = model.evaluate(N, 2.0, omega_for(model, 2.0, xi), 0.0, 0.0, 0.0)
        assert abs(out["Fx_c"]) < limit


def test_longitudinal_force_near_mu_n_leaves_little_lateral_force(hertz):
    """The friction ellipse from one solution: where Fx is 0.95 mu N, a lateral creepage gives
    |Fy| <= sqrt(1 - 0.95^2) mu N, and less than half of its value at xi = 0 (linear theory's
    -f22 eta there): the lateral creep stiffness dFy/deta falls below f22 / 2 as well (measured
    0.40 f22, against 0.98 f22 at xi = 0)."""
    eta = 3e-4
    alone = hertz.evaluate(N, 3.0, omega_for(hertz, 3.0, 0.0), 0.0, 0.0, eta)
    xi = -1e-3
    while True:
        out = hertz.evaluate(N, 3.0, omega_for(hertz, 3.0, xi), 0.0, 0.0, eta)
        if out["Fx_c"] >= 0.95 * MU * N:
            break
        xi *= 1.05
    assert out["Fx_c"] < 0.97 * MU * N
    assert abs(out["Fy_c"]) <= math.sqrt(1.0 - 0.95 ** 2) * MU * N
    assert abs(out["Fy_c"]) < 0.5 * abs(alone["Fy_c"])
    assert alone["Fy_c"] == pytest.approx(-alone["f22"] * eta, rel=0.1)
    assert -0.5 * out["f22"] < out["dFy_deta"] < 0.0 and alone["dFy_deta"] < -0.9 * alone["f22"]


@pytest.mark.parametrize("V, omega", [(3.0, 12.0), (3.0, 12.3), (-2.0, -7.9), (0.0, 0.04), (0.004, 0.0), (1.0, -4.0)])
def test_creepages_come_from_the_wheels_motion(worn, V, omega):
    """xi = (V - omega r_1) / |V|_eps and phi = omega sin(gamma_1) / |V|_eps of the primary patch,
    with r_roll = r_1 (test_model checks the sliding speed |V|_eps in the friction power)."""
    out = worn.evaluate(N, V, omega, 0.0, 0.0, 1e-4)
    q = worn.patches(N, 0.0)[0]
    v_norm = math.hypot(V, worn.params.v_eps)
    assert out["r_roll"] == q.r_roll and abs(q.r_roll - R0) < 2e-3
    assert out["xi"] == pytest.approx((V - omega * q.r_roll) / v_norm, rel=1e-12)
    assert out["phi"] == pytest.approx(omega * math.sin(q.gamma) / v_norm, rel=1e-12, abs=1e-15)
    assert worn.params.v_eps == PAPER_CRANE["v_eps"].value  # one regularisation speed, the crane's
    assert out["P_fric"] > 0.0


@pytest.mark.parametrize("model_name", ["hertz", "worn"])
def test_standstill_without_turning_gives_no_force_and_no_sliding(request, model_name):
    model = request.getfixturevalue(model_name)
    out = model.evaluate(N, 0.0, 0.0, 0.0005, 0.0, 0.0)
    assert out["a"] > 0.0 and out["F_max"] == MU * N
    assert out["xi"] == out["phi"] == out["Fx_c"] == out["Fy_c"] == out["Mz"] == 0.0
    assert out["P_fric"] == out["v_slide"] == out["slip_fraction"] == 0.0 and not out["gross_slip"]
    # the Jacobian at zero creepage is linear theory's: the crane's law at standstill
    assert out["dFx_dxi"] == pytest.approx(-out["f11"], rel=0.02)
    assert out["dFy_deta"] == pytest.approx(-out["f22"], rel=0.02)


#: States (V m/s, creepage xi_1, eta, dy m) of the Jacobian check: linear, partial slip, combined,
#: near full slip, backwards; on the 1:50 cone every state has spin.
STATES = [(3.0, -1e-5, 0.0, 0.0), (3.0, -1e-3, 0.0, 0.0), (2.0, 8e-4, -5e-4, 0.001), (1.0, -2.5e-3, 1e-3, 0.0),
          (-2.0, 1.2e-3, 3e-4, -0.001), (0.5, -2e-2, 0.0, 0.0)]


@pytest.mark.parametrize("profile", ["new", "cone", "worn"])
@pytest.mark.parametrize("state", STATES)
def test_jacobian_agrees_with_a_central_difference_oracle(hertz, worn, profile, state):
    """The model's Jacobian (the derivative of its one strip solution, summed over the patches
    with xi_i moving by r_i / r_1) against central differences of the forces summed here from
    strip_tangential: within 1e-6 of f11 + f22, Mz's within 1e-6 of f11 + f22 times 1 cm (the
    forward differences it replaces erred by up to 4.7e-4 and 6e-5)."""
    if profile == "cone":
        y = np.linspace(0.0, 0.060, 61)
        model = ContactModel({"wheel_dr": 0.02 * (y - 0.030), "normal": 0})
    else:
        model = hertz if profile == "new" else worn
    V, xi, eta, dy = state
    omega = omega_for(model, V, xi, dy)
    out = model.evaluate(N, V, omega, dy, 0.0, eta)
    if profile == "worn" and dy == 0.0:
        assert out["n_patches"] == 2
    if profile == "cone":
        assert out["phi"] != 0.0
    expected = central_jacobian(model, V, omega, dy, eta)
    scale = out["f11"] + out["f22"]
    got = jacobian(out)
    np.testing.assert_allclose(got[:2], expected[:2], rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(got[2], expected[2], rtol=0, atol=1e-6 * scale * 0.01)


def test_gross_slip_is_linear_theorys_full_slip_limit(hertz):
    """gross_slip iff sqrt((f11 xi)^2 + (f22 eta)^2) >= 3 mu N: just below and above, along xi,
    eta and a combined direction."""
    f = hertz.evaluate(N, 2.0, omega_for(hertz, 2.0, 0.0), 0.0, 0.0, 0.0)
    f11, f22 = f["f11"], f["f22"]
    limit = FULL_SLIP_PSI * MU * N
    for direction in (0.0, 0.5 * math.pi, 2.0, -1.0):
        for factor, expected in ((0.999, False), (1.001, True)):
            xi = factor * limit * math.cos(direction) / f11
            eta = factor * limit * math.sin(direction) / f22
            out = hertz.evaluate(N, 2.0, omega_for(hertz, 2.0, xi), 0.0, 0.0, eta)
            assert math.hypot(f11 * out["xi"], f22 * out["eta_c"]) == pytest.approx(factor * limit, rel=1e-9)
            assert out["gross_slip"] is expected, (direction, factor)
