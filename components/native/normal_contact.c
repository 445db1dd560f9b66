/* Non-Hertzian normal contact (Kik and Piotrowski 1996; Piotrowski and Kik 2008); see
 * normal_contact.h.  Follows components/contact/normal.py step by step (the Python documents
 * the method and is the oracle of this file): same regions, same virtual penetration factor,
 * same strip kernels and Gauss rules, the same Brent root finder (a port of scipy's brentq) on
 * (sum P)^(2/3) - N^(2/3), the same folding of the samples into strips.
 */
#include "normal_contact.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "contact_geometry.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define FALLBACK_PENETRATION_FACTOR 0.55
#define NEAR_RATIO 1.25
#define CROSS_PASSES 4
#define DELTA_START 5.0e-5
#define BRACKET 1.1
#define BRACKET_GROWTH 2.0
#define DELTA_STEPS 60
#define BRENT_XTOL 1e-22
#define BRENT_RTOL (4.0 * 2.220446049250313e-16)
#define BRENT_ITER 200

static const double GL2_X[2] = {-0.5773502691896257, 0.5773502691896257};
static const double GL2_W[2] = {1.0, 1.0};
static const double GL4_X[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
static const double GL4_W[4] = {0.34785484513745385, 0.6521451548625461, 0.6521451548625461, 0.34785484513745385};
static const double GL6_X[6] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
static const double GL6_W[6] = {0.17132449237917036, 0.3607615730481386, 0.46791393457269104,
                                0.46791393457269104, 0.3607615730481386, 0.17132449237917036};

double nc_strip_kernel_density(double tau)
{
    double t2 = tau * tau, root = sqrt(1.0 + t2), S;
    double kp = fabs(tau) / root;
    double K = M_PI / (2.0 * cg_agm(kp, 1.0 / (1.0 + t2), &S)); /* K - E = K S (cg_agm) */
    return 2.0 * root * K * S;
}

double nc_reference_strip_integral(double T)
{
    if (T <= 1.0) {
        static const double panel[6] = {0.0, 1.0 / 256.0, 1.0 / 64.0, 1.0 / 16.0, 0.25, 1.0};
        double total = -2.0 * T * (log(T) - 1.0);
        for (int k = 0; k < 5; k++) {
            double lo = panel[k] * T, hi = panel[k + 1] * T, sum = 0.0;
            for (int q = 0; q < 6; q++) {
                double u = 0.5 * (lo + hi) + 0.5 * (hi - lo) * GL6_X[q];
                sum += 0.5 * (hi - lo) * GL6_W[q] * (nc_strip_kernel_density(u) + 2.0 * log(u));
            }
            total += sum;
        }
        return total;
    }
    double total = nc_reference_strip_integral(1.0), L = log(T);
    int panels = (int)ceil(L);
    for (int k = 0; k < panels; k++) {
        double lo = k * L / panels, hi = (k + 1) * L / panels, sum = 0.0;
        for (int q = 0; q < 6; q++) {
            double tau = exp(0.5 * (lo + hi) + 0.5 * (hi - lo) * GL6_X[q]);
            sum += 0.5 * (hi - lo) * GL6_W[q] * tau * nc_strip_kernel_density(tau);
        }
        total += sum;
    }
    return total;
}

/* normal._strip_kernels for one strip. */
static double strip_kernel(double distance, double width, double xl)
{
    if (!(xl > 0.0))
        return 0.0;
    double d = fabs(distance);
    if (d == 0.0)
        return 2.0 * xl * nc_reference_strip_integral(0.5 * width / xl);
    double near = d - 0.5 * width, far = d + 0.5 * width, sum = 0.0;
    if (far > NEAR_RATIO * near) {
        double lo = log(near), hi = log(far);
        for (int q = 0; q < 4; q++) {
            double t = exp(0.5 * (lo + hi) + 0.5 * (hi - lo) * GL4_X[q]);
            sum += 0.5 * (hi - lo) * GL4_W[q] * t * nc_strip_kernel_density(t / xl);
        }
    } else {
        for (int q = 0; q < 2; q++) {
            double t = 0.5 * (near + far) + 0.5 * (far - near) * GL2_X[q];
            sum += 0.5 * (far - near) * GL2_W[q] * nc_strip_kernel_density(t / xl);
        }
    }
    return sum;
}

double nc_penetration_factor(double A, double B, int *from_hertz)
{
    double a, b, p0;
    *from_hertz = 0;
    if (!(A > 0.0 && B > 0.0))
        return FALLBACK_PENETRATION_FACTOR;
    if (cg_hertz(1.0, A, B, 1.0, 0.0, &a, &b, &p0) != CG_OK)
        return FALLBACK_PENETRATION_FACTOR;
    double big = A >= B ? A : B, small = A >= B ? B : A;
    double kp = sqrt(small / big);
    double S, complete_k = M_PI / (2.0 * cg_agm(kp, (1.0 - kp) * (1.0 + kp), &S));
    double area = a * b, unit_modulus = 0.5;
    *from_hertz = 1;
    return (2.0 * M_PI / 3.0) * unit_modulus * pow(area, 1.5) * pow(A * B, 0.25) * sqrt(big) / complete_k;
}

typedef struct nc_gap {
    double spacing;
    const double *r_roll, *gamma;
    int n;
    double e_star;
} nc_gap;

static double min_finite(const double *f, int n)
{
    double m = INFINITY;
    for (int k = 0; k < n; k++)
        if (f[k] < m)
            m = f[k];
    return m;
}

/* normal._region: region r (lo, hi, ref, f_min set) at true penetration `penetration` (m). */
static void region(const nc_gap *g, nc_work *w, nc_region *r, double penetration)
{
    const double *f = w->f;
    double h = g->spacing, f_min = r->f_min;
    int n = g->n, lo = r->lo, hi = r->hi, ref = r->ref;
    double cos_gamma = cos(g->gamma[ref]), level = f_min + penetration, y_left, y_right;
    int a = ref, b = ref;
    while (a > lo && f[a - 1] < level)
        a--;
    while (b < hi && f[b + 1] < level)
        b++;
    if (a == 0 || !(f[a - 1] >= level && isfinite(f[a - 1])))
        y_left = (a - 0.5) * h;
    else
        y_left = (a - 1 + (f[a - 1] - level) / (f[a - 1] - f[a])) * h;
    if (b == n - 1 || !(f[b + 1] >= level && isfinite(f[b + 1])))
        y_right = (b + 0.5) * h;
    else
        y_right = (b + (level - f[b]) / (f[b + 1] - f[b])) * h;
    double half_width = 0.5 * (y_right - y_left) / cos_gamma;
    double A = 0.5 * cos_gamma / g->r_roll[ref];
    double B = penetration > 0.0 ? penetration * cos_gamma / (half_width * half_width) : 0.0;
    double factor = nc_penetration_factor(A, B, &r->hertz_factor);
    double virtual_pen = factor * penetration, width = h / cos_gamma;
    double influence = 0.0, shape_xl = 0.0;
    for (int k = lo; k <= hi; k++) {
        w->v_raw[k] = virtual_pen - (f[k] - f_min);
        w->v[k] = w->v_raw[k] > 0.0 ? w->v_raw[k] : 0.0;
        w->xl[k] = sqrt(2.0 * g->r_roll[k] * w->v[k]);
        w->shape[k] = virtual_pen > 0.0 ? sqrt(w->v[k] / virtual_pen) : 0.0;
        influence += w->shape[k] * strip_kernel((k - ref) * width, width, w->xl[k]);
        shape_xl += w->shape[k] * w->xl[k];
    }
    influence /= M_PI * g->e_star;
    double peak = influence > 0.0 ? (penetration - (f[ref] - f_min)) * cos_gamma / influence : 0.0;
    r->penetration = penetration;
    r->factor = factor;
    r->cos_gamma = cos_gamma;
    r->peak = peak;
    r->load = peak * shape_xl * 0.5 * M_PI * width;
}

/* normal._regions: the patches at approach delta with their loads, the other patches' normal
 * displacement at each reference point taken off its penetration by CROSS_PASSES passes;
 * returns the total load (NAN beyond NC_MAX_REGIONS). */
static double regions(const nc_gap *g, nc_work *w, double delta)
{
    const double *f = w->f;
    double f0 = min_finite(f, g->n), h = g->spacing, total = 0.0;
    int n = g->n, j = 0;
    w->n_regions = 0;
    while (j < n) {
        if (!(f[j] - f0 < delta)) {
            j++;
            continue;
        }
        int lo = j;
        while (j + 1 < n && f[j + 1] - f0 < delta)
            j++;
        int hi = j;
        j++;
        if (w->n_regions == NC_MAX_REGIONS)
            return NAN;
        nc_region *r = &w->region[w->n_regions++];
        int ref = lo;
        for (int k = lo + 1; k <= hi; k++)
            if (f[k] < f[ref])
                ref = k;
        double f_min = f[ref];
        if (ref > 0 && ref < n - 1 && isfinite(f[ref - 1]) && isfinite(f[ref + 1])) {
            double curv = f[ref - 1] + f[ref + 1] - 2.0 * f[ref];
            if (curv > 0.0) {
                double slope = 0.5 * (f[ref + 1] - f[ref - 1]);
                f_min = f[ref] - slope * slope / (2.0 * curv);
            }
        }
        r->lo = lo;
        r->hi = hi;
        r->ref = ref;
        r->f_min = f_min;
        w->cross[w->n_regions - 1] = 0.0;
    }
    int passes = w->n_regions > 1 ? CROSS_PASSES : 1;
    for (int step = 0; step < passes; step++) {
        for (int i = 0; i < w->n_regions; i++) {
            nc_region *r = &w->region[i];
            region(g, w, r, delta - (r->f_min - f0) - w->cross[i] / cos(g->gamma[r->ref]));
        }
        if (step == passes - 1)
            break;
        for (int i = 0; i < w->n_regions; i++) {
            double u = 0.0;
            for (int k = 0; k < w->n_regions; k++) {
                const nc_region *source = &w->region[k];
                if (k == i || !(source->peak > 0.0))
                    continue;
                double sum = 0.0, width = h / source->cos_gamma;
                for (int q = source->lo; q <= source->hi; q++)
                    sum += w->shape[q] * strip_kernel((q - w->region[i].ref) * h, width, w->xl[q]);
                u += source->peak * sum / (M_PI * g->e_star);
            }
            w->cross[i] = u;
        }
    }
    for (int i = 0; i < w->n_regions; i++)
        total += w->region[i].load;
    return total;
}

typedef struct residual_args {
    const nc_gap *g;
    nc_work *w;
    double target;
    int failed;
} residual_args;

static double residual(residual_args *a, double delta)
{
    double total = regions(a->g, a->w, delta);
    if (!isfinite(total)) {
        a->failed = 1;
        return 0.0;
    }
    return pow(total, 2.0 / 3.0) - a->target;
}

/* scipy.optimize.brentq (scipy/optimize/Zeros/brentq.c) from the values at the ends, ported
 * line by line as normal._brent. */
static double brentq(residual_args *a, double xa, double xb, double fpre, double fcur)
{
    double xpre = xa, xcur = xb, xblk = 0.0, fblk = 0.0, spre = 0.0, scur = 0.0;
    if (fpre == 0.0)
        return xpre;
    if (fcur == 0.0)
        return xcur;
    for (int i = 0; i < BRENT_ITER && !a->failed; i++) {
        if (fpre != 0.0 && fcur != 0.0 && (signbit(fpre) != signbit(fcur))) {
            xblk = xpre;
            fblk = fpre;
            spre = scur = xcur - xpre;
        }
        if (fabs(fblk) < fabs(fcur)) {
            xpre = xcur;
            xcur = xblk;
            xblk = xpre;
            fpre = fcur;
            fcur = fblk;
            fblk = fpre;
        }
        double tol = (BRENT_XTOL + BRENT_RTOL * fabs(xcur)) / 2.0;
        double sbis = (xblk - xcur) / 2.0;
        if (fcur == 0.0 || fabs(sbis) < tol)
            return xcur;
        if (fabs(spre) > tol && fabs(fcur) < fabs(fpre)) {
            double stry;
            if (xpre == xblk) {
                stry = -fcur * (xcur - xpre) / (fcur - fpre);
            } else {
                double dpre = (fpre - fcur) / (xpre - xcur), dblk = (fblk - fcur) / (xblk - xcur);
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre));
            }
            double bound = 3.0 * fabs(sbis) - tol;
            if (2.0 * fabs(stry) < (fabs(spre) < bound ? fabs(spre) : bound)) {
                spre = scur;
                scur = stry;
            } else {
                spre = sbis;
                scur = sbis;
            }
        } else {
            spre = sbis;
            scur = sbis;
        }
        xpre = xcur;
        fpre = fcur;
        if (fabs(scur) > tol)
            xcur += scur;
        else
            xcur += (sbis > 0.0 ? tol : -tol);
        fcur = residual(a, xcur);
    }
    return xcur;
}

