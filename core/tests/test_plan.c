/* Planner tests: the paper's sample counts, grid optimality against the fewest samples that
 * Python's brute force found (vectors/plan_optimal.txt) and against a brute force here over
 * whole-sample phase lengths (written from the phase structure in vectors/plan_phases.txt,
 * not from the planner's products), bounds and endpoint on a sweep, sampler = eval, and
 * errors that leave the plan alone, and that every call returns within a bound (a plan that
 * holds, or an error) on a sweep of extreme inputs; and that the fast path gives what the
 * full search gives, byte for byte, on the vectors and a seeded sweep.
 *
 * Usage: test_plan VECTORS_DIR   (the repository's vectors/, written by vectors/generate.py) */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "snapff/plan.h"
#include "snapff/sampler.h"

#include "../src/plan_eval.h" /* sf__plan_compute_full: the full search alone */
#include "check.h"
#include "vectors.h"

static sf_plan_limits limits(double x, double v, double a, double j, double d, double ts)
{
    sf_plan_limits l;
    l.distance = x; l.v_max = v; l.a_max = a; l.j_max = j; l.d_max = d; l.ts = ts;
    return l;
}

static void test_paper_counts(void)
{
    static const struct { double d, j; long n; } cases[] = {
        {1e6, 2000, 868}, {1e7, 2000, 861}, {1e8, 2000, 861}, {1e12, 2000, 861},
        {(double)INFINITY, 2000, 860}};
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        sf_plan p;
        sf_plan_limits l = limits(0.08, 0.5, 10, cases[i].j, cases[i].d, 0.25e-3);
        CHECK(sf_plan_compute(&p, &l) == SF_OK, "plan");
        CHECK(p.total_samples == cases[i].n, "d=%g: %ld samples, expected %ld", cases[i].d,
              (long)p.total_samples, cases[i].n);
    }
}

/* The phases of the profiles of order 2..4: sign of the top derivative and level of the
 * length (0: n_1 .. order-1: the cruise) of each, and how many phases each level has. */
typedef struct phase_table {
    int n;
    int sign[SF_PLAN_MAX_PHASES], level[SF_PLAN_MAX_PHASES];
    int weight[4];
} phase_table;
static phase_table phases[5];

/* From vectors/plan_phases.txt (order phase sign level); 1 if complete. */
static int load_phases(const char *dir)
{
    static vec_table t;
    int i, order, ok = 1;
    if (vec_read(&t, dir, "plan_phases.txt", 4) < 1) return 0;
    memset(phases, 0, sizeof phases);
    for (i = 0; i < t.rows; ++i) {
        const int o = (int)t.v[i][0], k = (int)t.v[i][1], lev = (int)t.v[i][3];
        if (o < 2 || o > 4 || k != phases[o].n || k >= SF_PLAN_MAX_PHASES || lev < 0 || lev >= o) {
            ok = 0;
            continue;
        }
        phases[o].sign[k] = (int)t.v[i][2];
        phases[o].level[k] = lev;
        phases[o].weight[lev] += 1;
        phases[o].n += 1;
    }
    for (order = 2; order <= 4; ++order) ok = ok && phases[order].n == (1 << order) - 1;
    return ok;
}

/* Brute force: unit-amplitude profile built phase by phase from the highest derivative
 * (exact polynomial steps), its distance and peaks at the sample instants; the amplitude is
 * then the largest the bounds allow, and the candidate is feasible if that reaches x. */
