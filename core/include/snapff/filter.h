/**
 * @file filter.h
 * @brief Cascade of second-order sections (biquads), transposed direct form II.
 *
 * A section computes y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x,
 * the row layout of scipy.signal's sos arrays with a0 = 1 dropped.
 * Used for the feedback controller (PD + lead + low-pass) of the closed loop.
 */
#ifndef SNAPFF_FILTER_H
#define SNAPFF_FILTER_H

#include <stddef.h>
#include "snapff/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Capacity of a cascade; override at compile time if needed. */
#ifndef SF_SOS_MAX_SECTIONS
#define SF_SOS_MAX_SECTIONS 8
#endif

/** One section: numerator b0 b1 b2, denominator 1 a1 a2 (dimensionless z-domain coefficients). */
typedef struct sf_sos_section {
    sf_real b0, b1, b2, a1, a2;
} sf_sos_section;

/** Coefficients of a cascade; the overall gain is folded into the sections. */
typedef struct sf_sos_config {
    size_t n_sections;                         /**< 1 .. SF_SOS_MAX_SECTIONS */
    sf_sos_section section[SF_SOS_MAX_SECTIONS];
} sf_sos_config;

/** A cascade with its state. Caller-owned; set up with sf_sos_init. */
typedef struct sf_sos {
    sf_sos_config cfg;
    sf_real z1[SF_SOS_MAX_SECTIONS];
    sf_real z2[SF_SOS_MAX_SECTIONS];
} sf_sos;

/**
 * Check and copy the coefficients, zero the state.
 * @return SF_OK; SF_E_ARG for a null pointer or n_sections outside 1..SF_SOS_MAX_SECTIONS;
 *         SF_E_NUMERIC for a non-finite coefficient. On error *sos is unchanged.
 *         O(SF_SOS_MAX_SECTIONS).
 */
sf_status sf_sos_init(sf_sos *sos, const sf_sos_config *cfg);

/** Zero the state (the filter at rest). O(SF_SOS_MAX_SECTIONS). */
void sf_sos_reset(sf_sos *sos);

/** Filter one sample: input x and output in the units of the caller's design (in the
 *  loop: error [m] in, force [N] out). O(n_sections), no checks. */
sf_real sf_sos_step(sf_sos *sos, sf_real x);

/** Filter a block: y[k] = step(x[k]). x and y may be the same array. O(n n_sections), no
 *  checks. */
void sf_sos_process(sf_sos *sos, const sf_real *x, sf_real *y, size_t n);

#ifdef __cplusplus
}
#endif
#endif
