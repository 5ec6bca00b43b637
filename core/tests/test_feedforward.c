/* Fig. 8 feedforward: zero rigid-body servo error through the closed loop (both snap
 * sources, with and without the snap path), step == process bit for bit, the second
 * difference of a known sequence, delays, friction, block I against its closed form (exact
 * return after a sequence and its negation, both ends of the integers' range, the ts range),
 * non-finite inputs, and errors that leave the filter alone. The long runs (moves of 1e6 to
 * 2e8 samples, 1e8 samples back and forth) are test_ff_long.c. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "snapff/feedforward.h"
#include "snapff/loop.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"

#include "check.h"

static const double TS = 0.25e-3;

static sf_ff_config config(double mass, double delta, sf_ff_snap_source src, unsigned d)
{
    sf_ff_config c;
    memset(&c, 0, sizeof c);
    c.mass = mass;
    c.snap_gain = delta;
    c.ts = TS;
    c.snap_source = src;
    c.measurement_delay = d;
    return c;
}

enum { PRE = 50, POST = 400, NMAX = 2000 };

/* The Table I move (4th order), padded with rest, as acceleration and exact snap. */
static size_t table1(double *acc, double *snap)
{
    sf_plan p;
    sf_plan_limits l = {0.08, 0.5, 10, 2000, 1e6, 0.25e-3};
    sf_sampler sm;
    size_t n;
    sf_plan_compute(&p, &l);
    n = (size_t)(PRE + p.total_samples + POST);
    sf_sampler_init(&sm, &p, -PRE);
    sf_sampler_process(&sm, NULL, NULL, acc, NULL, snap, n);
    return n;
}

static void test_rigid_body_zero_error(void)
{
    static double acc[NMAX], snap[NMAX], f[NMAX], r[NMAX], e[NMAX];
    const size_t n = table1(acc, snap);
    int src, with_snap;
    for (src = 0; src < 2; ++src)
        for (with_snap = 0; with_snap < 2; ++with_snap) {
            sf_ff ff;
            sf_loop lp;
            sf_loop_config lc;
            sf_loop_signals sig;
            double peak = 0;
            size_t k;
            /* rigid body: delta = 0 is its snap gain; the snap path's delays stay on */
            sf_ff_config c = config(10, 0, (sf_ff_snap_source)src, 0);
            (void)with_snap;
            CHECK(sf_ff_init(&ff, &c) == SF_OK, "init");
            sf_ff_process(&ff, acc, snap, f, r, NULL, n);
            memset(&lc, 0, sizeof lc);
            lc.plant.n_blocks = 1;
            CHECK(sf_plant_rigid_block(&lc.plant.block[0], 10, TS) == SF_OK, "rigid block");
            lc.controller.n_sections = 1;
            lc.controller.section[0].b0 = 3e5; lc.controller.section[0].b1 = -2.8e5;
            lc.controller.section[0].a1 = -0.5;
            lc.force_limit = (double)INFINITY;
            CHECK(sf_loop_init(&lp, &lc) == SF_OK, "loop");
            memset(&sig, 0, sizeof sig);
            sig.error = e;
            sf_loop_process(&lp, r, f, NULL, &sig, n);
            for (k = 0; k < n; ++k) peak = fmax(peak, fabs(e[k]));
            CHECK(peak < 1e-12, "source %d: rigid-body servo error %.3g m", src, peak);
            CHECK(fabs(r[n - 1] - 0.08) < 1e-6, "position reference reaches the target (%.9g)", r[n - 1]);
        }
}

static void test_step_equals_process(void)
{
    static double acc[NMAX], snap[NMAX], f[NMAX], r[NMAX], v[NMAX];
    const size_t n = table1(acc, snap);
    int src;
    for (src = 0; src < 2; ++src) {
        sf_ff a, b;
        sf_ff_config c = config(10, -5.35e-7, (sf_ff_snap_source)src, 3);
        size_t k;
        int diff = 0;
        c.viscous = 20;
        c.coulomb = 1.5;
        sf_ff_init(&a, &c);
        b = a;
        sf_ff_process(&a, acc, snap, f, r, v, n);
        for (k = 0; k < n; ++k) {
            sf_ff_out o;
            sf_ff_step(&b, acc[k], snap[k], &o);
            diff += o.force != f[k] || o.position != r[k] || o.velocity != v[k];
        }
        CHECK(diff == 0, "source %d: %d samples differ between step and process", src, diff);
    }
}

