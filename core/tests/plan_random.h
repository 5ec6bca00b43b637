/* Random plan limits for the planner's sweeps (core/bench/bench_plan.c's worst case and
 * core/tests/plan_diff.c's comparison of two planners): a seeded xorshift generator, a
 * log-uniform draw, and the special values both mix in (the subnormals, the tolerance's
 * edges, overflow, infinity) and how they mix them into a move. Static: each program has its
 * own copy and sequence. */
#ifndef SNAPFF_PLAN_RANDOM_H
#define SNAPFF_PLAN_RANDOM_H

#include <math.h>

#include "snapff/plan.h"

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

/* The limits *l with one of them replaced (the distance scaled) by the special value sc, or
 * v and a set to land their phases on a whole number of samples, off by a multiple of the
 * tolerance, at random. */
static void with_special(sf_plan_limits *l, double sc)
{
    switch ((int)(u01() * 7.0)) {
    case 0: l->distance *= sc; break;
    case 1: l->v_max = sc; break;
    case 2: l->a_max = sc; break;
    case 3: l->j_max = sc; break;
    case 4: l->d_max = sc; break;
    case 5: l->ts = sc; break;
    default: {
        static const double off[] = {-2e-12, -1e-12, -5e-13, 0, 5e-13, 1e-12, 2e-12};
        const double k = floor(log_uniform(1, 1e9)), kk = floor(log_uniform(1, 1e6));
        l->v_max = l->distance / (l->ts * k) * (1 + off[(int)(u01() * 7.0) % 7]);
        l->a_max = l->v_max / (l->ts * kk) * (1 + off[(int)(u01() * 7.0) % 7]);
        break;
    }
    }
}

#endif
