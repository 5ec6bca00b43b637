/* Block I over long runs, through the planner's sampler and the Fig. 8 filter:
 *   - moves of 2e6 to 2e8 samples end on the planned position (to 1e-15 relative);
 *   - 1e8 samples of back-and-forth moves (orders 2, 3 and 4): no drift, and at rest after
 *     every return the filter's state is exactly that of a fresh filter, bit for bit;
 *   - 4th-order plans: the sampler evaluates the second half as the point mirror of the first,
 *     so the sampled accelerations sum to exactly zero and block I comes back exactly (as it
 *     does when the test mirrors the first half itself);
 *   - 1e8 samples of the reference axis's Table I move back and forth through sampler, Fig. 8
 *     and the closed loop (modal plant, PD): the servo error stays that of one move (no
 *     drift); at rest after the last return the filter's state is exactly the start and the
 *     loop's states come back to exactly zero (see loop_at_zero).
 * It prints what it measures. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "snapff/feedforward.h"
#include "snapff/loop.h"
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
            CHECK(v_far == 0 && p_back == 0 && at_rest_fresh(&ff), "%g m at ts %g, %s: not exact", x, ts,
                  mirror ? "mirrored" : "sampler");
        }
    }
}

/* The reference axis (10 kg; 600, 1100, 2500 Hz; damping 0.02; gains +1, -1, +1) with the PD
 * that snapff.pd_lowpass(axis, 80 Hz, ts = 0.25 ms, lowpass_hz = 400) designs. */
static void reference_loop(sf_loop *lp, double ts)
{
    static const double modes[3][2] = {{600, 1}, {1100, -1}, {2500, 1}};
    static const sf_sos_section pd[2] = {
        {6471548.067857044, -6206029.504088126, 0.0, -0.6827997248221488, 0.0},
        {0.0698557335321984, 0.1397114670643968, 0.0698557335321984, -1.2758616540728207, 0.5552845882016142}};
    sf_loop_config cfg;
    int i;
    memset(&cfg, 0, sizeof cfg);
    cfg.plant.n_blocks = 4;
    CHECK(sf_plant_rigid_block(&cfg.plant.block[0], 10, ts) == SF_OK, "rigid block");
    for (i = 0; i < 3; ++i)
        CHECK(sf_plant_mode_block(&cfg.plant.block[i + 1], 2 * 3.141592653589793 * modes[i][0], 0.02,
                                  modes[i][1] / 10, ts) == SF_OK, "mode block");
    cfg.controller.n_sections = 2;
    cfg.controller.section[0] = pd[0];
    cfg.controller.section[1] = pd[1];
    cfg.force_limit = (double)INFINITY;
    CHECK(sf_loop_init(lp, &cfg) == SF_OK, "loop init");
}

/* Every state of the loop exactly zero (the loop flushes states below the smallest normal
 * number, so that a decay does not end in a limit cycle among the subnormals). */
static int loop_at_zero(const sf_loop *lp)
{
    size_t i;
    int zero = lp->plant.y == 0;
    for (i = 0; i < SF_PLANT_MAX_BLOCKS; ++i) zero &= lp->plant.x1[i] == 0 && lp->plant.x2[i] == 0;
    for (i = 0; i < SF_SOS_MAX_SECTIONS; ++i) zero &= lp->controller.z1[i] == 0 && lp->controller.z2[i] == 0;
    for (i = 0; i < SF_LOOP_DELAY_LINE; ++i) zero &= lp->line[i] == 0;
    return zero;
}

