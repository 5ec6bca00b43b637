/**
 * @file plan.h
 * @brief Time-optimal rest-to-rest point-to-point moves on the sample grid.
 *
 * The symmetric profile of order 2, 3 or 4: the highest derivative (acceleration, jerk or
 * snap) is piecewise constant at +-A, every phase lasts a whole number of samples, no bound
 * is exceeded and the move ends exactly at `distance`. Among all such profiles, the plan
 * has the fewest samples (grid-optimal, not a rounded continuous solution).
 *
 * Phase lengths in samples. 4th order (15 phases): snap nd, jerk nj, acceleration na,
 * velocity nv, as  +d -  -d | a | -d - +d | v | -d - +d | -a | +d - -d  (snap signs; "-" = 0).
 * 3rd order (7 phases): jerk nj, acceleration na, velocity nv. 2nd order (3 phases).
 *
 * With q1 = nd, q2 = q1 + nj, q3 = q1 + q2 + na, q4 = q1 + q2 + q3 + nv (4th order) the move
 * takes q1 + q2 + q3 + q4 samples and, with h the sample time,
 *   peak velocity = x / (q4 h),   peak acceleration = x / (q3 q4 h^2),
 *   peak jerk = x / (q2 q3 q4 h^3),   snap = x / (q1 q2 q3 q4 h^4);
 * the search minimises the sum under these products (see plan.c). Lower orders drop q1
 * (and q2). Bounds hold to a relative 1e-12 (the rounding tolerance of decimal inputs).
 *
 * Range of the optimality claim: every move the planner accepts, up to SF_PLAN_MAX_SAMPLES
 * (2^52) samples. The search decides with conditions on exact integers (the levels, their
 * sums) and products of at most 7 roundings, with a slack of 1e-15 on the conditions that
 * choose candidates; so a shorter move could be missed only if it met a bound to within
 * ~1e-15 relative of the tolerance (a tie at the rounding of the inputs themselves).
 * Checked beyond brute force in exact rational arithmetic (tests/test_setpoint.py:
 * feasibility, and no shorter move among neighbours and along the directions where many
 * phase sets are nearly as short) from 1e6 to 1e15 samples. The previous search was not
 * optimal there when a ratio of bounds passed ~1e12 (scan limits rounded with the
 * tolerance, walks pruned on relaxations): 8 samples too many at 8.5e5, 2e9 at 7e11.
 * Equally short profiles: the one with the lower peak acceleration, then the longer
 * q_{L-1}, then the lower jerk and snap peaks, among those the search examines.
 */
#ifndef SNAPFF_PLAN_H
#define SNAPFF_PLAN_H

