/**
 * @file plant.h
 * @brief Discrete plant kept modal: a sum of decoupled 2x2 blocks.
 *
 * Each block is x+ = A x + b u, y_i = c x (no feedthrough); the plant output is
 * the sum of the block outputs. The rigid body is one block
 * (A = [1 Ts; 0 1], b = [Ts^2/2m; Ts/m], c = [1 0], exact ZOH: sf_plant_rigid_block),
 * every flexible mode another (its exact ZOH in closed form: sf_plant_mode_block; no
 * matrix exponential needed). Real poles are paired into a diagonal block. Keeping the blocks apart is what keeps a 500 nm flexible
 * effect visible next to a 0.08 m rigid-body motion: never expand the sum
 * into one polynomial.
 *
 * One sample, in this exact order (the loop and batch kernels repeat it, which keeps
 * every path bit-identical); blocks are padded with zero blocks to a multiple of 4:
 *
 *     t_i  = (cA)_1i x1_i + (cA)_2i x2_i
 *     p_j  = t_j + t_{j+4} + t_{j+8} + ...     (left to right, j = 0..3)
 *     x_i <- (A_i x_i) + b_i u                 (a11 x1 + a12 x2, then + b1 u)
 *     y   <- ((p_0 + p_1) + (p_2 + p_3)) + (cb) u
 *
 * with cA = c A and cb = sum_i c_i b_i precomputed: the part that does not depend on u
 * is off the feedback loop's critical path, and the four partial sums vectorise.
 */
#ifndef SNAPFF_PLANT_H
#define SNAPFF_PLANT_H

#include <stddef.h>
#include "snapff/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Capacity in 2x2 blocks (rigid body + modes); a multiple of 4, override at compile time. */
#ifndef SF_PLANT_MAX_BLOCKS
#define SF_PLANT_MAX_BLOCKS 32
#endif
#if SF_PLANT_MAX_BLOCKS % 4 != 0
#error "SF_PLANT_MAX_BLOCKS must be a multiple of 4"
#endif

/** One decoupled block: A = [a11 a12; a21 a22], input vector b, output row c. For the blocks
 *  of sf_plant_rigid_block / sf_plant_mode_block the states are position [m] and velocity
 *  [m/s], so a12 [s], a21 [1/s], b1 [m/N], b2 [m/(N s)], c = [1 0]. */
typedef struct sf_plant_block {
    sf_real a11, a12, a21, a22;
    sf_real b1, b2;
    sf_real c1, c2;
} sf_plant_block;

/** The plant's coefficients. Input: force [N]; output: position [m]. */
typedef struct sf_plant_config {
    size_t n_blocks;                           /**< 1 .. SF_PLANT_MAX_BLOCKS */
    sf_plant_block block[SF_PLANT_MAX_BLOCKS];
} sf_plant_config;

/** A plant with its state, block coefficients stored as arrays (vectorisable).
 *  Caller-owned; set up with sf_plant_init. */
typedef struct sf_plant {
    size_t n_blocks;                           /**< as configured */
    size_t n_padded;                           /**< n_blocks rounded up to a multiple of 4 */
    sf_real a11[SF_PLANT_MAX_BLOCKS], a12[SF_PLANT_MAX_BLOCKS];
    sf_real a21[SF_PLANT_MAX_BLOCKS], a22[SF_PLANT_MAX_BLOCKS];
    sf_real b1[SF_PLANT_MAX_BLOCKS], b2[SF_PLANT_MAX_BLOCKS];
    sf_real ca1[SF_PLANT_MAX_BLOCKS], ca2[SF_PLANT_MAX_BLOCKS]; /**< c*A by columns */
    sf_real cb;                                /**< sum over blocks of c*b */
    sf_real x1[SF_PLANT_MAX_BLOCKS], x2[SF_PLANT_MAX_BLOCKS];
    sf_real y;                                 /**< output at the current sample [m] */
} sf_plant;

/**
 * Check and copy the coefficients, start at rest (all states zero).
 * @return SF_OK; SF_E_ARG for a null pointer or a block count outside 1..SF_PLANT_MAX_BLOCKS;
 *         SF_E_NUMERIC for a non-finite coefficient, given or derived: finite blocks whose
 *         c A or c b (of one block, or summed over the blocks) overflows are refused too.
 *         On error *plant is unchanged. O(SF_PLANT_MAX_BLOCKS).
 */
