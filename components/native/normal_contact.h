/* Non-Hertzian normal contact on the sampled gap: Kik and Piotrowski's method (Kik and Piotrowski
 * 1996; Piotrowski and Kik 2008, Vehicle System Dynamics 46).
 *
 * The C twin of components/contact/normal.py (the oracle, which documents the method step by
 * step).  Input: the undeformed gap f[k] (m) between wheel and rail at tread positions
 * y0 + k spacing, the rolling radius r_roll[k] (m) and the contact angle gamma[k] (rad), the
 * normal force N, E and nu.  Output: up to NC_MAX_PATCHES patches sharing one rigid approach,
 * each with its strips (the contract of issue 9).  Needs cg_hertz (contact_geometry.c) for the
 * virtual penetration factor.  No allocation: the caller provides an nc_work.
 */
#ifndef NORMAL_CONTACT_H
#define NORMAL_CONTACT_H

#define NC_MAX_PATCHES 3
/* A region carrying less than this share of the loaded regions' total is no patch (normal.py's
 * MIN_PATCH_SHARE, which says why 1e-6; tests/unit/contact/test_normal_contact.py checks they agree). */
#define NC_MIN_PATCH_SHARE 1.0e-6
#define NC_STRIPS_PER_PATCH 16
/* Largest number of gap samples (0.025 mm over a 60 mm tread) and of separate regions. */
#define NC_MAX_SAMPLES 2401
#define NC_MAX_REGIONS 128

/* Return codes of nc_solve. */
#define NC_OK 0
#define NC_BAD (-1)        /* invalid input (message in err) */
#define NC_NO_ROOT (-2)    /* N not reached within the largest approach tried */

typedef struct nc_patch {
    double y_ref, y_centroid, y_lo, y_hi;  /* tread positions (m) */
    double load, area, p_max, a_eq, b_eq;  /* N, m^2, Pa, m, m */
    double gamma, r_roll;                  /* at the reference point (rad, m) */
    double penetration, penetration_factor;
    int hertz_factor;                      /* 1: eps from Hertz; 0: Kik-Piotrowski's 0.55 */
    int n_strips;
    double strip_y[NC_STRIPS_PER_PATCH], strip_w[NC_STRIPS_PER_PATCH], strip_xl[NC_STRIPS_PER_PATCH];
    double strip_p[NC_STRIPS_PER_PATCH], strip_q[NC_STRIPS_PER_PATCH];
} nc_patch;

typedef struct nc_result {
    int n_patches;       /* sorted by y_ref; slots beyond n_patches are zero */
    double approach;     /* rigid approach delta (m) from the smallest gap */
    double load_scale;   /* sum of the loads at delta / N before scaling to N (1 at a root) */
    nc_patch patch[NC_MAX_PATCHES];
} nc_result;

typedef struct nc_region {
    int lo, hi, ref, hertz_factor;
    double f_min, penetration, factor, cos_gamma, peak, load;
} nc_region;

typedef struct nc_work {
    double f[NC_MAX_SAMPLES];
    double v_raw[NC_MAX_SAMPLES], v[NC_MAX_SAMPLES], xl[NC_MAX_SAMPLES], shape[NC_MAX_SAMPLES];
    nc_region region[NC_MAX_REGIONS];
    double cross[NC_MAX_REGIONS]; /* normal displacement from the other patches at each reference (m) */
    int n_regions;
    /* set by nc_solve: the regions it kept as patches (loaded with at least NC_MIN_PATCH_SHARE of
     * the total, the NC_MAX_PATCHES largest) and the scale N / (their load sum) of their
     * pressures; the solution on the samples themselves (normal_table.c) is xl[k],
     * peak scale shape[k] over each kept region's samples */
    int kept[NC_MAX_REGIONS];
    double scale;
} nc_work;

/* Solve the normal contact of n gap samples (3 <= n <= NC_MAX_SAMPLES) under normal force N (N)
 * with n_strips (1..NC_STRIPS_PER_PATCH) strips per patch.  N <= 0 gives no patch.  Returns
 * NC_OK, NC_BAD (err names the argument) or NC_NO_ROOT; out is zeroed unless NC_OK. */
int nc_solve(double y0, double spacing, const double *gap, const double *r_roll, const double *gamma, int n,
             double N, double E, double nu, int n_strips, nc_work *work, nc_result *out, char *err, int nerr);

/* The x-integral of a semi-elliptic strip load (unit peak) over its half-length, divided by the
 * half-length, at lateral distance tau half-lengths (normal.strip_kernel_density). */
double nc_strip_kernel_density(double tau);
/* integral_0^T of nc_strip_kernel_density (normal.reference_strip_integral). */
double nc_reference_strip_integral(double T);
/* Virtual penetration factor for relative curvatures A, B (1/m); *from_hertz 0 for the fallback. */
double nc_penetration_factor(double A, double B, int *from_hertz);

#endif
