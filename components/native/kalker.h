/* Kalker's linear-theory creepage coefficients (Kalker 1990 Table E.3 and appendix E): the C twin
 * of components/contact/kalker.py. */
#ifndef KALKER_H
#define KALKER_H

/* out = (C11, C22, C23) for semi-axis ratio a/b > 0 (a along the rolling direction) and Poisson
 * ratio 0 <= nu <= 0.5: Table E.3 inside 0.1 <= a/b <= 10, the asymptotes outside. */
void kalker_coefficients(double a_over_b, double nu, double out[3]);

/* out = Kalker's slender-ellipse asymptotes at a/b (a/b -> 0 for a/b <= 1, else b/a -> 0). */
void kalker_asymptotes(double a_over_b, double nu, double out[3]);

#endif