static void test_second_difference_and_delays(void)
{
    /* a[k] = k^2 ts^2: second difference = 2 exactly; force = m a[k-1] + delta * 2 */
    sf_ff ff;
    sf_ff_config c = config(2, 0.5, SF_FF_DIFFERENCE, 2);
    sf_ff_out o;
    double pos[12];
    int k;
    CHECK(sf_ff_init(&ff, &c) == SF_OK, "init");
    for (k = 0; k < 12; ++k) {
        const double a = (double)k * k * TS * TS;
        const double a_prev = (double)(k - 1) * (k - 1) * TS * TS;
        sf_ff_step(&ff, a, 0, &o);
        pos[k] = o.position;
        if (k >= 2) CHECK(fabs(o.force - (2 * a_prev + 0.5 * 2)) < 1e-12, "k=%d force %.17g", k, o.force);
    }
    /* position: block I of a, delayed by 1 (differences) + 2 (measurement) samples */
    {
        sf_ff g;
        sf_ff_config c0 = config(2, 0, SF_FF_EXACT, 0);
        sf_ff_init(&g, &c0);
        for (k = 0; k < 12; ++k) {
            sf_ff_step(&g, (double)k * k * TS * TS, 0, &o);
            if (k + 3 < 12) CHECK(o.position == pos[k + 3], "k=%d delayed position", k);
        }
    }
}

static void test_friction_sign(void)
{
    sf_ff ff;
    sf_ff_config c = config(1, 0, SF_FF_EXACT, 0);
    sf_ff_out o;
    int k;
    c.viscous = 10;
    c.coulomb = 2;
    sf_ff_init(&ff, &c);
    sf_ff_step(&ff, -1.0, 0, &o);
    CHECK(o.force == -1.0, "at rest: no friction term (%g)", o.force);
    for (k = 0; k < 5; ++k) sf_ff_step(&ff, -1.0, 0, &o);
    CHECK(fabs(o.force - (-1.0 + 10 * o.velocity - 2)) < 1e-15 && o.velocity < 0, "moving backwards");
}

/* The other terms, against their definitions: the jerk as the central difference about the
 * delayed sample (difference source) or as given (exact source), the offset at rest too, the
 * smoothed sign, negative gains; the paper's two terms unchanged, bit for bit, when the other
 * gains are 0; a jerk gain with sf_ff_step and the exact source gives NaN, not a wrong force. */
