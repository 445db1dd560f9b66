/* The non-Hertzian normal contact as a table over offset and load (normal_table.h); the C twin
 * of components/contact/normal_table.py. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "normal_table.h"
#include "normal_contact.h"

static const double LOAD_FACTORS[NT_LOADS] = {0.1, 0.3, 0.6, 1.0, 1.5, 2.2};
#define LOAD_TIE 1.0e-9

double nt_chebyshev_edge(double lo, double span, int k, int n) { return lo + span * 0.5 * (1.0 - cos(M_PI * k / n)); }

void nt_table_free(nt_table *t)
{
    free(t->xl);
    free(t->p);
    free(t->lo);
    free(t->hi);
    free(t->solved);
    free(t->work);
    t->xl = t->p = NULL;
    t->lo = t->hi = NULL;
    t->solved = NULL;
    t->work = NULL;
}

/* normal.sample_fields: the Kik-Piotrowski solution on the samples (xl, p; 0 outside patches). */
static int sample_fields(const double *gap, const double *r_roll, const double *gamma, int n, double h, double N,
                         double E, double nu, nc_work *work, float *xl, float *p, char *err, size_t nerr)
{
    nc_result res;
    int i, k;
    if (nc_solve(0.0, h, gap, r_roll, gamma, n, N, E, nu, 1, work, &res, err, (int)nerr) != NC_OK) return -1;
    for (k = 0; k < n; k++) xl[k] = p[k] = 0.0f;
    for (i = 0; i < work->n_regions; i++) {
        const nc_region *r = &work->region[i];
        if (!work->kept[i]) continue;
        for (k = r->lo; k <= r->hi; k++) {
            xl[k] = (float)work->xl[k];
            p[k] = (float)(r->peak * work->scale * work->shape[k]);
        }
    }
    return 0;
}

/* Solve node (k, m) unless done; 0, or -1 with a message in err. */
static int solve_node(nt_table *t, int k, int m, char *err, size_t nerr)
{
    const int node = k * NT_LOADS + m;
    const size_t at = (size_t)node * NT_CELLS;
    const double dy = t->dy_min + (t->dy_max - t->dy_min) * k / (t->n - 1);
    double f[NT_CELLS], r[NT_CELLS], gamma[NT_CELLS];
    int lo = NT_CELLS, hi = 0, c;
    if (t->solved[node]) return 0;
    cg_gap_sample(t->geometry, dy, NT_CELLS, f, r, gamma);
    if (sample_fields(f, r, gamma, NT_CELLS, t->cell, t->loads[m], t->E, t->nu, t->work, t->xl + at, t->p + at, err,
                      nerr) != 0) {
        size_t used = strlen(err);
        snprintf(err + used, nerr > used ? nerr - used : 0, " (dy = %g m, N = %g N)", dy, t->loads[m]);
        return -1;
    }
    for (c = 0; c < NT_CELLS; c++) {
        if (t->xl[at + c] != 0.0f || t->p[at + c] != 0.0f) {
            if (c < lo) lo = c;
            hi = c + 1;
        }
    }
    t->lo[node] = lo < hi ? lo : 0;
    t->hi[node] = hi;
    t->solved[node] = 1;
    return 0;
}