static int feasible(int order, const int *n, double x, const double *bound, double h)
{
    const phase_table *ph = &phases[order];
    const int np = ph->n;
    const int *pat = ph->sign, *len = ph->level;
    double st[5] = {0, 0, 0, 0, 0}; /* p v a j s (unit amplitude on the top derivative) */
    double pk[4] = {0, 0, 0, 0};    /* v a j s */
    double amp = INFINITY;
    int i, k, m;
    for (i = 0; i < np; ++i)
        for (k = 0; k < n[len[i]]; ++k) {
            double top = pat[i];
            if (order == 4) st[4] = top;
            else if (order == 3) st[3] = top;
            else st[2] = top;
            st[0] += h * (st[1] + h * (st[2] / 2 + h * (st[3] / 6 + h * st[4] / 24)));
            st[1] += h * (st[2] + h * (st[3] / 2 + h * st[4] / 6));
            if (order >= 3) st[2] += h * (st[3] + h * st[4] / 2);
            if (order == 4) st[3] += h * st[4];
            for (m = 0; m < 4; ++m) pk[m] = fmax(pk[m], fabs(st[m + 1]));
            if (order == 4) pk[3] = 1;
            if (order == 3) pk[2] = 1;
        }
    /* bound[] = v a j d; the amplitude A scales every peak */
    for (m = 0; m < order; ++m)
        if (pk[m] > 0) amp = fmin(amp, bound[m] / pk[m]);
    return amp * st[0] >= x * (1 - 1e-12);
}

static long brute(int order, double x, const double *bound, double h, long nmax)
{
    long best = -1;
    int n[4];
    /* total samples: the phase lengths, weighted by how many phases each level has (4th
     * order: 8 nd + 4 nj + 2 na + nv); levels the order lacks weigh 0 */
    const int *w = phases[order].weight;
    for (n[0] = 1; w[0] * n[0] <= nmax; ++n[0])
        for (n[1] = 0; w[0] * n[0] + w[1] * n[1] <= nmax; ++n[1])
            for (n[2] = 0; w[2] == 0 ? n[2] == 0 : w[0] * n[0] + w[1] * n[1] + w[2] * n[2] <= nmax; ++n[2])
                for (n[3] = 0; w[3] == 0 ? n[3] == 0 :
                     w[0] * n[0] + w[1] * n[1] + w[2] * n[2] + w[3] * n[3] <= nmax; ++n[3]) {
                    const long tot = w[0] * n[0] + w[1] * n[1] + w[2] * n[2] + w[3] * n[3];
                    if (best >= 0 && tot >= best) continue;
                    if (feasible(order, n, x, bound, h)) best = tot;
                }
    return best;
}

static unsigned rng = 2024u;
static double uniform(double lo, double hi)
{
    rng = rng * 1664525u + 1013904223u;
    return lo + (hi - lo) * (double)(rng >> 8) / 16777216.0;
}

/* Small random moves (totals of 8 .. ~70 samples, so the brute force stays cheap) for the
 * orders order_lo .. 4, with the snap phase set to last snap_lo .. snap_hi samples at most. */
static void sweep_against_brute_force(int cases, double snap_lo, double snap_hi, int order_lo)
{
    int c, order;
    for (c = 0; c < cases; ++c) {
        const double h = 1e-3;
        const double x = pow(10, uniform(-7, -4));
        const double v = x / (h * uniform(3, 25)), a = v / (h * uniform(0.5, 10));
        const double j = a / (h * uniform(0.3, 6)), d = j / (h * uniform(snap_lo, snap_hi));
        const double bound[4] = {v, a, j, d};
        for (order = order_lo; order <= 4; ++order) {
            sf_plan p;
            sf_plan_limits l = limits(x, v, a, order >= 3 ? j : (double)INFINITY,
                                      order == 4 ? d : (double)INFINITY, h);
            long bf;
            if (sf_plan_compute(&p, &l) != SF_OK) { CHECK(0, "plan failed"); continue; }
            bf = brute(order, x, bound, h, p.total_samples);
            CHECK(bf == p.total_samples, "case %d order %d: planner %ld, brute force %ld "
                  "(x=%.17g v=%.17g a=%.17g j=%.17g d=%.17g)", c, order, (long)p.total_samples, bf,
                  x, v, a, j, d);
        }
    }
}

