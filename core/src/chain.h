/* The integrator chain through one phase of constant top derivative, exactly (Taylor): shared
 * by plan_from.c (its searches' inner loop) and least_time.c (not public). */
#ifndef SNAPFF_CHAIN_H
#define SNAPFF_CHAIN_H

/* One phase's steps t/k of sf__advance(), k = 1 .. 4 (c[0] unused) */
static inline void sf__steps(double t, double *c)
{
    c[0] = 0;
    c[1] = t;
    c[2] = t * 0.5;
    c[3] = t / 3.0;
    c[4] = t * 0.25;
}

/* The chain of order L (x_0 .. x_{L-1}, L = 2 .. 4) through one phase of constant x_L = u, for
 * its steps c (sf__steps()). */
static inline void sf__advance_by(int L, double *x, double u, const double *c)
{
    /* Horner for x_i(t) = x_i + t (x_{i+1} + t/2 (x_{i+2} + t/3 (... + t/(L-i) u))) (the
     * searches spend most of their time here) */
    double y[4];
    int i, k;
    if (L == 4) { /* the same sums, written out (the searches' inner loop) */
        const double x0 = x[0], x1 = x[1], x2 = x[2], x3 = x[3];
        x[0] = x0 + (x1 + (x2 + (x3 + u * c[4]) * c[3]) * c[2]) * c[1];
        x[1] = x1 + (x2 + (x3 + u * c[3]) * c[2]) * c[1];
        x[2] = x2 + (x3 + u * c[2]) * c[1];
        x[3] = x3 + u * c[1];
        return;
    }
    if (L == 3) {
        const double x0 = x[0], x1 = x[1], x2 = x[2];
        x[0] = x0 + (x1 + (x2 + u * c[3]) * c[2]) * c[1];
        x[1] = x1 + (x2 + u * c[2]) * c[1];
        x[2] = x2 + u * c[1];
        return;
    }
    for (i = 0; i < L; ++i) {
        double s = u;
        for (k = L - i; k >= 1; --k) s = x[i + k - 1] + s * c[k];
        y[i] = s;
    }
    for (i = 0; i < L; ++i) x[i] = y[i];
}

/* .. for t (samples or seconds, as x's units) */
static inline void sf__advance(int L, double *x, double u, double t)
{
    double c[5];
    sf__steps(t, c);
    sf__advance_by(L, x, u, c);
}

#endif