static void test_terms(void)
{
    enum { N = 400 };
    static double acc[N], jerk[N], snap[N], f2[N], f6[N], p6[N], v6[N];
    int src;
    size_t k;
    for (k = 0; k < N; ++k) {
        const double t = (double)k * TS;
        acc[k] = k < 20 ? 0.0 : 3.0 * sin(40.0 * t) - 1.0;
        jerk[k] = k < 20 ? 0.0 : 120.0 * cos(40.0 * t);
        snap[k] = k < 20 ? 0.0 : -4800.0 * sin(40.0 * t);
    }
    for (src = 0; src < 2; ++src) {
        sf_ff a, b;
        sf_ff_config c2 = config(2, -3e-6, (sf_ff_snap_source)src, 1), c6 = c2;
        c6.viscous = -7;
        c6.coulomb = 1.5;
        c6.jerk_gain = 2e-3;
        c6.offset = -9.81;
        c6.coulomb_velocity = src == SF_FF_DIFFERENCE ? 0.0 : 0.02;
        CHECK(sf_ff_init(&a, &c2) == SF_OK && sf_ff_init(&b, &c6) == SF_OK, "init");
        sf_ff_process(&a, acc, snap, f2, NULL, NULL, N);
        sf_ff_process_jerk(&b, acc, jerk, snap, f6, p6, v6, N);
        for (k = 2; k < N; ++k) {
            const double j = src == SF_FF_DIFFERENCE ? (acc[k] - acc[k - 2]) / (2 * TS) : jerk[k];
            const double x = v6[k] / 0.02;
            const double sg = c6.coulomb_velocity == 0 ? (v6[k] > 0) - (v6[k] < 0)
                                                       : (x > 1 ? 1 : (x < -1 ? -1 : x));
            const double want = f2[k] - 7 * v6[k] + 1.5 * sg + 2e-3 * j - 9.81;
            CHECK(fabs(f6[k] - want) <= 1e-12 * (fabs(want) + 10), "src %d k=%zu: force %.17g, want %.17g", src,
                  k, f6[k], want);
        }
        CHECK(f6[0] == -9.81 && v6[0] == 0, "src %d: at rest only the offset (%g)", src, f6[0]);
        {   /* the paper's two terms through sf_ff_step_jerk: what sf_ff_process gives, bit for bit */
            sf_ff_out o;
            CHECK(sf_ff_init(&a, &c2) == SF_OK, "init");
            for (k = 0; k < N; ++k) {
                sf_ff_step_jerk(&a, acc[k], jerk[k], snap[k], &o);
                CHECK(memcmp(&o.force, &f2[k], sizeof o.force) == 0, "src %d k=%zu: two terms not bit-identical",
                      src, k);
            }
        }
    }
    {
        sf_ff ff;
        sf_ff_out o;
        sf_ff_config c = config(2, 0, SF_FF_EXACT, 0);
        c.jerk_gain = 1e-3;
        CHECK(sf_ff_init(&ff, &c) == SF_OK, "init");
        sf_ff_step(&ff, 1.0, 0, &o);
        CHECK(isnan(o.force), "exact source, jerk gain, no jerk: NaN (%g)", o.force);
    }
}

/* sf_ff_set_gains: the state kept (the same positions as a filter that ran with the new gains
 * from the start, and the force of its terms), the contract's refusals with the filter left as
 * it was, and another ts, source or delay refused. */
static void test_set_gains(void)
{
    sf_ff a, b, before;
    sf_ff_config c1 = config(10, -5e-7, SF_FF_DIFFERENCE, 1), c2 = c1, bad;
    sf_ff_out oa, ob;
    int k;
    c2.mass = 10.5;
    c2.snap_gain = -8e-7;
    c2.viscous = 20;
    CHECK(sf_ff_init(&a, &c1) == SF_OK && sf_ff_init(&b, &c2) == SF_OK, "init");
    for (k = 0; k < 100; ++k) {
        const double acc = k < 50 ? 3.0 : -3.0;
        if (k == 40) CHECK(sf_ff_set_gains(&a, &c2) == SF_OK, "set gains");
        sf_ff_step(&a, acc, 0, &oa);
        sf_ff_step(&b, acc, 0, &ob);
        CHECK(oa.position == ob.position && oa.velocity == ob.velocity, "k=%d: state kept", k);
        if (k >= 40) CHECK(oa.force == ob.force, "k=%d: the new gains' force", k);
    }
    before = a;
    bad = c2; bad.mass = -1; CHECK(sf_ff_set_gains(&a, &bad) == SF_E_LIMITS, "mass < 0");
    bad = c2; bad.snap_gain = (double)NAN; CHECK(sf_ff_set_gains(&a, &bad) == SF_E_NUMERIC, "delta NaN");
    bad = c2; bad.ts = 2 * TS; CHECK(sf_ff_set_gains(&a, &bad) == SF_E_ARG, "another ts");
    bad = c2; bad.snap_source = SF_FF_EXACT; CHECK(sf_ff_set_gains(&a, &bad) == SF_E_ARG, "another source");
    bad = c2; bad.measurement_delay = 2; CHECK(sf_ff_set_gains(&a, &bad) == SF_E_ARG, "another delay");
    CHECK(sf_ff_set_gains(NULL, &c2) == SF_E_ARG && sf_ff_set_gains(&a, NULL) == SF_E_ARG, "null");
    CHECK(memcmp(&a, &before, sizeof a) == 0, "filter unchanged after refusals");
}

