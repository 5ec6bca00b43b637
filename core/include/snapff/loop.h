/**
 * @file loop.h
 * @brief Closed-loop servo simulation of the paper's Fig. 1, sample by sample.
 *
 * Per sample k (all at the sample time of the discretised plant):
 *
 *     y[k]   plant output                                   [m]
 *     m[k]   = Q(y[k] + n[k])      measurement: noise, then encoder quantisation
 *     e_m[k] = r[k] - m[k - d]     error the controller sees (d samples of delay)
 *     u[k]   = sat(C(q) e_m[k] + f[k])   force, held over the sample (ZOH)   [N]
 *     e[k]   = r[k] - y[k]         true servo error                          [m]
 *     e_o[k] = r[k] - (P f)[k]     open-loop error of the feedforward alone (eq. 4)
 *
 * with Q(v) = q floor(v/q + 1/2) for a quantum q > 0 and sat() a symmetric
 * force limit. The plant must be strictly proper (it is: a ZOH discretisation),
 * so there is no algebraic loop even with d = 0.
 */
#ifndef SNAPFF_LOOP_H
#define SNAPFF_LOOP_H

#include <stddef.h>
#include "snapff/status.h"
#include "snapff/filter.h"
#include "snapff/plant.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Delay line length (a power of two); the largest delay is SF_LOOP_DELAY_LINE - 1 samples. */
#ifndef SF_LOOP_DELAY_LINE
#define SF_LOOP_DELAY_LINE 64
#endif

/** Lanes the batch kernel advances together, one per element of a hardware vector of
 *  doubles (wider than the registers spills; AVX-512 measured slower than 4 lanes). */
#ifndef SF_LOOP_LANES
#if defined(__AVX__)
#define SF_LOOP_LANES 4
#else
#define SF_LOOP_LANES 2
#endif
#endif

/** Friction of the machine, a force against the plant's own velocity v at the plant input,
 *  held over each sample with the actuator's force (the plant is driven by u - F):
 *
 *      F = F_c + viscous v,   F_c of level  L(v) = coulomb + (stribeck - coulomb) exp(-(v / stribeck_velocity)^2)
 *
 *  v is the velocity of the rigid body (the first block, when it is one: the velocity of the
 *  axis's centre of mass), else the sum of the blocks' second states, the velocity of plants
 *  made of sf_plant_rigid_block / sf_plant_mode_block blocks (their states are position and
 *  velocity): sf_loop_init refuses friction on a plant whose blocks' outputs are not c = [1 0].
 *  (Holding the measured output's velocity, modes included, at rest would invert the flexible
 *  dynamics: its sampling zero near z = -1 makes a force that alternates every sample.)
 *
 *  The Coulomb part is the discrete-time stick-slip law (the set-valued sign solved for the
 *  next sample, as in Kikuuwe et al., "Coulomb friction in discrete time", 2005): w, the
 *  velocity the plant would have at the next sample under u - viscous v, is computed from the
 *  blocks that give v (w = sum (a21 x1 + a22 x2) + B (u - viscous v), B = sum b2); if |w| <= B L(0) (L(0) =
 *  stribeck when given, else coulomb) the friction holds the plant: F_c = w / B, its velocity
 *  at the next sample is exactly 0 (stiction); otherwise it slides, F_c = sgn(w) L(v). A plain
 *  sgn(v) held over a sample would reverse a small velocity every sample (a limit cycle of
 *  about L ts^2 / m, tens of nm on a 10 kg axis at 4 kHz, driven by nothing but sensor noise);
 *  this law leaves a plant at rest at rest while |u| < L(0). All zero (the default of a zeroed
 *  config): no friction, and the loop runs exactly as without this struct. */
typedef struct sf_friction {
    sf_real coulomb;              /**< Coulomb level [N], finite >= 0 */
    sf_real viscous;              /**< viscous coefficient [N s/m], finite >= 0 */
    sf_real stribeck;             /**< the breakaway level at v -> 0 [N], finite >= 0; 0 = none */
    sf_real stribeck_velocity;    /**< the Stribeck velocity [m/s], finite > 0 when stribeck > 0 */
} sf_friction;

/** Everything that defines one loop. */
typedef struct sf_loop_config {
    sf_plant_config plant;        /**< discrete modal plant, force [N] -> position [m] */
    sf_sos_config controller;     /**< feedback C(z), error [m] -> force [N] */
    unsigned delay;               /**< measurement delay [samples], 0 .. SF_LOOP_DELAY_LINE-1 */
    sf_real quantization;              /**< encoder resolution [m], finite >= 0; 0 = no quantisation */
    sf_real force_limit;          /**< actuator saturation [N], > 0; +inf = none */
    sf_friction friction;         /**< the machine's friction (zero: none) */
} sf_loop_config;