static void test_grid_optimal_against_brute_force(void)
{
    sweep_against_brute_force(300, 0.3, 4, 2);
}

static void test_low_snap_bound_against_brute_force(void)
{
    /* j / (d h) of 40 .. 400 samples: the planner's convex search over the snap phase */
    sweep_against_brute_force(300, 40, 400, 4);
}

/* The fewest samples of Python's brute force (vectorised over every candidate up to a
 * length), for small moves in every order and long snap phases (the convex search). */
static void test_optimal_vectors(const char *dir)
{
    static vec_table t;
    int i, n_long_snap = 0;
    if (vec_read(&t, dir, "plan_optimal.txt", 8) < 1) {
        CHECK(0, "plan_optimal.txt");
        return;
    }
    for (i = 0; i < t.rows; ++i) {
        const double *r = t.v[i];
        sf_plan p;
        sf_plan_limits l = limits(r[1], r[2], r[3], r[4], r[5], r[6]);
        if (sf_plan_compute(&p, &l) != SF_OK) { CHECK(0, "row %d: plan failed", i); continue; }
        CHECK(p.order == (int)r[0], "row %d: order %d, expected %g", i, p.order, r[0]);
        CHECK((double)p.total_samples == r[7], "row %d (order %g): planner %ld samples, brute force %g "
              "(x=%.17g v=%.17g a=%.17g j=%.17g d=%.17g)", i, r[0], (long)p.total_samples, r[7],
              r[1], r[2], r[3], r[4], r[5]);
        n_long_snap += r[0] == 4 && r[4] / (r[5] * r[6]) > 32;
    }
    CHECK(t.rows >= 300 && n_long_snap >= 50, "%d cases, %d with a long snap phase", t.rows, n_long_snap);
}

static void test_bounds_endpoint_sampler(void)
{
    int c;
    for (c = 0; c < 2000; ++c) {
        const double h = pow(10, uniform(-5, -2));
        const double x = (c % 2 ? -1 : 1) * pow(10, uniform(-7, 1));
        const double v = pow(10, uniform(-3, 1)), a = pow(10, uniform(-1, 3));
        const double j = pow(10, uniform(1, 5)), d = pow(10, uniform(3, 9));
        const int order = 2 + c % 3;
        sf_plan p;
        sf_plan_limits l = limits(x, v, a, order >= 3 ? j : (double)INFINITY,
                                  order == 4 ? d : (double)INFINITY, h);
        sf_sampler sm;
        sf_plan_state o, e;
        int64_t k, k0, stride;
        const double tol = 1 + 1e-12;
        sf_plan other;
        memset(&p, 0, sizeof p);
        memset(&other, 0xA5, sizeof other);
        if (sf_plan_compute(&p, &l) != SF_OK) { CHECK(0, "plan failed case %d", c); continue; }
        /* every byte of the plan is written, whatever the target held before */
        CHECK(sf_plan_compute(&other, &l) == SF_OK && memcmp(&p, &other, sizeof p) == 0,
              "case %d (order %d): the plan depends on the target's previous bytes", c, order);
        CHECK(fabs(p.final_position - x) <= 1e-12 * fabs(x), "case %d: endpoint %.17g vs %.17g", c,
              p.final_position, x);
        CHECK(p.peak_velocity <= v * tol && p.peak_acceleration <= a * tol, "case %d peaks", c);
        if (order >= 3) CHECK(p.peak_jerk <= j * tol, "case %d jerk %g > %g", c, p.peak_jerk, j);
        if (order == 4) CHECK(p.peak_snap <= d * tol, "case %d snap %g > %g", c, p.peak_snap, d);
        /* the streaming sampler over windows spread across the move (all of a short one) */
        stride = p.total_samples / 16 + 1;
        for (k0 = -3; k0 < p.total_samples + 3; k0 += stride) {
            sf_sampler_init(&sm, &p, k0);
            for (k = k0; k < k0 + 64 && k < p.total_samples + 3; ++k) {
                sf_sampler_step(&sm, &o);
                sf_plan_eval(&p, k, &e);
                CHECK(memcmp(&o, &e, sizeof o) == 0, "case %d k=%ld: sampler differs from eval", c, (long)k);
                CHECK(fabs(o.velocity) <= v * tol && fabs(o.acceleration) <= a * tol * (1 + 1e-9),
                      "case %d k=%ld: sample exceeds v or a", c, (long)k);
                if (order >= 3) CHECK(fabs(o.jerk) <= j * tol * (1 + 1e-9), "case %d sample jerk", c);
            }
        }
        sf_plan_eval(&p, p.total_samples, &e);
        CHECK(e.position == x && e.velocity == 0, "case %d: rest at the target", c);
    }
}