int nt_table_build(nt_table *t, const cg_table *g, double N_ref, double E, double nu, int n_strips,
                   char *err, size_t nerr)
{
    size_t size;
    int m;
    memset(t, 0, sizeof *t);
    t->geometry = g;
    t->n = g->n;
    t->dy_min = g->dy_min;
    t->dy_max = g->dy_max;
    t->cell = g->tread_width / NT_INTERVALS;
    t->rail_offset = g->rail_offset;
    t->E = E;
    t->nu = nu;
    t->N_ref = N_ref;
    t->n_strips = n_strips;
    for (m = 0; m < NT_LOADS; m++) t->loads[m] = N_ref * LOAD_FACTORS[m];
    size = (size_t)t->n * NT_LOADS * NT_CELLS;
    t->xl = (float *)calloc(size, sizeof(float));
    t->p = (float *)calloc(size, sizeof(float));
    t->lo = (int *)calloc((size_t)t->n * NT_LOADS, sizeof(int));
    t->hi = (int *)calloc((size_t)t->n * NT_LOADS, sizeof(int));
    t->solved = (unsigned char *)calloc((size_t)t->n * NT_LOADS, 1);
    t->work = (nc_work *)malloc(sizeof(nc_work));
    if (!t->xl || !t->p || !t->lo || !t->hi || !t->solved || !t->work) {
        nt_table_free(t);
        snprintf(err, nerr, "out of memory for the normal contact table");
        return -1;
    }
    /* the centred node at the reference load: a profile without a solution fails at setup */
    {
        const double u = (0.0 - t->dy_min) / (t->dy_max - t->dy_min) * (t->n - 1);
        int k = (int)u, mid = 0;
        while (mid < NT_LOADS - 1 && LOAD_FACTORS[mid] < 1.0) mid++;
        if (k > t->n - 1) k = t->n - 1;
        if (k < 0) k = 0;
        if (solve_node(t, k, mid, err, nerr) != 0) {
            nt_table_free(t);
            return -1;
        }
    }
    return 0;
}

/* Averages over [a, b] of the sample fields xl and load density (pi/2) p xl, sample c constant
 * on [(c - 1/2) h, (c + 1/2) h]. */
static void cell_average(const double *xl, const double *p, double h, double a, double b, double *xl_mean,
                         double *load_mean)
{
    int c, c0 = (int)floor(a / h + 0.5 + 1e-9), c1 = (int)ceil(b / h + 0.5 - 1e-9);
    double sx = 0.0, sl = 0.0;
    for (c = c0; c < c1; c++) {
        const double hi = (c + 0.5) * h < b ? (c + 0.5) * h : b, lo = (c - 0.5) * h > a ? (c - 0.5) * h : a;
        const double overlap = hi - lo;
        if (overlap > 0.0) {
            sx += xl[c] * overlap;
            sl += 0.5 * M_PI * p[c] * xl[c] * overlap;
        }
    }
    *xl_mean = sx / (b - a);
    *load_mean = sl / (b - a);
}

