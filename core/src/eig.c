/*
 * Eigenvalues of a real matrix without a heap: balancing (Parlett and Reinsch: rows and
 * columns scaled by powers of 2, so exactly), Householder reduction to upper Hessenberg
 * form, then the Francis implicit double-shift QR iteration on the Hessenberg matrix with
 * deflation at negligible subdiagonal entries (Golub and Van Loan, Matrix Computations,
 * 4th ed., algorithms 7.4.2 and 7.5.1-7.5.2, eigenvalues only: each sweep updates the active
 * window alone). Backward stable: the eigenvalues are those of a matrix within a few
 * machine epsilons (relative to its norm) of the given one, as LAPACK's dgeev.
 */
#include "eig.h"

#include <float.h>
#include <math.h>

#define A(i, j) a[(size_t)(i) * n + (size_t)(j)]

/* Scale row i by 1/f and column i by f (f a power of 2) until each row's and column's
 * off-diagonal 1-norms are within a factor of 2: the eigenvalues do not change, their
 * condition often improves by orders of magnitude for a matrix with entries of very
 * different sizes (a plant in metres beside a controller in N/m). */
static void balance(double *a, size_t n)
{
    int done = 0, sweeps = 0;
    while (!done && sweeps++ < 100) {
        size_t i, j;
        done = 1;
        for (i = 0; i < n; ++i) {
            double c = 0, r = 0;
            for (j = 0; j < n; ++j)
                if (j != i) {
                    c += fabs(A(j, i));
                    r += fabs(A(i, j));
                }
            if (c > 0 && r > 0) {
                const double s = c + r;
                double f = 1, g = r / 2;
                int steps = 0;
                while (c < g && steps++ < 2200) { f *= 2; c *= 4; }
                g = r * 2;
                while (c > g && steps++ < 4400) { f /= 2; c /= 4; }
                if ((c + r) / f < 0.95 * s) {
                    done = 0;
                    for (j = 0; j < n; ++j) A(i, j) /= f;
                    for (j = 0; j < n; ++j) A(j, i) *= f;
                }
            }
        }
    }
}

/* A <- Q^T A Q upper Hessenberg, Q a product of Householder reflections; v: n doubles. */
static void hessenberg(double *a, size_t n, double *v)
{
    size_t k, i, j;
    for (k = 0; k + 2 < n; ++k) {
        double scale = 0, h = 0, g;
        for (i = k + 1; i < n; ++i) scale += fabs(A(i, k));
        if (scale == 0) continue;
        for (i = k + 1; i < n; ++i) {
            v[i] = A(i, k) / scale;
            h += v[i] * v[i];
        }
        g = v[k + 1] > 0 ? -sqrt(h) : sqrt(h);   /* the column becomes g e_1 (times scale) */
        h -= v[k + 1] * g;                        /* v'v / 2 for v = x - g e_1 */
        v[k + 1] -= g;
        /* from the left, P = I - v v' / h, on the columns right of k */
        for (j = k + 1; j < n; ++j) {
            double f = 0;
            for (i = k + 1; i < n; ++i) f += v[i] * A(i, j);
            f /= h;
            for (i = k + 1; i < n; ++i) A(i, j) -= f * v[i];
        }
        /* from the right, on every row */
        for (i = 0; i < n; ++i) {
            double f = 0;
            for (j = k + 1; j < n; ++j) f += A(i, j) * v[j];
            f /= h;
            for (j = k + 1; j < n; ++j) A(i, j) -= f * v[j];
        }
        A(k + 1, k) = scale * g;
        for (i = k + 2; i < n; ++i) A(i, k) = 0;
    }
}

/* The eigenvalues of [[p, q], [r, s]], without cancellation in the smaller real one. */
static void eig2(double p, double q, double r, double s, double *re, double *im)
{
    const double half = 0.5 * (p - s), disc = half * half + q * r;
    if (disc >= 0) {
        const double z = half + (half >= 0 ? sqrt(disc) : -sqrt(disc));
        re[0] = s + z;
        re[1] = z != 0 ? s - (q * r) / z : s;
        im[0] = im[1] = 0;
    } else {
        re[0] = re[1] = s + half;
        im[0] = sqrt(-disc);
        im[1] = -im[0];
    }
}

/* Apply the reflector I - beta v v' (v of length m = 2 or 3, from row/column k) to rows
 * k..k+m-1 of columns c0..c1 from the left and to columns k..k+m-1 of rows r0..r1 from the
 * right. */
static void reflect(double *a, size_t n, const double *v, int m, double beta, long k, long c0, long c1,
                    long r0, long r1)
{
    long i, j;
    for (j = c0; j <= c1; ++j) {
        double p = v[0] * A(k, j) + v[1] * A(k + 1, j);
        if (m == 3) p += v[2] * A(k + 2, j);
        p *= beta;
        A(k, j) -= p * v[0];
        A(k + 1, j) -= p * v[1];
        if (m == 3) A(k + 2, j) -= p * v[2];
    }
    for (i = r0; i <= r1; ++i) {
        double p = A(i, k) * v[0] + A(i, k + 1) * v[1];
        if (m == 3) p += A(i, k + 2) * v[2];
        p *= beta;
        A(i, k) -= p * v[0];
        A(i, k + 1) -= p * v[1];
        if (m == 3) A(i, k + 2) -= p * v[2];
    }
}