#include <stddef.h>
#include <stdint.h>
#include "snapff/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Most phases of a plan: 15 in a 4th-order rest-to-rest move; a plan from a state
 *  (sf_plan_from) may hold up to 32 (a stop, then a rest-to-rest move: 25; the snap-limited
 *  least time's profile of a long move, 8 arcs and 7 plateaus with a switch sample each: 30). */
#define SF_PLAN_MAX_PHASES 32

/** Relative tolerance of the bounds (every derivative within bound (1 + tolerance), the
 *  rounding included) and of the end position. */
#define SF_PLAN_TOLERANCE 1e-12

/** Most samples a move may take: 2^52. Longer moves are refused (SF_E_ARG). */
#define SF_PLAN_MAX_SAMPLES 4503599627370496.0

/** What to plan. j_max = +inf plans 2nd order (then d_max must be +inf too); d_max = +inf 3rd. */
typedef struct sf_plan_limits {
    sf_real distance;   /**< signed move [m], finite, nonzero, not subnormal */
    sf_real v_max;      /**< velocity bound [m/s], finite > 0 */
    sf_real a_max;      /**< acceleration bound [m/s^2], finite > 0 */
    sf_real j_max;      /**< jerk bound [m/s^3], > 0, +inf = none (2nd order) */
    sf_real d_max;      /**< snap bound [m/s^4], > 0, +inf = none (3rd order) */
    sf_real ts;         /**< sample time [s], finite > 0 */
} sf_plan_limits;

/** A planned move: phase table and the closed-form state at the start of each phase. */
typedef struct sf_plan {
    int order;                            /**< 2, 3 or 4 */
    int n_phases;                         /**< 3, 7 or 15; a plan from a state: 1 to SF_PLAN_MAX_PHASES */
    sf_real ts;                           /**< [s] */
    sf_real distance;                     /**< [m], signed (a plan from a state: target - start) */
    int64_t total_samples;                /**< samples from start to standstill */
    int64_t phase_samples[SF_PLAN_MAX_PHASES];
    int64_t phase_start[SF_PLAN_MAX_PHASES];
    sf_real p0[SF_PLAN_MAX_PHASES];       /**< position at each phase start [m] */
    sf_real v0[SF_PLAN_MAX_PHASES];       /**< velocity [m/s] */
    sf_real a0[SF_PLAN_MAX_PHASES];       /**< acceleration [m/s^2] */
    sf_real j0[SF_PLAN_MAX_PHASES];       /**< jerk [m/s^3] (constant in 3rd order phases) */
    sf_real s0[SF_PLAN_MAX_PHASES];       /**< snap [m/s^4] (4th order), constant per phase */
    sf_real peak_velocity, peak_acceleration, peak_jerk, peak_snap; /**< magnitudes reached */
    sf_real final_position;               /**< polynomial value at the last sample [m] */
    /* plans from a state (sf_plan_from, sf_plan_stop); zero in a rest-to-rest plan */
    int from_state;                       /**< 1: phases are evaluated forward from their stored
                                               start states, before the move is the start state,
                                               after it the rest at `target` */
    unsigned outside;                     /**< bounds the start was outside and is brought back
                                               within: SF_PLAN_OUTSIDE_* bits (0: none) */
    sf_real start_position, start_velocity, start_acceleration, start_jerk; /**< the start state */
    sf_real target;                       /**< where the move comes to rest [m] (absolute) */
} sf_plan;

/** sf_plan.outside bits: the start's velocity, acceleration or jerk exceeded its bound. */
#define SF_PLAN_OUTSIDE_VELOCITY 1u
#define SF_PLAN_OUTSIDE_ACCELERATION 2u
#define SF_PLAN_OUTSIDE_JERK 4u

/** The state of a plan at one sample instant (one sample of what the Python side calls a
 *  setpoint, a whole profile): position [m], velocity [m/s], acceleration [m/s^2],
 *  jerk [m/s^3], snap [m/s^4]. */
typedef struct sf_plan_state {
    sf_real position, velocity, acceleration, jerk, snap;
} sf_plan_state;

/**
 * Plan a move. Bounded for every input, finite or not: a few to some 60 candidate phase
 * sets, each O(1), and bisections of at most 64 steps; a few microseconds at worst (the
 * sweep of `make bench`). Most moves take a fast path to the same plan (one to a few
 * candidates in a window around a guess): 0.1 to 0.5 us typical.
 * @return SF_OK; SF_E_ARG for null pointers or a move of more than SF_PLAN_MAX_SAMPLES
 *         samples; SF_E_LIMITS for a bound or ts that is not positive or NaN, v_max, a_max
 *         or ts infinite, a finite d_max without j_max, a zero / subnormal / non-finite
 *         distance, or a ts and bounds whose profile double cannot hold (a peak
 *         derivative that overflows or is not a normal number, e.g. any move at
 *         ts >= 1e195: its acceleration underflows). A returned plan has its peaks within the bounds (to 4e-12) and its
 *         middle and final_position at half and all of the distance (to 4e-12 relative).
 *         *plan unchanged on error.
 */
sf_status sf_plan_compute(sf_plan *plan, const sf_plan_limits *limits);

/**
 * Write into dst the profile of src (same phases) moving `distance` [m] instead: every
 * quantity scales by distance / src->distance. For axes that must start and stop together
 * on a line. dst may be src. O(phases).
 * @return SF_OK, SF_E_ARG (null, or a plan from a state), SF_E_LIMITS (distance not finite, or a scaled quantity
 *         would leave double precision: overflow, or a nonzero one underflowing into the
 *         subnormals). dst unchanged on error; distance 0 gives an axis at rest.
 */
sf_status sf_plan_scale(sf_plan *dst, const sf_plan *src, sf_real distance);

/**
 * The state at sample k (k < 0: at rest at 0; k >= total_samples: at rest at distance; a
 * plan from a state: before the move its start state, after it at rest at its target),
 * from the closed-form polynomial of its phase: no accumulation. O(1) (at most
 * SF_PLAN_MAX_PHASES comparisons), no checks.
 * Phase convention: phase i holds samples [phase_start[i], phase_start[i] + phase_samples[i]).
 */
void sf_plan_eval(const sf_plan *plan, int64_t k, sf_plan_state *out);

/** A state to plan from: position [m], velocity [m/s], acceleration [m/s^2], jerk [m/s^3].
 *  3rd order ignores the jerk (it may jump), 2nd order the acceleration too. */
typedef struct sf_plan_start {
    sf_real position, velocity, acceleration, jerk;
} sf_plan_start;

/**
 * The shortest move found from the state `start` to rest at `target` [m] (absolute), within
 * the bounds of `limits` (its distance is ignored; order from j_max and d_max as in
 * sf_plan_compute). Every phase is a whole number of samples, its top derivative constant;
 * the bounds hold at every sample and between samples (to SF_PLAN_TOLERANCE), except a
 * derivative the start was beyond, until it is back within its bound (plan->outside says
 * which; it is brought back as fast as the other bounds allow: within 1.25 times the least
 * time they allow plus 4 samples, or where that cannot keep them after, as soon as the
 * fallback plan brings it back, or, where there is no such fallback either (about 1 in 200
 * such derivatives), where the part of the plan that brings it back ends:
 * docs/online-planning.md); the plan starts exactly at
 * `start`; its last sample is `target` to SF_PLAN_TOLERANCE of the plan's excursion (plus
 * 16 DBL_EPSILON (|start| + |target|)), its end derivatives 0 to
 * SF_PLAN_TOLERANCE of their bounds (or of the plan's own peaks where a start beyond a bound
 * took them further). From a sample of the plan sf_plan_compute gives for these limits and
 * some distance to `target`, the planner tries to recognise that plan and returns its rest
 * where it does (all of Table I's samples, about 99.5 % of 80,000 random 4th-order ones:
 * docs/online-planning.md); after the least time's own profile on the grid, which is the
 * plan where it reaches the lower bound (as many samples as the rest, or fewer).
 *
 * The profile: one of a few templates of whole-sample phases (plan_from.c), its lengths
 * chosen by a bounded search and its peaks fitted so that the end is exact.
 *
 * Bounded for every input (at most about 29,000 fitted candidates: 700 for the searches, 60
 * for each of at most 41 starts from a plateau held, an arcs' hold or two (two also with their
 * levels rows of the fit) or plateau, the arcs at their bound or a plateau turn, 250 for the
 * merged template from a plateau, 180 for the plateau turn's roundings, 314 for the stop at
 * the bounds after a cruise, 2420 for the stop's shapes near the stopping point, 7360 for the
 * best plan's own shape (ten shapes at most, each also split where an arc touches a bound,
 * each searched with its hold's level a row of the fit and without, 184 each; twice where
 * the newer starts' best is shaped apart, and a third time for the fallback's stop where
 * the fallback is the best), 80
 * for the holds that ease the snap's steps, 214 for the fallbacks, twice
 * for a start beyond a bound, those two again where a shaped plan's physical end misses the
 * target; and about 1100 rest-to-rest plans to recognise a running one), but not
 * real-time: a few us at the median, about a ms for a 4th-order retarget and a few ms at
 * worst on a PC; plan outside the real-time cycle, from the running
 * plan's state at a sample at least the planner's worst time ahead, and switch with
 * sf_sampler_retarget when the sampler gets there (examples/c/retarget.c).
 * @return SF_OK; SF_E_ARG for null pointers or a move of more than SF_PLAN_MAX_SAMPLES
 *         samples; SF_E_LIMITS for bounds as sf_plan_compute refuses them, subnormal bounds,
 *         a start or target that is not finite, or a plan whose values pass double's range or
 *         whose physical end misses the target by more than the tolerance; SF_E_STATE for a
 *         start from which the bounds cannot be kept (a derivative that will pass its bound
 *         whatever the snap does). *plan unchanged on error.
 */
sf_status sf_plan_from(sf_plan *plan, const sf_plan_start *start, sf_real target,
                       const sf_plan_limits *limits);

/** The shortest stop to rest from `start`, its position free: as sf_plan_from, with the rest
 *  position wherever the stop ends (plan->target). */
sf_status sf_plan_stop(sf_plan *plan, const sf_plan_start *start, const sf_plan_limits *limits);

/** The least time [s] of a jerk-limited move from `start` to rest at `target` (stop != 0: to
 *  rest anywhere), in continuous time with the jerk free to jump: |v| <= v_max, |a| <= a_max,
 *  |j| <= j_max (limits->distance, d_max and ts are not used). The duration a continuous-time,
 *  time-optimal generator such as Ruckig gives; every plan sf_plan_from or sf_plan_stop makes
 *  from that state under those bounds, of either order, takes at least this long, to within
 *  what SF_PLAN_TOLERANCE at its end and bounds allows (its jerk is constant over each sample,
 *  or continuous, and within j_max). O(1): about 400 evaluations of a closed form at most.
 *  SF_OK and *seconds; SF_E_LIMITS for a bound that is not positive and finite, a start or
 *  target that is not finite, or a time past double's range; SF_E_STATE for a start outside the bounds, or one whose
 *  acceleration takes the velocity past v_max however fast it is brought to 0 (then no such
 *  least time is defined: sf_plan_from brings such a start back first). *seconds unchanged on
 *  error. */
sf_status sf_plan_least_time(const sf_plan_start *start, sf_real target, const sf_plan_limits *limits, int stop,
                             sf_real *seconds);

/** Index of the phase holding sample k, or -1 before the move, n_phases after it.
 *  O(1) (at most SF_PLAN_MAX_PHASES comparisons), no checks. */
int sf_plan_phase_of(const sf_plan *plan, int64_t k);

#ifdef __cplusplus
}
#endif
#endif