/* normal._solve_approach; returns NC_OK and *delta, or an error code. */
static int solve_approach(const nc_gap *g, nc_work *w, double N, double *delta)
{
    residual_args a = {g, w, pow(N, 2.0 / 3.0), 0};
    double guess = DELTA_START, first = 0.0;
    int found = 0;
    for (int s = 0; s < DELTA_STEPS && !found; s++) {
        first = residual(&a, guess) + a.target;
        if (a.failed)
            return NC_BAD;
        if (first > 0.0)
            found = 1;
        else
            guess *= BRACKET_GROWTH;
    }
    if (!found)
        return NC_NO_ROOT;
    guess *= a.target / first;
    double lo = guess / BRACKET, hi = guess * BRACKET;
    double f_lo = residual(&a, lo), f_hi = residual(&a, hi);
    for (int s = 0; s < DELTA_STEPS && f_lo > 0.0; s++) {
        lo /= BRACKET_GROWTH;
        f_lo = residual(&a, lo);
    }
    for (int s = 0; s < DELTA_STEPS && f_hi < 0.0; s++) {
        hi *= BRACKET_GROWTH;
        f_hi = residual(&a, hi);
    }
    if (a.failed)
        return NC_BAD;
    if (!(f_lo <= 0.0 && 0.0 <= f_hi))
        return NC_NO_ROOT;
    *delta = brentq(&a, lo, hi, f_lo, f_hi);
    return a.failed ? NC_BAD : NC_OK;
}

