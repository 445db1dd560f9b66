/* cranewear FMU "wear": Archard wear of one wheel on its tread grid, amplification and the
 * worn-profile update (DESIGN 7; Yu, Zhang and Fottner 2025, eq. (1)-(7)).
 *
 * The oracle is components/wear (model.py and the modules it uses); every formula here is the
 * one documented there.  Every contact patch (patch_*[i], N > 0) and every used strip slot
 * (strip_*[j]) wears.  Cell values belong to the cell centres; the profile points y_k read them
 * by linear interpolation between column centres (components/wear/grid.py).  Storage:
 *   method 0 "paper": grid = the depth of each cell, stamped per step by eq. (1) and (6);
 *   method 1 "strip": grid = the differences along x of the depth, so a step that sweeps rows
 *     i1..i2 touches at most four rows of the columns the strips reach (plus row 0 for full
 *     revolutions), whatever the grid size; the depth is its prefix sum along x, formed when read.
 * colsum[c] (sum over the rows of column c) is kept up to date, so the transverse profile costs
 * O(n_y) to read; the cell maxima, the profile update (from colsum) and the out-of-roundness (from
 * the amplified grid) are computed in cw_refresh when first read after a step, once per step.
 * What the contact did in the wearing steps (volume per Jendel region, peak pressures, patch sizes,
 * the patches' lateral position and its spread, time and volume in gross slip;
 * components/wear/contact_stats.py) is summed in contact_stats and published after every step.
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
#define MAX_CELLS 50000000L
#define JENDEL_REGIONS 4
#define STRIPS_PER_PATCH (CW_N_strip_y / CW_N_patch_N) /* patch i in strip slots i * 16 .. */
typedef char strip_slots_are_whole_patches[CW_N_strip_y % CW_N_patch_N == 0 ? 1 : -1];

/* sums over the wearing steps (contact_stats.py ContactStatistics) */
typedef struct {
    double volume_region[JENDEL_REGIONS]; /* Archard volume in region r + 1 */
    double volume, volume_multi;          /* Archard volume counted; of it, in steps with >= 2 loaded patches */
    double p0_max, p0_volume, a_volume, b_volume; /* largest p0; sums of p0_i V_i, a_i V_i, b_i V_i */
    int yc_shifted;                       /* yc_shift (K) set: the first wearing patch's yc */
    double yc_shift, yc_volume, yc2_volume; /* K; sums of V_i (yc_i - K), V_i (yc_i - K)^2 */
    double gross_slip_time, volume_gross_slip; /* counted steps ending in gross slip: time, Archard volume */
} contact_stats;

