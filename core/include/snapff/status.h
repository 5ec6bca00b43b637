/**
 * @file status.h
 * @brief Status codes shared by every snapff core object, and the real type.
 *
 * Convention (as in Ruckig): 0 means ok / still working, 1 means finished,
 * negative values are errors grouped by cause. A call that returns an error
 * leaves the object it was given exactly as it was.
 */
#ifndef SNAPFF_STATUS_H
#define SNAPFF_STATUS_H

#ifdef __cplusplus
extern "C" {
#endif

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
    SF_E_ARG = -1,        /**< null pointer, size out of range or capacity exceeded */
    SF_E_LIMITS = -2,     /**< a physical bound is non-positive or not finite */
    SF_E_NUMERIC = -3     /**< a coefficient is NaN or infinite */
} sf_status;

/** Human-readable text of a status code; never NULL. */
const char *sf_status_str(sf_status status);

#ifdef __cplusplus
}
#endif
#endif