/* Block I of a constant acceleration a from rest: p[n] = a ts^2 n^2 / 2, v[n] = a ts n; the
 * reference is exact to rounding at any length and any size of the integers (the position
 * crosses 2^127 units, where the conversion moves to the high words, at ts = 1e-8). Tiny
 * accelerations (below 2^-18 m/s^2) are truncated to q = 2^-70 m/s^2: at most 2^-71 T^2 m. */
static void test_block_i_closed_form(void)
{
    static const double cases[][3] = {/* ts, a, samples */
        {0.25e-3, 10, 4000}, {0.25e-3, -3.7, 12345}, {1e-6, 0.123456789, 3000000},
        {1e-8, 1e6, 2000000}, {1e-8, -1e6, 2000000}, {1e3, 1e-3, 1000}, {1e-3, 5e-6, 10000}};
    size_t i;
    for (i = 0; i < sizeof cases / sizeof cases[0]; ++i) {
        const double ts = cases[i][0], a = cases[i][1], n = cases[i][2];
        sf_ff ff;
        sf_ff_config c = config(0, 0, SF_FF_EXACT, 0);
        sf_ff_out o;
        long k;
        double p, v, worst = 0;
        c.ts = ts;
        CHECK(sf_ff_init(&ff, &c) == SF_OK, "init ts %g", ts);
        for (k = 0; k < (long)n; ++k) {
            sf_ff_step(&ff, a, 0, &o);
            if (k % 997 == 0) { /* the position of sample k holds a[0..k-1] */
                const double want = a * ts * ts * (double)k * (double)k / 2;
                if (want != 0) worst = fmax(worst, fabs(o.position - want) / fabs(want));
                else CHECK(o.position == 0, "k = 0: %g", o.position);
            }
        }
        sf_ff_step(&ff, 0, 0, &o);
        p = a * ts * ts * n * n / 2;
        v = a * ts * n;
        CHECK(fabs(o.position - p) <= 1e-15 * fabs(p), "ts %g a %g: p %.17g, want %.17g", ts, a, o.position, p);
        CHECK(fabs(o.velocity - v) <= 1e-15 * fabs(v), "ts %g a %g: v %.17g, want %.17g", ts, a, o.velocity, v);
        CHECK(worst <= 1e-15, "ts %g a %g: worst relative error along the way %.3g", ts, a, worst);
    }
    {   /* below 2^-18 m/s^2: truncated towards zero, by less than 2^-71 T^2 m over T */
        sf_ff ff;
        sf_ff_config c = config(0, 0, SF_FF_EXACT, 0);
        sf_ff_out o;
        const double a = 1e-9, ts = 1e-3, n = 1e5, T = n * ts;
        long k;
        c.ts = ts;
        sf_ff_init(&ff, &c);
        for (k = 0; k < (long)n; ++k) sf_ff_step(&ff, a, 0, &o);
        sf_ff_step(&ff, 0, 0, &o);
        CHECK(o.position <= a * T * T / 2 * (1 + 1e-15) && o.position >= a * T * T / 2 - ldexp(T * T, -71),
              "a 1e-9 over %g s: error %.3g m, bound %.3g m", T, o.position - a * T * T / 2, ldexp(T * T, -71));
    }
}

/* A sequence that sums to zero leaves block I's velocity exactly zero, and the same sequence
 * negated brings the position exactly back: the state equals a fresh filter's, bit for bit. */
