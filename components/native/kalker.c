/* Kalker's creepage coefficients C11, C22, C23 of the linear theory of rolling contact: the C
 * twin of components/contact/kalker.py, its test oracle (tests/unit/contact/test_kalker.py
 * compiles this file alone and compares).
 *
 * J.J. Kalker, Three-Dimensional Elastic Bodies in Rolling Contact, Kluwer 1990, Table E.3
 * (nu = 0, 0.25, 0.5), copied from components/contact/data/kalker_linear_coefficients.csv, inside
 * 0.1 <= a/b <= 10; beyond it Kalker's slender-ellipse asymptotes (appendix E; Kalker 1967)
 * themselves, as in Vollebregt's CONTACT (linrol, src/m_hertz.f90, github.com/eve70a/CONTACT).
 * The coefficients jump where the two meet (DESIGN 6.5). */
#include "kalker.h"

#include <math.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define KALKER_ROWS 19
#define KALKER_TABLE_END 0.1
static const double KALKER_A_OVER_B[KALKER_ROWS] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1111, 1.25, 1.4286, 1.6667, 2.0, 2.5, 3.3333, 5.0, 10.0};
/* KALKER_C[row][nu = 0, 0.25, 0.5][C11, C22, C23] */
static const double KALKER_C[KALKER_ROWS][3][3] = {
    {{2.51, 2.51, 0.334}, {3.31, 2.52, 0.473}, {4.85, 2.53, 0.731}}, /* a/b = 0.1 */
    {{2.59, 2.59, 0.483}, {3.37, 2.63, 0.603}, {4.81, 2.66, 0.809}}, /* a/b = 0.2 */
    {{2.68, 2.68, 0.607}, {3.44, 2.75, 0.715}, {4.8, 2.81, 0.889}}, /* a/b = 0.3 */
    {{2.78, 2.78, 0.72}, {3.53, 2.88, 0.823}, {4.82, 2.98, 0.977}}, /* a/b = 0.4 */
    {{2.88, 2.88, 0.827}, {3.62, 3.01, 0.929}, {4.83, 3.14, 1.07}}, /* a/b = 0.5 */
    {{2.98, 2.98, 0.93}, {3.72, 3.14, 1.03}, {4.91, 3.31, 1.18}}, /* a/b = 0.6 */
    {{3.09, 3.09, 1.03}, {3.81, 3.28, 1.14}, {4.97, 3.48, 1.29}}, /* a/b = 0.7 */
    {{3.19, 3.19, 1.13}, {3.91, 3.41, 1.25}, {5.05, 3.65, 1.4}}, /* a/b = 0.8 */
    {{3.29, 3.29, 1.23}, {4.01, 3.54, 1.36}, {5.12, 3.82, 1.51}}, /* a/b = 0.9 */
    {{3.4, 3.4, 1.33}, {4.12, 3.67, 1.47}, {5.2, 3.98, 1.63}}, /* a/b = 1.0 */
    {{3.51, 3.51, 1.44}, {4.22, 3.81, 1.59}, {5.3, 4.16, 1.77}}, /* a/b = 1.1111 */
    {{3.65, 3.65, 1.58}, {4.36, 3.99, 1.75}, {5.42, 4.39, 1.94}}, /* a/b = 1.25 */
    {{3.82, 3.82, 1.76}, {4.54, 4.21, 1.95}, {5.58, 4.67, 2.18}}, /* a/b = 1.4286 */
    {{4.06, 4.06, 2.01}, {4.78, 4.5, 2.23}, {5.8, 5.04, 2.5}}, /* a/b = 1.6667 */
    {{4.37, 4.37, 2.35}, {5.1, 4.9, 2.62}, {6.11, 5.56, 2.96}}, /* a/b = 2.0 */
    {{4.84, 4.84, 2.88}, {5.57, 5.48, 3.24}, {6.57, 6.31, 3.7}}, /* a/b = 2.5 */
    {{5.57, 5.57, 3.79}, {6.34, 6.4, 4.32}, {7.34, 7.51, 5.01}}, /* a/b = 3.3333 */
    {{6.96, 6.96, 5.72}, {7.78, 8.14, 6.63}, {8.82, 9.79, 7.89}}, /* a/b = 5.0 */
    {{10.7, 10.7, 12.2}, {11.7, 12.8, 14.6}, {12.9, 16.0, 18.0}}, /* a/b = 10.0 */
};