/* normal._patch: one region folded into n equal strips. */
static void fold_patch(const nc_gap *g, double y0, const nc_work *w, const nc_region *r, double scale, int n_strips,
                       nc_patch *p)
{
    double h = g->spacing, width = h / r->cos_gamma;
    int first = -1, last = -1;
    for (int k = r->lo; k <= r->hi; k++)
        if (w->v[k] > 0.0) {
            if (first < 0)
                first = k;
            last = k;
        }
    double s_first = (first - r->ref) * width, s_last = (last - r->ref) * width;
    double s_lo = first == r->lo ? s_first - 0.5 * width
                                 : s_first - width * w->v_raw[first] / (w->v_raw[first] - w->v_raw[first - 1]);
    double s_hi = last == r->hi ? s_last + 0.5 * width
                                : s_last + width * w->v_raw[last] / (w->v_raw[last] - w->v_raw[last + 1]);
    double peak = r->peak * scale, load = 0.0, area = 0.0, moment = 0.0, shape_max = 0.0, xl_max = 0.0;
    double w_c = (s_hi - s_lo) / n_strips;
    double strip_load[NC_STRIPS_PER_PATCH] = {0}, strip_area[NC_STRIPS_PER_PATCH] = {0}, strip_v[NC_STRIPS_PER_PATCH] = {0};
    for (int k = r->lo; k <= r->hi; k++) {
        double s = (k - r->ref) * width;
        double sample_load = peak * w->shape[k] * w->xl[k] * 0.5 * M_PI * width;
        double sample_area = 2.0 * w->xl[k] * width;
        load += sample_load;
        area += sample_area;
        moment += sample_load * (y0 + h * k);
        if (w->shape[k] > shape_max)
            shape_max = w->shape[k];
        if (w->xl[k] > xl_max)
            xl_max = w->xl[k];
        for (int c = 0; c < n_strips; c++) {
            double lower = s - 0.5 * width, upper = s + 0.5 * width;
            double b_lo = s_lo + w_c * c, b_hi = s_lo + w_c * (c + 1);
            if (c > 0 && b_lo > lower)
                lower = b_lo;
            if (c < n_strips - 1 && b_hi < upper)
                upper = b_hi;
            double overlap = upper - lower > 0.0 ? (upper - lower) / width : 0.0;
            strip_load[c] += sample_load * overlap;
            strip_area[c] += sample_area * overlap;
            strip_v[c] += w->v[k] * r->cos_gamma * width * overlap;
        }
    }
    memset(p, 0, sizeof(*p));
    double q_norm = 0.0;
    for (int c = 0; c < n_strips; c++) {
        p->strip_y[c] = 0.5 * ((s_lo + w_c * (c + 1)) + (s_lo + w_c * c));
        p->strip_w[c] = w_c;
        p->strip_xl[c] = strip_area[c] / (2.0 * w_c);
        p->strip_p[c] = p->strip_xl[c] > 0.0 ? strip_load[c] / (0.5 * M_PI * p->strip_xl[c] * w_c) : 0.0;
        strip_v[c] /= w_c;
        q_norm += 4.0 / 3.0 * strip_v[c] * p->strip_xl[c] * w_c;
    }
    for (int c = 0; c < n_strips; c++)
        p->strip_q[c] = strip_v[c] * (load / q_norm);
    double ratio = xl_max / (0.5 * (s_hi - s_lo));
    double b_eq = sqrt(area / (M_PI * ratio));
    double y_ref = y0 + r->ref * h;
    p->y_ref = y_ref;
    p->y_centroid = moment / load;
    p->y_lo = y_ref + s_lo * r->cos_gamma;
    p->y_hi = y_ref + s_hi * r->cos_gamma;
    p->load = load;
    p->area = area;
    p->p_max = peak * shape_max;
    p->a_eq = ratio * b_eq;
    p->b_eq = b_eq;
    p->gamma = g->gamma[r->ref];
    p->r_roll = g->r_roll[r->ref];
    p->penetration = r->penetration;
    p->penetration_factor = r->factor;
    p->hertz_factor = r->hertz_factor;
    p->n_strips = n_strips;
}

