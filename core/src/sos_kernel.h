/* The one second-order-section update (transposed direct form II), shared by filter.c
 * (sf_sos_step), loop.c's per-sample kernel and loop.c's batch kernel on GNU vectors, so
 * that the three agree bit for bit. Not part of the public API.
 *
 * A macro, because the same expressions must serve sf_real and the batch's vector type
 * (elementwise IEEE operations in this order; with -ffp-contract=off nothing is fused):
 *
 *     out = b0 v + z1
 *     z1  = (b1 v - a1 out) + z2
 *     z2  = b2 v - a2 out
 *     v   = out
 *
 * T is the type of v and of the state (sf_real or a vector of it); V, Z1 and Z2 are
 * lvalues, updated in place and evaluated more than once (pass plain variables or array
 * elements, nothing with side effects); each coefficient is evaluated once. */
#ifndef SNAPFF_SOS_KERNEL_H
#define SNAPFF_SOS_KERNEL_H

#include <float.h>
#include "snapff/status.h"

/* A state whose magnitude is below the smallest normal number, set to +0. A decaying state
 * otherwise ends in a limit cycle among the subnormals (a x rounds back to the same
 * subnormal for |a| < 1), and a loop at rest would never come back to exactly zero; the
 * loop flushes its states so once every SF_LOOP_DELAY_LINE samples (loop.c). */
#ifdef SF_SINGLE_PRECISION
#define SF__TINY FLT_MIN
#else
#define SF__TINY DBL_MIN
#endif
#define SF__FLUSH(X) ((X) = ((X) < SF__TINY && (X) > -SF__TINY) ? (sf_real)0 : (X))

#define SF__SOS_SECTION(T, V, Z1, Z2, B0, B1, B2, A1, A2)                                \
    do {                                                                              \
        const T sf__out = (B0) * (V) + (Z1);                                          \
        (Z1) = ((B1) * (V) - (A1) * sf__out) + (Z2);                                  \
        (Z2) = (B2) * (V) - (A2) * sf__out;                                           \
        (V) = sf__out;                                                                \
    } while (0)

#endif
