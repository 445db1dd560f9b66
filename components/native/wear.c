/* cranewear FMU "wear": Archard wear of one wheel on its tread grid, amplification and the
 * worn-profile update (DESIGN 7; Yu, Zhang and Fottner 2025, eq. (1)-(7)).
 *
 * The oracle is components/wear (model.py and the modules it uses); every formula here is the
 * one documented there.  Storage:
 *   method 0 "paper": grid = the depth of each cell, stamped per step by eq. (1) and (6);
 *   method 1 "strip": grid = the differences along x of the depth, so a step that sweeps rows
 *     i1..i2 touches at most four rows of the columns the strips reach (plus row 0 for full
 *     revolutions), whatever the grid size; the depth is its prefix sum along x, formed when read.
 * colsum[c] (sum over the rows of column c) is kept up to date, so the transverse profile costs
 * O(n_y) to read; the cell maxima and the amplified update are computed lazily in cw_refresh.
 */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cw_model.h"
#include "cw_vars.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define PAPER 0
#define STRIP 1
#define AMP_NONE 0
#define AMP_LINEAR 1
#define AMP_NORMAL 2
#define AMP_GAUSSIAN 3
#define UPDATE_LIMIT CW_CONST_UPDATE_LIMIT /* m, Braghin et al. 2006: components.wear.profile */
#define GAUSSIAN_HALF_WIDTH_SIGMAS 8.0
#define NODE_TOLERANCE 1e-9
#define MAX_CELLS 50000000L

typedef struct {
    int method, amplification, n_amp, volume_conserving, smooth_half;
    double hardness, k[5], vs_12, vs_23, p_limit;
    int n_x, n_y;
    double circumference, dx, dy, area;
    int col[CW_N_wheel_dr];          /* grid column of each profile point y_k */
    double *grid;                    /* depth (paper) or its x-differences (strip), n_x * n_y */
    double *colsum;                  /* sum over rows of the depth, n_y */
    double *dense;                   /* depth when read (strip only), n_x * n_y */
    double *amplified;               /* amplified depth, n_x * n_y, made when read */
    double *lateral;                 /* strip: depth per passage of each column, n_y */
    double *scratch;                 /* n_y */
    int kernel_lo, kernel_n;         /* lateral amplification kernel: offsets lo .. lo + n - 1 */
    double *kernel;
    double s_prev;
    int stepped;
    double volume_archard, volume;
    int fresh_profile, fresh_cells, fresh_update, warned_limit;
} wear_model;

/* ---- random numbers: splitmix64 + Box-Muller (components/wear/amplify.py) ---- */