static void test_loop_back_and_forth(void)
{
    const double ts = 2.5e-4;
    const sf_ff_config c = {10, -5.348e-7, ts, SF_FF_DIFFERENCE, 0, 0, 0, 0, 0, 0}; /* eq. 10's delta */
    const sf_plan_limits there_l = {0.08, 0.5, 10, 2000, 1e6, ts}, back_l = {-0.08, 0.5, 10, 2000, 1e6, ts};
    sf_plan there, back;
    sf_ff ff;
    sf_loop lp;
    sf_loop_out lo;
    double samples = 0, peak = 0, far = 0;
    long trips = 0;
    int64_t k;
    CHECK(sf_plan_compute(&there, &there_l) == SF_OK && sf_plan_compute(&back, &back_l) == SF_OK, "plans");
    memset(&ff, 0, sizeof ff);
    sf_ff_init(&ff, &c);
    reference_loop(&lp, ts);
    while (samples < 1e8) {
        const sf_plan *p[2] = {&there, &back};
        int leg;
        for (leg = 0; leg < 2; ++leg) {
            sf_sampler sm;
            sf_plan_state s;
            sf_ff_out o;
            sf_sampler_init(&sm, p[leg], 0);
            for (k = 0; k < p[leg]->total_samples + REST; ++k) {
                sf_sampler_step(&sm, &s);
                sf_ff_step(&ff, s.acceleration, s.snap, &o);
                sf_loop_step(&lp, o.position, o.force, 0, &lo);
                peak = fmax(peak, fabs(lo.error));
            }
            if (leg == 0) far = fmax(far, fabs(o.position - 0.08));
            samples += (double)(p[leg]->total_samples + REST);
        }
        ++trips;
    }
    for (k = 0; k < 200000 && !loop_at_zero(&lp); ++k) {
        sf_ff_out o;
        sf_ff_step(&ff, 0, 0, &o);
        sf_loop_step(&lp, o.position, o.force, 0, &lo);
    }
    printf("loop back and forth: %ld trips, %.3g samples; peak servo error %.3g m, reference at the far end "
           "off by %.2g m at most; every loop state exactly zero %ld samples after the last return\n",
           trips, samples, peak, far, (long)k);
    CHECK(peak < 30e-9, "servo error %.3g m: more than the single move's 17 nm, the loop drifted", peak);
    CHECK(far <= 1e-15 * 0.08, "reference off the target by %.3g m", far);
    CHECK(at_rest_fresh(&ff), "filter state not the start after the last return");
    CHECK(loop_at_zero(&lp), "loop states not exactly zero 2e5 samples after the last return");
}

/* The open-loop error r - P f over a move of 1e8 samples (12.5 km at 0.5 m/s, the reference
 * axis, acceleration feedforward), against the plant run beside it in more precision: its
 * rigid body in double-double arithmetic (hi + lo, about 106 bits: a long double rigid body
 * drifts by 6e-9 m here itself; __float128 finds the same 1.8e-13 m as double-double but takes a
 * minute), its modes in long double. The loop's rigid-body part comes from the second
 * difference of r and does not drift with the position, as r minus a double-precision
 * position does (printed beside it). */
typedef struct { double hi, lo; } dd;

static dd dd_norm(double hi, double lo)
{
    dd r;
    r.hi = hi + lo;
    r.lo = lo - (r.hi - hi);
    return r;
}

static dd dd_add(dd a, dd b) /* Knuth's two-sum of the high parts, then the low parts */
{
    const double s = a.hi + b.hi, bb = s - a.hi;
    return dd_norm(s, ((a.hi - (s - bb)) + (b.hi - bb)) + (a.lo + b.lo));
}

static dd dd_mul(dd a, double b) /* Dekker's exact product of a.hi and b (no FMA: -ffp-contract=off) */
{
    const double p = a.hi * b, sp = 134217729.0;
    const double ta = sp * a.hi, ah = ta - (ta - a.hi), al = a.hi - ah;
    const double tb = sp * b, bh = tb - (tb - b), bl = b - bh;
    return dd_norm(p, ((((ah * bh - p) + ah * bl) + al * bh) + al * bl) + a.lo * b);
}

static dd dd_of(double v)
{
    dd r;
    r.hi = v;
    r.lo = 0;
    return r;
}

