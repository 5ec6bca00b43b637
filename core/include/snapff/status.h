/**
 * @file status.h
 * @brief Status codes shared by every snapff core object, and the real type.
 *
 * Convention (as in Ruckig): 0 means ok / still working, 1 means finished,
 * negative values are errors grouped by cause, the same cause giving the same code in
 * every function:
 *
 *   SF_E_ARG      a null pointer, a count or size out of range (blocks, sections), a delay
 *                 longer than its delay line, an unknown enum value, or a result too large
 *                 to represent (a move of more than SF_PLAN_MAX_SAMPLES = 2^52 samples);
 *   SF_E_LIMITS   a physical quantity out of its range, NaN and infinities included: sample
 *                 time, motion bounds, distance, mass, friction, encoder quantum, force
 *                 limit, a mode's frequency or damping; also a sample time and bounds whose
 *                 move double cannot represent (a peak derivative that under/overflows);
 *   SF_E_NUMERIC  a non-finite coefficient, and nothing else: of a plant block (given, or
 *                 computed by sf_plant_rigid_block / sf_plant_mode_block), of a filter
 *                 section, the snap gain, a mode's gain;
 *   SF_E_STATE    a start state (sf_plan_from, sf_plan_stop) from which the bounds cannot
 *                 be kept: whatever the top derivative does, a bound will be passed.
 *
 * A call that returns an error leaves the object it was given exactly as it was. Which
 * code a call with several faults returns is not specified.
 */
#ifndef SNAPFF_STATUS_H
#define SNAPFF_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

/** The longest measurement delay [samples] every part of the core holds: the loop's delay
 *  line (SF_LOOP_DELAY_LINE - 1) and the Fig. 8 filter's (SF_FF_DELAY_LINE - 2, its lag
 *  takes one more) both hold it. One meaning of "delay" for the C, Python and TOML sides:
 *  the samples by which the measurement lags. */
#define SF_MAX_DELAY 62

/** Floating-point type of the core. Define SF_SINGLE_PRECISION for float (FPU-only MCUs). */
#ifdef SF_SINGLE_PRECISION
typedef float sf_real;
#else
typedef double sf_real;
#endif

/** Result of a core call. */
typedef enum sf_status {
    SF_OK = 0,            /**< done, or still working (streaming objects) */
    SF_FINISHED = 1,      /**< a streaming object has produced its last sample */
    SF_E_ARG = -1,        /**< null pointer, size, count or enum out of range */
    SF_E_LIMITS = -2,     /**< a physical quantity out of its range, or NaN / infinite */
    SF_E_NUMERIC = -3,    /**< a coefficient is NaN or infinite */
    SF_E_STATE = -4       /**< a start state from which the bounds cannot be kept */
} sf_status;

/** Human-readable text of a status code; never NULL. O(1). */
const char *sf_status_str(sf_status status);

/** The code's name, as in this header ("SF_E_ARG", ...; "SF_UNKNOWN" for another value). O(1). */
const char *sf_status_name(sf_status status);

#ifdef __cplusplus
}
#endif
#endif