int nt_patches(nt_table *t, double N, double dy, nt_patch *out, int max_patches, char *err, size_t nerr)
{
    const cg_table *g = t->geometry;
    double xl[NT_CELLS], p[NT_CELLS], w[4], scale = 1.0, u, tk, v, s, total = 0.0;
    double load[NT_CELLS / 2 + 1], gamma[NT_CELLS / 2 + 1];
    int lo[NT_CELLS / 2 + 1], hi[NT_CELLS / 2 + 1], ref[NT_CELLS / 2 + 1], order[NT_CELLS / 2 + 1];
    int k, m, c, i, j, n_runs = 0, n_out, c_first, c_last;
    const float *corner_xl[4], *corner_p[4];
    const double h = t->cell;
    /* bilinear in dy and ln N (normal_table.NormalTable.fields) */
    u = ((dy < t->dy_min ? t->dy_min : (dy > t->dy_max ? t->dy_max : dy)) - t->dy_min) /
        (t->dy_max - t->dy_min) * (t->n - 1);
    k = (int)u;
    if (k > t->n - 2) k = t->n - 2;
    tk = u - k;
    s = log(N);
    if (s <= log(t->loads[0])) {
        m = 0;
        v = 0.0;
        scale = cbrt(N / t->loads[0]);
    } else if (s >= log(t->loads[NT_LOADS - 1])) {
        m = NT_LOADS - 2;
        v = 1.0;
        scale = cbrt(N / t->loads[NT_LOADS - 1]);
    } else {
        m = 0;
        while (m < NT_LOADS - 2 && s > log(t->loads[m + 1])) m++;
        v = (s - log(t->loads[m])) / (log(t->loads[m + 1]) - log(t->loads[m]));
    }
    w[0] = (1 - tk) * (1 - v);
    w[1] = (1 - tk) * v;
    w[2] = tk * (1 - v);
    w[3] = tk * v;
    {
        int c_lo = NT_CELLS, c_hi = 0;
        for (i = 0; i < 4; i++) {
            const int node = (k + i / 2) * NT_LOADS + m + i % 2;
            if (solve_node(t, k + i / 2, m + i % 2, err, nerr) != 0) return -1;
            const size_t at = (size_t)node * NT_CELLS;
            corner_xl[i] = t->xl + at;
            corner_p[i] = t->p + at;
            if (t->hi[node] > t->lo[node]) {
                if (t->lo[node] < c_lo) c_lo = t->lo[node];
                if (t->hi[node] > c_hi) c_hi = t->hi[node];
            }
        }
        /* only c_first .. c_last - 1 is interpolated, and runs and strips read nothing else */
        c_first = c_lo;
        c_last = c_hi;
    }
    for (c = c_first; c < c_last; c++) {
        double sx = 0.0, sp = 0.0;
        for (i = 0; i < 4; i++) {
            sx += w[i] * (double)corner_xl[i][c];
            sp += w[i] * (double)corner_p[i][c];
        }
        xl[c] = sx * scale;
        p[c] = sp * scale;
    }
    /* runs of samples with xl > 0, each with its reference sample, contact angle and load */
    for (c = c_first; c < c_last;) {
        double sum = 0.0;
        if (!(xl[c] > 0.0)) {
            c++;
            continue;
        }
        lo[n_runs] = c;
        ref[n_runs] = c;
        while (c < c_last && xl[c] > 0.0) {
            sum += 0.5 * M_PI * p[c] * xl[c];
            if (p[c] > p[ref[n_runs]]) ref[n_runs] = c;
            c++;
        }
        hi[n_runs] = c;
        gamma[n_runs] = atan(cg_rail_slope(g, ref[n_runs] * h - t->rail_offset + dy));
        load[n_runs] = sum * h / cos(gamma[n_runs]);
        order[n_runs] = n_runs;
        n_runs++;
    }
    /* by decreasing load, ties (LOAD_TIE) in tread order (normal_table._by_load) */
    for (i = 1; i < n_runs; i++) {
        const int key = order[i];
        for (j = i - 1; j >= 0 && load[order[j]] < load[key] * (1.0 - LOAD_TIE); j--) order[j + 1] = order[j];
        order[j + 1] = key;
    }
    /* none below NC_MIN_PATCH_SHARE of the runs' total, the scale restores N (NormalTable.patches) */
    for (i = 0; i < n_runs; i++) total += load[order[i]];
    for (i = 0, n_out = 0; i < n_runs && n_out < max_patches; i++)
        if (load[order[i]] >= NC_MIN_PATCH_SHARE * total) order[n_out++] = order[i];
    total = 0.0;
    for (i = 0; i < n_out; i++) total += load[order[i]];
    for (i = 0; i < n_out; i++) {
        const int run = order[i], n = t->n_strips;
        nt_patch *q = &out[i];
        double cos_gamma;
        q->normal_force = N * load[run] / total;
        q->yc = ref[run] * h;
        q->gamma = gamma[run];
        q->r_roll = cg_wheel_radius(g, q->yc);
        cos_gamma = cos(q->gamma);
        q->half_width = 0.5 * (hi[run] - lo[run]) * h / cos_gamma;
        q->n = n;
        for (j = 0; j < n; j++) {
            const double a = nt_chebyshev_edge((lo[run] - 0.5) * h, (hi[run] - lo[run]) * h, j, n);
            const double b = nt_chebyshev_edge((lo[run] - 0.5) * h, (hi[run] - lo[run]) * h, j + 1, n);
            double xl_mean, load_mean;
            cell_average(xl, p, h, a, b, &xl_mean, &load_mean);
            q->xl[j] = xl_mean;
            q->shape[j] = xl_mean > 0.0 ? load_mean / (0.5 * M_PI * xl_mean) : 0.0;
            q->y[j] = (0.5 * (a + b) - q->yc) / cos_gamma;
            q->w[j] = (b - a) / cos_gamma;
        }
    }
    return n_out;
}
