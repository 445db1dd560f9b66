/* The non-Hertzian normal contact as a table over lateral offset and load: the C twin of
 * components/contact/normal_table.py (its oracle and documentation).  Kik and Piotrowski's
 * patches (normal_contact.c) are solved at setup at the contact table's offsets and at
 * NT_LOADS multiples of the reference load, stored as the fields xl (half-length) and p (peak
 * pressure) over NT_CELLS tread cells, and interpolated every step (bilinear in dy and ln N);
 * each run of cells with xl > 0 is one patch, cut into n_strips strips of Chebyshev widths on
 * the tread: over the run's extent [y0, y1] (its cells, each a cell wide about its sample) edge k
 * is at y0 + (y1 - y0) (1 - cos(pi k / n_strips)) / 2, so the strips narrow towards the run's
 * ends (nt_chebyshev_edge; patches.chebyshev_edges). */
#ifndef NORMAL_TABLE_H
#define NORMAL_TABLE_H

#include <stddef.h>

#include "contact_geometry.h"

#define NT_INTERVALS 600
#define NT_CELLS (NT_INTERVALS + 1) /* samples at k tread_width / NT_INTERVALS */
#define NT_LOADS 6
#define NT_MAX_STRIPS 16

typedef struct nt_table {
    int n;                     /* offset nodes (those of the contact table) */
    double dy_min, dy_max, cell, rail_offset, nu;
    double loads[NT_LOADS];
    int n_strips;
    float *xl, *p;             /* [n][NT_LOADS][NT_CELLS], single precision (normal_table.py) */
    int *lo, *hi;              /* [n][NT_LOADS]: the node's nonzero cells lie in lo .. hi-1 */
    unsigned char *solved;     /* [n][NT_LOADS]: node solved (nodes are solved when first needed) */
    const cg_table *geometry;  /* the contact table whose profile and offsets this one follows */
    double E, N_ref;
    struct nc_work *work;      /* the solver's work space */
} nt_table;

/* One patch of a step: load (N), reference point (tread position yc, contact angle gamma,
 * rolling radius r_roll), half-width in the contact plane, and n strips in the contact plane
 * (y from the reference point, width w, half-length xl, normal-pressure peak shape). */
typedef struct nt_patch {
    double normal_force, yc, gamma, r_roll, half_width;
    int n;
    double y[NT_MAX_STRIPS], w[NT_MAX_STRIPS], xl[NT_MAX_STRIPS], shape[NT_MAX_STRIPS];
} nt_patch;

/* Set up the table for the profile and offsets of g (kept by pointer; loads are multiples of
 * N_ref > 0, the caller's reference load: contact.c passes the default's when N_ref = 0) and
 * solve the node of dy = 0 at N_ref; 0, or -1 with a message in err.  Further nodes are solved
 * when a step first needs them (each node on its own: the values do not depend on the order). */
int nt_table_build(nt_table *t, const cg_table *g, double N_ref, double E, double nu, int n_strips,
                   char *err, size_t nerr);
void nt_table_free(nt_table *t);

/* The patches at normal force N > 0 and offset dy, by decreasing load; returns their number, or
 * -1 with a message in err when a node has no solution. */
int nt_patches(nt_table *t, double N, double dy, nt_patch *out, int max_patches, char *err, size_t nerr);

/* Edge k of n strips of Chebyshev widths over [lo, lo + span] (patches.chebyshev_edges). */
double nt_chebyshev_edge(double lo, double span, int k, int n);

#endif
