/* Fig. 8 feedforward: zero rigid-body servo error through the closed loop (both snap
 * sources, with and without the snap path), step == process bit for bit, the second
 * difference of a known sequence, delays, friction, and errors that leave the filter alone. */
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
    bad = good; bad.coulomb = -1; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "coulomb < 0");
    /* status.h: a physical quantity that is NaN or infinite is SF_E_LIMITS, a non-finite
     * coefficient (the snap gain) SF_E_NUMERIC */
    bad = good; bad.ts = (double)NAN; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "ts NaN");
    bad = good; bad.ts = (double)INFINITY; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "ts inf");
    bad = good; bad.mass = (double)INFINITY; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "mass inf");
    bad = good; bad.mass = (double)NAN; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "mass NaN");
    bad = good; bad.viscous = (double)NAN; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "viscous NaN");
    bad = good; bad.coulomb = (double)INFINITY; CHECK(sf_ff_init(&ff, &bad) == SF_E_LIMITS, "coulomb inf");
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
    test_errors_leave_filter();
    return check_summary();
}