typedef struct {
    int method, amplification, n_amp, volume_conserving, smooth_half;
    double hardness, k[5], vs_12, vs_23, p_limit;
    int n_x, n_y;
    double circumference, dx, dy, area;
    int col_lo[CW_N_wheel_dr], col_hi[CW_N_wheel_dr]; /* profile point y_k reads (1 - w) v[lo] + w v[hi] */
    double col_w[CW_N_wheel_dr];
    double *grid;                    /* depth (paper) or its x-differences (strip), n_x * n_y */
    double *colsum;                  /* sum over rows of the depth, n_y */
    double *dense;                   /* depth when read (strip only), n_x * n_y */
    double *amplified;               /* amplified depth, n_x * n_y, made when read */
    double *lateral;                 /* strip: depth per passage of each column, n_y */
    double *scratch;                 /* n_y */
    int kernel_lo, kernel_n;         /* lateral amplification kernel: offsets lo .. lo + n - 1 */
    double *kernel;
    int sigma_measured, seed;        /* sigma_measured: the kernel follows yc_std (remade when it changed) */
    double kernel_sigma;             /* the sigma the kernel was made with */
    double s_prev;
    int stepped;
    double volume_archard, volume;
    contact_stats stats;
    int fresh_profile, fresh_cells, fresh_update, fresh_roundness, warned_limit;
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
    m->sigma_measured = inst->b[CW_B_sigma_measured] != 0;
    m->seed = inst->i[CW_I_seed];
    m->kernel_sigma = m->sigma_measured ? 0.0 : sigma;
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
    for (k = 0; k < CW_N_wheel_dr; k++) { /* grid.py TreadGrid.profile_weights */
        double t = k * (width / (double)(CW_N_wheel_dr - 1)) / m->dy - 0.5, w;
        int lo = (int)floor(t);
        if (lo > m->n_y - 2) lo = m->n_y - 2;
        if (lo < 0) lo = 0;
        w = m->n_y > 1 ? t - lo : 0.0;
        m->col_lo[k] = lo;
        m->col_hi[k] = lo + 1 < m->n_y ? lo + 1 : m->n_y - 1;
        m->col_w[k] = w < 0.0 ? 0.0 : (w > 1.0 ? 1.0 : w);
    }
    m->grid = (double *)calloc((size_t)(n_x * n_y), sizeof(double));
    m->amplified = (double *)calloc((size_t)(n_x * n_y), sizeof(double));
    m->dense = method == STRIP ? (double *)calloc((size_t)(n_x * n_y), sizeof(double)) : NULL;
    m->colsum = (double *)calloc((size_t)n_y, sizeof(double));
    m->lateral = (double *)calloc((size_t)n_y, sizeof(double));
    m->scratch = (double *)calloc((size_t)n_y, sizeof(double));
    if (!m->grid || !m->amplified || (method == STRIP && !m->dense) || !m->colsum || !m->lateral || !m->scratch ||
        make_kernel(m, m->sigma_measured ? 0.0 : sigma, inst->i[CW_I_seed])) {
        cw_log(inst, CW_ERROR, "wear: out of memory for a %ld x %ld grid", n_x, n_y);
        return CW_ERROR;
    }
    m->s_prev = r[CW_R_s_roll];
    return CW_OK;
}

/* ---- Archard and Jendel (components/wear/archard.py) ---- */

/* Jendel region 1..4 of pressure p and sliding velocity vs (archard.py JendelMap.region) */
static int jendel_region(const wear_model *m, double p, double vs) {
    vs = fabs(vs);
    if (p >= m->p_limit) return 4;
    if (vs < m->vs_12) return 1;
    if (vs < m->vs_23) return 2;
    return 3;
}

static double jendel_k(const wear_model *m, double p, double vs) { return m->k[jendel_region(m, p, vs)]; }

/* ---- what the contact did (components/wear/contact_stats.py) ---- */

/* count one step that wore: region_volume[r] its Archard volume in region r + 1, patch_volume[i]
 * patch i's (ContactStatistics.add) */
static void stats_add(wear_model *m, const double *r, const double *region_volume, const double *patch_volume) {
    contact_stats *st = &m->stats;
    double step = 0.0;
    int i, loaded = 0;
    for (i = 0; i < JENDEL_REGIONS; i++) st->volume_region[i] += region_volume[i];
    for (i = 0; i < CW_N_patch_N; i++) step += patch_volume[i];
    st->volume += step;
    for (i = 0; i < CW_N_patch_N; i++) {
        double p0 = r[CW_R_patch_p0 + i];
        if (!(r[CW_R_patch_N + i] > 0.0)) continue;
        loaded++;
        if (p0 > st->p0_max) st->p0_max = p0;
    }
    if (loaded >= 2) st->volume_multi += step;
    for (i = 0; i < CW_N_patch_N; i++) {
        st->p0_volume += patch_volume[i] * r[CW_R_patch_p0 + i];
        st->a_volume += patch_volume[i] * r[CW_R_patch_a + i];
        st->b_volume += patch_volume[i] * r[CW_R_patch_b + i];
    }
    for (i = 0; i < CW_N_patch_N && !st->yc_shifted; i++)
        if (patch_volume[i] != 0.0) {
            st->yc_shift = r[CW_R_patch_yc + i];
            st->yc_shifted = 1;
        }
    if (st->yc_shifted) {
        double s1 = 0.0, s2 = 0.0; /* summed per step first, as numpy's dot over the patches does */
        for (i = 0; i < CW_N_patch_N; i++) {
            double offset = r[CW_R_patch_yc + i] - st->yc_shift;
            s1 += patch_volume[i] * offset;
            s2 += patch_volume[i] * (offset * offset);
        }
        st->yc_volume += s1;
        st->yc2_volume += s2;
    }
}