static void test_open_loop_long(void)
{
    const double ts = 2.5e-4;
    const sf_ff_config c = {10, 0, ts, SF_FF_DIFFERENCE, 0, 0, 0, 0, 0, 0};
    const sf_plan_limits l = {12500, 0.5, 10, 2000, 1e6, ts};
    sf_plan p;
    sf_ff ff;
    sf_loop lp;
    sf_loop_out lo;
    sf_sampler sm;
    sf_plant naive;
    long double x1[SF_PLANT_MAX_BLOCKS] = {0}, x2[SF_PLANT_MAX_BLOCKS] = {0}, y_modes = 0;
    dd q1 = {0, 0}, q2 = {0, 0}, y_rigid = {0, 0}; /* the rigid body (block 0) */
    double worst = 0, worst_naive = 0, peak = 0, peak_r = 0;
    int64_t k;
    size_t i;
    CHECK(sf_plan_compute(&p, &l) == SF_OK, "plan");
    memset(&ff, 0, sizeof ff);
    sf_ff_init(&ff, &c);
    reference_loop(&lp, ts);
    naive = lp.plant;
    sf_plant_reset(&naive);
    sf_sampler_init(&sm, &p, 0);
    for (k = 0; k < p.total_samples + REST; ++k) {
        sf_plan_state s;
        sf_ff_out o;
        long double next = 0;
        const sf_plant *pl = &lp.plant;
        long double want;
        sf_sampler_step(&sm, &s);
        sf_ff_step(&ff, s.acceleration, s.snap, &o);
        sf_loop_step(&lp, o.position, o.force, 0, &lo);
        /* r - y_rigid: the high parts agree in their leading digits (exact), then the low part */
        want = ((long double)(o.position - y_rigid.hi) - (long double)y_rigid.lo) - y_modes;
        worst = fmax(worst, fabs((double)((long double)lo.open_loop_error - want)));
        worst_naive = fmax(worst_naive, fabs((double)((long double)(o.position - sf_plant_output(&naive)) - want)));
        peak = fmax(peak, fabs(lo.open_loop_error));
        peak_r = fmax(peak_r, fabs(o.position));
        sf_plant_step(&naive, o.force);
        y_rigid = dd_add(dd_add(q1, dd_mul(q2, pl->a12[0])), dd_mul(dd_of(o.force), pl->b1[0])); /* c = [1 0] */
        q1 = y_rigid;
        q2 = dd_add(q2, dd_mul(dd_of(o.force), pl->b2[0]));
        for (i = 1; i < pl->n_blocks; ++i) { /* as sf__plant_advance, in long double */
            const long double v1 = x1[i], v2 = x2[i];
            next += (long double)pl->ca1[i] * v1 + (long double)pl->ca2[i] * v2;
            x1[i] = (long double)pl->a11[i] * v1 + (long double)pl->a12[i] * v2 + (long double)pl->b1[i] * o.force;
            x2[i] = (long double)pl->a21[i] * v1 + (long double)pl->a22[i] * v2 + (long double)pl->b2[i] * o.force;
        }
        y_modes = next + ((long double)pl->cb - (long double)pl->b1[0]) * o.force; /* the modes' c b */
    }
    printf("open loop, %.3g samples to %.0f m: peak open-loop error %.3g m; off the plant in double-double by "
           "%.2g m at most (r - y in double: %.2g m)\n", (double)(p.total_samples + REST), peak_r, peak,
           worst, worst_naive);
    CHECK(p.total_samples > 100000000 - 1000000, "a move of 1e8 samples (%.3g)", (double)p.total_samples);
    CHECK(worst <= 1e-12 * peak_r, "open-loop error %.3g m off the reference plant (1e-12 of %.0f m)", worst,
          peak_r);
    CHECK(worst <= 1e-6 * peak, "open-loop error %.3g m off the reference plant: 1e-6 of its peak %.3g m",
          worst, peak);
}

int main(void)
{
    test_open_loop_long();
    test_end_position();
    test_back_and_forth();
    test_sampler_residual();
    test_loop_back_and_forth();
    return check_summary();
}