/* 1/C quadratic through nu = 0, 0.25, 0.5 (Lagrange weights). */
static double kalker_nu(const double c[3], double nu) {
    const double w0 = (nu - 0.25) * (nu - 0.5) / ((0.0 - 0.25) * (0.0 - 0.5));
    const double w1 = (nu - 0.0) * (nu - 0.5) / ((0.25 - 0.0) * (0.25 - 0.5));
    const double w2 = (nu - 0.0) * (nu - 0.25) / ((0.5 - 0.0) * (0.5 - 0.25));
    return 1.0 / (w0 / c[0] + w1 / c[1] + w2 / c[2]);
}

/* Table E.3 inside 0.1 <= a/b <= 10: linear in min(a/b, b/a) within each half, then in nu. */
static void kalker_table(double a_over_b, double nu, double out[3]) {
    const int upper = a_over_b > 1.0;
    const double x = upper ? 1.0 / a_over_b : a_over_b;
    double xs[10], c_nu[3], c_lo, c_hi, t;
    int rows[10], n = 0, i, j, k, lo;
    for (i = 0; i < KALKER_ROWS; i++) {
        const double g = KALKER_A_OVER_B[i];
        if (upper ? g >= 1.0 : g <= 1.0) {
            rows[n] = i;
            xs[n] = upper ? 1.0 / g : g;
            n++;
        }
    }
    if (upper) { /* ascending in b/a */
        for (i = 0; i < n / 2; i++) {
            double tx = xs[i];
            int tr = rows[i];
            xs[i] = xs[n - 1 - i];
            rows[i] = rows[n - 1 - i];
            xs[n - 1 - i] = tx;
            rows[n - 1 - i] = tr;
        }
    }
    lo = 0;
    while (lo < n - 2 && x > xs[lo + 1]) lo++;
    t = (x - xs[lo]) / (xs[lo + 1] - xs[lo]);
    if (x <= xs[0]) t = 0.0;
    if (x >= xs[n - 1]) {
        lo = n - 2;
        t = 1.0;
    }
    for (j = 0; j < 3; j++) {
        for (k = 0; k < 3; k++) {
            c_lo = KALKER_C[rows[lo]][k][j];
            c_hi = KALKER_C[rows[lo + 1]][k][j];
            c_nu[k] = c_lo + t * (c_hi - c_lo);
        }
        out[j] = kalker_nu(c_nu, nu);
    }
}

/* Kalker's slender-ellipse asymptotes (Kalker 1990 appendix E; CONTACT's linrol), g = min(a/b,
 * b/a), lam = ln(16 / g^2). */
void kalker_asymptotes(double a_over_b, double nu, double out[3]) {
    const double pi = M_PI;
    if (a_over_b <= 1.0) {
        const double g = a_over_b;
        out[0] = pi * pi / (4.0 * (1.0 - nu));
        out[1] = pi * pi / 4.0;
        out[2] = pi * sqrt(g) / (3.0 * (1.0 - nu)) * (1.0 + nu * (log(16.0 / g) - 5.0));
    } else {
        const double g = 1.0 / a_over_b;
        const double lam = log(16.0 / (g * g));
        const double s = lam - 2.0 * nu, w = (1.0 - nu) * lam + 2.0 * nu;
        out[0] = 2.0 * pi / (s * g) * (1.0 + (3.0 - log(4.0)) / s);
        out[1] = 2.0 * pi / (g * w) * (1.0 + (1.0 - nu) * (3.0 - log(4.0)) / w);
        out[2] = 2.0 * pi / (3.0 * pow(g, 1.5) * ((1.0 - nu) * lam - 2.0 + 4.0 * nu));
    }
}

/* (C11, C22, C23): the table inside 0.1 <= a/b <= 10, the asymptotes outside. */
void kalker_coefficients(double a_over_b, double nu, double out[3]) {
    const double g = a_over_b < 1.0 ? a_over_b : 1.0 / a_over_b;
    if (g >= KALKER_TABLE_END)
        kalker_table(a_over_b, nu, out);
    else
        kalker_asymptotes(a_over_b, nu, out);
}
