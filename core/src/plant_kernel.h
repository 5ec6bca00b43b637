/* The plant's per-sample arithmetic (see plant.h for the order), shared by plant.c and
 * loop.c so that the standalone plant, the loop and its batch kernel agree bit for bit.
 * Not part of the public API.
 *
 * With GCC or Clang the four blocks of a group are one vector (GNU vector extensions,
 * elementwise IEEE operations in the same order as the plain C below, so the results are
 * identical); other compilers, or -DSF_NO_VECTOR_EXT, use the plain C. */
#ifndef SNAPFF_PLANT_KERNEL_H
#define SNAPFF_PLANT_KERNEL_H

#include <stddef.h>
#include <string.h>
#include "snapff/plant.h"

#if defined(__GNUC__)
#define SF__INLINE static inline __attribute__((always_inline))
#else
#define SF__INLINE static inline
#endif

#if defined(__GNUC__) && !defined(SF_NO_VECTOR_EXT)
#define SF__VECTOR 1
typedef sf_real sf__v4 __attribute__((vector_size(4 * sizeof(sf_real))));
/* unaligned loads and stores of four reals (macros: no vector crosses a function call) */
#define SF__LD4(v, p) memcpy(&(v), (p), sizeof(v))
#define SF__ST4(p, v) memcpy((p), &(v), sizeof(v))
#endif

/* Advance states x1, x2 by one sample with input u; return the next output. `np` is the
 * padded block count (a multiple of 4). */
SF__INLINE sf_real sf__plant_advance(const sf_plant *restrict p, sf_real *restrict x1,
                                    sf_real *restrict x2, sf_real u, size_t np)
{
    size_t g;
#ifdef SF__VECTOR
    sf__v4 acc = {0, 0, 0, 0};
    for (g = 0; g < np; g += 4) {
        sf__v4 v1, v2, ca1, ca2, a11, a12, a21, a22, b1, b2, n1, n2;
        SF__LD4(v1, x1 + g);
        SF__LD4(v2, x2 + g);
        SF__LD4(ca1, p->ca1 + g);
        SF__LD4(ca2, p->ca2 + g);
        SF__LD4(a11, p->a11 + g);
        SF__LD4(a12, p->a12 + g);
        SF__LD4(a21, p->a21 + g);
        SF__LD4(a22, p->a22 + g);
        SF__LD4(b1, p->b1 + g);
        SF__LD4(b2, p->b2 + g);
        acc = acc + (ca1 * v1 + ca2 * v2);
        n1 = (a11 * v1 + a12 * v2) + b1 * u;
        n2 = (a21 * v1 + a22 * v2) + b2 * u;
        SF__ST4(x1 + g, n1);
        SF__ST4(x2 + g, n2);
    }
    return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + p->cb * u;
#else
    sf_real acc[4] = {0, 0, 0, 0};
    size_t j;
    for (g = 0; g < np; g += 4)
        for (j = 0; j < 4; ++j) {
            const size_t i = g + j;
            const sf_real v1 = x1[i], v2 = x2[i];
            acc[j] = acc[j] + (p->ca1[i] * v1 + p->ca2[i] * v2);
            x1[i] = (p->a11[i] * v1 + p->a12[i] * v2) + p->b1[i] * u;
            x2[i] = (p->a21[i] * v1 + p->a22[i] * v2) + p->b2[i] * u;
        }
    return ((acc[0] + acc[1]) + (acc[2] + acc[3])) + p->cb * u;
#endif
}

#endif
