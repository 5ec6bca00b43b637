/* Plan limits for the fuzz targets from the fuzzer's bytes: the contract of sf_plan_compute,
 * the range it is documented to handle today, and generators of limits in that range. */
#ifndef SNAPFF_FUZZ_PLAN_INPUTS_H
#define SNAPFF_FUZZ_PLAN_INPUTS_H

#include "snapff/plan.h"

#include "fuzz_util.h"

/* The contract of sf_plan_compute (plan.h): which limits it must accept. */
static inline int contract_valid(const sf_plan_limits *l)
{
    const double inf = (double)INFINITY;
    if (!fz_finite(l->distance) || l->distance == 0) return 0;
    if (!(l->v_max > 0) || !fz_finite(l->v_max)) return 0;
    if (!(l->a_max > 0) || !fz_finite(l->a_max)) return 0;
    if (!(l->ts > 0) || !fz_finite(l->ts)) return 0;
    if (!(l->j_max > 0) || !(l->d_max > 0)) return 0;
    if (l->j_max == inf && l->d_max != inf) return 0;
    return 1;
}

static inline int order_of(const sf_plan_limits *l)
{
    const double inf = (double)INFINITY;
    return l->j_max == inf ? 2 : l->d_max == inf ? 3 : 4;
}

/* The range where the planner must return a plan (every valid input returns within
 * FZ_CPU_LIMIT: a plan, SF_E_ARG for a move of more than SF_PLAN_MAX_SAMPLES samples, or
 * SF_E_LIMITS when its derivatives would leave double precision). In samples,
 *     n_v = |x| / (v_max ts)    n_a = v_max / (a_max ts)
 *     n_j = a_max / (j_max ts)  n_d = j_max / (d_max ts)      (as far as the order has them)
 * each within [1e-6, 1e9] ("bounds within 1e-6 .. 1e9 relative to each other"), and twice
 * their sum below 1e9, so that the move has fewer than 1e9 samples (a move that reaches every
 * bound takes the sum; one limited by the snap alone takes up to 8^(3/4) / 4 = 1.19 times it;
 * the rest is the rounding to whole samples). Outside it the plan, when there is one, is
 * checked all the same. */
#define N_LO 1e-6
#define N_HI 1e9

static inline int in_handled_range(const sf_plan_limits *l)
{
    const int order = order_of(l);
    const double ts = l->ts;
    double n[4], sum = 0;
    int i, k = 2;
    n[0] = fabs(l->distance) / (l->v_max * ts);
    n[1] = l->v_max / (l->a_max * ts);
    if (order >= 3) n[k++] = l->a_max / (l->j_max * ts);
    if (order == 4) n[k++] = l->j_max / (l->d_max * ts);
    for (i = 0; i < k; ++i) {
        if (!(n[i] >= N_LO && n[i] <= N_HI)) return 0;
        sum += n[i];
    }
    return 2 * sum < N_HI;
}

/* Every finite limit within 1e-60 .. 1e60 in magnitude: with the handled range, where a plan
 * is required. Near the subnormals (a distance of 5e-324 m, say) the planner may refuse
 * (SF_E_LIMITS: its derivatives would leave double precision). */
static inline int ordinary_magnitudes(const sf_plan_limits *l)
{
    const double v[6] = {l->distance, l->v_max, l->a_max, l->j_max, l->d_max, l->ts};
    int i;
    for (i = 0; i < 6; ++i)
        if (fz_finite(v[i]) && !(fabs(v[i]) >= 1e-60 && fabs(v[i]) <= 1e60)) return 0;
    return 1;
}

/* A sample count: log-uniform (32 bits), a whole number, a whole number off by a few
 * rounding tolerances (where ceil_tol decides), or a small fraction. */
static inline double fz_count(fz *z)
{
    const unsigned sel = fz_u8(z);
    switch (sel % 4u) {
    case 0: {
        const double u = (double)fz_u32(z) / 4294967295.0;
        return exp(log(N_LO) + u * (log(N_HI) - log(N_LO))); /* not the cap: reproducers stay valid */
    }
    case 1: return (double)(1u + fz_u16(z));
    case 2: return (double)(1u + fz_u16(z)) * (1.0 + SF_PLAN_TOLERANCE * ((double)(int)(fz_u8(z) % 9u) - 4.0));
    default: return (double)(1u + fz_u8(z)) / (double)(1u + fz_u8(z));
    }
}

/* limits from ts, distance and the sample counts */
static inline void from_counts(fz *z, sf_plan_limits *l)
{
    const int order = 2 + (int)(fz_u8(z) % 3u);
    const double ts = fz_log(z, 1e-6, 1e-1);
    const double x = fz_log(z, 1e-9, 1e3) * ((fz_u8(z) & 1u) ? -1.0 : 1.0);
    const double nv = fz_count(z), na = fz_count(z), nj = fz_count(z), nd = fz_count(z);
    l->ts = ts;
    l->distance = x;
    l->v_max = fabs(x) / (nv * ts);
    l->a_max = l->v_max / (na * ts);
    l->j_max = order >= 3 ? l->a_max / (nj * ts) : (double)INFINITY;
    l->d_max = order == 4 ? l->j_max / (nd * ts) : (double)INFINITY;
}

static inline double decimal(fz *z, int e_lo, int e_hi)
{
    const double m = (double)(1u + fz_u16(z) % 1000u);
    const int e = e_lo + (int)(fz_u8(z) % (unsigned)(e_hi - e_lo + 1));
    return m * pow(10.0, e);
}

static inline void from_decimals(fz *z, sf_plan_limits *l)
{
    const int order = 2 + (int)(fz_u8(z) % 3u);
    l->ts = decimal(z, -9, -2);
    l->distance = decimal(z, -12, 0) * ((fz_u8(z) & 1u) ? -1.0 : 1.0);
    l->v_max = decimal(z, -6, 3);
    l->a_max = decimal(z, -5, 6);
    l->j_max = order >= 3 ? decimal(z, -4, 9) : (double)INFINITY;
    l->d_max = order == 4 ? decimal(z, -3, 12) : (double)INFINITY;
}

static inline void from_anything(fz *z, sf_plan_limits *l)
{
    l->distance = fz_any(z);
    l->v_max = fz_any(z);
    l->a_max = fz_any(z);
    l->j_max = fz_any(z);
    l->d_max = fz_any(z);
    l->ts = fz_any(z);
}

static inline void print_limits(const void *lim)
{
    const sf_plan_limits *l = (const sf_plan_limits *)lim;
    if (l == NULL) return;
    fprintf(stderr, "limits: distance %.17g v %.17g a %.17g j %.17g d %.17g ts %.17g\n",
            l->distance, l->v_max, l->a_max, l->j_max, l->d_max, l->ts);
}
#endif