static void test_errors_leave_plan(void)
{
    sf_plan p, before;
    sf_plan_limits good = limits(0.08, 0.5, 10, 2000, 1e6, 0.25e-3), bad;
    CHECK(sf_plan_compute(&p, &good) == SF_OK, "plan");
    before = p;
    bad = good; bad.v_max = 0; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "v 0");
    bad = good; bad.a_max = -1; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "a < 0");
    bad = good; bad.j_max = (double)NAN; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "j NaN");
    bad = good; bad.d_max = 0; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "d 0");
    bad = good; bad.ts = 0; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "ts 0");
    bad = good; bad.ts = (double)NAN; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "ts NaN");
    bad = good; bad.ts = (double)INFINITY; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "ts inf");
    bad = good; bad.v_max = (double)INFINITY; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "v inf");
    bad = good; bad.a_max = (double)NAN; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "a NaN");
    bad = good; bad.distance = (double)NAN; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "x NaN");
    bad = good; bad.distance = (double)INFINITY; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "x inf");
    bad = good; bad.distance = 0; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "x 0");
    bad = good; bad.j_max = (double)INFINITY; CHECK(sf_plan_compute(&p, &bad) == SF_E_LIMITS, "d without j");
    bad = good; bad.v_max = 1e-300; CHECK(sf_plan_compute(&p, &bad) == SF_E_ARG, "too long");
    CHECK(sf_plan_compute(NULL, &good) == SF_E_ARG, "null");
    CHECK(sf_plan_scale(&p, &before, (double)NAN) == SF_E_LIMITS, "scale to NaN");
    CHECK(sf_plan_scale(&p, &before, (double)INFINITY) == SF_E_LIMITS, "scale to inf");
    CHECK(sf_plan_scale(&p, NULL, 1.0) == SF_E_ARG && sf_plan_scale(NULL, &before, 1.0) == SF_E_ARG,
          "scale null");
    CHECK(memcmp(&p, &before, sizeof p) == 0, "plan unchanged after errors");
}

static void test_scale(void)
{
    /* the same phases moving -0.04 m instead of 0.08 m, into another plan and in place */
    sf_plan p, q;
    sf_plan_limits l = limits(0.08, 0.5, 10, 2000, 1e6, 0.25e-3);
    sf_plan_state a, b;
    CHECK(sf_plan_compute(&p, &l) == SF_OK, "plan");
    CHECK(sf_plan_scale(&q, &p, -0.04) == SF_OK, "scale");
    CHECK(q.total_samples == p.total_samples && q.distance == -0.04, "same phases, new distance");
    CHECK(q.peak_velocity == 0.5 * p.peak_velocity && q.peak_snap == 0.5 * p.peak_snap, "peaks scale");
    CHECK(fabs(q.final_position + 0.04) <= 1e-12 * 0.04, "endpoint %.17g", q.final_position);
    sf_plan_eval(&p, 300, &a);
    sf_plan_eval(&q, 300, &b);
    CHECK(b.position == -0.5 * a.position && b.acceleration == -0.5 * a.acceleration, "state scales");
    CHECK(sf_plan_scale(&p, &p, -0.04) == SF_OK && memcmp(&p, &q, sizeof p) == 0, "in place");
    CHECK(sf_plan_scale(&q, &p, 0.0) == SF_OK, "scale to 0");
    sf_plan_eval(&q, 300, &b);
    CHECK(b.position == 0 && b.velocity == 0 && q.final_position == 0, "distance 0: at rest");
}

