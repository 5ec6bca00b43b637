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
SF__INLINE sf__v4 sf__ld4(const sf_real *p) { sf__v4 v; memcpy(&v, p, sizeof v); return v; }
SF__INLINE void sf__st4(sf_real *p, sf__v4 v) { memcpy(p, &v, sizeof v); }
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
        const sf__v4 v1 = sf__ld4(x1 + g), v2 = sf__ld4(x2 + g);
        acc = acc + (sf__ld4(p->ca1 + g) * v1 + sf__ld4(p->ca2 + g) * v2);
        sf__st4(x1 + g, (sf__ld4(p->a11 + g) * v1 + sf__ld4(p->a12 + g) * v2) + sf__ld4(p->b1 + g) * u);
        sf__st4(x2 + g, (sf__ld4(p->a21 + g) * v1 + sf__ld4(p->a22 + g) * v2) + sf__ld4(p->b2 + g) * u);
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
