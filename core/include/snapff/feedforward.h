/**
 * @file feedforward.h
 * @brief The discrete jerk-derivative ("snap") feedforward of the paper's Fig. 8.
 *
 * Acceleration setpoint a[k] in [m/s^2]; out come
 *   - the position reference: block I, the ZOH double integrator
 *     I(z) = ts^2 (z + 1) / (2 (z - 1)^2), exactly how a rigid body moves under m a[k] held
 *     over each sample (and its velocity, for friction feedforward);
 *   - the force  f = K_acc a + K_djerk s  with s the snap estimate.
 *
 * Snap source:
 *   SF_FF_DIFFERENCE: s[k] = (a[k] - 2 a[k-1] + a[k-2]) / ts^2, two causal backward
 *     differences; they cost one sample, so the position and acceleration paths are
 *     delayed by one sample to match (Fig. 8's delay operators).
 *   SF_FF_EXACT: s[k] is given (the planner's closed-form snap, constant over each sample);
 *     no delay is needed.
 *
 * Measurement delay d: the measured position lags by d samples, so the position reference
 * is delayed by d more samples than the force: the feedforward is advanced by d samples
 * relative to the measurement.
 *
 * The other terms: f = viscous v + coulomb sgn(v) + mass a + jerk_gain j + snap_gain s + offset,
 * every term at the same (delayed) sample as the acceleration term: v the reference
 * velocity of block I at that sample, j the jerk. A term whose gain is 0 is not computed, so
 * the paper's two-term filter (mass and snap_gain only) is what it always was, bit for bit.
 *   - jerk, SF_FF_DIFFERENCE: j = (a[k] - a[k-2]) / (2 ts), the central difference about
 *     k - 1, the sample of the delayed acceleration and of the snap's second difference;
 *     SF_FF_EXACT: j is given with each sample (sf_ff_step_jerk; sf_ff_step passes NaN, so a
 *     nonzero jerk gain with sf_ff_step gives a NaN force rather than a silently wrong one).
 *   - sgn(v): the sign (0 at v = 0) when coulomb_velocity is 0; otherwise the saturation
 *     v / coulomb_velocity clipped to [-1, 1], which removes the force's jump where the
 *     reference velocity changes sign (a reversal) at the price of less Coulomb force below
 *     coulomb_velocity. At rest before and after a move v is exactly 0 (block I is exact),
 *     so the Coulomb term is exactly 0 there either way.
 *   - offset: a constant force [N] (gravity on a vertical axis, a cable's pull), at rest too.
 *
 * Block I is exact, so it does not drift. Each a[k] is taken as a whole number of
 * q = 2^-70 m/s^2 (exact for |a| >= 2^-18 m/s^2 in double, 2^-47 in float; smaller values
 * are truncated towards zero, by less than q = 8.5e-22 m/s^2, which moves the position of a
 * move lasting T seconds by less than 2^-71 T^2 m, 1.7e-17 m for T = 200 s), and the
 * velocity and position are kept as exact integers: V = sum of a / q (128 bits) and
 * P = 2 p / (ts^2 q) (192 bits), updated P += V[k] + V[k+1], V += a[k] / q, which is I(z)
 * without rounding. Only the outputs are rounded: p = P ts^2 2^-71 and v = V ts 2^-70, to a
 * few ulp. So the reference ends on the position the held accelerations reach, however
 * long the move; and integer addition being associative, accelerations that sum to zero
 * leave the velocity exactly zero, and such a move followed by the same move negated leaves the
 * position exactly where it started, bit for bit. The state holds |a| < SF_FF_ACC_MAX = 2^55
 * m/s^2, |v| < 2^57 ts m/s and |p| < 2^120 ts^2 m (at ts = 1e-8: 1.4e9 m/s, 1.3e20 m).
 * Cost: about 60 integer operations and 9 int/float conversions per sample.
 *
 * Non-finite inputs: the sample functions check nothing. An acceleration that is NaN,
 * infinite or of magnitude >= SF_FF_ACC_MAX poisons block I until sf_ff_reset: every
 * position and velocity it reaches is NaN (and so the force, when viscous > 0). A
 * non-finite acceleration also makes the force non-finite while the acceleration term and
 * the differences hold it (one sample with SF_FF_EXACT, three with SF_FF_DIFFERENCE); a
 * non-finite snap (SF_FF_EXACT), the force of its own sample.
 */
#ifndef SNAPFF_FEEDFORWARD_H
#define SNAPFF_FEEDFORWARD_H

#include <stddef.h>
#include <stdint.h>
#include "snapff/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Longest measurement delay [samples] + 1 + 1; a power of two. */
#ifndef SF_FF_DELAY_LINE
#define SF_FF_DELAY_LINE 64
#endif

/** Range of the sample time [s] that sf_ff_init accepts: 1/ts^2 and block I's output units
 *  (ts^2 2^-71 .. ts^2 2^57) are finite and normal, in float as in double. */
#define SF_FF_TS_MIN 1e-8
#define SF_FF_TS_MAX 1e3

/** Accelerations [m/s^2] of this magnitude or more (2^55) poison block I (see above). */
#define SF_FF_ACC_MAX 36028797018963968.0

typedef enum sf_ff_snap_source {
    SF_FF_DIFFERENCE = 0, /**< snap from two backward differences of a (Fig. 8) */
    SF_FF_EXACT = 1       /**< snap given with each sample (from the planner) */
} sf_ff_snap_source;