/* The fuzz findings on the edges (core/fuzz/findings/), as plain checks. */
static void test_edges_found_by_fuzzing(void)
{
    sf_plan p, q, before;
    sf_sampler sm;
    sf_plan_state st;
    /* bound-tolerance-ulp: the bound holds to SF_PLAN_TOLERANCE itself, rounding included */
    sf_plan_limits l = limits(1.0004e-9, 1.5516e-8, 2.7443395497195855e-07, INFINITY, INFINITY, 1e-6);
    CHECK(sf_plan_compute(&p, &l) == SF_OK, "bound-tolerance-ulp: plan");
    CHECK(p.peak_acceleration <= l.a_max * (1 + SF_PLAN_TOLERANCE), "peak acceleration %.17g over a_max %.17g",
          p.peak_acceleration, l.a_max);
    /* scale-ratio-overflow: a ratio that overflows, or a scaled value that leaves double
     * precision, is refused and the destination left as it was */
    l = limits(0.08, 0.5, 10, 2000, 1e6, 0.25e-3);
    CHECK(sf_plan_compute(&p, &l) == SF_OK, "plan");
    memset(&q, 0x5A, sizeof q);
    before = q;
    CHECK(sf_plan_scale(&q, &p, 1e-320) == SF_E_LIMITS && memcmp(&q, &before, sizeof q) == 0,
          "scale to a subnormal distance: refused, destination unchanged");
    CHECK(sf_plan_scale(&q, &p, 1e305) == SF_E_LIMITS && memcmp(&q, &before, sizeof q) == 0,
          "scale that overflows: refused, destination unchanged");
    /* subnormal-distance: refused, not a plan that ends at twice the distance */
    l = limits(4.94e-324, 4.94e-324, 4.94e-324, INFINITY, INFINITY, 1.0);
    before = p;
    CHECK(sf_plan_compute(&p, &l) == SF_E_LIMITS && memcmp(&p, &before, sizeof p) == 0,
          "subnormal distance: refused, plan unchanged");
    /* sampler index-overflow: the cursor stops at INT64_MAX, at rest at the target */
    CHECK(sf_sampler_init(&sm, &p, INT64_MAX - 1) == SF_OK, "sampler init near INT64_MAX");
    (void)sf_sampler_step(&sm, &st);
    CHECK(sf_sampler_step(&sm, &st) == SF_FINISHED && sm.k == INT64_MAX && st.position == p.distance &&
              st.velocity == 0, "at INT64_MAX: finished, at rest at the target");
    CHECK(sf_sampler_step(&sm, &st) == SF_FINISHED && sm.k == INT64_MAX, "stays at INT64_MAX");
}

static void test_no_drift_far_out(void)
{
    /* a very long move: the sample 1e9 steps in is the closed form, not an accumulation */
    sf_plan p;
    sf_plan_limits l = limits(1e5, 1e-4, 1e-3, 1e-2, (double)INFINITY, 1e-3);
    sf_plan_state o;
    CHECK(sf_plan_compute(&p, &l) == SF_OK, "plan");
    CHECK(p.total_samples > 1000000000, "long move (%ld samples)", (long)p.total_samples);
    sf_plan_eval(&p, p.total_samples - 1, &o);
    CHECK(fabs(o.position - 1e5) < 1e-9 * 1e5, "last sample %.17g", o.position);
    CHECK(fabs(p.final_position - 1e5) <= 1e-12 * 1e5, "endpoint %.17g", p.final_position);
}


