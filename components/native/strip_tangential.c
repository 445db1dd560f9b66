/* Tangential contact integrated exactly along each strip: the continuous limit of FASTSIM's
 * strip march (Kalker 1982, Vehicle System Dynamics 11) solved zone by zone as in Kalker's strip
 * theory and FaStrip (Sichani, Enblom and Berg 2016, Vehicle System Dynamics 54).
 *
 * The C twin of components/contact/strip_tangential.py (its test oracle; the derivation is in
 * its docstring): per strip, adhesion from the leading edge in closed form (p the integral of the
 * rigid slip g, quadratic in x with spin), slip onset at the first upward root of |p|^2 - B^2,
 * without spin the slip zone along g in closed form, with spin the direction of the traction
 * along the slip zone by fourth-order Magnus steps on the half-angle vector (in psi, x = xl cos
 * psi), Simpson quadrature and re-adhesion where g.e < dB/dxi.  strip_tangential_jacobian
 * carries d/d(gx, gy0) of every quantity alongside (forward mode, the Python's _*_t functions
 * formula by formula; pairs d[0] along gx, d[1] along gy0).  No global state, no malloc. */
#include "strip_tangential.h"

#include <math.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define MAX_ZONES 8
#define NEWTON_ITERATIONS 60
#define ROOT_TOLERANCE 1e-12
#define READHESION_ITERATIONS 4

static const double GL2_LO = 0.21132486540518708; /* 0.5 - 0.5/sqrt(3) */
static const double GL2_HI = 0.7886751345948129;  /* 0.5 + 0.5/sqrt(3) */
static const double GL4_NODES[4] = {0.5 - 0.5 * 0.8611363115940526, 0.5 - 0.5 * 0.3399810435848563,
                                    0.5 + 0.5 * 0.3399810435848563, 0.5 + 0.5 * 0.8611363115940526};
static const double GL4_WEIGHTS[4] = {0.5 * 0.3478548451374538, 0.5 * 0.6521451548625461,
                                      0.5 * 0.6521451548625461, 0.5 * 0.3478548451374538};
static const double MAGNUS_COMMUTATOR = 0.28867513459481287; /* sqrt(3)/6 */

typedef struct {
    double fx, fy, mz, work, traction, power, slip_length;
} strip_sums;

/* d(fx, fy, mz)/d(gx, gy0) of one strip (strip_tangential.py's _StripTangent). */
typedef struct {
    double fx[2], fy[2], mz[2];
} strip_tangent;

/* The tangent of a unit vector e = v/|v|: (dv - e (e.dv))/|v| (_t_unit). */
static void t_unit(double vx, double vy, const double dvx[2], const double dvy[2], double norm, double dex[2],
                   double dey[2]) {
    const double ex = vx / norm, ey = vy / norm;
    int t;
    for (t = 0; t < 2; t++) {
        const double along = ex * dvx[t] + ey * dvy[t];
        dex[t] = (dvx[t] - ex * along) / norm;
        dey[t] = (dvy[t] - ey * along) / norm;
    }
}

/* One strip's constants in the frame of the rolling direction. */
typedef struct {
    int elliptic;
    double y, xl, m, mu, L1, L2, gx, gy0, k;
} strip_def;

static double norm2(double a, double b) { return sqrt(a * a + b * b); }

static double horner(const double c[4], double u) {
    return ((c[3] * u + c[2]) * u + c[1]) * u + c[0];
}

static double newton_root(const double c[4], double lo, double hi) {
    const double dc[4] = {c[1], 2.0 * c[2], 3.0 * c[3], 0.0};
    const double scale = hi;
    double u = 0.5 * (lo + hi);
    int it;
    for (it = 0; it < NEWTON_ITERATIONS; it++) {
        const double f = horner(c, u);
        double d, u_new;
        if (f == 0.0) return u;
        if (f > 0.0)
            hi = u;
        else
            lo = u;
        d = horner(dc, u);
        u_new = d != 0.0 ? u - f / d : 0.5 * (lo + hi);
        if (!(lo < u_new && u_new < hi)) u_new = 0.5 * (lo + hi);
        if (fabs(u_new - u) <= ROOT_TOLERANCE * scale || hi - lo <= ROOT_TOLERANCE * scale) return u_new;
        u = u_new;
    }
    return u;
}

/* First u in [0, upper] where the cubic c crosses from <= 0 to > 0 (0 if c(0) > 0, upper if never). */
static double first_upward_root(const double c[4], double upper) {
    double breaks[3], lo, f_lo;
    int nb = 0, i;
    const double d1 = c[1], d2 = 2.0 * c[2], d3 = 3.0 * c[3];
    if (c[0] > 0.0 || (c[0] == 0.0 && (c[1] > 0.0 || (c[1] == 0.0 && c[2] > 0.0)))) return 0.0;
    if (d3 != 0.0) {
        const double disc = d2 * d2 - 4.0 * d3 * d1;
        if (disc > 0.0) {
            const double q = -0.5 * (d2 + copysign(sqrt(disc), d2));
            double r1 = q / d3, r2 = d1 / q;
            if (r2 < r1) {
                const double t = r1;
                r1 = r2;
                r2 = t;
            }
            if (0.0 < r1 && r1 < upper) breaks[nb++] = r1;
            if (0.0 < r2 && r2 < upper) breaks[nb++] = r2;
        }
    } else if (d2 != 0.0) {
        const double r = -d1 / d2;
        if (0.0 < r && r < upper) breaks[nb++] = r;
    }
    breaks[nb++] = upper;
    lo = 0.0;
    f_lo = horner(c, 0.0);
    for (i = 0; i < nb; i++) {
        const double hi = breaks[i], f_hi = horner(c, hi);
        if (f_lo <= 0.0 && 0.0 < f_hi) return newton_root(c, lo, hi);
        lo = hi;
        f_lo = f_hi;
    }
    return upper;
}

static void half_angle(double ex, double ey, double z[2]) {
    if (ex > -0.5) {
        const double c = sqrt(0.5 * (1.0 + ex));
        z[0] = c;
        z[1] = ey / (2.0 * c);
    } else {
        double s = sqrt(0.5 * (1.0 - ex));
        s = ey >= 0.0 ? s : -s;
        z[0] = ey / (2.0 * s);
        z[1] = s;
    }
}

/* (cos, sin) of psi + eps from (c, s) of psi and rot = (cos, sin)(eps). */
static void rotate(double c, double s, const double rot[2], double *c_out, double *s_out) {
    *c_out = c * rot[0] - s * rot[1];
    *s_out = s * rot[0] + c * rot[1];
}

