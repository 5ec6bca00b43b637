/* Block I over long runs, through the planner's sampler and the Fig. 8 filter:
 *   - moves of 2e6 to 2e8 samples end on the planned position (to 1e-15 relative);
 *   - 1e8 samples of back-and-forth moves (orders 2, 3 and 4): no drift, and at rest after
 *     every return the filter's state is exactly that of a fresh filter, bit for bit;
 *   - 4th-order plans whose sampled acceleration does not sum to exactly zero (the sampler
 *     evaluates the second half's polynomials, which round differently from the first
 *     half's): block I then keeps the rigid body's residual velocity (1e-19 m/s); the same
 *     plans with the second half mirrored from the first come back exactly.
 * It prints what it measures. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "snapff/feedforward.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"

#include "check.h"

enum { REST = 100 }; /* rest samples after a move: more than the delay line */

static sf_ff_config fig8(double ts)
{
    sf_ff_config c;
    memset(&c, 0, sizeof c);
    c.mass = 10;
    c.snap_gain = -5.35e-7;
    c.ts = ts;
    c.snap_source = SF_FF_DIFFERENCE;
    c.measurement_delay = 2;
    c.viscous = 20;
    c.coulomb = 1.5;
    return c;
}

/* A rest-to-rest move through the sampler, then REST samples at rest; the last output. */
static sf_ff_out run_move(sf_ff *ff, const sf_plan *p)
{
    sf_sampler sm;
    sf_plan_state s;
    sf_ff_out o;
    int64_t k;
    sf_sampler_init(&sm, p, 0);
    for (k = 0; k < p->total_samples + REST; ++k) {
        sf_sampler_step(&sm, &s);
        sf_ff_step(ff, s.acceleration, s.snap, &o);
    }
    return o;
}

static int plan(sf_plan *p, int order, double x, double ts)
{
    const sf_plan_limits l = {x, 0.5, 10, order >= 3 ? 2000 : (double)INFINITY,
                              order == 4 ? 1e6 : (double)INFINITY, ts};
    return sf_plan_compute(p, &l) == SF_OK;
}

static int at_rest_fresh(const sf_ff *ff)
{
    sf_ff fresh;
    const sf_ff_config c = ff->cfg;
    memset(&fresh, 0, sizeof fresh);
    sf_ff_init(&fresh, &c);
    fresh.head = ff->head;
    return memcmp(ff, &fresh, sizeof fresh) == 0;
}

/* 2e6 .. 2e8 samples: the end of the reference against the planned distance. */
static void test_end_position(void)
{
    static const double moves[][2] = {{1, 1e-6}, {100, 1e-6}, {10, 1e-5}, {100, 1e-5}};
    size_t i;
    for (i = 0; i < sizeof moves / sizeof moves[0]; ++i) {
        const double x = moves[i][0], ts = moves[i][1];
        const sf_ff_config c = fig8(ts);
        sf_plan p;
        sf_ff ff;
        sf_ff_out o;
        CHECK(plan(&p, 4, x, ts), "plan");
        memset(&ff, 0, sizeof ff);
        CHECK(sf_ff_init(&ff, &c) == SF_OK, "init");
        o = run_move(&ff, &p);
        printf("move %g m at ts %g (%.3g samples): end error %.3g m (%.2g relative), velocity at rest %.3g m/s\n",
               x, ts, (double)p.total_samples, o.position - x, (o.position - x) / x, o.velocity);
        CHECK(fabs(o.position - x) <= 1e-15 * x, "move %g m at ts %g: end error %.3g m", x, ts, o.position - x);
        CHECK(fabs(o.velocity) <= 1e-17, "move %g m at ts %g: velocity at rest %.3g m/s", x, ts, o.velocity);
        CHECK(ff.a1 == 0 && ff.a2 == 0, "acceleration history at rest");
    }
}

/* 1e8 samples of moves there and back (order 4: 3 m, 1 m and 0.08 m, order 3: 1 m, order 2:
 * 0.3 m, at 10 kHz), each followed by rest: at the far end the reference is the target,
 * back at the start the state is a fresh filter's, bit for bit, every time. */