/* What every returned plan must be, and every refusal: the plan as it was. */
static void check_call(const sf_plan_limits *l, const char *what, long c)
{
    sf_plan p, before;
    sf_status st;
    clock_t t0;
    double cpu;
    const double tol = 1 + 4 * SF_PLAN_TOLERANCE;
    memset(&p, 0x5a, sizeof p);
    before = p;
    t0 = clock();
    st = sf_plan_compute(&p, l);
    cpu = (double)(clock() - t0) / CLOCKS_PER_SEC;
    /* generous for CI: the worst case is a few microseconds (make bench) */
    CHECK(cpu < 1e-3, "%s %ld: %.3g s (x=%.17g v=%.17g a=%.17g j=%.17g d=%.17g ts=%.17g)", what, c,
          cpu, l->distance, l->v_max, l->a_max, l->j_max, l->d_max, l->ts);
    if (st != SF_OK) {
        CHECK(st == SF_E_ARG || st == SF_E_LIMITS, "%s %ld: status %d", what, c, (int)st);
        CHECK(memcmp(&p, &before, sizeof p) == 0, "%s %ld: plan changed on error", what, c);
        return;
    }
    {
        int64_t sum = 0;
        int i;
        for (i = 0; i < p.n_phases; ++i) {
            CHECK(p.phase_samples[i] >= 0, "%s %ld: negative phase", what, c);
            sum += p.phase_samples[i];
        }
        CHECK(sum == p.total_samples && (double)p.total_samples <= SF_PLAN_MAX_SAMPLES,
              "%s %ld: %ld samples", what, c, (long)p.total_samples);
    }
    CHECK(fabs(p.final_position - l->distance) <= 4 * SF_PLAN_TOLERANCE * fabs(l->distance),
          "%s %ld: endpoint %.17g vs %.17g (ts=%.17g)", what, c, p.final_position, l->distance, l->ts);
    CHECK(p.peak_velocity <= l->v_max * tol && p.peak_acceleration <= l->a_max * tol &&
          (p.order < 3 || p.peak_jerk <= l->j_max * tol) && (p.order < 4 || p.peak_snap <= l->d_max * tol),
          "%s %ld: a peak above its bound", what, c);
}

static double log_uniform(double lo, double hi) { return lo * pow(hi / lo, uniform(0, 1)); }

/* The inputs that hung or went wrong (the issue), then a seeded sweep of extreme ones:
 * log-uniform bounds over 1e-30..1e30, ts 1e-9..1 s, distances 1e-12..1e12 m, phase lengths
 * up to 1e16 samples, and special values in every field. */