/** One loop with its state. Caller-owned; set up with sf_loop_init. */
typedef struct sf_loop {
    sf_plant plant;               /**< closed-loop plant (coefficients and state) */
    sf_real ox1[SF_PLANT_MAX_BLOCKS];  /**< state of the same plant driven by f alone */
    sf_real ox2[SF_PLANT_MAX_BLOCKS];
    sf_real oy;                   /**< its output, P f [m] (less the rigid body's, below) */
    /** The open-loop error of the rigid body, when the plant's first block is one as
     *  sf_plant_rigid_block makes it (A = [1 a12; 0 1], c = [1 0]): computed from the
     *  second difference of r, not as r minus a position, so that it does not drift on long
     *  moves (ox1[0], ox2[0] stay zero and oy is the modes' output then). State e[k-1],
     *  e[k-2], r[k-1], r[k-1] - r[k-2], f[k-1], f[k-2]; coefficients b1, a12 b2 - b1. */
    sf_real re[4], ru[2], rc[2];
    int rigid;                    /**< the first block is a rigid body */
    int started;                  /**< a sample has run since sf_loop_reset */
    sf_sos controller;
    sf_real line[SF_LOOP_DELAY_LINE];
    unsigned head;
    unsigned delay;
    sf_real quantization;
    sf_real force_limit;
    sf_friction friction;
    int has_friction;             /**< any friction term nonzero */
    size_t friction_blocks;       /**< the blocks whose velocity the friction feels: 1 (the rigid body) or all */
    sf_real friction_b2;          /**< B = sum of their b2 [m/(N s)]: velocity per force over a sample */
} sf_loop;

/** What one sample produced. */
typedef struct sf_loop_out {
    sf_real error;                /**< r - y [m] */
    sf_real measured_error;       /**< r - m[k-d], what the controller saw [m] */
    sf_real control;              /**< u [N], the actuator's force (friction not subtracted) */
    sf_real output;               /**< y [m] */
    sf_real open_loop_error;      /**< r - P f [m] */
} sf_loop_out;

/** Output arrays of a block run; any may be NULL when not wanted. Length n each.
 *  With open_loop_error NULL the open-loop plant is not run at all (cheaper). */
typedef struct sf_loop_signals {
    sf_real *error;
    sf_real *measured_error;
    sf_real *control;
    sf_real *output;
    sf_real *open_loop_error;
} sf_loop_signals;

/**
 * Check the configuration and start at rest.
 * @return SF_OK; SF_E_ARG (null, block or section count, delay too long, friction on a plant
 *         whose blocks are not c = [1 0]); SF_E_LIMITS (quantization not finite >= 0,
 *         force_limit not > 0 or NaN, a friction term not finite >= 0, a Stribeck level without
 *         its velocity finite > 0); SF_E_NUMERIC (a non-finite
 *         plant or controller coefficient, the plant's derived c A and c b included: see
 *         sf_plant_init). On error *loop is unchanged.
 *         O(blocks + sections + SF_LOOP_DELAY_LINE).
 */
sf_status sf_loop_init(sf_loop *loop, const sf_loop_config *cfg);

/** Back to rest: plant, controller and delay line zeroed. O(capacities). */
void sf_loop_reset(sf_loop *loop);

/** One sample: reference r [m], feedforward force f [N], sensor noise [m]. O(blocks + sections).
 *  Once every SF_LOOP_DELAY_LINE samples (when the delay line's head wraps) every plant and
 *  controller state below the smallest normal number is set to +0, in steps, blocks and the
 *  batch alike: a loop left at rest comes back to exactly zero, not to a limit cycle among
 *  the subnormals. */
void sf_loop_step(sf_loop *loop, sf_real r, sf_real f, sf_real noise, sf_loop_out *out);

/**
 * A block of n samples: inputs r [m], f [N] and noise [m] (may be NULL: none), outputs into
 * the arrays of *out. Bit-identical to n calls of sf_loop_step. O(n (blocks + sections)),
 * no checks.
 */
void sf_loop_process(sf_loop *loop, const sf_real *r, const sf_real *f, const sf_real *noise,
                     const sf_loop_signals *out, size_t n);

/**
 * Many independent loops from rest, each with its own configuration and signals:
 * lane i reads r[i*n .. i*n+n-1] (same for f and noise; noise may be NULL) and writes its
 * outputs at the same offsets. Lanes run SF_LOOP_LANES at a time, vectorised across lanes,
 * each vector holding lanes of one padded block count (n_blocks rounded up to 4) and one
 * section count (a batch of mixed counts fills fewer vectors fully); each lane's result is
 * bit-identical to sf_loop_process on that lane alone, infinities and signed zeros included
 * (a NaN may come out as a NaN of another sign or payload). Lanes with friction run one by
 * one through sf_loop_process (the same results by construction).
 * O(n_lanes n (blocks + sections)), plus one sf_loop_init per lane.
 * @return SF_OK; SF_E_ARG for a null cfg, r, f or out; or the first error of sf_loop_init
 *         over the configurations. On error nothing is run and nothing written.
 */
sf_status sf_loop_batch(const sf_loop_config *cfg, size_t n_lanes, const sf_real *r,
                        const sf_real *f, const sf_real *noise, const sf_loop_signals *out,
                        size_t n);

#ifdef __cplusplus
}
#endif
#endif