/* z advanced over a psi step h by fourth-order Magnus on z' = (J/2)[[gx, gy], [gy, -gx]] z
 * (Gauss nodes with cos, sin c1, s1 and c2, s2); commutator dropped where it would outgrow the
 * relaxation. */
static void magnus_step(const strip_def *d, const double za[2], double h, double c1, double s1, double c2,
                        double s2, double zb[2]) {
    double j1, j2, a1, a2, b1, b2, alpha, beta, gamma, sigma2, r, decay, even, odd, nc, ns, norm;
    if (h <= 0.0) {
        zb[0] = za[0];
        zb[1] = za[1];
        return;
    }
    if (d->elliptic) {
        j1 = j2 = d->xl / d->m;
    } else {
        j1 = d->xl / (d->m * s1);
        j2 = d->xl / (d->m * s2);
    }
    a1 = 0.5 * j1 * d->gx;
    a2 = 0.5 * j2 * d->gx;
    b1 = 0.5 * j1 * (d->gy0 + d->k * d->xl * (1.0 - c1));
    b2 = 0.5 * j2 * (d->gy0 + d->k * d->xl * (1.0 - c2));
    alpha = 0.5 * h * (a1 + a2);
    beta = 0.5 * h * (b1 + b2);
    gamma = MAGNUS_COMMUTATOR * h * h * (a2 * b1 - b2 * a1);
    sigma2 = alpha * alpha + beta * beta;
    if (gamma * gamma > 0.25 * sigma2) gamma = 0.0;
    r = sqrt(sigma2 - gamma * gamma);
    decay = exp(-2.0 * r);
    even = 0.5 * (1.0 + decay);
    odd = r > 1e-3 ? (1.0 - decay) / (2.0 * r) : 1.0 - r + (2.0 / 3.0) * r * r - r * r * r / 3.0;
    nc = even * za[0] + odd * (alpha * za[0] + (beta + gamma) * za[1]);
    ns = even * za[1] + odd * ((beta - gamma) * za[0] - alpha * za[1]);
    norm = 1.0 / norm2(nc, ns);
    zb[0] = nc * norm;
    zb[1] = ns * norm;
}

/* Integrands per d psi at (cos, sin) = (c, s): fx, fy, mz, |p|, |p||s|, sliding test (< 0: adheres). */
static void node(const strip_def *d, double c, double s, const double z[2], double f[6]) {
    const double ex = z[0] * z[0] - z[1] * z[1], ey = 2.0 * z[0] * z[1];
    const double bd = d->elliptic ? d->m * s * d->xl * s : d->m * s * s * d->xl * s;
    const double bbd = d->elliptic ? d->m * d->m * s * c : 2.0 * d->m * d->m * s * s * s * c;
    const double gy = d->gy0 + d->k * d->xl * (1.0 - c);
    const double slide = bd * (d->gx * ex + gy * ey) - bbd;
    f[0] = bd * ex;
    f[1] = bd * ey;
    f[2] = bd * (d->xl * c * ey - d->y * ex);
    f[3] = bd;
    f[4] = (slide > 0.0 ? slide : 0.0) * norm2(d->L1 * ex, d->L2 * ey);
    f[5] = slide;
}

static void simpson(strip_sums *st, double mu, double width, const double fa[6], const double fm[6],
                    const double fb[6]) {
    const double w = width / 6.0;
    const double power = w * (fa[4] + 4.0 * fm[4] + fb[4]);
    st->fx += w * (fa[0] + 4.0 * fm[0] + fb[0]);
    st->fy += w * (fa[1] + 4.0 * fm[1] + fb[1]);
    st->mz += w * (fa[2] + 4.0 * fm[2] + fb[2]);
    st->traction += w * (fa[3] + 4.0 * fm[3] + fb[3]);
    st->power += power;
    st->work += power / mu;
}

/* magnus_step with its tangent (_magnus_step_t): dz[t] = d(zc, zs) along t, the step length and the
 * Gauss-node angles moving by dh, dp1, dp2. */
static void magnus_step_t(const strip_def *d, const double za[2], double dza[2][2], double h, const double dh[2],
                          double c1, double s1, const double dp1[2], double c2, double s2, const double dp2[2],
                          double zb[2], double dzb[2][2]) {
    double j1, j2, dj1[2] = {0.0, 0.0}, dj2[2] = {0.0, 0.0}, G1, G2, a1, a2, b1, b2, alpha, beta, gamma, sigma2;
    double r, decay, even, odd, P, Q, nc, ns, norm;
    int kept, series, t;
    if (h <= 0.0) {
        zb[0] = za[0];
        zb[1] = za[1];
        memcpy(dzb, dza, 4 * sizeof(double));
        return;
    }
    if (d->elliptic) {
        j1 = j2 = d->xl / d->m;
    } else {
        j1 = d->xl / (d->m * s1);
        j2 = d->xl / (d->m * s2);
        for (t = 0; t < 2; t++) {
            dj1[t] = -j1 * c1 * dp1[t] / s1;
            dj2[t] = -j2 * c2 * dp2[t] / s2;
        }
    }
    G1 = d->gy0 + d->k * d->xl * (1.0 - c1);
    G2 = d->gy0 + d->k * d->xl * (1.0 - c2);
    a1 = 0.5 * j1 * d->gx;
    a2 = 0.5 * j2 * d->gx;
    b1 = 0.5 * j1 * G1;
    b2 = 0.5 * j2 * G2;
    alpha = 0.5 * h * (a1 + a2);
    beta = 0.5 * h * (b1 + b2);
    gamma = MAGNUS_COMMUTATOR * h * h * (a2 * b1 - b2 * a1);
    sigma2 = alpha * alpha + beta * beta;
    kept = !(gamma * gamma > 0.25 * sigma2);
    if (!kept) gamma = 0.0;
    r = sqrt(sigma2 - gamma * gamma);
    decay = exp(-2.0 * r);
    even = 0.5 * (1.0 + decay);
    series = !(r > 1e-3);
    odd = !series ? (1.0 - decay) / (2.0 * r) : 1.0 - r + (2.0 / 3.0) * r * r - r * r * r / 3.0;
    P = alpha * za[0] + (beta + gamma) * za[1];
    Q = (beta - gamma) * za[0] - alpha * za[1];
    nc = even * za[0] + odd * P;
    ns = even * za[1] + odd * Q;
    norm = 1.0 / norm2(nc, ns);
    zb[0] = nc * norm;
    zb[1] = ns * norm;
    for (t = 0; t < 2; t++) {
        const double da1 = 0.5 * (dj1[t] * d->gx + j1 * (t == 0));
        const double da2 = 0.5 * (dj2[t] * d->gx + j2 * (t == 0));
        const double db1 = 0.5 * (dj1[t] * G1 + j1 * ((t == 1) + d->k * d->xl * s1 * dp1[t]));
        const double db2 = 0.5 * (dj2[t] * G2 + j2 * ((t == 1) + d->k * d->xl * s2 * dp2[t]));
        const double dalpha = 0.5 * (dh[t] * (a1 + a2) + h * (da1 + da2));
        const double dbeta = 0.5 * (dh[t] * (b1 + b2) + h * (db1 + db2));
        const double dgamma = kept ? MAGNUS_COMMUTATOR * (2.0 * h * dh[t] * (a2 * b1 - b2 * a1) +
                                                          h * h * (da2 * b1 + a2 * db1 - db2 * a1 - b2 * da1))
                                   : 0.0;
        const double dr = r > 0.0 ? (alpha * dalpha + beta * dbeta - gamma * dgamma) / r : 0.0;
        const double ddecay = -2.0 * decay * dr, deven = 0.5 * ddecay;
        const double dodd = !series ? (-ddecay - 2.0 * odd * dr) / (2.0 * r) : (-1.0 + (4.0 / 3.0) * r - r * r) * dr;
        const double dzc = dza[t][0], dzs = dza[t][1];
        const double dP = dalpha * za[0] + alpha * dzc + (dbeta + dgamma) * za[1] + (beta + gamma) * dzs;
        const double dQ = (dbeta - dgamma) * za[0] + (beta - gamma) * dzc - dalpha * za[1] - alpha * dzs;
        const double dnc = deven * za[0] + even * dzc + dodd * P + odd * dP;
        const double dns = deven * za[1] + even * dzs + dodd * Q + odd * dQ;
        const double along = zb[0] * dnc + zb[1] * dns;
        dzb[t][0] = (dnc - zb[0] * along) * norm;
        dzb[t][1] = (dns - zb[1] * along) * norm;
    }
}