sf_status sf_plant_init(sf_plant *plant, const sf_plant_config *cfg);

/** Back to rest. O(SF_PLANT_MAX_BLOCKS). */
void sf_plant_reset(sf_plant *plant);

/** Output at the current sample [m]. O(1). */
sf_real sf_plant_output(const sf_plant *plant);

/** Advance one sample with force u [N] held over it (ZOH). O(n_blocks), no checks. */
void sf_plant_step(sf_plant *plant, sf_real u);

/** Open-loop block: y[k] = output at sample k [m], then step with u[k] [N].
 *  O(n n_blocks), no checks. */
void sf_plant_process(sf_plant *plant, const sf_real *u, sf_real *y, size_t n);

/**
 * The rigid body's block, the exact ZOH of x'' = u / mass: A = [1 ts; 0 1],
 * b = [ts^2 / (2 mass); ts / mass], c = [1 0]; states position [m] and velocity [m/s].
 * @param block  written on success
 * @param mass   [kg], finite > 0
 * @param ts     sample time [s], finite > 0
 * @return SF_OK; SF_E_ARG (null block); SF_E_LIMITS (mass or ts not finite > 0);
 *         SF_E_NUMERIC (a coefficient overflows, e.g. ts / mass). *block unchanged on error.
 *         O(1).
 */
sf_status sf_plant_rigid_block(sf_plant_block *block, sf_real mass, sf_real ts);

/**
 * A flexible mode's block, the exact ZOH of x'' + 2 damping omega x' + omega^2 x = g u with
 * g = gain_per_mass (k / m): A_d = expm(A ts), b_d = int_0^ts expm(A t) dt b, states
 * x [m] and x' [m/s], c = [1 0]; the static gain is g / omega^2 [m/N]. Closed form, with
 * sigma = damping omega, omega_d = omega sqrt(1 - damping^2), e = exp(-sigma ts):
 *
 *     a11 = e (cos(omega_d ts) + sigma sin(omega_d ts) / omega_d)    a12 = e sin(omega_d ts) / omega_d
 *     a21 = -omega^2 a12                                             a22 = e (cos - sigma sin / omega_d)
 *     b1  = g (1 - a11) / omega^2                                    b2  = g a12
 *
 * evaluated without cancellation (1 - a11 as a sum of positive terms, series for small
 * arguments, sin(x)/x for omega_d -> 0): every entry is accurate to a few ulp of its own
 * size for omega ts -> 0 and damping -> 1 (more only where the entry itself is
 * ill-conditioned in omega ts, as sin(omega_d ts) near pi); a11 and a22 to an ulp of 1
 * where they cross zero. Over omega ts in [1e-8, 3] and damping in [0, 0.999] it agrees
 * with scipy.linalg.expm of the augmented matrix [[A ts, b ts], [0, 0]] to 2.5e-14 per
 * entry, relative to max(|entry|, 0.01 of its natural size: 1, ts, omega^2 ts, |g| ts^2/2,
 * |g| ts); the C tests hold it to 1e-13 (vectors/mode_zoh.txt). Computed in double
 * whatever sf_real is.
 * @param block          written on success
 * @param omega          undamped natural frequency [rad/s], finite > 0
 * @param damping        relative damping [-], 0 <= damping < 1 (underdamped)
 * @param gain_per_mass  modal gain over the mass, k / m [1/kg], finite, any sign
 * @param ts             sample time [s], finite > 0
 * @return SF_OK; SF_E_ARG (null block); SF_E_LIMITS (omega or ts not finite > 0, damping
 *         outside [0, 1) or NaN); SF_E_NUMERIC (gain_per_mass not finite, or a coefficient
 *         overflows). *block unchanged on error.
 *         O(1): at most three exp/expm1, four sin/cos, a sqrt and about 60 multiply-adds;
 *         set-up code, not per sample.
 */
sf_status sf_plant_mode_block(sf_plant_block *block, sf_real omega, sf_real damping,
                              sf_real gain_per_mass, sf_real ts);

#ifdef __cplusplus
}
#endif
#endif