static void test_exact_return(void)
{
    enum { N = 20000 };
    static double acc[N], neg[N];
    unsigned seed = 12345u;
    size_t k;
    int src;
    for (k = 0; k < N / 2; ++k) { /* random accelerations of every magnitude, then mirrored */
        seed = seed * 1103515245u + 12345u;
        acc[k] = ldexp((double)(seed >> 8) / 16777216.0 - 0.5, (int)(seed % 60u) - 40);
        acc[N - 1 - k] = -acc[k];
    }
    for (k = 0; k < N; ++k) neg[k] = -acc[k];
    for (src = 0; src < 2; ++src) {
        sf_ff ff, fresh;
        sf_ff_config c = config(10, -5.35e-7, (sf_ff_snap_source)src, 2);
        sf_ff_out o;
        c.viscous = 3;
        c.coulomb = 0.5;
        memset(&ff, 0, sizeof ff);
        memset(&fresh, 0, sizeof fresh);
        sf_ff_init(&ff, &c);
        sf_ff_init(&fresh, &c);
        sf_ff_process(&ff, acc, NULL, NULL, NULL, NULL, N);
        CHECK(ff.v[0] == 0 && ff.v[1] == 0, "source %d: velocity words %llx %llx", src,
              (unsigned long long)ff.v[1], (unsigned long long)ff.v[0]);
        sf_ff_process(&ff, neg, NULL, NULL, NULL, NULL, N);
        for (k = 0; k < SF_FF_DELAY_LINE; ++k) sf_ff_step(&ff, 0, 0, &o);
        CHECK(o.position == 0 && o.velocity == 0 && o.force == 0, "source %d: at rest p %g v %g f %g",
              src, o.position, o.velocity, o.force);
        fresh.head = ff.head;
        CHECK(memcmp(&ff, &fresh, sizeof ff) == 0, "source %d: state back to the start, bit for bit", src);
    }
}

/* A non-finite or too large acceleration poisons block I until reset (documented; the core
 * checks nothing); reset gives back a fresh filter. */
static void test_non_finite_poisons_until_reset(void)
{
    const double bad[] = {(double)NAN, (double)INFINITY, -(double)INFINITY, SF_FF_ACC_MAX, -1e300};
    size_t i;
    for (i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        sf_ff ff, fresh;
        sf_ff_config c = config(10, -5e-7, SF_FF_DIFFERENCE, 0);
        sf_ff_out o;
        int k, all_nan = 1;
        memset(&ff, 0, sizeof ff);
        memset(&fresh, 0, sizeof fresh);
        sf_ff_init(&ff, &c);
        sf_ff_init(&fresh, &c);
        sf_ff_step(&ff, 1.0, 0, &o);
        sf_ff_step(&ff, bad[i], 0, &o);
        sf_ff_step(&ff, 0.5, 0, &o); /* the reference of the sample before, delayed by the lag */
        for (k = 0; k < 100; ++k) {
            sf_ff_step(&ff, 0.5, 0, &o);
            all_nan &= isnan(o.position) && isnan(o.velocity);
        }
        CHECK(all_nan, "input %g: position and velocity NaN until reset", bad[i]);
        CHECK(isfinite(o.force), "input %g: the force is finite again once the differences pass", bad[i]);
        sf_ff_reset(&ff);
        CHECK(memcmp(&ff, &fresh, sizeof ff) == 0, "input %g: reset gives a fresh filter", bad[i]);
    }
    {   /* the largest acceleration held */
        sf_ff ff;
        sf_ff_config c = config(0, 0, SF_FF_EXACT, 0);
        sf_ff_out o;
        const double a = nextafter(SF_FF_ACC_MAX, 0);
        sf_ff_init(&ff, &c);
        sf_ff_step(&ff, -a, 0, &o);
        sf_ff_step(&ff, 0, 0, &o);
        CHECK(fabs(o.velocity + a * TS) <= 1e-15 * a * TS && fabs(o.position + a * TS * TS / 2) <= 1e-15 * a * TS * TS / 2,
              "a = -(2^55 - ulp): v %.17g p %.17g", o.velocity, o.position);
    }
}

/* ts: the range SF_FF_TS_MIN .. SF_FF_TS_MAX; outside, 1/ts^2 or ts^2 2^64 would overflow
 * (1e-300, 1e195) or the units fall below the normal range. */