/* normal._large_regions: marks in large[] the loaded regions that carry at least
 * NC_MIN_PATCH_SHARE of the loaded regions' total; returns their number, and in *loaded the
 * number of loaded regions. */
static int large_regions(const nc_work *w, int *large, int *loaded)
{
    double total = 0.0;
    int count = 0;
    *loaded = 0;
    for (int i = 0; i < w->n_regions; i++)
        if (w->region[i].load > 0.0)
            total += w->region[i].load;
    for (int i = 0; i < w->n_regions; i++) {
        large[i] = w->region[i].load > 0.0 && w->region[i].load >= NC_MIN_PATCH_SHARE * total;
        count += large[i];
        *loaded += w->region[i].load > 0.0;
    }
    return count;
}

static int bad(char *err, int nerr, const char *msg, double value)
{
    if (err && nerr > 0)
        snprintf(err, (size_t)nerr, msg, value);
    return NC_BAD;
}

int nc_solve(double y0, double spacing, const double *gap, const double *r_roll, const double *gamma, int n,
             double N, double E, double nu, int n_strips, nc_work *work, nc_result *out, char *err, int nerr)
{
    memset(out, 0, sizeof(*out));
    out->load_scale = 1.0;
    if (!isfinite(N))
        return bad(err, nerr, "normal_force: must be finite, got %g", N);
    if (!(isfinite(E) && E > 0.0))
        return bad(err, nerr, "E: Young's modulus must be finite and > 0 Pa, got %g", E);
    if (!(isfinite(nu) && nu > -1.0 && nu < 0.5))
        return bad(err, nerr, "nu: Poisson's ratio must lie in (-1, 0.5), got %g", nu);
    if (n_strips < 1 || n_strips > NC_STRIPS_PER_PATCH)
        return bad(err, nerr, "n_strips: must be an integer in 1..16, got %g", (double)n_strips);
    if (!(isfinite(spacing) && spacing > 0.0))
        return bad(err, nerr, "spacing: must be finite and > 0 m, got %g", spacing);
    if (n < 3 || n > NC_MAX_SAMPLES)
        return bad(err, nerr, "gap: needs 3..2401 samples, got %g", (double)n);
    for (int k = 0; k < n; k++) {
        if (!isfinite(gap[k]) || !(isfinite(r_roll[k]) && r_roll[k] > 0.0) ||
            !(isfinite(gamma[k]) && fabs(gamma[k]) < 0.5 * M_PI)) {
            if (err && nerr > 0)
                snprintf(err, (size_t)nerr, "gap, r_roll, gamma [%d]: invalid sample (%g, %g, %g)", k, gap[k], r_roll[k],
                         gamma[k]);
            return NC_BAD;
        }
    }
    if (N <= 0.0)
        return NC_OK;
    nc_gap g = {spacing, r_roll, gamma, n, E / (2.0 * (1.0 - nu * nu))};
    memcpy(work->f, gap, sizeof(double) * (size_t)n);
    double delta;
    int large[NC_MAX_REGIONS], n_large = 0, n_loaded = 0;
    int rc = solve_approach(&g, work, N, &delta);
    if (rc == NC_OK && isfinite(regions(&g, work, delta)))
        n_large = large_regions(work, large, &n_loaded);
    if (rc == NC_OK && (n_large < n_loaded || n_large > NC_MAX_PATCHES)) {
        /* leave out the small regions and the smallest beyond NC_MAX_PATCHES (their basins) and
         * solve again: the patches kept carry N at the root (normal._solved_regions says why) */
        int dropped[NC_MAX_REGIONS] = {0};
        for (int i = 0; i < work->n_regions; i++)
            dropped[i] = work->region[i].load > 0.0 && !large[i];
        for (int d = 0; d < n_large - NC_MAX_PATCHES; d++) {
            int smallest = -1;
            for (int i = 0; i < work->n_regions; i++)
                if (!dropped[i] && large[i] && (smallest < 0 || work->region[i].load < work->region[smallest].load))
                    smallest = i;
            dropped[smallest] = 1;
        }
        for (int i = 0; i < work->n_regions; i++)
            if (dropped[i]) {
                int lo = work->region[i].lo, hi = work->region[i].hi;
                while (lo > 0 && work->f[lo - 1] >= work->f[lo])
                    lo--;
                while (hi < n - 1 && work->f[hi + 1] >= work->f[hi])
                    hi++;
                for (int k = lo; k <= hi; k++)
                    work->f[k] = INFINITY;
            }
        rc = solve_approach(&g, work, N, &delta);
        if (rc == NC_OK)
            regions(&g, work, delta);
    }
    if (rc != NC_OK) {
        if (err && nerr > 0)
            snprintf(err, (size_t)nerr, rc == NC_NO_ROOT ? "normal_force: %g N is not reached by any approach"
                                                         : "normal contact: more than 128 separate regions (N %g)", N);
        return rc;
    }
    /* the large regions, at most NC_MAX_PATCHES of the largest loads (still some to leave out:
     * the scale restores N) */
    int kept[NC_MAX_PATCHES], n_kept = 0;
    int *taken = work->kept;
    memset(taken, 0, sizeof work->kept);
    large_regions(work, large, &n_loaded);
    while (n_kept < NC_MAX_PATCHES) {
        int largest = -1;
        for (int i = 0; i < work->n_regions; i++)
            if (!taken[i] && large[i] && (largest < 0 || work->region[i].load > work->region[largest].load))
                largest = i;
        if (largest < 0)
            break;
        taken[largest] = 1;
        kept[n_kept++] = largest;
    }
    double total = 0.0;
    for (int i = 0; i < work->n_regions; i++)
        if (taken[i])
            total += work->region[i].load;
    double scale = N / total;
    work->scale = scale;
    out->approach = delta;
    out->load_scale = total / N;
    for (int i = 0; i < n_kept; i++)
        fold_patch(&g, y0, work, &work->region[kept[i]], scale, n_strips, &out->patch[out->n_patches++]);
    /* sort by y_ref (insertion sort of at most NC_MAX_PATCHES) */
    for (int i = 1; i < out->n_patches; i++)
        for (int k = i; k > 0 && out->patch[k].y_ref < out->patch[k - 1].y_ref; k--) {
            nc_patch tmp = out->patch[k];
            out->patch[k] = out->patch[k - 1];
            out->patch[k - 1] = tmp;
        }
    return NC_OK;
}
