/* Random plan limits for the planner's sweeps (core/bench/bench_plan.c's worst case and
 * core/tests/plan_diff.c's comparison of two planners): a seeded xorshift generator, a
 * log-uniform draw, and the special values both mix in (the subnormals, the tolerance's
 * edges, overflow, infinity). Static: each program has its own copy and sequence. */
#ifndef SNAPFF_PLAN_RANDOM_H
#define SNAPFF_PLAN_RANDOM_H

#include <math.h>

static unsigned long long xs = 0x9E3779B97F4A7C15ull;

/* uniform in [0, 1) */
static double u01(void)
{
    xs ^= xs << 13;
    xs ^= xs >> 7;
    xs ^= xs << 17;
    return (double)(xs >> 11) / 9007199254740992.0;
}

/* log-uniform in [lo, hi) */
static double log_uniform(double lo, double hi) { return lo * pow(hi / lo, u01()); }

static const double special[] = {0x1p-1074, 0x1p-1022, 1e-300, 1e-40, 1e-16, 1.0 - 1e-12, 1.0,
                                 1.0 + 1e-12, 1e16, 1e20, 1e40, 1e195, 1e300, 1.7976931348623157e308,
                                 (double)INFINITY};
#define N_SPECIAL ((int)(sizeof special / sizeof special[0]))

/* one of the special values, at random */
static double any_special(void) { return special[(int)(u01() * N_SPECIAL) % N_SPECIAL]; }

#endif