/* standard deviation of the patch centres weighted by their volume (contact_stats.py) */
static double stats_yc_std(const contact_stats *st) {
    double weight = st->volume != 0.0 ? st->volume : 1.0;
    double mean_offset = st->yc_volume / weight, var = st->yc2_volume / weight - mean_offset * mean_offset;
    return sqrt(var > 0.0 ? var : 0.0);
}

static void stats_publish(const wear_model *m, double *r) {
    const contact_stats *st = &m->stats;
    double weight = st->volume != 0.0 ? st->volume : 1.0;
    int k;
    for (k = 0; k < CW_N_volume_region; k++) r[CW_R_volume_region + k] = st->volume_region[k];
    r[CW_R_p0_max] = st->p0_max;
    r[CW_R_p0_mean] = st->p0_volume / weight;
    r[CW_R_a_mean] = st->a_volume / weight;
    r[CW_R_b_mean] = st->b_volume / weight;
    r[CW_R_multi_patch_share] = st->volume_multi / weight;
    r[CW_R_yc_mean] = st->volume != 0.0 ? (st->yc_shifted ? st->yc_shift : 0.0) + st->yc_volume / weight : 0.0;
    r[CW_R_yc_std] = stats_yc_std(st);
    r[CW_R_gross_slip_time] = st->gross_slip_time;
    r[CW_R_volume_gross_slip] = st->volume_gross_slip;
}

static double wrap_x(const wear_model *m, double x) {
    double c = m->circumference;
    double xw = x - c * floor(x / c);
    return xw >= c ? xw - c : xw;
}

/* ---- method "paper" (components/wear/paper.py) ---- */

