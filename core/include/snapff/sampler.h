/**
 * @file sampler.h
 * @brief Streaming state of a plan, one sample per controller cycle.
 *
 * Every sample is the closed-form polynomial of its phase at (k - phase start) ts, so there
 * is no accumulation and no drift however long it runs. O(1) per sample.
 */
#ifndef SNAPFF_SAMPLER_H
#define SNAPFF_SAMPLER_H

#include <stddef.h>
#include <stdint.h>
#include "snapff/plan.h"

#ifdef __cplusplus
extern "C" {
#endif

/** A cursor over a plan. The plan must outlive the sampler. */
typedef struct sf_sampler {
    const sf_plan *plan;
    int64_t k;          /**< next sample index (may start negative: rest before the move);
                             stays at INT64_MAX once there (rest at the target) */
    int phase;          /**< phase holding k (-1 before, n_phases after) */
} sf_sampler;

/**
 * Start at sample `start` (negative: that many rest samples before the move); any start
 * from INT64_MIN to INT64_MAX.
 * @return SF_OK, or SF_E_ARG for a null pointer. *sampler unchanged on error.
 */
sf_status sf_sampler_init(sf_sampler *sampler, const sf_plan *plan, int64_t start);

/**
 * The plan state of the current sample, then advance. O(1) (the cursor moves forward over
 * at most SF_PLAN_MAX_PHASES phases), no checks.
 * @return SF_OK while the move is on (or before it), SF_FINISHED from the first sample at
 *         standstill on (the state stays at rest at the target).
 */
sf_status sf_sampler_step(sf_sampler *sampler, sf_plan_state *out);

/** The state of the sample the next sf_sampler_step returns, without advancing: the start
 *  for a plan that continues from it (sf_plan_from, sf_plan_stop). O(1), no checks. */
void sf_sampler_state(const sf_sampler *sampler, sf_plan_start *out);

/**
 * Switch a running sampler to `plan`, a plan from the state sf_sampler_state gives (made by
 * sf_plan_from or sf_plan_stop from it): the next sample is the new plan's first, so
 * position, velocity, acceleration and jerk continue. The old plan may be freed after the
 * call; the new one must outlive the sampler. O(1).
 * The sampler's sample index starts again at 0 with the new plan. Planning is not real-time
 * (sf_plan_from): plan from the running plan's state at a sample at least the planner's
 * worst time ahead (sf_plan_eval at that sample), outside the cycle, into a second sf_plan,
 * and switch in the cycle whose next sample it is (examples/c/retarget.c).
 * @return SF_OK; SF_E_ARG for a null pointer, a plan of a lower order than the running one
 *         (its top derivative would jump) or of another sample time (ts: the same value,
 *         exactly), or a plan that does not start at the sampler's
 *         state (to SF_PLAN_TOLERANCE of each quantity's scale). *sampler unchanged on
 *         error.
 */
sf_status sf_sampler_retarget(sf_sampler *sampler, const sf_plan *plan);

/** n samples into arrays (any may be NULL): position [m], velocity [m/s], acceleration
 *  [m/s^2], jerk [m/s^3], snap [m/s^4]. Equals n calls of sf_sampler_step: O(n), no checks. */
void sf_sampler_process(sf_sampler *sampler, sf_real *position, sf_real *velocity,
                        sf_real *acceleration, sf_real *jerk, sf_real *snap, size_t n);

#ifdef __cplusplus
}
#endif
#endif
