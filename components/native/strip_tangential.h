/* Tangential contact integrated exactly along each strip (the continuous limit of FASTSIM's
 * strip march, Kalker 1982; FaStrip, Sichani, Enblom and Berg 2016).  The C twin of
 * components/contact/strip_tangential.py, which derives the formulas and is its test oracle. */
#ifndef STRIP_TANGENTIAL_H
#define STRIP_TANGENTIAL_H

#ifndef STRIPS_PER_PATCH
#define STRIPS_PER_PATCH 16
#endif
#define ST_SLIP_SUBSTEPS 8

enum { ST_BOUND_ELLIPTIC = 0, ST_BOUND_PARABOLIC = 1 };

/* Patch totals (forces of the rail on the wheel, N; Mz N m about the patch reference point;
 * P_fric W; v_slide = P_fric / integral |p| dA, the traction-weighted mean sliding speed, m/s) and per strip (in the order of the input strips): work = integral of
 * p_bound |s| dx (N/m), vs traction-weighted mean sliding speed (m/s), slip_length (m), fx, fy
 * the traction integrated along the strip (N/m), traction = integral |p| dx (N/m).  Slots past
 * the patch's strips are zero. */
typedef struct {
    double Fx, Fy, Mz, slip_fraction, P_fric, v_slide;
    double work[STRIPS_PER_PATCH], vs[STRIPS_PER_PATCH], slip_length[STRIPS_PER_PATCH];
    double fx[STRIPS_PER_PATCH], fy[STRIPS_PER_PATCH], traction[STRIPS_PER_PATCH];
    double traction_total; /* integral of |p| over the patch, sum of traction w (N) */
} st_result;

/* n strips (1..STRIPS_PER_PATCH) at y (m) of width w (m), half-length xl (m), elliptic peak
 * p_peak and parabolic peak q_peak (Pa); flexibilities L1, L2, L3 (m/Pa); creepages xi, eta
 * and spin phi (1/m) normalised by |V|; speed V (m/s); bound ST_BOUND_*; substeps per slip zone
 * (<= 0: ST_SLIP_SUBSTEPS).  Returns 0, or -1 on n or bound out of range (out zeroed). */
int strip_tangential(int n, const double *y, const double *w, const double *xl, const double *p_peak,
                     const double *q_peak, double L1, double L2, double L3, double mu, double xi,
                     double eta, double phi, double speed, int bound, int substeps, st_result *out);

/* strip_tangential and the derivative of its solution, jacobian[i][j] = d(Fx, Fy, Mz)_i /
 * d(xi, eta)_j, by forward mode through the same solution (strip_tangential.py's jacobian=True). */
int strip_tangential_jacobian(int n, const double *y, const double *w, const double *xl, const double *p_peak,
                              const double *q_peak, double L1, double L2, double L3, double mu, double xi,
                              double eta, double phi, double speed, int bound, int substeps, st_result *out,
                              double jacobian[3][2]);

#endif