static void test_every_call_bounded(void)
{
    static const double special[] = {0x1p-1074, DBL_MIN, 1e-300, 1e-40, 1e-12, 1.0 - 1e-12, 1.0,
                                     1.0 + 1e-12, 1e16, 1e20, 1e40, 1e195, 1e300, DBL_MAX,
                                     (double)INFINITY, (double)NAN, 0.0, -1.0};
    const int nsp = (int)(sizeof special / sizeof special[0]);
    const double inf = (double)INFINITY;
    sf_plan p;
    sf_plan_limits l;
    long c;
    int k;
    /* the cases: 3rd order from a_max >= 1e16, 4th from >= 1e20, tiny bounds */
    for (k = 14; k <= 30; ++k) {
        l = limits(0.5, 0.5, pow(10, k), 2000, inf, 0.00025);
        CHECK(sf_plan_compute(&p, &l) == SF_OK, "3rd order a_max 1e%d", k);
        check_call(&l, "3rd order a_max", k);
        l.d_max = 1e6;
        CHECK(sf_plan_compute(&p, &l) == SF_OK, "4th order a_max 1e%d", k);
        check_call(&l, "4th order a_max", k);
    }
    l = limits(0.5, 0.5, 1e-300, 2000, inf, 0.00025);
    CHECK(sf_plan_compute(&p, &l) == SF_E_ARG, "a_max 1e-300: too long");
    l = limits(0.08, 0.5, 1e-40, inf, inf, 2.5e-4);
    CHECK(sf_plan_compute(&p, &l) == SF_E_ARG, "a_max 1e-40: too long");
    /* ts >= 1e195: the profile's derivatives underflow; it used to end at twice the distance */
    for (k = 0; k < 3; ++k) {
        l = limits(0.5, 0.5, 1, k >= 1 ? 2000 : inf, k == 2 ? 1e6 : inf, 1e195);
        CHECK(sf_plan_compute(&p, &l) == SF_E_LIMITS, "ts 1e195, order %d", 2 + k);
    }
    l = limits(0.5, 0.5, 1, 2000, 1e6, 1e100);
    CHECK(sf_plan_compute(&p, &l) == SF_E_LIMITS, "ts 1e100, 4th order: snap underflows");
    /* the sweep */
    for (c = 0; c < 40000; ++c) {
        const int order = 2 + (int)(c % 3), kind = (int)((c / 3) % 3);
        if (kind == 0) {
            l = limits((c % 2 ? -1 : 1) * log_uniform(1e-12, 1e12), log_uniform(1e-30, 1e30),
                       log_uniform(1e-30, 1e30), log_uniform(1e-30, 1e30), log_uniform(1e-30, 1e30),
                       log_uniform(1e-9, 1));
        } else if (kind == 1) {
            const double h = log_uniform(1e-9, 1), x = log_uniform(1e-12, 1e12);
            const double v = x / (h * log_uniform(1e-3, 1e16)), a = v / (h * log_uniform(1e-3, 1e16));
            const double j = a / (h * log_uniform(1e-3, 1e16)), d = j / (h * log_uniform(1e-3, 1e16));
            l = limits(x, v, a, j, d, h);
        } else {
            double *field;
            l = limits(0.08, 0.5, 10, 2000, 1e6, 0.25e-3);
            field = &l.distance + (int)uniform(0, 5.999);
            *field = special[(int)uniform(0, nsp - 0.001)] * (uniform(0, 1) < 0.5 ? 1 : *field);
        }
        if (order < 4 && kind != 2) l.d_max = inf;
        if (order < 3 && kind != 2) l.j_max = inf;
        check_call(&l, "sweep", c);
    }
}


/* The fast path (sf_plan_compute) against the full search alone (sf__plan_compute_full):
 * the same status and the same bytes, on plan_optimal.txt and on a seeded sweep of ordinary
 * moves, short ones (chains, ties), whole numbers of samples off by multiples of 1e-13
 * (ties at the tolerance), long ones and wide log-uniform ones. (Checked beyond this on
 * 1e7 inputs against the search before the fast path.) */
static int same_as_full(const sf_plan_limits *l)
{
    sf_plan a, b;
    sf_status sa, sb;
    memset(&a, 0x5a, sizeof a);
    memset(&b, 0x5a, sizeof b);
    sa = sf_plan_compute(&a, l);
    sb = sf__plan_compute_full(&b, l);
    return sa == sb && memcmp(&a, &b, sizeof a) == 0;
}

