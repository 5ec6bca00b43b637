/* The open-loop error of the plant's rigid body, computed without cancellation (loop.c), so
 * that r - P f does not drift on long moves. Not part of the public API.
 *
 * Why: r (block I, exact integers) and the rigid body's output y both grow to the move's
 * length, and their difference is the open-loop error, some nanometres. A rigid-body state
 * in sf_real rounds at every sample; over a 500 m move of 1000 s the rounding adds up to
 * tens of nanometres (a random walk, integrated twice).
 *
 * How: for the rigid body (A = [1 a12; 0 1], b = [b1 b2], c = [1 0], from rest) the second
 * difference of its output is y[k] - 2 y[k-1] + y[k-2] = b1 u[k-1] + (a12 b2 - b1) u[k-2],
 * so its open-loop error e = r - y obeys
 *
 *     e[k] = 2 e[k-1] - e[k-2] + (d[k] - d[k-1]) - (b1 u[k-1] + c2 u[k-2]),
 *     d[k] = r[k] - r[k-1],  c2 = a12 b2 - b1,
 *
 * with the reference held at r[0] before the start (e[-1] = e[-2] = r[0], u = 0). Every
 * term is small: d[k] is the exact difference of two neighbouring doubles (Sterbenz), and
 * e itself is the error, not the position. Nothing of the move's length is rounded.
 *
 * The macro takes the arithmetic type T (sf_real, or a GNU vector of them for the batch's
 * lanes) so that every lane repeats the scalar operations in the same order, bit for bit. */
#ifndef SNAPFF_RIGID_KERNEL_H
#define SNAPFF_RIGID_KERNEL_H

/* One sample: from r (this sample's reference), u1 = u[k-1] and u2 = u[k-2], the state
 * E1 = e[k-1], E2 = e[k-2], R1 = r[k-1], D1 = d[k-1] becomes that of the next sample, and
 * E (this sample's e) is returned in OUT. */
#define SF__RIGID_ERROR(T, R, U1, U2, B1, C2, E1, E2, R1, D1, OUT)                     \
    do {                                                                              \
        const T sf__d = (R) - (R1);                                                   \
        const T sf__e = ((((E1) + (E1)) - (E2)) + (sf__d - (D1))) - ((B1) * (U1) + (C2) * (U2)); \
        (E2) = (E1);                                                                  \
        (E1) = sf__e;                                                                 \
        (R1) = (R);                                                                   \
        (D1) = sf__d;                                                                 \
        (OUT) = sf__e;                                                                \
    } while (0)

#endif
