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
 * Friction: f += viscous * v_ref + coulomb * sign(v_ref), at the reference velocity of
 * the same (delayed) sample as the acceleration term.
 */
#ifndef SNAPFF_FEEDFORWARD_H
#define SNAPFF_FEEDFORWARD_H

#include <stddef.h>
#include "snapff/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Longest measurement delay [samples] + 1 + 1; a power of two. */
#ifndef SF_FF_DELAY_LINE
#define SF_FF_DELAY_LINE 64
#endif

typedef enum sf_ff_snap_source {
    SF_FF_DIFFERENCE = 0, /**< snap from two backward differences of a (Fig. 8) */
    SF_FF_EXACT = 1       /**< snap given with each sample (from the planner) */
} sf_ff_snap_source;

/** Configuration: gains and timing. */
typedef struct sf_ff_config {
    sf_real mass;                 /**< K_acc = m_t [kg], finite >= 0 */
    sf_real snap_gain;            /**< K_djerk = delta [kg s^2], finite, any sign */
    sf_real ts;                   /**< sample time [s], finite > 0 */
    sf_ff_snap_source snap_source; /**< SF_FF_DIFFERENCE or SF_FF_EXACT */
    unsigned measurement_delay;   /**< [samples], 0 .. SF_FF_DELAY_LINE - 2 */
    sf_real viscous;              /**< viscous friction [N s/m], finite >= 0 */
    sf_real coulomb;              /**< Coulomb friction [N], finite >= 0 */
} sf_ff_config;

/** The filter with its state. Caller-owned; set up with sf_ff_init. */
typedef struct sf_ff {
    sf_ff_config cfg;
    unsigned lag;                 /**< samples by which position and acceleration are delayed */
    sf_real inv_ts2;              /**< 1 / ts^2 */
    sf_real a1, a2;               /**< a[k-1], a[k-2] */
    sf_real p, v;                 /**< block I state: position and velocity at sample k */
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
 * @return SF_OK; SF_E_ARG (null, unknown snap source, delay too long); SF_E_LIMITS (ts not
 *         finite > 0; mass, viscous or coulomb not finite >= 0); SF_E_NUMERIC (snap_gain not
 *         finite). *ff unchanged on error. O(SF_FF_DELAY_LINE).
 */
sf_status sf_ff_init(sf_ff *ff, const sf_ff_config *cfg);

/** Back to rest. O(SF_FF_DELAY_LINE). */
void sf_ff_reset(sf_ff *ff);

/** One sample: acceleration setpoint [m/s^2] and, for SF_FF_EXACT, the snap [m/s^4]
 *  (ignored otherwise). O(1), no checks. */
void sf_ff_step(sf_ff *ff, sf_real acc, sf_real snap, sf_ff_out *out);

/** A block of n samples: inputs acc [m/s^2] and snap [m/s^4] (may be NULL: zero), outputs
 *  force [N], position [m], velocity [m/s] (any may be NULL). Equals n calls of sf_ff_step:
 *  O(n), no checks. */
void sf_ff_process(sf_ff *ff, const sf_real *acc, const sf_real *snap, sf_real *force,
                   sf_real *position, sf_real *velocity, size_t n);

#ifdef __cplusplus
}
#endif
#endif