/** Configuration: gains and timing. */
typedef struct sf_ff_config {
    sf_real mass;                 /**< K_acc = m_t [kg], finite >= 0 */
    sf_real snap_gain;            /**< K_djerk = delta [kg s^2], finite, any sign */
    sf_real ts;                   /**< sample time [s], SF_FF_TS_MIN .. SF_FF_TS_MAX */
    sf_ff_snap_source snap_source; /**< SF_FF_DIFFERENCE or SF_FF_EXACT */
    unsigned measurement_delay;   /**< [samples], 0 .. SF_FF_DELAY_LINE - 2 */
    sf_real viscous;              /**< velocity gain c_v [N s/m], finite, any sign */
    sf_real coulomb;              /**< Coulomb gain c_c [N], finite, any sign */
    sf_real jerk_gain;            /**< jerk gain c_j [kg s], finite, any sign */
    sf_real offset;               /**< constant force c_0 [N], finite, any sign */
    sf_real coulomb_velocity;     /**< smoothing velocity of sgn(v) [m/s], finite >= 0; 0: the sign */
} sf_ff_config;

/** The filter with its state. Caller-owned; set up with sf_ff_init. */
typedef struct sf_ff {
    sf_ff_config cfg;
    unsigned lag;                 /**< samples by which position and acceleration are delayed */
    sf_real inv_ts2;              /**< 1 / ts^2 */
    sf_real inv_2ts;              /**< 1 / (2 ts) */
    sf_real inv_cv;               /**< 1 / coulomb_velocity (0 when it is 0) */
    sf_real p_unit[5];            /**< ts^2 2^(32 i - 71) [m]: the units of P's half-words */
    sf_real v_unit[3];            /**< ts 2^(32 i - 70) [m/s]: the units of V's half-words */
    sf_real a1, a2;               /**< a[k-1], a[k-2] */
    uint64_t v[2];                /**< block I velocity at sample k: sum of a / q, 128-bit two's
                                       complement, least significant word first */
    uint64_t p[3];                /**< block I position at sample k, 2 p / (ts^2 q): 192 bits */
    sf_real poison;               /**< 0, or NaN after an input block I cannot hold */
    sf_real line_p[SF_FF_DELAY_LINE], line_v[SF_FF_DELAY_LINE];
    unsigned head;
} sf_ff;

/** One sample's outputs. */
typedef struct sf_ff_out {
    sf_real force;                /**< feedforward force [N] */
    sf_real position;             /**< position reference [m], delayed to match */
    sf_real velocity;             /**< reference velocity of the force's sample [m/s] */
} sf_ff_out;

/**
 * Check and copy the configuration; start at rest.
 * @return SF_OK; SF_E_ARG (null, unknown snap source, delay too long); SF_E_LIMITS (ts NaN
 *         or outside SF_FF_TS_MIN .. SF_FF_TS_MAX, or a constant derived from it not finite
 *         and normal; mass not finite >= 0; coulomb_velocity not finite >= 0, or so small
 *         that its inverse is not finite); SF_E_NUMERIC (snap_gain, viscous, coulomb,
 *         jerk_gain or offset not finite). *ff unchanged on error. O(SF_FF_DELAY_LINE).
 */
sf_status sf_ff_init(sf_ff *ff, const sf_ff_config *cfg);

/**
 * Change the gains of a running filter, its state kept (a tuned m or delta applied while it
 * runs): cfg is checked as sf_ff_init checks it, and its ts, snap_source and
 * measurement_delay must be the filter's own. The force of the next sample uses the new
 * gains; the position reference does not depend on them.
 * @return SF_OK; sf_ff_init's errors; SF_E_ARG also for another ts, snap source or delay.
 *         *ff unchanged on error. O(1).
 */
sf_status sf_ff_set_gains(sf_ff *ff, const sf_ff_config *cfg);

/** Back to rest. O(SF_FF_DELAY_LINE). */
void sf_ff_reset(sf_ff *ff);

/** One sample: acceleration setpoint [m/s^2] and, for SF_FF_EXACT, the jerk [m/s^3] and
 *  snap [m/s^4] of the same sample (ignored otherwise). O(1), no checks: a non-finite input
 *  poisons the state (see above). */
void sf_ff_step_jerk(sf_ff *ff, sf_real acc, sf_real jerk, sf_real snap, sf_ff_out *out);

/** sf_ff_step_jerk without a jerk (NaN: see the jerk term above). */
void sf_ff_step(sf_ff *ff, sf_real acc, sf_real snap, sf_ff_out *out);

/** A block of n samples: inputs acc [m/s^2] and snap [m/s^4] (may be NULL: zero), outputs
 *  force [N], position [m], velocity [m/s] (any may be NULL). Equals n calls of sf_ff_step:
 *  O(n), no checks. */
void sf_ff_process(sf_ff *ff, const sf_real *acc, const sf_real *snap, sf_real *force,
                   sf_real *position, sf_real *velocity, size_t n);

/** sf_ff_process with the jerk [m/s^3] (may be NULL: NaN, as sf_ff_step) for SF_FF_EXACT:
 *  equals n calls of sf_ff_step_jerk. */
void sf_ff_process_jerk(sf_ff *ff, const sf_real *acc, const sf_real *jerk, const sf_real *snap,
                        sf_real *force, sf_real *position, sf_real *velocity, size_t n);

#ifdef __cplusplus
}
#endif
#endif