static void test_fast_path_is_the_full_search(const char *dir)
{
    static vec_table t;
    const double inf = (double)INFINITY;
    long c, bad = 0;
    int i, order;
    if (vec_read(&t, dir, "plan_optimal.txt", 8) < 1) {
        CHECK(0, "plan_optimal.txt");
        return;
    }
    for (i = 0; i < t.rows; ++i) {
        const double *r = t.v[i];
        sf_plan_limits l = limits(r[1], r[2], r[3], r[4], r[5], r[6]);
        CHECK(same_as_full(&l), "row %d: the fast path differs from the full search", i);
    }
    rng = 77u;
    for (c = 0; c < 120000; ++c) {
        const int kind = (int)(c % 6);
        sf_plan_limits l;
        if (kind == 0) { /* ordinary moves */
            l = limits((c % 2 ? -1 : 1) * log_uniform(1e-7, 10), log_uniform(1e-3, 10),
                       log_uniform(0.1, 1e3), log_uniform(1, 1e5), log_uniform(1e2, 1e9),
                       log_uniform(1e-5, 1e-2));
        } else if (kind == 1) { /* phases of 0.3 .. 1e3 samples */
            const double h = log_uniform(1e-5, 1e-2), x = log_uniform(1e-6, 1);
            const double v = x / (h * log_uniform(0.3, 1e4)), a = v / (h * log_uniform(0.3, 1e3));
            const double j = a / (h * log_uniform(0.3, 1e3));
            l = limits(x, v, a, j, j / (h * log_uniform(0.3, 1e3)), h);
        } else if (kind == 2) { /* whole numbers of samples, off by k 1e-13 */
            const double h = 0.25e-3, x = floor(log_uniform(1, 1e6)) * 1e-6;
            const double v = x / (h * floor(log_uniform(1, 1e5))) * (1 + 1e-13 * floor(uniform(-20, 21)));
            const double a = v / (h * floor(log_uniform(1, 1e3))) * (1 + 1e-13 * floor(uniform(-20, 21)));
            const double j = a / (h * floor(log_uniform(1, 1e3))) * (1 + 1e-13 * floor(uniform(-20, 21)));
            l = limits(x, v, a, j, j / (h * floor(log_uniform(1, 100))) * (1 + 1e-13 * floor(uniform(-20, 21))), h);
        } else if (kind == 3) { /* long moves, phases up to 1e12 samples */
            const double h = log_uniform(1e-6, 1e-2), x = log_uniform(1e-3, 1e3);
            const double v = x / (h * log_uniform(1, 1e12)), a = v / (h * log_uniform(1, 1e9));
            const double j = a / (h * log_uniform(1, 1e7));
            l = limits(x, v, a, j, j / (h * log_uniform(1, 1e5)), h);
        } else if (kind == 4) { /* the paper's move, bounds around it */
            l = limits(1e-4 * pow(3000, uniform(0, 1)), 0.5, 10 * pow(4, uniform(-0.5, 0.5)),
                       2000 * pow(4, uniform(-0.5, 0.5)), log_uniform(1e4, 1e8), 0.25e-3);
        } else { /* wide log-uniform */
            l = limits((c % 2 ? -1 : 1) * log_uniform(1e-12, 1e12), log_uniform(1e-30, 1e30),
                       log_uniform(1e-30, 1e30), log_uniform(1e-30, 1e30), log_uniform(1e-30, 1e30),
                       log_uniform(1e-9, 1));
        }
        order = 3 + (int)((c / 6) % 2);
        if (order < 4) l.d_max = inf;
        if (!same_as_full(&l)) {
            if (bad < 5)
                CHECK(0, "sweep %ld: the fast path differs from the full search (x=%.17g v=%.17g "
                      "a=%.17g j=%.17g d=%.17g ts=%.17g)", c, l.distance, l.v_max, l.a_max, l.j_max,
                      l.d_max, l.ts);
            ++bad;
        }
    }
    CHECK(bad == 0, "%ld of 120000 differ", bad);
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        printf("usage: %s VECTORS_DIR\n", argv[0]);
        return 2;
    }
    if (!load_phases(argv[1])) {
        printf("FAIL: %s/plan_phases.txt is missing or incomplete\n", argv[1]);
        return 1;
    }
    test_paper_counts();
    test_optimal_vectors(argv[1]);
    test_grid_optimal_against_brute_force();
    test_low_snap_bound_against_brute_force();
    test_bounds_endpoint_sampler();
    test_errors_leave_plan();
    test_scale();
    test_edges_found_by_fuzzing();
    test_no_drift_far_out();
    test_every_call_bounded();
    test_fast_path_is_the_full_search(argv[1]);
    return check_summary();
}