/* Visit the cell centres of eq. (1) for the ellipse at (x0, y0): per row only the columns within the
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
        double u = (((double)i + 0.5) * m->dx - x0) / a, chord, *cells = NULL;
        long j_lo, j_hi;
        if (u * u > 1.0) continue;
        chord = b * sqrt(1.0 - u * u);
        j_lo = (long)floor((y0 - chord) / m->dy) - 1;
        j_hi = (long)floor((y0 + chord) / m->dy) + 1;
        if (j_lo < j_min) j_lo = j_min;
        if (j_hi > j_max) j_hi = j_max;
        if (add) cells = m->grid + (((i % m->n_x) + m->n_x) % m->n_x) * m->n_y;
        for (j = j_lo; j <= j_hi; j++) {
            double v = (((double)j + 0.5) * m->dy - y0) / b;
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

/* every patch i with N > 0 stamped at its own yc with its own a, b (paper.py paper_step) */
static double paper_step(wear_model *m, const double *r, double h, double s_start, double s_end) {
    double archard = 0.0, got = 0.0, region_volume[JENDEL_REGIONS] = {0.0}, patch_volume[CW_N_patch_N] = {0.0};
    int i, wore = 0;
    for (i = 0; i < CW_N_patch_N; i++) {
        double a = r[CW_R_patch_a + i], b = r[CW_R_patch_b + i], normal_force = r[CW_R_patch_N + i];
        double v_slide = r[CW_R_patch_v_slide + i], sliding = fabs(v_slide) * h, volume, ds, share;
        int n, s;
        if (!(a > 0.0 && b > 0.0 && normal_force > 0.0 && sliding > 0.0)) continue;
        volume = jendel_k(m, r[CW_R_patch_p0 + i], v_slide) * normal_force * sliding / m->hardness;
        if (volume == 0.0) continue;
        wore = 1;
        patch_volume[i] = volume;
        region_volume[jendel_region(m, r[CW_R_patch_p0 + i], v_slide) - 1] += volume;
        ds = s_end - s_start;
        n = fabs(ds) <= a ? 1 : (int)ceil(fabs(ds) / a);
        share = volume / n;
        for (s = 1; s <= n; s++) got += paper_stamp(m, s_start + ds * ((double)s / n), r[CW_R_patch_yc + i], a, b, share);
        archard += volume;
    }
    m->volume_archard += archard;
    m->volume += got;
    if (wore) stats_add(m, r, region_volume, patch_volume);
    return archard;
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

/* returns the step's Archard volume */
static double strip_step(wear_model *m, const double *r, double s_start, double s_end) {
    const double *sy = r + CW_R_strip_y, *swidth = r + CW_R_strip_w, *sw = r + CW_R_strip_work;
    const double *sp = r + CW_R_strip_p, *sv = r + CW_R_strip_vs;
    double length = fabs(s_end - s_start), sum_dw = 0.0, sum_q = 0.0;
    double c = m->circumference, revolutions, rest, xa, xb, passes;
    double region_volume[JENDEL_REGIONS] = {0.0}, patch_volume[CW_N_patch_N] = {0.0};
    int j, col, c_lo = m->n_y, c_hi = -1, wore = 0;
    if (length == 0.0) return 0.0;
    for (j = 0; j < CW_N_strip_y; j++) { /* every slot with its own width; unused: zero width and work (strip.py) */
        double d = jendel_k(m, sp[j], sv[j]) * sw[j] / m->hardness, lo, hi, width = swidth[j];
        int k_lo, k_hi;
        if (d == 0.0 || !(width > 0.0)) continue;
        sum_dw += d * width;
        wore = 1;
        patch_volume[j / STRIPS_PER_PATCH] += length * d * width;
        region_volume[jendel_region(m, sp[j], sv[j]) - 1] += length * d * width;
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
    m->volume_archard += length * sum_dw;
    if (wore) stats_add(m, r, region_volume, patch_volume);
    if (c_hi < c_lo) return length * sum_dw;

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
    return length * sum_dw;
}

/* ---- step ---- */

static const char *const scalar_inputs[] = {"s_roll", "V"};

static int check_inputs(cw_instance *inst) {
    const double *r = inst->r;
    const int slots[] = {CW_R_s_roll, CW_R_V};
    const int arrays[] = {CW_R_patch_N, CW_R_patch_yc, CW_R_patch_a, CW_R_patch_b, CW_R_patch_p0, CW_R_patch_v_slide,
                          CW_R_strip_y, CW_R_strip_w, CW_R_strip_work, CW_R_strip_p, CW_R_strip_vs};
    const int lengths[] = {CW_N_patch_N, CW_N_patch_yc, CW_N_patch_a, CW_N_patch_b, CW_N_patch_p0, CW_N_patch_v_slide,
                           CW_N_strip_y, CW_N_strip_w, CW_N_strip_work, CW_N_strip_p, CW_N_strip_vs};
    const char *const array_names[] = {"patch_N", "patch_yc", "patch_a", "patch_b", "patch_p0", "patch_v_slide",
                                       "strip_y", "strip_w", "strip_work", "strip_p", "strip_vs"};
    int k, j;
    for (k = 0; k < 2; k++)
        if (!isfinite(r[slots[k]])) {
            cw_log(inst, CW_ERROR, "input %s is not finite (%g) at t = %g", scalar_inputs[k], r[slots[k]], inst->time);
            return CW_ERROR;
        }
    for (k = 0; k < 11; k++)
        for (j = 0; j < lengths[k]; j++)
            if (!isfinite(r[arrays[k] + j])) {
                cw_log(inst, CW_ERROR, "input %s[%d] is not finite (%g) at t = %g", array_names[k], j, r[arrays[k] + j], inst->time);
                return CW_ERROR;
            }
    for (j = 0; j < CW_N_strip_w; j++)
        if (r[CW_R_strip_w + j] < 0.0) {
            cw_log(inst, CW_ERROR, "input strip_w[%d] is negative (%g) at t = %g", j, r[CW_R_strip_w + j], inst->time);
            return CW_ERROR;
        }
    return CW_OK;
}

int cw_step(cw_instance *inst, double h) {
    wear_model *m = (wear_model *)inst->model;
    double s_end, s_start, archard;
    if (check_inputs(inst) != CW_OK) return CW_ERROR;
    s_start = m->s_prev;
    s_end = inst->r[CW_R_s_roll];
    m->s_prev = s_end;
    m->stepped = 1;
    /* warm-up, up to wear_from within EVENT_TOLERANCE of the step: nothing is counted */
    if (inst->time + h <= inst->r[CW_R_wear_from] + CW_CONST_EVENT_TOLERANCE * h) return CW_OK;
    if (m->method == STRIP && s_end == s_start) {
        if (inst->b[CW_B_gross_slip]) { /* counted, wearing nothing; the grid is unchanged */
            m->stats.gross_slip_time += h;
            stats_publish(m, inst->r);
        }
        return CW_OK;
    }
    archard = m->method == STRIP ? strip_step(m, inst->r, s_start, s_end) : paper_step(m, inst->r, h, s_start, s_end);
    if (inst->b[CW_B_gross_slip]) { /* contact_stats.py ContactStatistics.add_slip */
        m->stats.gross_slip_time += h;
        m->stats.volume_gross_slip += archard;
    }
    inst->r[CW_R_volume_archard] = m->volume_archard;
    inst->r[CW_R_volume] = m->volume;
    stats_publish(m, inst->r);
    m->fresh_profile = m->fresh_cells = m->fresh_update = m->fresh_roundness = 0;
    return CW_OK;
}

/* ---- lazily computed outputs ---- */

/* The columns ever worn: colsum > 0 exactly where some cell of the column was stamped; every
 * other column is zero throughout, so the grid passes below visit [*lo, *hi] only.  0 if none. */
static int worn_columns(const wear_model *m, int *lo, int *hi) {
    for (*lo = 0; *lo < m->n_y && m->colsum[*lo] == 0.0; ++*lo) {}
    for (*hi = m->n_y - 1; *hi >= *lo && m->colsum[*hi] == 0.0; --*hi) {}
    return *lo <= *hi;
}

static const double *depth_grid(wear_model *m) {
    long i;
    int c, lo, hi, n_y = m->n_y;
    if (m->method != STRIP || !worn_columns(m, &lo, &hi)) return m->method != STRIP ? m->grid : m->dense;
    memcpy(m->dense + lo, m->grid + lo, sizeof(double) * (size_t)(hi - lo + 1));
    for (i = 1; i < m->n_x; i++) {
        const double *diff = m->grid + i * n_y;
        const double *above = m->dense + (i - 1) * n_y;
        double *row = m->dense + i * n_y;
        for (c = lo; c <= hi; c++) row[c] = above[c] + diff[c];
    }
    return m->dense;
}

/* column values (at the column centres) read at profile point y_k (grid.py at_profile_points) */
static double at_point(const wear_model *m, const double *v, int k) {
    return (1.0 - m->col_w[k]) * v[m->col_lo[k]] + m->col_w[k] * v[m->col_hi[k]];
}

static void refresh_profile(cw_instance *inst, wear_model *m) {
    double *r = inst->r;
    int k, c, c_max = 0;
    for (c = 1; c < m->n_y; c++)
        if (m->colsum[c] > m->colsum[c_max]) c_max = c;
    r[CW_R_depth_max] = m->colsum[c_max] / m->n_x;
    r[CW_R_depth_max_y] = (c_max + 0.5) * m->dy;
    if (c_max > 0 && c_max < m->n_y - 1) { /* grid.py TreadGrid.peak_position */
        const double *v = m->colsum + c_max;
        double curvature = v[-1] - 2.0 * v[0] + v[1], offset;
        if (curvature < 0.0) {
            offset = 0.5 * (v[-1] - v[1]) / curvature;
            r[CW_R_depth_max_y] += (offset > 0.5 ? 0.5 : (offset < -0.5 ? -0.5 : offset)) * m->dy;
        }
    }
    for (k = 0; k < CW_N_depth_profile; k++) r[CW_R_depth_profile + k] = at_point(m, m->colsum, k) / m->n_x;
    r[CW_R_volume_archard] = m->volume_archard;
    r[CW_R_volume] = m->volume;
    m->fresh_profile = 1;
}

static void refresh_cells(cw_instance *inst, wear_model *m) {
    const double *depth = depth_grid(m);
    double *colmax = m->scratch, best;
    long i;
    int c, k, lo, hi;
    for (c = 0; c < m->n_y; c++) colmax[c] = 0.0;
    if (worn_columns(m, &lo, &hi)) {
        for (c = lo; c <= hi; c++) colmax[c] = depth[c];
        for (i = 1; i < m->n_x; i++)
            for (c = lo; c <= hi; c++)
                if (depth[i * m->n_y + c] > colmax[c]) colmax[c] = depth[i * m->n_y + c];
    }
    best = colmax[0];
    for (c = 1; c < m->n_y; c++)
        if (colmax[c] > best) best = colmax[c];
    inst->r[CW_R_depth_max_cell] = best;
    for (k = 0; k < CW_N_depth_profile_max; k++) inst->r[CW_R_depth_profile_max + k] = at_point(m, colmax, k);
    m->fresh_cells = 1;
}

/* With sigma_measured the kernel of eq. (7) is made from the run's yc_std as it stands (remade
 * only when it changed since); 1 when out of memory. */
static int measured_kernel(cw_instance *inst, wear_model *m) {
    double sigma;
    if (!m->sigma_measured) return 0;
    sigma = stats_yc_std(&m->stats);
    if (sigma == m->kernel_sigma && m->kernel) return 0;
    free(m->kernel);
    m->kernel = NULL;
    m->kernel_sigma = sigma;
    if (make_kernel(m, sigma, m->seed)) {
        cw_log(inst, CW_ERROR, "wear: out of memory for the amplification kernel (sigma %g m)", sigma);
        return 1;
    }
    return 0;
}

/* The row mean of the amplified depth is the kernel applied to the row mean of the depth
 * (the amplification is linear and acts along y only): O(n_y kernel_n), no grid pass. */
static void refresh_update(cw_instance *inst, wear_model *m) {
    double *mean = m->lateral, *smoothed = m->scratch, *r = inst->r;
    double lost = 0.0, increase = 0.0;
    int n_y = m->n_y, c, o, k, h = m->smooth_half;
    for (c = 0; c < n_y; c++) mean[c] = 0.0;
    for (o = 0; o < m->kernel_n; o++) {
        int off = m->kernel_lo + o, c0 = off < 0 ? -off : 0, c1 = off > 0 ? n_y - off : n_y;
        double w = m->kernel[o];
        if (w == 0.0 || c1 <= c0) continue;
        for (c = c0; c < c1; c++) mean[c + off] += w * m->colsum[c];
    }
    for (c = 0; c < n_y; c++) {
        double off_tread = 0.0;
        for (o = 0; o < m->kernel_n; o++) {
            int target = c + m->kernel_lo + o;
            if (target < 0 || target >= n_y) off_tread += m->kernel[o];
        }
        mean[c] /= m->n_x;
        lost += m->colsum[c] * off_tread;
    }
    for (c = 0; c < n_y; c++) {
        double sum = 0.0;
        if (h == 0) {
            smoothed[c] = mean[c];
            continue;
        }
        for (o = -h; o <= h; o++) {  /* the triangular window (h + 1 - |o|) / (h + 1)^2 */
            int j = c + o;
            if (j < 0) j = -1 - j;
            else if (j >= n_y) j = 2 * n_y - 1 - j;
            sum += (double)(h + 1 - abs(o)) * mean[j];
        }
        smoothed[c] = sum / ((double)(h + 1) * (h + 1));
    }
    for (k = 0; k < CW_N_wheel_dr_new; k++) {
        double d = at_point(m, smoothed, k);
        r[CW_R_wheel_dr_new + k] = r[CW_R_wheel_dr + k] + d;
        if (k == 0 || d > increase) increase = d;
    }
    for (c = 0; c < n_y; c++) mean[c] = 0.0;
    r[CW_R_volume_lost] = lost * m->area;
    inst->b[CW_B_update_exceeds_limit] = increase > UPDATE_LIMIT;
    if (increase > UPDATE_LIMIT && !m->warned_limit) {
        cw_log(inst, CW_WARNING,
               "one profile update deepens the profile by %.3g mm, more than the recommended 0.1 mm "
               "(Braghin et al. 2006): fewer cycles per iteration or a smaller N_amp", increase * 1e3);
        m->warned_limit = 1;
    }
    m->fresh_update = 1;
}

/* Out-of-roundness needs the amplified grid itself (its maximum over the rows of each column),
 * within the reach of the kernel from the worn columns (elsewhere it is zero). */
static void refresh_roundness(cw_instance *inst, wear_model *m) {
    const double *depth = depth_grid(m);
    double *amp = m->amplified, oor = 0.0;
    int n_y = m->n_y, c, o, lo, hi, t_lo, t_hi;
    long i;
    if (worn_columns(m, &lo, &hi)) {
        t_lo = lo + m->kernel_lo < 0 ? 0 : lo + m->kernel_lo;
        t_hi = hi + m->kernel_lo + m->kernel_n - 1 >= n_y ? n_y - 1 : hi + m->kernel_lo + m->kernel_n - 1;
        for (i = 0; i < m->n_x; i++) memset(amp + i * n_y + t_lo, 0, sizeof(double) * (size_t)(t_hi - t_lo + 1));
        for (o = 0; o < m->kernel_n; o++) {
            int off = m->kernel_lo + o, c0 = off < 0 ? -off : 0, c1 = off > 0 ? n_y - off : n_y;
            double w = m->kernel[o];
            if (c0 < lo) c0 = lo;
            if (c1 > hi + 1) c1 = hi + 1;
            if (w == 0.0 || c1 <= c0) continue;
            for (i = 0; i < m->n_x; i++) {
                const double *src = depth + i * n_y;
                double *dst = amp + i * n_y + off;
                for (c = c0; c < c1; c++) dst[c] += w * src[c];
            }
        }
        for (c = t_lo; c <= t_hi; c++) {
            double total = 0.0, top = amp[c], mean;
            for (i = 0; i < m->n_x; i++) {
                double z = amp[i * n_y + c];
                total += z;
                if (z > top) top = z;
            }
            mean = total / m->n_x;
            if (top - mean > oor) oor = top - mean;
        }
    }
    inst->r[CW_R_out_of_roundness] = oor;
    m->fresh_roundness = 1;
}

static int in_range(unsigned int vr, unsigned int first, unsigned int n) { return vr >= first && vr < first + n; }

int cw_refresh(cw_instance *inst, const unsigned int vr[], size_t nvr) {
    wear_model *m = (wear_model *)inst->model;
    size_t k;
    if (!m) return CW_OK;
    if ((!m->fresh_update || !m->fresh_roundness) && measured_kernel(inst, m)) return CW_ERROR;
    for (k = 0; k < nvr; k++) {
        unsigned int v = vr[k];
        if (!m->fresh_profile && (v == CW_VR_depth_max || v == CW_VR_depth_max_y ||
                                  in_range(v, CW_VR_depth_profile, CW_N_depth_profile)))
            refresh_profile(inst, m);
        if (!m->fresh_cells && (v == CW_VR_depth_max_cell || in_range(v, CW_VR_depth_profile_max, CW_N_depth_profile_max)))
            refresh_cells(inst, m);
        if (!m->fresh_update && (v == CW_VR_volume_lost || v == CW_VR_update_exceeds_limit ||
                                 in_range(v, CW_VR_wheel_dr_new, CW_N_wheel_dr_new)))
            refresh_update(inst, m);
        if (!m->fresh_roundness && v == CW_VR_out_of_roundness) refresh_roundness(inst, m);
    }
    return CW_OK;
}

static int refresh_all(cw_instance *inst, wear_model *m) {
    if ((!m->fresh_update || !m->fresh_roundness) && measured_kernel(inst, m)) return CW_ERROR;
    if (!m->fresh_profile) refresh_profile(inst, m);
    if (!m->fresh_cells) refresh_cells(inst, m);
    if (!m->fresh_update) refresh_update(inst, m);
    if (!m->fresh_roundness) refresh_roundness(inst, m);
    return CW_OK;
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
    return refresh_all(inst, m);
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
    if (refresh_all(inst, m) != CW_OK) return CW_ERROR;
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