static uint64_t splitmix64(uint64_t *state) {
    uint64_t z;
    *state += 0x9E3779B97F4A7C15ULL;
    z = *state;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double uniform01(uint64_t *state) {
    return (double)(splitmix64(state) >> 11) * (1.0 / 9007199254740992.0);
}

static void normal_shifts(int n, double sigma, int seed, double *out) {
    uint64_t state = (uint64_t)(int64_t)seed;
    int m = 0;
    while (m < n) {
        double u1 = 1.0 - uniform01(&state);
        double u2 = uniform01(&state);
        double r = sqrt(-2.0 * log(u1));
        out[m++] = sigma * (r * cos(2.0 * M_PI * u2));
        if (m < n) out[m++] = sigma * (r * sin(2.0 * M_PI * u2));
    }
}

/* psi(t) = E[max(0, t + Y)], Y ~ N(0, sigma) */
static double ramp_expectation(double t, double sigma) {
    double z = t / sigma;
    double cdf = 0.5 * erfc(-z / sqrt(2.0));
    double pdf = exp(-0.5 * z * z) / sqrt(2.0 * M_PI);
    return t * cdf + sigma * pdf;
}

/* ---- setup ---- */

static int check(cw_instance *inst, int ok, const char *what) {
    if (!ok) cw_log(inst, CW_ERROR, "invalid parameter %s", what);
    return ok ? 0 : 1;
}

static int make_kernel(wear_model *m, double sigma, int seed) {
    int o;
    if (m->amplification == AMP_NONE || m->amplification == AMP_LINEAR || sigma == 0.0) {
        m->kernel_lo = 0;
        m->kernel_n = 1;
        m->kernel = (double *)malloc(sizeof(double));
        if (!m->kernel) return 1;
        m->kernel[0] = m->amplification == AMP_NONE ? 1.0 : (double)m->n_amp;
        return 0;
    }
    if (m->amplification == AMP_NORMAL) {
        double *shifts = (double *)malloc(sizeof(double) * (size_t)m->n_amp);
        int lo = 0, hi = 0, s;
        if (!shifts) return 1;
        normal_shifts(m->n_amp, sigma, seed, shifts);
        for (s = 0; s < m->n_amp; s++) {
            int n = (int)floor(shifts[s] / m->dy);
            if (s == 0 || n < lo) lo = n;
            if (s == 0 || n + 1 > hi) hi = n + 1;
        }
        m->kernel_lo = lo;
        m->kernel_n = hi - lo + 1;
        m->kernel = (double *)calloc((size_t)m->kernel_n, sizeof(double));
        if (!m->kernel) {
            free(shifts);
            return 1;
        }
        for (s = 0; s < m->n_amp; s++) {
            double x = shifts[s] / m->dy;
            double n = floor(x), f = x - n;
            m->kernel[(int)n - lo] += 1.0 - f;
            m->kernel[(int)n + 1 - lo] += f;
        }
        free(shifts);
        return 0;
    }
    {
        int half = (int)ceil(GAUSSIAN_HALF_WIDTH_SIGMAS * sigma / m->dy) + 1;
        m->kernel_lo = -half;
        m->kernel_n = 2 * half + 1;
        m->kernel = (double *)calloc((size_t)m->kernel_n, sizeof(double));
        if (!m->kernel) return 1;
        for (o = 0; o <= half; o++) {
            double c = -o * m->dy;
            double upper = o > 0 ? ramp_expectation(c + m->dy, sigma) : m->dy + ramp_expectation(-m->dy, sigma);
            double w = (upper - 2.0 * ramp_expectation(c, sigma) + ramp_expectation(c - m->dy, sigma)) / m->dy;
            m->kernel[half + o] = m->n_amp * w;
            m->kernel[half - o] = m->n_amp * w;
        }
    }
    return 0;
}

int cw_setup(cw_instance *inst) {
    const double *r = inst->r;
    double R0 = r[CW_R_R0], width = r[CW_R_tread_width], cell = r[CW_R_cell];
    double sigma = r[CW_R_sigma], smoothing = r[CW_R_smoothing];
    int method = inst->i[CW_I_method], amplification = inst->i[CW_I_amplification];
    int n_amp = inst->i[CW_I_N_amp], bad = 0, k;
    double circumference = 2.0 * M_PI * R0;
    long n_x = 0, n_y = 0;
    wear_model *m;

    if (inst->model) cw_teardown(inst);
    bad += check(inst, method == PAPER || method == STRIP, "method: must be 0 (paper) or 1 (strip)");
    bad += check(inst, amplification >= AMP_NONE && amplification <= AMP_GAUSSIAN,
                 "amplification: must be 0 none, 1 linear, 2 normal or 3 gaussian");
    bad += check(inst, n_amp >= 1, "N_amp: the amplification factor must be >= 1");
    bad += check(inst, sigma >= 0.0 && isfinite(sigma), "sigma: must be >= 0 and finite (m)");
    bad += check(inst, isfinite(inst->r[CW_R_wear_from]), "wear_from: must be finite (s)");
    bad += check(inst, r[CW_R_hardness] > 0.0 && isfinite(r[CW_R_hardness]), "hardness: must be positive and finite (Pa)");
    bad += check(inst, r[CW_R_k1] >= 0.0 && isfinite(r[CW_R_k1]), "k1: a wear coefficient must be >= 0 and finite");
    bad += check(inst, r[CW_R_k2] >= 0.0 && isfinite(r[CW_R_k2]), "k2: a wear coefficient must be >= 0 and finite");
    bad += check(inst, r[CW_R_k3] >= 0.0 && isfinite(r[CW_R_k3]), "k3: a wear coefficient must be >= 0 and finite");
    bad += check(inst, r[CW_R_k4] >= 0.0 && isfinite(r[CW_R_k4]), "k4: a wear coefficient must be >= 0 and finite");
    bad += check(inst, r[CW_R_vs_12] >= 0.0 && r[CW_R_vs_12] < r[CW_R_vs_23] && isfinite(r[CW_R_vs_23]),
                 "vs_12, vs_23: need 0 <= vs_12 < vs_23 < inf (m/s)");
    bad += check(inst, r[CW_R_p_ratio] > 0.0 && isfinite(r[CW_R_p_ratio]), "p_ratio: must be positive and finite");
    bad += check(inst, R0 > 0.0 && isfinite(R0), "R0: the wheel radius must be positive and finite (m)");
    bad += check(inst, width > 0.0 && isfinite(width), "tread_width: must be positive and finite (m)");
    bad += check(inst, cell > 0.0 && isfinite(cell), "cell: the cell size must be positive and finite (m)");
    for (k = 0; k < CW_N_wheel_dr; k++)
        if (!isfinite(r[CW_R_wheel_dr + k])) {
            cw_log(inst, CW_ERROR, "invalid parameter wheel_dr[%d]: not finite", k);
            bad++;
        }
    if (!bad) {
        bad += check(inst, cell <= width && cell <= circumference, "cell: larger than the tread width or the circumference");
        n_x = lround(circumference / cell);
        n_y = lround(width / cell);
        if (n_x < 1) n_x = 1;
        if (n_y < 1) n_y = 1;
        if (!bad && (double)n_x * (double)n_y > (double)MAX_CELLS) {
            cw_log(inst, CW_ERROR, "invalid parameter cell: %ld x %ld cells exceed the limit of %ld", n_x, n_y, MAX_CELLS);
            bad++;
        }
    }
    if (!bad) {
        double dy = width / (double)n_y;
        bad += check(inst, smoothing >= 0.0 && isfinite(smoothing), "smoothing: the window length must be >= 0 (m)");
        if (!bad && lround(smoothing / (2.0 * dy)) > n_y - 1) {
            cw_log(inst, CW_ERROR, "invalid parameter smoothing: the window %g m is wider than the tread (%g m)", smoothing, width);
            bad++;
        }
    }
    if (bad) return CW_ERROR;

    m = (wear_model *)calloc(1, sizeof(wear_model));
    if (!m) {
        cw_log(inst, CW_ERROR, "wear: out of memory");
        return CW_ERROR;
    }
    inst->model = m;
    m->method = method;
    m->amplification = amplification;
    m->n_amp = n_amp;
    m->volume_conserving = inst->b[CW_B_volume_conserving] != 0;
    m->hardness = r[CW_R_hardness];
    m->k[0] = 0.0;
    m->k[1] = r[CW_R_k1];
    m->k[2] = r[CW_R_k2];
    m->k[3] = r[CW_R_k3];
    m->k[4] = r[CW_R_k4];
    m->vs_12 = r[CW_R_vs_12];
    m->vs_23 = r[CW_R_vs_23];
    m->p_limit = r[CW_R_p_ratio] * r[CW_R_hardness];
    m->n_x = (int)n_x;
    m->n_y = (int)n_y;
    m->circumference = circumference;
    m->dx = circumference / (double)n_x;
    m->dy = width / (double)n_y;
    m->area = m->dx * m->dy;
    m->smooth_half = (int)lround(smoothing / (2.0 * m->dy));
    {
        double ratio = (double)n_y / (double)(CW_N_wheel_dr - 1);
        for (k = 0; k < CW_N_wheel_dr; k++) {
            int c = (int)floor(k * ratio + NODE_TOLERANCE);
            m->col[k] = c < n_y - 1 ? c : n_y - 1;
        }
    }
    m->grid = (double *)calloc((size_t)(n_x * n_y), sizeof(double));
    m->amplified = (double *)calloc((size_t)(n_x * n_y), sizeof(double));
    m->dense = method == STRIP ? (double *)calloc((size_t)(n_x * n_y), sizeof(double)) : NULL;
    m->colsum = (double *)calloc((size_t)n_y, sizeof(double));
    m->lateral = (double *)calloc((size_t)n_y, sizeof(double));
    m->scratch = (double *)calloc((size_t)n_y, sizeof(double));
    if (!m->grid || !m->amplified || (method == STRIP && !m->dense) || !m->colsum || !m->lateral || !m->scratch ||
        make_kernel(m, sigma, inst->i[CW_I_seed])) {
        cw_log(inst, CW_ERROR, "wear: out of memory for a %ld x %ld grid", n_x, n_y);
        return CW_ERROR;
    }
    m->s_prev = r[CW_R_s_roll];
    return CW_OK;
}

/* ---- Archard and Jendel (components/wear/archard.py) ---- */

static double jendel_k(const wear_model *m, double p, double vs) {
    vs = fabs(vs);
    if (p >= m->p_limit) return m->k[4];
    if (vs < m->vs_12) return m->k[1];
    if (vs < m->vs_23) return m->k[2];
    return m->k[3];
}

static double wrap_x(const wear_model *m, double x) {
    double c = m->circumference;
    double xw = x - c * floor(x / c);
    return xw >= c ? xw - c : xw;
}

/* ---- method "paper" (components/wear/paper.py) ---- */

/* Visit the nodes of eq. (1) for the ellipse at (x0, y0): per row only the columns within the
 * ellipse's chord (one column of margin each side, then the exact test of eq. (1)).  With
 * add = 0 return the sum of the eq. (6) depths; with add = 1 add scale times them to the grid. */
static double paper_nodes(wear_model *m, double x0, double y0, double a, double b, double volume, int add,
                          double scale) {
    double peak = 1.5 * volume / (M_PI * a * b), sum = 0.0;
    long i_lo = (long)floor((x0 - a) / m->dx), i_hi = (long)floor((x0 + a) / m->dx) + 1;
    long j_min = (long)floor((y0 - b) / m->dy), j_max = (long)floor((y0 + b) / m->dy) + 1;
    long i, j;
    if (i_hi - i_lo + 1 > m->n_x) i_hi = i_lo + m->n_x - 1;
    if (j_min < 0) j_min = 0;
    if (j_max > m->n_y - 1) j_max = m->n_y - 1;
    for (i = i_lo; i <= i_hi; i++) {
        double u = ((double)i * m->dx - x0) / a, chord, *cells = NULL;
        long j_lo, j_hi;
        if (u * u > 1.0) continue;
        chord = b * sqrt(1.0 - u * u);
        j_lo = (long)floor((y0 - chord) / m->dy) - 1;
        j_hi = (long)floor((y0 + chord) / m->dy) + 1;
        if (j_lo < j_min) j_lo = j_min;
        if (j_hi > j_max) j_hi = j_max;
        if (add) cells = m->grid + (((i % m->n_x) + m->n_x) % m->n_x) * m->n_y;
        for (j = j_lo; j <= j_hi; j++) {
            double v = ((double)j * m->dy - y0) / b;
            double rho2 = u * u + v * v, rest, z;
            if (rho2 > 1.0) continue;
            rest = 1.0 - sqrt(rho2);
            z = peak * sqrt(rest > 0.0 ? rest : 0.0);
            if (add) {
                z *= scale;
                cells[j] += z;
                m->colsum[j] += z;
            }
            sum += z;
        }
    }
    return sum;
}

/* One eq. (6) stamp of Archard volume ``volume``; returns the volume the grid got. */
static double paper_stamp(wear_model *m, double s, double y0, double a, double b, double volume) {
    double x0 = wrap_x(m, s), carried;
    if (!m->volume_conserving) return paper_nodes(m, x0, y0, a, b, volume, 1, 1.0) * m->area;
    carried = paper_nodes(m, x0, y0, a, b, volume, 0, 1.0);
    if (carried == 0.0) return 0.0;
    paper_nodes(m, x0, y0, a, b, volume, 1, volume / (carried * m->area));
    return volume;
}

static void paper_step(wear_model *m, const double *r, double h, double s_start, double s_end) {
    double a = r[CW_R_a], b = r[CW_R_b], normal_force = r[CW_R_N], v_slide = r[CW_R_v_slide];
    double sliding = fabs(v_slide) * h, volume, ds, share, got = 0.0;
    int n, s;
    if (!(a > 0.0 && b > 0.0 && normal_force > 0.0 && sliding > 0.0)) return;
    volume = jendel_k(m, r[CW_R_p0], v_slide) * normal_force * sliding / m->hardness;
    if (volume == 0.0) return;
    ds = s_end - s_start;
    n = fabs(ds) <= a ? 1 : (int)ceil(fabs(ds) / a);
    share = volume / n;
    for (s = 1; s <= n; s++) got += paper_stamp(m, s_start + ds * ((double)s / n), r[CW_R_yc], a, b, share);
    m->volume_archard += volume;
    m->volume += got;
}

/* ---- method "strip" (components/wear/strip.py) ---- */

/* add w times the lateral depth to row i of the x-differences (rows past the end drop out) */
static void add_row(wear_model *m, long i, double w, int c_lo, int c_hi) {
    double *row;
    int c;
    if (i >= m->n_x || w == 0.0) return;
    row = m->grid + i * m->n_y;
    for (c = c_lo; c <= c_hi; c++) row[c] += w * m->lateral[c];
}

/* the swept cover of [u, v] (0 <= u <= v <= circumference) as differences along x */
static void cover_interval(wear_model *m, double u, double v, int c_lo, int c_hi) {
    long i1 = (long)floor(u / m->dx), i2 = (long)floor(v / m->dx);
    if (i1 > m->n_x - 1) i1 = m->n_x - 1;
    if (i2 > m->n_x - 1) i2 = m->n_x - 1;
    if (i1 == i2) {
        double f = (v - u) / m->dx;
        add_row(m, i1, f, c_lo, c_hi);
        add_row(m, i1 + 1, -f, c_lo, c_hi);
        return;
    }
    {
        double f1 = ((double)(i1 + 1) * m->dx - u) / m->dx;
        double f2 = (v - (double)i2 * m->dx) / m->dx;
        add_row(m, i1, f1, c_lo, c_hi);
        add_row(m, i1 + 1, 1.0 - f1, c_lo, c_hi);
        add_row(m, i2, f2 - 1.0, c_lo, c_hi);
        add_row(m, i2 + 1, -f2, c_lo, c_hi);
    }
}

static void strip_step(wear_model *m, const double *r, double s_start, double s_end) {
    const double *sy = r + CW_R_strip_y, *sw = r + CW_R_strip_work, *sp = r + CW_R_strip_p, *sv = r + CW_R_strip_vs;
    double length = fabs(s_end - s_start), b = r[CW_R_b], width, sum_d = 0.0, sum_q = 0.0;
    double c = m->circumference, revolutions, rest, xa, xb, passes;
    int n_active = 0, j, col, c_lo = m->n_y, c_hi = -1;
    for (j = 0; j < CW_N_strip_y; j++)
        if (sy[j] != 0.0 || sw[j] != 0.0 || sp[j] != 0.0 || sv[j] != 0.0) n_active++;
    if (n_active == 0 || length == 0.0 || !(b > 0.0)) return;
    width = 2.0 * b / n_active;
    for (j = 0; j < CW_N_strip_y; j++) {
        double d, lo, hi;
        int k_lo, k_hi;
        if (!(sy[j] != 0.0 || sw[j] != 0.0 || sp[j] != 0.0 || sv[j] != 0.0)) continue;
        d = jendel_k(m, sp[j], sv[j]) * sw[j] / m->hardness;
        sum_d += d;
        if (d == 0.0) continue;
        lo = sy[j] - 0.5 * width;
        hi = sy[j] + 0.5 * width;
        k_lo = (int)floor(lo / m->dy);
        k_hi = (int)floor(hi / m->dy);
        if (k_lo < 0) k_lo = 0;
        if (k_hi > m->n_y - 1) k_hi = m->n_y - 1;
        for (col = k_lo; col <= k_hi; col++) {
            double top = (col + 1) * m->dy, bottom = col * m->dy;
            double overlap = (hi < top ? hi : top) - (lo > bottom ? lo : bottom);
            if (overlap > 0.0) {
                m->lateral[col] += d * overlap / m->dy;
                if (col < c_lo) c_lo = col;
                if (col > c_hi) c_hi = col;
            }
        }
    }
    m->volume_archard += length * sum_d * width;
    if (c_hi < c_lo) return;

    revolutions = floor(length / c);
    rest = length - revolutions * c;
    xa = wrap_x(m, s_start < s_end ? s_start : s_end);
    xb = xa + rest;
    if (revolutions > 0.0) add_row(m, 0, revolutions, c_lo, c_hi);
    if (xb <= c) {
        cover_interval(m, xa, xb, c_lo, c_hi);
    } else {
        cover_interval(m, xa, c, c_lo, c_hi);
        cover_interval(m, 0.0, xb - c, c_lo, c_hi);
    }
    passes = length / m->dx;
    for (col = c_lo; col <= c_hi; col++) {
        m->colsum[col] += passes * m->lateral[col];
        sum_q += m->lateral[col];
        m->lateral[col] = 0.0;
    }
    m->volume += length * sum_q * m->dy;
}

/* ---- step ---- */

static const char *const scalar_inputs[] = {"s_roll", "V", "N", "yc", "a", "b", "p0", "v_slide"};

static int check_inputs(cw_instance *inst) {
    const double *r = inst->r;
    const int slots[] = {CW_R_s_roll, CW_R_V, CW_R_N, CW_R_yc, CW_R_a, CW_R_b, CW_R_p0, CW_R_v_slide};
    const int arrays[] = {CW_R_strip_y, CW_R_strip_work, CW_R_strip_p, CW_R_strip_vs};
    const char *const array_names[] = {"strip_y", "strip_work", "strip_p", "strip_vs"};
    int k, j;
    for (k = 0; k < 8; k++)
        if (!isfinite(r[slots[k]])) {
            cw_log(inst, CW_ERROR, "input %s is not finite (%g) at t = %g", scalar_inputs[k], r[slots[k]], inst->time);
            return CW_ERROR;
        }
    for (k = 0; k < 4; k++)
        for (j = 0; j < CW_N_strip_y; j++)
            if (!isfinite(r[arrays[k] + j])) {
                cw_log(inst, CW_ERROR, "input %s[%d] is not finite (%g) at t = %g", array_names[k], j, r[arrays[k] + j], inst->time);
                return CW_ERROR;
            }
    return CW_OK;
}

int cw_step(cw_instance *inst, double h) {
    wear_model *m = (wear_model *)inst->model;
    double s_end, s_start;
    if (check_inputs(inst) != CW_OK) return CW_ERROR;
    s_start = m->s_prev;
    s_end = inst->r[CW_R_s_roll];
    m->s_prev = s_end;
    m->stepped = 1;
    if (inst->time + h <= inst->r[CW_R_wear_from] + 1e-12) return CW_OK; /* warm-up: nothing is counted */
    if (m->method == STRIP) {
        if (s_end == s_start) return CW_OK;
        strip_step(m, inst->r, s_start, s_end);
    } else {
        paper_step(m, inst->r, h, s_start, s_end);
    }
    inst->r[CW_R_volume_archard] = m->volume_archard;
    inst->r[CW_R_volume] = m->volume;
    m->fresh_profile = m->fresh_cells = m->fresh_update = 0;
    return CW_OK;
}

/* ---- lazily computed outputs ---- */

static const double *depth_grid(wear_model *m) {
    long i;
    int c, n_y = m->n_y;
    if (m->method != STRIP) return m->grid;
    memcpy(m->dense, m->grid, sizeof(double) * (size_t)n_y);
    for (i = 1; i < m->n_x; i++) {
        const double *diff = m->grid + i * n_y;
        const double *above = m->dense + (i - 1) * n_y;
        double *row = m->dense + i * n_y;
        for (c = 0; c < n_y; c++) row[c] = above[c] + diff[c];
    }
    return m->dense;
}

static void refresh_profile(cw_instance *inst, wear_model *m) {
    double *r = inst->r;
    int k, c, c_max = 0;
    for (c = 1; c < m->n_y; c++)
        if (m->colsum[c] > m->colsum[c_max]) c_max = c;
    r[CW_R_depth_max] = m->colsum[c_max] / m->n_x;
    r[CW_R_depth_max_y] = c_max * m->dy;
    for (k = 0; k < CW_N_depth_profile; k++) r[CW_R_depth_profile + k] = m->colsum[m->col[k]] / m->n_x;
    r[CW_R_volume_archard] = m->volume_archard;
    r[CW_R_volume] = m->volume;
    m->fresh_profile = 1;
}

static void refresh_cells(cw_instance *inst, wear_model *m) {
    const double *depth = depth_grid(m);
    double *colmax = m->scratch, best;
    long i;
    int c, k;
    for (c = 0; c < m->n_y; c++) colmax[c] = depth[c];
    for (i = 1; i < m->n_x; i++)
        for (c = 0; c < m->n_y; c++)
            if (depth[i * m->n_y + c] > colmax[c]) colmax[c] = depth[i * m->n_y + c];
    best = colmax[0];
    for (c = 1; c < m->n_y; c++)
        if (colmax[c] > best) best = colmax[c];
    inst->r[CW_R_depth_max_cell] = best;
    for (k = 0; k < CW_N_depth_profile_max; k++) inst->r[CW_R_depth_profile_max + k] = colmax[m->col[k]];
    m->fresh_cells = 1;
}

static void refresh_update(cw_instance *inst, wear_model *m) {
    const double *depth = depth_grid(m);
    double *amp = m->amplified, *mean = m->lateral, *smoothed = m->scratch, *r = inst->r;
    double lost = 0.0, oor = 0.0, increase = 0.0;
    int n_y = m->n_y, c, o, k, h = m->smooth_half;
    long i, cells = (long)m->n_x * n_y;
    memset(amp, 0, sizeof(double) * (size_t)cells);
    for (o = 0; o < m->kernel_n; o++) {
        int off = m->kernel_lo + o, c0 = off < 0 ? -off : 0, c1 = off > 0 ? n_y - off : n_y;
        double w = m->kernel[o];
        if (w == 0.0 || c1 <= c0) continue;
        for (i = 0; i < m->n_x; i++) {
            const double *src = depth + i * n_y;
            double *dst = amp + i * n_y + off;
            for (c = c0; c < c1; c++) dst[c] += w * src[c];
        }
    }
    for (c = 0; c < n_y; c++) {
        double off_tread = 0.0, total = 0.0, top;
        for (o = 0; o < m->kernel_n; o++) {
            int target = c + m->kernel_lo + o;
            if (target < 0 || target >= n_y) off_tread += m->kernel[o];
        }
        top = amp[c];
        for (i = 0; i < m->n_x; i++) {
            double z = amp[i * n_y + c];
            total += z;
            if (z > top) top = z;
        }
        mean[c] = total / m->n_x;
        if (c == 0 || top - mean[c] > oor) oor = top - mean[c];
        lost += m->colsum[c] * off_tread;
    }
    for (c = 0; c < n_y; c++) {
        double sum = 0.0;
        if (h == 0) {
            smoothed[c] = mean[c];
            continue;
        }
        for (o = -h; o <= h; o++) {
            int j = c + o;
            if (j < 0) j = -1 - j;
            else if (j >= n_y) j = 2 * n_y - 1 - j;
            sum += mean[j];
        }
        smoothed[c] = sum / (2 * h + 1);
    }
    for (k = 0; k < CW_N_wheel_dr_new; k++) {
        double d = smoothed[m->col[k]];
        r[CW_R_wheel_dr_new + k] = r[CW_R_wheel_dr + k] + d;
        if (k == 0 || d > increase) increase = d;
    }
    for (c = 0; c < n_y; c++) mean[c] = 0.0;
    r[CW_R_volume_lost] = lost * m->area;
    r[CW_R_out_of_roundness] = oor;
    inst->b[CW_B_update_exceeds_limit] = increase > UPDATE_LIMIT;
    if (increase > UPDATE_LIMIT && !m->warned_limit) {
        cw_log(inst, CW_WARNING,
               "one profile update deepens the profile by %.3g mm, more than the recommended 0.1 mm "
               "(Braghin et al. 2006): fewer cycles per iteration or a smaller N_amp", increase * 1e3);
        m->warned_limit = 1;
    }
    m->fresh_update = 1;
}

static int in_range(unsigned int vr, unsigned int first, unsigned int n) { return vr >= first && vr < first + n; }

int cw_refresh(cw_instance *inst, const unsigned int vr[], size_t nvr) {
    wear_model *m = (wear_model *)inst->model;
    size_t k;
    if (!m) return CW_OK;
    for (k = 0; k < nvr; k++) {
        unsigned int v = vr[k];
        if (!m->fresh_profile && (v == CW_VR_depth_max || v == CW_VR_depth_max_y ||
                                  in_range(v, CW_VR_depth_profile, CW_N_depth_profile)))
            refresh_profile(inst, m);
        if (!m->fresh_cells && (v == CW_VR_depth_max_cell || in_range(v, CW_VR_depth_profile_max, CW_N_depth_profile_max)))
            refresh_cells(inst, m);
        if (!m->fresh_update && (v == CW_VR_volume_lost || v == CW_VR_out_of_roundness || v == CW_VR_update_exceeds_limit ||
                                 in_range(v, CW_VR_wheel_dr_new, CW_N_wheel_dr_new)))
            refresh_update(inst, m);
    }
    return CW_OK;
}

static void refresh_all(cw_instance *inst, wear_model *m) {
    if (!m->fresh_profile) refresh_profile(inst, m);
    if (!m->fresh_cells) refresh_cells(inst, m);
    if (!m->fresh_update) refresh_update(inst, m);
}

int cw_outputs(cw_instance *inst) {
    wear_model *m = (wear_model *)inst->model;
    if (!m->stepped) {
        if (!isfinite(inst->r[CW_R_s_roll])) {
            cw_log(inst, CW_ERROR, "input s_roll is not finite (%g) at t = %g", inst->r[CW_R_s_roll], inst->time);
            return CW_ERROR;
        }
        m->s_prev = inst->r[CW_R_s_roll];
    }
    refresh_all(inst, m);
    return CW_OK;
}

/* ---- terminate: the grid as .npy (NumPy format 1.0) ---- */

static int write_npy(cw_instance *inst, wear_model *m, const char *path) {
    const double *depth = depth_grid(m);
    char header[128];
    unsigned char preamble[10] = {0x93, 'N', 'U', 'M', 'P', 'Y', 1, 0, 0, 0};
    size_t len, total, cells = (size_t)m->n_x * (size_t)m->n_y, k;
    const uint16_t probe = 1;
    int little = *(const unsigned char *)&probe == 1;
    FILE *f;
    len = (size_t)snprintf(header, sizeof header, "{'descr': '<f8', 'fortran_order': False, 'shape': (%d, %d), }",
                           m->n_x, m->n_y);
    total = 10 + len + 1;
    while (total % 64) {
        header[len++] = ' ';
        total++;
    }
    header[len++] = '\n';
    preamble[8] = (unsigned char)(len & 0xff);
    preamble[9] = (unsigned char)(len >> 8);
    f = fopen(path, "wb");
    if (!f) {
        cw_log(inst, CW_ERROR, "output_path: cannot open %s for writing", path);
        return CW_ERROR;
    }
    fwrite(preamble, 1, 10, f);
    fwrite(header, 1, len, f);
    if (little) {
        fwrite(depth, sizeof(double), cells, f);
    } else {
        for (k = 0; k < cells; k++) {
            unsigned char b[8], *p = (unsigned char *)&depth[k];
            int q;
            for (q = 0; q < 8; q++) b[q] = p[7 - q];
            fwrite(b, 1, 8, f);
        }
    }
    if (fclose(f) != 0) {
        cw_log(inst, CW_ERROR, "output_path: writing %s failed", path);
        return CW_ERROR;
    }
    return CW_OK;
}

int cw_terminate(cw_instance *inst) {
    wear_model *m = (wear_model *)inst->model;
    const char *path = inst->s[CW_S_output_path];
    if (!m) return CW_OK;
    refresh_all(inst, m);
    if (path && path[0]) return write_npy(inst, m, path);
    return CW_OK;
}

void cw_teardown(cw_instance *inst) {
    wear_model *m = (wear_model *)inst->model;
    if (!m) return;
    free(m->grid);
    free(m->colsum);
    free(m->dense);
    free(m->amplified);
    free(m->lateral);
    free(m->scratch);
    free(m->kernel);
    free(m);
    inst->model = NULL;
}