/* Tangents of node()'s fx, fy, mz and sliding test (_node_t): df[0..3][t]. */
static void node_t(const strip_def *d, double c, double s, const double dpsi[2], const double z[2],
                   double dz[2][2], double df[4][2]) {
    const double ex = z[0] * z[0] - z[1] * z[1], ey = 2.0 * z[0] * z[1];
    const double xl = d->xl, m = d->m, k = d->k;
    const double bd = d->elliptic ? m * s * xl * s : m * s * s * xl * s;
    const double gy = d->gy0 + k * xl * (1.0 - c);
    int t;
    for (t = 0; t < 2; t++) {
        const double dc = -s * dpsi[t], ds = c * dpsi[t];
        const double dzc = dz[t][0], dzs = dz[t][1];
        const double dex = 2.0 * (z[0] * dzc - z[1] * dzs), dey = 2.0 * (dzc * z[1] + z[0] * dzs);
        const double dbd = d->elliptic ? 2.0 * m * xl * s * ds : 3.0 * m * xl * s * s * ds;
        const double dbbd = d->elliptic ? m * m * (ds * c + s * dc) : 2.0 * m * m * (3.0 * s * s * ds * c + s * s * s * dc);
        const double dgy = (t == 1) - k * xl * dc;
        df[0][t] = dbd * ex + bd * dex;
        df[1][t] = dbd * ey + bd * dey;
        df[2][t] = dbd * (xl * c * ey - d->y * ex) + bd * (xl * dc * ey + xl * c * dey - d->y * dex);
        df[3][t] = dbd * (d->gx * ex + gy * ey) + bd * ((t == 0) * ex + d->gx * dex + dgy * ey + gy * dey) - dbbd;
    }
}

/* Tangent of simpson()'s fx, fy, mz (_simpson_t). */
static void simpson_t(strip_tangent *dst, double width, const double dwidth[2], const double fa[6],
                      double dfa[4][2], const double fm[6], double dfm[4][2], const double fb[6],
                      double dfb[4][2]) {
    const double w = width / 6.0;
    int t;
    for (t = 0; t < 2; t++) {
        const double dw = dwidth[t] / 6.0;
        dst->fx[t] += dw * (fa[0] + 4.0 * fm[0] + fb[0]) + w * (dfa[0][t] + 4.0 * dfm[0][t] + dfb[0][t]);
        dst->fy[t] += dw * (fa[1] + 4.0 * fm[1] + fb[1]) + w * (dfa[1][t] + 4.0 * dfm[1][t] + dfb[1][t]);
        dst->mz[t] += dw * (fa[2] + 4.0 * fm[2] + fb[2]) + w * (dfa[2][t] + 4.0 * dfm[2][t] + dfb[2][t]);
    }
}

/* magnus_direct with its tangent: the interval's start and width moving by dpsi_lo, dwidth. */
static void magnus_direct_t(const strip_def *d, const double za[2], double dza[2][2], double psi_lo,
                            const double dpsi_lo[2], double width, const double dwidth[2], double zb[2],
                            double dzb[2][2]) {
    const double p1 = psi_lo + GL2_LO * width, p2 = psi_lo + GL2_HI * width;
    double dp1[2], dp2[2];
    int t;
    for (t = 0; t < 2; t++) {
        dp1[t] = dpsi_lo[t] + GL2_LO * dwidth[t];
        dp2[t] = dpsi_lo[t] + GL2_HI * dwidth[t];
    }
    magnus_step_t(d, za, dza, width, dwidth, cos(p1), sin(p1), dp1, cos(p2), sin(p2), dp2, zb, dzb);
}

/* Magnus over [psi_lo, psi_lo + width] with direct trigonometry (the re-adhesion path). */
static void magnus_direct(const strip_def *d, const double za[2], double psi_lo, double width, double zb[2]) {
    const double p1 = psi_lo + GL2_LO * width, p2 = psi_lo + GL2_HI * width;
    magnus_step(d, za, width, cos(p1), sin(p1), cos(p2), sin(p2), zb);
}

/* Slip zone from xi_start with direction e in ceil(substeps (pi - psi_start)/pi) Simpson pairs
 * (at least 2 with the parabolic bound, singular at the trailing edge);
 * returns 1 with the re-adhesion (psi, px, py), or 0 when it slides to the trailing edge.
 * With dst (else NULL) the tangents as well: the start moving by dxi_start, e by (dex, dey); dst
 * takes the zone's d(fx, fy, mz), the re-adhesion's tangents go to dpsi_r, dpx, dpy. */
static double clamp_unit(double v) { return v < -1.0 ? -1.0 : (v > 1.0 ? 1.0 : v); }

typedef struct {
    strip_tangent *dst;
    double dxi_start[2], dex[2], dey[2];
    double dpsi_r[2], dpx[2], dpy[2]; /* out */
} zone_tangent;

