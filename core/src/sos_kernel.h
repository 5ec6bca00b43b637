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

#define SF__SOS_SECTION(T, V, Z1, Z2, B0, B1, B2, A1, A2)                                \
    do {                                                                              \
        const T sf__out = (B0) * (V) + (Z1);                                          \
        (Z1) = ((B1) * (V) - (A1) * sf__out) + (Z2);                                  \
        (Z2) = (B2) * (V) - (A2) * sf__out;                                           \
        (V) = sf__out;                                                                \
    } while (0)

#endif