static void test_back_and_forth(void)
{
    static const struct { int order; double x; } moves[] = {{4, 3}, {3, 1}, {4, 0.08}, {2, 0.3}, {4, 1}};
    enum { M = sizeof moves / sizeof moves[0] };
    const double ts = 1e-4;
    const sf_ff_config c = fig8(ts);
    sf_plan there[M], back[M];
    sf_ff ff;
    double samples = 0, worst_far = 0;
    long trips = 0, far_bad = 0, not_fresh = 0, not_zero = 0;
    size_t i;
    for (i = 0; i < M; ++i)
        CHECK(plan(&there[i], moves[i].order, moves[i].x, ts) && plan(&back[i], moves[i].order, -moves[i].x, ts),
              "plan %zu", i);
    memset(&ff, 0, sizeof ff);
    sf_ff_init(&ff, &c);
    while (samples < 1e8) {
        for (i = 0; i < M; ++i) {
            const double x = moves[i].x;
            sf_ff_out o = run_move(&ff, &there[i]);
            worst_far = fmax(worst_far, fabs(o.position - x) / x);
            far_bad += !(fabs(o.position - x) <= 1e-15 * x && o.velocity == 0 && ff.v[0] == 0 && ff.v[1] == 0);
            o = run_move(&ff, &back[i]);
            not_zero += !(o.position == 0 && o.velocity == 0 && o.force == 0);
            not_fresh += !at_rest_fresh(&ff);
            samples += (double)(2 * (there[i].total_samples + REST));
            ++trips;
        }
    }
    printf("back and forth: %ld trips, %.3g samples; at the far end worst relative error %.2g; "
           "%ld far ends off, %ld returns not at 0, %ld states not fresh\n",
           trips, samples, worst_far, far_bad, not_zero, not_fresh);
    CHECK(far_bad == 0, "%ld far ends not on the target (or moving)", far_bad);
    CHECK(not_zero == 0, "%ld returns not at 0 exactly", not_zero);
    CHECK(not_fresh == 0, "%ld returns whose state is not exactly the start", not_fresh);
}

/* The acceleration of sample k: the sampler's polynomial (mirror = 0), or its first half
 * with the second half mirrored, a[N - k] = -a[k], as a point-symmetric profile is. */
static double acceleration(const sf_plan *p, int64_t k, int mirror)
{
    sf_plan_state s;
    const int64_t n = p->total_samples;
    if (mirror && 2 * k > n) {
        if (k >= n) return 0;
        sf_plan_eval(p, n - k, &s);
        return -s.acceleration;
    }
    if (mirror && 2 * k == n) return 0;
    sf_plan_eval(p, k, &s);
    return s.acceleration;
}

static sf_ff_out run_mirrored(sf_ff *ff, const sf_plan *p, int mirror)
{
    sf_ff_out o;
    int64_t k;
    for (k = 0; k < p->total_samples + REST; ++k) sf_ff_step(ff, acceleration(p, k, mirror), 0, &o);
    return o;
}

static void test_sampler_residual(void)
{
    static const double moves[][2] = {{0.01, 2.5e-4}, {0.001, 1e-5}, {3, 1e-5}, {1, 1e-6}};
    size_t i;
    for (i = 0; i < sizeof moves / sizeof moves[0]; ++i) {
        const double x = moves[i][0], ts = moves[i][1];
        const sf_ff_config c = fig8(ts);
        sf_plan p, q;
        sf_ff ff;
        sf_ff_out o;
        int mirror;
        CHECK(plan(&p, 4, x, ts) && plan(&q, 4, -x, ts), "plan");
        for (mirror = 0; mirror < 2; ++mirror) {
            double v_far, p_back;
            memset(&ff, 0, sizeof ff);
            sf_ff_init(&ff, &c);
            o = run_mirrored(&ff, &p, mirror);
            v_far = o.velocity;
            CHECK(fabs(o.position - x) <= 1e-15 * x, "%g m at ts %g, mirror %d: far end %.3g m off", x, ts,
                  mirror, o.position - x);
            o = run_mirrored(&ff, &q, mirror);
            p_back = o.position;
            printf("%g m at ts %g, %s: velocity at the far end %.3g m/s, position back %.3g m%s\n", x, ts,
                   mirror ? "second half mirrored" : "sampler's own second half", v_far, p_back,
                   at_rest_fresh(&ff) ? ", state exactly the start" : "");
            if (mirror) {
                CHECK(v_far == 0 && p_back == 0 && at_rest_fresh(&ff), "%g m at ts %g mirrored: not exact", x, ts);
            } else {
                /* the rigid body's residual velocity: it moves the reference 1e-19 m per second */
                CHECK(fabs(v_far) <= 1e-17 && fabs(p_back) <= 1e-17 * ts * (double)(p.total_samples + REST) * 2,
                      "%g m at ts %g: residual v %.3g m/s, p %.3g m", x, ts, v_far, p_back);
                CHECK(o.velocity == 0 && ff.v[0] == 0 && ff.v[1] == 0, "%g m at ts %g: velocity back exactly 0", x, ts);
            }
        }
    }
}

int main(void)
{
    test_end_position();
    test_back_and_forth();
    test_sampler_residual();
    return check_summary();
}
