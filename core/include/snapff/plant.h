/**
 * @file plant.h
 * @brief Discrete plant kept modal: a sum of decoupled 2x2 blocks.
 *
 * Each block is x+ = A x + b u, y_i = c x (no feedthrough); the plant output is
 * the sum of the block outputs. The rigid body is one block
 * (A = [1 Ts; 0 1], b = [Ts^2/2m; Ts/m], c = [1 0], exact ZOH), every flexible
 * mode another (its exact ZOH discretisation). Real poles are paired into a
 * diagonal block. Keeping the blocks apart is what keeps a 500 nm flexible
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

/** One decoupled block: A = [a11 a12; a21 a22], input vector b [m/N per sample], output row c. */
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
 *         SF_E_NUMERIC for a non-finite coefficient. On error *plant is unchanged.
 *         O(SF_PLANT_MAX_BLOCKS).
 */
sf_status sf_plant_init(sf_plant *plant, const sf_plant_config *cfg);

/** Back to rest. */
void sf_plant_reset(sf_plant *plant);

/** Output at the current sample [m]. */
sf_real sf_plant_output(const sf_plant *plant);

/** Advance one sample with force u [N] held over it (ZOH). O(n_blocks), no checks. */
void sf_plant_step(sf_plant *plant, sf_real u);

/** Open-loop block: y[k] = output at sample k, then step with u[k]. */
void sf_plant_process(sf_plant *plant, const sf_real *u, sf_real *y, size_t n);

#ifdef __cplusplus
}
#endif
#endif