static void test_ts_range(void)
{
    static const double bad[] = {1e-300, 1e-160, 1e-9, 1e4, 1e160, 1e195, -1e-3, 5e-324};
    sf_ff ff, before;
    sf_ff_config c = config(10, -5e-7, SF_FF_DIFFERENCE, 0);
    sf_ff_out o;
    size_t i;
    c.ts = SF_FF_TS_MIN;
    CHECK(sf_ff_init(&ff, &c) == SF_OK, "ts = SF_FF_TS_MIN accepted");
    sf_ff_step(&ff, 1, 0, &o);
    sf_ff_step(&ff, 3, 0, &o); /* second difference 1: the snap is 1 / ts^2 = 1e16 m/s^4 */
    CHECK(fabs(o.force - (10 - 5e-7 / (c.ts * c.ts))) <= 1e-15 * 5e9, "ts min: force %.17g", o.force);
    c.ts = SF_FF_TS_MAX;
    CHECK(sf_ff_init(&ff, &c) == SF_OK, "ts = SF_FF_TS_MAX accepted");
    sf_ff_step(&ff, 1, 0, &o);
    sf_ff_step(&ff, 1, 0, &o);
    sf_ff_step(&ff, 0, 0, &o);
    CHECK(o.position == 1e6 / 2, "ts max: position %.17g after one sample of 1 m/s^2", o.position);
    before = ff;
    for (i = 0; i < sizeof bad / sizeof bad[0]; ++i) {
        c.ts = bad[i];
        CHECK(sf_ff_init(&ff, &c) == SF_E_LIMITS, "ts %g refused", bad[i]);
    }
    CHECK(memcmp(&ff, &before, sizeof ff) == 0, "filter unchanged after refused ts");
}

static void test_errors_leave_filter(void)
{
    sf_ff ff, before;
    sf_ff_config good = config(10, -5e-7, SF_FF_DIFFERENCE, 0), bad;
    sf_ff_out o;
    CHECK(sf_ff_init(&ff, &good) == SF_OK, "init");
    sf_ff_step(&ff, 1.0, 0, &o);
    before = ff;
    bad = good; bad.ts = 0; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "ts 0");
    bad = good; bad.mass = -1; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "mass < 0");
    bad = good; bad.snap_gain = (double)NAN; CHECK(sf_ff_init(&ff, &bad) == SF_E_NUMERIC, "delta NaN");
    bad = good; bad.measurement_delay = SF_FF_DELAY_LINE; CHECK(sf_ff_init(&ff, &bad) == SF_E_ARG, "delay");
    bad = good; bad.snap_source = (sf_ff_snap_source)7; CHECK(sf_ff_init(&ff, &bad) == SF_E_ARG, "source");
    bad = good; bad.coulomb_velocity = -1; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "coulomb_velocity < 0");
    bad = good; bad.coulomb_velocity = 1e-320; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "1 / coulomb_velocity inf");
    /* status.h: a physical quantity that is NaN or infinite is SF_E_LIMITS, a non-finite
     * coefficient (the snap gain) SF_E_NUMERIC */
    bad = good; bad.ts = (double)NAN; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "ts NaN");
    bad = good; bad.ts = (double)INFINITY; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "ts inf");
    bad = good; bad.mass = (double)INFINITY; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "mass inf");
    bad = good; bad.mass = (double)NAN; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "mass NaN");
    bad = good; bad.viscous = (double)NAN; CHECK(sf_ff_init(&ff, &bad) == SF_E_NUMERIC, "viscous NaN");
    bad = good; bad.coulomb = (double)INFINITY; CHECK(sf_ff_init(&ff, &bad) == SF_E_NUMERIC, "coulomb inf");
    bad = good; bad.jerk_gain = (double)NAN; CHECK(sf_ff_init(&ff, &bad) == SF_E_NUMERIC, "jerk gain NaN");
    bad = good; bad.offset = (double)-INFINITY; CHECK(sf_ff_init(&ff, &bad) == SF_E_NUMERIC, "offset -inf");
    bad = good; bad.snap_gain = (double)-INFINITY; CHECK(sf_ff_init(&ff, &bad) == SF_E_NUMERIC, "delta -inf");
    CHECK(sf_ff_init(NULL, &good) == SF_E_ARG && sf_ff_init(&ff, NULL) == SF_E_ARG, "null");
    CHECK(memcmp(&ff, &before, sizeof ff) == 0, "filter unchanged after failed init");
}

int main(void)
{
    test_rigid_body_zero_error();
    test_step_equals_process();
    test_second_difference_and_delays();
    test_friction_sign();
    test_terms();
    test_set_gains();
    test_block_i_closed_form();
    test_exact_return();
    test_non_finite_poisons_until_reset();
    test_ts_range();
    test_errors_leave_filter();
    return check_summary();
}