static int slip_zone(const strip_def *d, strip_sums *st, double xi_start, double ex, double ey,
                     int substeps, int readhesion, double *psi_r_out, double *px_out, double *py_out,
                     zone_tangent *tz) {
    const double cos_start = clamp_unit(1.0 - xi_start / d->xl);
    const double sin_start = sqrt(fmax(xi_start * (2.0 * d->xl - xi_start), 0.0)) / d->xl;
    const double psi_start = acos(cos_start);
    const double span = M_PI - psi_start;
    int n_pairs = (int)ceil(substeps * span / M_PI - 1e-9), i, q, t;
    double h, half, rot1[2], rot2[2], rot_half[2], psi_a = psi_start, ca, sa, za[2], fa[6];
    /* tangents: psi_s, the step, the current node's angle, direction and integrands */
    double dpsi_start[2] = {0.0, 0.0}, dh[2] = {0.0, 0.0}, dhalf[2] = {0.0, 0.0}, dpsi_a[2] = {0.0, 0.0};
    double dza[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, dfa[4][2];
    if (n_pairs < (d->elliptic ? 1 : 2)) n_pairs = d->elliptic ? 1 : 2;
    h = span / n_pairs;
    half = 0.5 * h;
    rot1[0] = cos(GL2_LO * half);
    rot1[1] = sin(GL2_LO * half);
    rot_half[0] = cos(half);
    rot_half[1] = sin(half);
    rot2[0] = rot_half[0] * rot1[0] + rot_half[1] * rot1[1];
    rot2[1] = rot_half[1] * rot1[0] - rot_half[0] * rot1[1];
    ca = cos_start;
    sa = sin_start;
    half_angle(ex, ey, za);
    node(d, ca, sa, za, fa);
    if (tz) {
        for (t = 0; t < 2; t++) {
            const double dtheta = ex * tz->dey[t] - ey * tz->dex[t];
            dpsi_start[t] = sin_start > 0.0 ? tz->dxi_start[t] / (d->xl * sin_start) : 0.0;
            dh[t] = -dpsi_start[t] / n_pairs;
            dhalf[t] = 0.5 * dh[t];
            dpsi_a[t] = dpsi_start[t];
            dza[t][0] = -0.5 * dtheta * za[1];
            dza[t][1] = 0.5 * dtheta * za[0];
        }
        node_t(d, ca, sa, dpsi_start, za, dza, dfa);
    }
    for (i = 0; i < n_pairs; i++) {
        const int last = i == n_pairs - 1;
        const double psi_b = last ? M_PI : psi_start + (i + 1) * h;
        double c1, s1, c2, s2, cm, sm, c3, s3, c4, s4, cb, sb, zm[2], zb[2], fm[6], fb[6];
        double dpsi_m[2], dpsi_b[2], dzm[2][2], dzb[2][2], dfm[4][2], dfb[4][2];
        rotate(ca, sa, rot1, &c1, &s1);
        rotate(ca, sa, rot2, &c2, &s2);
        rotate(ca, sa, rot_half, &cm, &sm);
        magnus_step(d, za, half, c1, s1, c2, s2, zm);
        rotate(cm, sm, rot1, &c3, &s3);
        rotate(cm, sm, rot2, &c4, &s4);
        if (last) {
            cb = -1.0;
            sb = 0.0;
        } else {
            rotate(cm, sm, rot_half, &cb, &sb);
        }
        magnus_step(d, zm, half, c3, s3, c4, s4, zb);
        node(d, cm, sm, zm, fm);
        node(d, cb, sb, zb, fb);
        if (tz) { /* node psi_s + f (pi - psi_s) moves by (1 - f) dpsi_s */
            double dp1[2], dp2[2], dp3[2], dp4[2], zt[2];
            for (t = 0; t < 2; t++) {
                dp1[t] = (1.0 - (i + 0.5 * GL2_LO) / n_pairs) * dpsi_start[t];
                dp2[t] = (1.0 - (i + 0.5 * GL2_HI) / n_pairs) * dpsi_start[t];
                dpsi_m[t] = (1.0 - (i + 0.5) / n_pairs) * dpsi_start[t];
                dp3[t] = (1.0 - (i + 0.5 + 0.5 * GL2_LO) / n_pairs) * dpsi_start[t];
                dp4[t] = (1.0 - (i + 0.5 + 0.5 * GL2_HI) / n_pairs) * dpsi_start[t];
                dpsi_b[t] = (1.0 - (i + 1.0) / n_pairs) * dpsi_start[t];
            }
            magnus_step_t(d, za, dza, half, dhalf, c1, s1, dp1, c2, s2, dp2, zt, dzm);
            magnus_step_t(d, zm, dzm, half, dhalf, c3, s3, dp3, c4, s4, dp4, zt, dzb);
            node_t(d, cm, sm, dpsi_m, zm, dzm, dfm);
            node_t(d, cb, sb, dpsi_b, zb, dzb, dfb);
        }
        if (readhesion && (fm[5] < 0.0 || (!last && fb[5] < 0.0))) {
            const int first = fm[5] < 0.0;
            const double lo = first ? psi_a : psi_a + half;
            const double *zlo = first ? za : zm;
            double left = lo, right = first ? psi_a + half : psi_b;
            double s_left = first ? fa[5] : fm[5], s_right = first ? fm[5] : fb[5];
            double psi_r, width, zmr[2], zr[2], fmr[6], fr[6], cmr, smr, cr, sr, b_r;
            double dlo[2], dzlo[2][2], dleft[2], dright[2], ds_left[2], ds_right[2];
            if (tz) {
                for (t = 0; t < 2; t++) {
                    dlo[t] = first ? dpsi_a[t] : dpsi_m[t];
                    dzlo[t][0] = first ? dza[t][0] : dzm[t][0];
                    dzlo[t][1] = first ? dza[t][1] : dzm[t][1];
                    dleft[t] = dlo[t];
                    dright[t] = first ? dpsi_m[t] : dpsi_b[t];
                    ds_left[t] = s_left > 0.0 ? (first ? dfa[3][t] : dfm[3][t]) : 0.0;
                    ds_right[t] = first ? dfm[3][t] : dfb[3][t];
                }
            }
            if (s_left < 0.0) s_left = 0.0;
            for (q = 0; q < READHESION_ITERATIONS; q++) {
                const double trial = left + (right - left) * s_left / (s_left - s_right);
                double zt[2], ft[6], dtrial[2], dzt[2][2], dft[4][2];
                magnus_direct(d, zlo, lo, trial - lo, zt);
                node(d, cos(trial), sin(trial), zt, ft);
                if (tz) {
                    const double ql = s_left / (s_left - s_right), gap = (s_left - s_right) * (s_left - s_right);
                    double dstep[2];
                    for (t = 0; t < 2; t++) {
                        dtrial[t] = dleft[t] + (dright[t] - dleft[t]) * ql +
                                    (right - left) * (s_left * ds_right[t] - s_right * ds_left[t]) / gap;
                        dstep[t] = dtrial[t] - dlo[t];
                    }
                    magnus_direct_t(d, zlo, dzlo, lo, dlo, trial - lo, dstep, zt, dzt);
                    node_t(d, cos(trial), sin(trial), dtrial, zt, dzt, dft);
                }
                if (ft[5] < 0.0) {
                    right = trial;
                    s_right = ft[5];
                    if (tz)
                        for (t = 0; t < 2; t++) {
                            dright[t] = dtrial[t];
                            ds_right[t] = dft[3][t];
                        }
                } else {
                    left = trial;
                    s_left = ft[5];
                    if (tz)
                        for (t = 0; t < 2; t++) {
                            dleft[t] = dtrial[t];
                            ds_left[t] = dft[3][t];
                        }
                }
            }
            psi_r = left + (right - left) * s_left / (s_left - s_right);
            width = psi_r - psi_a;
            {
                const double psi0 = atan2(sa, ca), w2 = 0.5 * width;
                double psi1;
                magnus_direct(d, za, psi0, w2, zmr);
                cmr = cos(psi0 + w2);
                smr = sin(psi0 + w2);
                psi1 = atan2(smr, cmr);
                magnus_direct(d, zmr, psi1, w2, zr);
                cr = cos(psi1 + w2);
                sr = sin(psi1 + w2);
                if (tz) {
                    const double ql = s_left / (s_left - s_right), gap = (s_left - s_right) * (s_left - s_right);
                    double dwidth[2], dw2[2], dpsi1[2], dzmr[2][2], dzr[2][2], dfmr[4][2], dfr[4][2], zt[2];
                    for (t = 0; t < 2; t++) {
                        tz->dpsi_r[t] = dleft[t] + (dright[t] - dleft[t]) * ql +
                                        (right - left) * (s_left * ds_right[t] - s_right * ds_left[t]) / gap;
                        dwidth[t] = tz->dpsi_r[t] - dpsi_a[t];
                        dw2[t] = 0.5 * dwidth[t];
                        dpsi1[t] = dpsi_a[t] + dw2[t];
                    }
                    magnus_direct_t(d, za, dza, psi0, dpsi_a, w2, dw2, zt, dzmr);
                    magnus_direct_t(d, zmr, dzmr, psi1, dpsi1, w2, dw2, zt, dzr);
                    node_t(d, cmr, smr, dpsi1, zmr, dzmr, dfmr);
                    node_t(d, cr, sr, tz->dpsi_r, zr, dzr, dfr);
                    node(d, cmr, smr, zmr, fmr);
                    node(d, cr, sr, zr, fr);
                    simpson_t(tz->dst, width, dwidth, fa, dfa, fmr, dfmr, fr,
                              dfr);
                    b_r = d->elliptic ? d->m * sr : d->m * sr * sr;
                    for (t = 0; t < 2; t++) {
                        const double dsr = cr * tz->dpsi_r[t];
                        const double db_r = d->elliptic ? d->m * dsr : 2.0 * d->m * sr * dsr;
                        const double dzc = dzr[t][0], dzs = dzr[t][1];
                        tz->dpx[t] = db_r * (zr[0] * zr[0] - zr[1] * zr[1]) + b_r * 2.0 * (zr[0] * dzc - zr[1] * dzs);
                        tz->dpy[t] = db_r * 2.0 * zr[0] * zr[1] + b_r * 2.0 * (dzc * zr[1] + zr[0] * dzs);
                    }
                }
            }
            node(d, cmr, smr, zmr, fmr);
            node(d, cr, sr, zr, fr);
            simpson(st, d->mu, width, fa, fmr, fr);
            st->slip_length += d->xl * (ca - cr);
            b_r = d->elliptic ? d->m * sr : d->m * sr * sr;
            *psi_r_out = psi_r;
            *px_out = b_r * (zr[0] * zr[0] - zr[1] * zr[1]);
            *py_out = b_r * 2.0 * zr[0] * zr[1];
            return 1;
        }
        simpson(st, d->mu, h, fa, fm, fb);
        if (tz) {
            simpson_t(tz->dst, h, dh, fa, dfa, fm, dfm, fb,
                      dfb);
            memcpy(dpsi_a, dpsi_b, sizeof dpsi_a);
            memcpy(dza, dzb, sizeof dza);
            memcpy(dfa, dfb, sizeof dfa);
        }
        st->slip_length += d->xl * (ca - cb);
        psi_a = psi_b;
        ca = cb;
        sa = sb;
        za[0] = zb[0];
        za[1] = zb[1];
        memcpy(fa, fb, sizeof fa);
    }
    return 0;
}

/* Adhesion zone of rolled length U from xi_r with traction (pxr, pyr) there. */
static void adhesion(const strip_def *d, strip_sums *st, double xi_r, double pxr, double pyr, double gyr, double U) {
    const double gx = d->gx, k = d->k;
    const double fx = pxr * U + 0.5 * gx * U * U;
    const double fy = pyr * U + 0.5 * gyr * U * U + k * (U * U * U) / 6.0;
    const double u_py = 0.5 * pyr * U * U + gyr * (U * U * U) / 3.0 + k * (U * U * U * U) / 8.0;
    const double x_r = d->xl - xi_r;
    double traction = 0.0;
    int i;
    st->fx += fx;
    st->fy += fy;
    st->mz += x_r * fy - u_py - d->y * fx;
    for (i = 0; i < 4; i++) {
        const double u = GL4_NODES[i] * U;
        traction += GL4_WEIGHTS[i] * norm2(pxr + gx * u, pyr + gyr * u + 0.5 * k * u * u);
    }
    st->traction += traction * U;
}

/* Tangent of adhesion()'s fx, fy, mz (_adhesion_t). */
static void adhesion_t(const strip_def *d, strip_tangent *dst, double xi_r, double pxr, double pyr, double gyr,
                       double U, const double dxi_r[2], const double dpxr[2], const double dpyr[2],
                       const double dgyr[2], const double dU[2]) {
    const double gx = d->gx, k = d->k;
    const double fy = pyr * U + 0.5 * gyr * U * U + k * (U * U * U) / 6.0;
    int t;
    for (t = 0; t < 2; t++) {
        const double dgx = t == 0;
        const double dfx = dpxr[t] * U + pxr * dU[t] + 0.5 * dgx * U * U + gx * U * dU[t];
        const double dfy = dpyr[t] * U + pyr * dU[t] + 0.5 * dgyr[t] * U * U + gyr * U * dU[t] + 0.5 * k * U * U * dU[t];
        const double du_py = 0.5 * dpyr[t] * U * U + pyr * U * dU[t] + dgyr[t] * (U * U * U) / 3.0 +
                             gyr * U * U * dU[t] + 0.5 * k * (U * U * U) * dU[t];
        dst->fx[t] += dfx;
        dst->fy[t] += dfy;
        dst->mz[t] += -dxi_r[t] * fy + (d->xl - xi_r) * dfy - du_py - d->y * dfx;
    }
}

/* d(fx, fy, mz)/d(gx, gy) without spin in closed form (_strip_without_spin_t): the onset's motion
 * drops out (continuous integrand), adhesion gives (xi_s^2/2) I, slip b_int (I - e e^T)/|g|; at
 * g = 0 the whole strip adheres. */
static void strip_without_spin_t(const strip_def *d, strip_tangent *dst, double gy) {
    const double gx = d->gx, xl = d->xl, m = d->m, y = d->y;
    const double g_abs = norm2(gx, gy);
    double xi_s, b_int = 0.0, xb_int = 0.0, de[2][2] = {{0.0, 0.0}, {0.0, 0.0}}, adh;
    int t;
    if (g_abs == 0.0) {
        xi_s = 2.0 * xl;
    } else {
        const double r = g_abs * xl / m;
        double cos_s, sin_s, ghx, ghy;
        if (d->elliptic) {
            cos_s = (r * r - 1.0) / (r * r + 1.0);
            sin_s = 2.0 * r / (r * r + 1.0);
            b_int = m * xl * 0.5 * (M_PI - atan2(sin_s, cos_s) + sin_s * cos_s);
            xb_int = -m * xl * xl * (sin_s * sin_s * sin_s) / 3.0;
        } else {
            cos_s = r - 1.0 < 1.0 ? r - 1.0 : 1.0;
            sin_s = sqrt(fmax(1.0 - cos_s * cos_s, 0.0));
            b_int = m * xl * (2.0 / 3.0 + cos_s - (cos_s * cos_s * cos_s) / 3.0);
            xb_int = -m * xl * xl * (sin_s * sin_s * sin_s * sin_s) / 4.0;
        }
        xi_s = xl * (1.0 - cos_s);
        ghx = gx / g_abs;
        ghy = gy / g_abs;
        de[0][0] = (1.0 - ghx * ghx) / g_abs;
        de[0][1] = -ghx * ghy / g_abs;
        de[1][0] = -ghx * ghy / g_abs;
        de[1][1] = (1.0 - ghy * ghy) / g_abs;
    }
    adh = 0.5 * xi_s * xi_s;
    for (t = 0; t < 2; t++) {
        const double dex = de[t][0], dey = de[t][1];
        dst->fx[t] += (t == 0 ? adh : 0.0) + dex * b_int;
        dst->fy[t] += (t == 1 ? adh : 0.0) + dey * b_int;
        dst->mz[t] += (t == 1 ? xl * xi_s * xi_s / 2.0 - (xi_s * xi_s * xi_s) / 3.0 : -y * adh) + dey * xb_int -
                      y * dex * b_int;
    }
}

/* g constant: adhesion from the leading edge, then slip along g/|g| (closed form). */
static void strip_without_spin(const strip_def *d, strip_sums *st, double gy) {
    const double gx = d->gx, xl = d->xl, m = d->m, y = d->y;
    const double g_abs = norm2(gx, gy);
    double r, cos_s, sin_s, xi_s, ghx, ghy, b_int, xb_int, bb_int, slip_scale;
    if (g_abs == 0.0) return;
    r = g_abs * xl / m;
    if (d->elliptic) {
        cos_s = (r * r - 1.0) / (r * r + 1.0);
        sin_s = 2.0 * r / (r * r + 1.0);
    } else {
        cos_s = r - 1.0 < 1.0 ? r - 1.0 : 1.0;
        sin_s = sqrt(fmax(1.0 - cos_s * cos_s, 0.0));
    }
    xi_s = xl * (1.0 - cos_s);
    ghx = gx / g_abs;
    ghy = gy / g_abs;
    st->fx += 0.5 * gx * xi_s * xi_s;
    st->fy += 0.5 * gy * xi_s * xi_s;
    st->mz += gy * (xl * xi_s * xi_s / 2.0 - (xi_s * xi_s * xi_s) / 3.0) - y * 0.5 * gx * xi_s * xi_s;
    st->traction += 0.5 * g_abs * xi_s * xi_s;
    if (d->elliptic) {
        const double psi_s = atan2(sin_s, cos_s);
        b_int = m * xl * 0.5 * (M_PI - psi_s + sin_s * cos_s);
        xb_int = -m * xl * xl * (sin_s * sin_s * sin_s) / 3.0;
        bb_int = -0.5 * ((m * sin_s) * (m * sin_s));
    } else {
        b_int = m * xl * (2.0 / 3.0 + cos_s - (cos_s * cos_s * cos_s) / 3.0);
        xb_int = -m * xl * xl * (sin_s * sin_s * sin_s * sin_s) / 4.0;
        bb_int = -0.5 * ((m * sin_s * sin_s) * (m * sin_s * sin_s));
    }
    slip_scale = norm2(d->L1 * ghx, d->L2 * ghy);
    st->fx += ghx * b_int;
    st->fy += ghy * b_int;
    st->mz += ghy * xb_int - y * ghx * b_int;
    st->traction += b_int;
    st->power += (g_abs * b_int - bb_int) * slip_scale;
    st->work += (g_abs * b_int - bb_int) * slip_scale / d->mu;
    st->slip_length += 2.0 * xl - xi_s;
}

/* |p|^2 - B^2 in u = xi - xi_r with the known root divided out (see the Python). */
static void onset_polynomial(const strip_def *d, double xi_r, double pxr, double pyr, double gyr, int leading,
                             double out[4]) {
    const double gx = d->gx, k = d->k, xl = d->xl, m = d->m;
    const double c[5] = {pxr * pxr + pyr * pyr, 2.0 * (pxr * gx + pyr * gyr), gx * gx + gyr * gyr + pyr * k,
                         gyr * k, 0.25 * k * k};
    const double beta0 = xi_r * (2.0 * xl - xi_r), beta1 = 2.0 * (xl - xi_r);
    const double scale = m / (xl * xl);
    double b[5], f[5];
    int i;
    if (d->elliptic) {
        b[0] = scale * m * beta0;
        b[1] = scale * m * beta1;
        b[2] = -scale * m;
        b[3] = 0.0;
        b[4] = 0.0;
    } else {
        const double s2 = scale * scale;
        b[0] = s2 * beta0 * beta0;
        b[1] = s2 * 2.0 * beta0 * beta1;
        b[2] = s2 * (beta1 * beta1 - 2.0 * beta0);
        b[3] = -2.0 * s2 * beta1;
        b[4] = s2;
    }
    for (i = 0; i < 5; i++) f[i] = c[i] - b[i];
    if (leading && !d->elliptic) {
        out[0] = f[2];
        out[1] = f[3];
        out[2] = f[4];
        out[3] = 0.0;
    } else {
        out[0] = f[1];
        out[1] = f[2];
        out[2] = f[3];
        out[3] = f[4];
    }
}

/* Tangents of onset_polynomial()'s coefficients (_onset_polynomial_t): out[t][0..3]. */
static void onset_polynomial_t(const strip_def *d, double xi_r, double pxr, double pyr, double gyr, int leading,
                               const double dxi_r[2], const double dpxr[2], const double dpyr[2],
                               const double dgyr[2], double out[2][4]) {
    const double gx = d->gx, k = d->k, xl = d->xl, m = d->m;
    const double beta0 = xi_r * (2.0 * xl - xi_r), beta1 = 2.0 * (xl - xi_r);
    const double scale = m / (xl * xl);
    int t, i;
    for (t = 0; t < 2; t++) {
        const double dgx = t == 0;
        const double dc[5] = {2.0 * (pxr * dpxr[t] + pyr * dpyr[t]),
                              2.0 * (dpxr[t] * gx + pxr * dgx + dpyr[t] * gyr + pyr * dgyr[t]),
                              2.0 * (gx * dgx + gyr * dgyr[t]) + dpyr[t] * k, dgyr[t] * k, 0.0};
        const double dbeta0 = (2.0 * xl - 2.0 * xi_r) * dxi_r[t], dbeta1 = -2.0 * dxi_r[t];
        double db[5] = {0.0, 0.0, 0.0, 0.0, 0.0}, df[5];
        if (d->elliptic) {
            db[0] = scale * m * dbeta0;
            db[1] = scale * m * dbeta1;
        } else {
            const double s2 = scale * scale;
            db[0] = 2.0 * s2 * beta0 * dbeta0;
            db[1] = s2 * 2.0 * (dbeta0 * beta1 + beta0 * dbeta1);
            db[2] = s2 * (2.0 * beta1 * dbeta1 - 2.0 * dbeta0);
            db[3] = -2.0 * s2 * dbeta1;
        }
        for (i = 0; i < 5; i++) df[i] = dc[i] - db[i];
        if (leading && !d->elliptic) {
            out[t][0] = df[2];
            out[t][1] = df[3];
            out[t][2] = df[4];
            out[t][3] = 0.0;
        } else {
            for (i = 0; i < 4; i++) out[t][i] = df[i + 1];
        }
    }
}

/* dU of U = first_upward_root(poly, upper) (_root_tangent): 0 at u = 0, dupper without a crossing,
 * else -(d poly)(U) / poly'(U); clamped: poly[0]'s tangent is 0. */
static void root_tangent(const double poly[4], double dpoly[2][4], double U, double upper,
                         const double dupper[2], int clamped, double dU[2]) {
    const double dc[4] = {poly[1], 2.0 * poly[2], 3.0 * poly[3], 0.0};
    const double slope = horner(dc, U);
    int t;
    for (t = 0; t < 2; t++) {
        if (U == 0.0) {
            dU[t] = 0.0;
        } else if (U == upper) {
            dU[t] = dupper[t];
        } else {
            if (clamped) dpoly[t][0] = 0.0;
            dU[t] = slope != 0.0 ? -horner(dpoly[t], U) / slope : 0.0;
        }
    }
}

/* Alternating adhesion and slip zones along a strip with spin; with dst (else NULL) its
 * d(fx, fy, mz)/d(gx, gy0) as well (_strip_with_spin). */
static void strip_with_spin(const strip_def *d, strip_sums *st, int substeps, strip_tangent *dst) {
    const double xl = d->xl, gx = d->gx, k = d->k;
    double xi_r = 0.0, pxr = 0.0, pyr = 0.0, p_abs, ex, ey;
    double dxi_r[2] = {0.0, 0.0}, dpxr[2] = {0.0, 0.0}, dpyr[2] = {0.0, 0.0};
    zone_tangent tz;
    int leading = 1, zone, t;
    tz.dst = dst;
    for (zone = 0; zone < MAX_ZONES; zone++) {
        const double gyr = d->gy0 + k * xi_r;
        double poly[4], U, xi_s, px, py, psi_r, dgyr[2], dpoly[2][4], dU[2], dupper[2];
        int clamped = 0;
        onset_polynomial(d, xi_r, pxr, pyr, gyr, leading, poly);
        if (!leading && poly[0] > 0.0) {
            poly[0] = 0.0;
            clamped = 1;
        }
        U = first_upward_root(poly, 2.0 * xl - xi_r);
        if (dst) {
            for (t = 0; t < 2; t++) {
                dgyr[t] = (t == 1) + k * dxi_r[t];
                dupper[t] = -dxi_r[t];
            }
            onset_polynomial_t(d, xi_r, pxr, pyr, gyr, leading, dxi_r, dpxr, dpyr, dgyr, dpoly);
            root_tangent(poly, dpoly, U, 2.0 * xl - xi_r, dupper, clamped, dU);
            if (U > 0.0) adhesion_t(d, dst, xi_r, pxr, pyr, gyr, U, dxi_r, dpxr, dpyr, dgyr, dU);
        }
        if (U > 0.0) adhesion(d, st, xi_r, pxr, pyr, gyr, U);
        xi_s = xi_r + U;
        if (xi_s >= 2.0 * xl) return;
        px = pxr + gx * U;
        py = pyr + gyr * U + 0.5 * k * U * U;
        p_abs = norm2(px, py);
        if (p_abs > 0.0) {
            ex = px / p_abs;
            ey = py / p_abs;
            if (dst) {
                double dpx[2], dpy[2];
                for (t = 0; t < 2; t++) {
                    dpx[t] = dpxr[t] + (t == 0) * U + gx * dU[t];
                    dpy[t] = dpyr[t] + dgyr[t] * U + gyr * dU[t] + k * U * dU[t];
                }
                t_unit(px, py, dpx, dpy, p_abs, tz.dex, tz.dey);
            }
        } else {
            const double gys = d->gy0 + k * xi_s, g_abs = norm2(gx, gys);
            ex = g_abs > 0.0 ? gx / g_abs : 1.0;
            ey = g_abs > 0.0 ? gys / g_abs : 0.0;
            if (dst) {
                const double dgx[2] = {1.0, 0.0};
                double dgys[2];
                for (t = 0; t < 2; t++) dgys[t] = (t == 1) + k * (dxi_r[t] + dU[t]);
                if (g_abs > 0.0) {
                    t_unit(gx, gys, dgx, dgys, g_abs, tz.dex, tz.dey);
                } else {
                    memset(tz.dex, 0, sizeof tz.dex);
                    memset(tz.dey, 0, sizeof tz.dey);
                }
            }
        }
        if (dst)
            for (t = 0; t < 2; t++) tz.dxi_start[t] = dxi_r[t] + dU[t];
        if (!slip_zone(d, st, xi_s, ex, ey, substeps, 1, &psi_r, &pxr, &pyr, dst ? &tz : NULL)) return;
        xi_r = xl * (1.0 - cos(psi_r));
        if (dst)
            for (t = 0; t < 2; t++) {
                dxi_r[t] = xl * sin(psi_r) * tz.dpsi_r[t];
                dpxr[t] = tz.dpx[t];
                dpyr[t] = tz.dpy[t];
            }
        leading = 0;
    }
    p_abs = norm2(pxr, pyr);
    ex = p_abs > 0.0 ? pxr / p_abs : 1.0;
    ey = p_abs > 0.0 ? pyr / p_abs : 0.0;
    if (dst) {
        if (p_abs > 0.0) {
            t_unit(pxr, pyr, dpxr, dpyr, p_abs, tz.dex, tz.dey);
        } else {
            memset(tz.dex, 0, sizeof tz.dex);
            memset(tz.dey, 0, sizeof tz.dey);
        }
        memcpy(tz.dxi_start, dxi_r, sizeof dxi_r);
    }
    {
        double psi_r, px, py;
        slip_zone(d, st, xi_r, ex, ey, substeps, 0, &psi_r, &px, &py, dst ? &tz : NULL);
    }
}

static int solve(int n, const double *y, const double *w, const double *xl, const double *p_peak,
                 const double *q_peak, double L1, double L2, double L3, double mu, double xi, double eta,
                 double phi, double speed, int bound, int substeps, st_result *out, double jacobian[3][2]) {
    const int forward = speed >= 0.0;
    const double sign = forward ? 1.0 : -1.0;
    const double xi_f = sign * xi, eta_f = sign * eta, v_abs = fabs(speed);
    const int elliptic = bound == ST_BOUND_ELLIPTIC;
    double area = 0.0, slip_area = 0.0, P = 0.0, Fx = 0.0, Fy = 0.0, Mz = 0.0, traction_total = 0.0;
    double dF[3][2] = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}}; /* d(Fx, Fy, Mz)/d(gx, gy0), rolling frame */
    int j, t;
    memset(out, 0, sizeof *out);
    if (jacobian) memset(jacobian, 0, 6 * sizeof(double));
    if (n < 1 || n > STRIPS_PER_PATCH || (bound != ST_BOUND_ELLIPTIC && bound != ST_BOUND_PARABOLIC)) return -1;
    if (substeps <= 0) substeps = ST_SLIP_SUBSTEPS;
    for (j = 0; j < n; j++) {
        const double yj = sign * y[j], peak = elliptic ? p_peak[j] : q_peak[j];
        strip_sums st = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
        strip_tangent dst = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
        strip_def d;
        area += 2.0 * xl[j] * w[j];
        if (!(xl[j] > 0.0 && peak > 0.0 && w[j] > 0.0)) continue;
        d.elliptic = elliptic;
        d.y = yj;
        d.xl = xl[j];
        d.m = mu * peak;
        d.mu = mu;
        d.L1 = L1;
        d.L2 = L2;
        d.gx = -(xi_f / L1 - phi * yj / L3);
        d.k = phi / L3;
        if (phi == 0.0) {
            d.gy0 = 0.0;
            strip_without_spin(&d, &st, -eta_f / L2);
            if (jacobian) strip_without_spin_t(&d, &dst, -eta_f / L2);
        } else {
            d.gy0 = -(eta_f / L2 + phi * xl[j] / L3);
            strip_with_spin(&d, &st, substeps, jacobian ? &dst : NULL);
        }
        if (jacobian)
            for (t = 0; t < 2; t++) {
                dF[0][t] += dst.fx[t] * w[j];
                dF[1][t] += dst.fy[t] * w[j];
                dF[2][t] += dst.mz[t] * w[j];
            }
        Fx += st.fx * w[j];
        Fy += st.fy * w[j];
        Mz += st.mz * w[j];
        slip_area += st.slip_length * w[j];
        P += mu * v_abs * st.work * w[j];
        out->work[j] = st.work;
        out->vs[j] = st.traction > 0.0 ? v_abs * st.power / st.traction : 0.0;
        out->slip_length[j] = st.slip_length;
        out->fx[j] = sign * st.fx;
        out->fy[j] = sign * st.fy;
        out->traction[j] = st.traction;
        traction_total += st.traction * w[j];
    }
    out->Fx = sign * Fx;
    out->Fy = sign * Fy;
    out->Mz = Mz;
    out->slip_fraction = area > 0.0 ? slip_area / area : 0.0;
    out->P_fric = P;
    out->traction_total = traction_total;
    out->v_slide = traction_total > 0.0 ? P / traction_total : 0.0;
    if (jacobian) /* gx = -(sign xi / L1 - ...), gy0 = -(sign eta / L2 + ...); Fx, Fy = sign (rolling frame's) */
        for (j = 0; j < 3; j++) {
            jacobian[j][0] = -dF[j][0] / L1 * (j == 2 ? sign : 1.0);
            jacobian[j][1] = -dF[j][1] / L2 * (j == 2 ? sign : 1.0);
        }
    return 0;
}

int strip_tangential(int n, const double *y, const double *w, const double *xl, const double *p_peak,
                     const double *q_peak, double L1, double L2, double L3, double mu, double xi,
                     double eta, double phi, double speed, int bound, int substeps, st_result *out) {
    return solve(n, y, w, xl, p_peak, q_peak, L1, L2, L3, mu, xi, eta, phi, speed, bound, substeps, out, NULL);
}

int strip_tangential_jacobian(int n, const double *y, const double *w, const double *xl, const double *p_peak,
                              const double *q_peak, double L1, double L2, double L3, double mu, double xi,
                              double eta, double phi, double speed, int bound, int substeps, st_result *out,
                              double jacobian[3][2]) {
    return solve(n, y, w, xl, p_peak, q_peak, L1, L2, L3, mu, xi, eta, phi, speed, bound, substeps, out, jacobian);
}