/* The reflector that takes x (length m) to a multiple of e_1: v and beta = 2 / v'v; 0 when
 * x is zero (nothing to do). */
static int householder(const double *x, int m, double *v, double *beta)
{
    double scale = fabs(x[0]) + fabs(x[1]) + (m == 3 ? fabs(x[2]) : 0), nrm, vv;
    int i;
    if (scale == 0) return 0;
    for (i = 0; i < m; ++i) v[i] = x[i] / scale;
    nrm = sqrt(v[0] * v[0] + v[1] * v[1] + (m == 3 ? v[2] * v[2] : 0));
    v[0] += v[0] >= 0 ? nrm : -nrm;                  /* v = x + sign(x0) |x| e_1 */
    vv = v[0] * v[0] + v[1] * v[1] + (m == 3 ? v[2] * v[2] : 0);
    *beta = 2 / vv;
    return 1;
}

/* Whether the subdiagonal entry h = A(k, k-1) can be set to zero: first the classic test,
 * |h| <= eps (|A(k-1,k-1)| + |A(k,k)|), then the sharper one of Ahues and Tisseur (1997),
 * which deflates only when zeroing h changes the eigenvalues of the trailing 2 x 2 by less
 * than an ulp of their size: it keeps small eigenvalues accurate relative to themselves. */
static int negligible(const double *a, size_t n, long k, double norm)
{
    const double h = fabs(A(k, k - 1));
    double tst = fabs(A(k - 1, k - 1)) + fabs(A(k, k)), ab, ba, aa, bb, s;
    if (h <= DBL_MIN) return 1;
    if (tst == 0) tst = norm;
    if (!(h <= DBL_EPSILON * tst)) return 0;
    ab = fmax(h, fabs(A(k - 1, k)));
    ba = fmin(h, fabs(A(k - 1, k)));
    aa = fmax(fabs(A(k, k)), fabs(A(k - 1, k - 1) - A(k, k)));
    bb = fmin(fabs(A(k, k)), fabs(A(k - 1, k - 1) - A(k, k)));
    s = aa + ab;
    return ba * (ab / s) <= fmax(DBL_MIN, DBL_EPSILON * (bb * (aa / s)));
}

int sf__eig_real(double *a, size_t n, double *scratch, double *re, double *im)
{
    const long nn = (long)n;
    const long max_sweeps = 30 * (nn > 10 ? nn : 10);
    long hi = nn - 1, sweeps = 0, its = 0;
    double norm = 0;
    size_t i, j;
    for (i = 0; i < n * n; ++i)
        if (!isfinite(a[i])) return 0;
    balance(a, n);
    hessenberg(a, n, scratch);
    for (i = 0; i < n; ++i)
        for (j = i > 0 ? i - 1 : 0; j < n; ++j) norm += fabs(A(i, j));
    if (!isfinite(norm)) return 0;
    while (hi >= 0) {
        long l = hi, k;
        double s, t, x[3], v[3], beta;
        /* the active window [l, hi]: the lowest negligible subdiagonal entry above hi */
        while (l > 0) {
            if (negligible(a, n, l, norm)) {
                A(l, l - 1) = 0;
                break;
            }
            --l;
        }
        if (l == hi) {                      /* a 1 x 1 block has split off */
            re[hi] = A(hi, hi);
            im[hi] = 0;
            --hi;
            its = 0;
            continue;
        }
        if (l == hi - 1) {                  /* a 2 x 2 block */
            eig2(A(hi - 1, hi - 1), A(hi - 1, hi), A(hi, hi - 1), A(hi, hi), &re[hi - 1], &im[hi - 1]);
            hi -= 2;
            its = 0;
            continue;
        }
        if (sweeps++ >= max_sweeps) return 0;
        ++its;
        if (its % 10 == 0) {                /* an exceptional shift breaks a cycle */
            const double w = fabs(A(hi, hi - 1)) + fabs(A(hi - 1, hi - 2));
            s = 1.5 * w;
            t = w * w;
        } else {                            /* the eigenvalues of the trailing 2 x 2 */
            s = A(hi - 1, hi - 1) + A(hi, hi);
            t = A(hi - 1, hi - 1) * A(hi, hi) - A(hi - 1, hi) * A(hi, hi - 1);
        }
        /* the first column of (H - s1 I)(H - s2 I) = H^2 - s H + t I */
        x[0] = A(l, l) * A(l, l) + A(l, l + 1) * A(l + 1, l) - s * A(l, l) + t;
        x[1] = A(l + 1, l) * (A(l, l) + A(l + 1, l + 1) - s);
        x[2] = A(l + 1, l) * A(l + 2, l + 1);
        /* chase the bulge down the window */
        for (k = l; k <= hi - 2; ++k) {
            if (householder(x, 3, v, &beta)) {
                reflect(a, n, v, 3, beta, k, k > l ? k - 1 : l, hi, l, k + 3 < hi ? k + 3 : hi);
                if (k > l) A(k + 1, k - 1) = A(k + 2, k - 1) = 0;
            }
            x[0] = A(k + 1, k);
            x[1] = A(k + 2, k);
            if (k < hi - 2) x[2] = A(k + 3, k);
        }
        if (householder(x, 2, v, &beta)) {
            reflect(a, n, v, 2, beta, hi - 1, hi - 2, hi, l, hi);
            A(hi, hi - 2) = 0;
        }
    }
    return 1;
}
