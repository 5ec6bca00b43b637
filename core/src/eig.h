/* The eigenvalues of a real square matrix (design.c's closed-loop poles); not public API. */
#ifndef SNAPFF_EIG_H
#define SNAPFF_EIG_H

#include <stddef.h>

/* The n eigenvalues of the row-major n x n matrix a (destroyed) into re[], im[] (complex
 * pairs adjacent, positive imaginary part first); scratch holds n doubles. Returns 1, or 0
 * when a is not finite or the QR iteration did not converge within 30 sweeps per eigenvalue
 * (re, im then undefined). O(n^3). */
int sf__eig_real(double *a, size_t n, double *scratch, double *re, double *im);

#endif
