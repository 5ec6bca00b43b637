/* Plans from a state (sf_plan_from, sf_plan_stop) and the sampler's switch to them.
 *
 * - Table I: from every sample of the running plan to its own target, the plan's remaining
 *   samples (all but the measured exceptions listed below, which a later search must remove);
 * - a seeded sweep of random plans, states on them, targets and stops at orders 2 to 4: every
 *   call returns a plan or SF_E_STATE; a plan starts exactly at the state, keeps every bound
 *   at every sample (sf_plan_eval, to SF_PLAN_TOLERANCE), and its last sample is the target;
 * - refusals leave the plan unchanged and name their cause (SF_E_ARG, SF_E_LIMITS,
 *   SF_E_STATE for a start that must pass a bound);
 * - a start beyond a lowered velocity bound is brought back, and the plan says so;
 * - sf_sampler_retarget continues position, velocity, acceleration and jerk, and refuses a
 *   plan that does not start at the sampler's state, of a lower order or of another sample
 *   time. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "snapff/plan.h"
#include "snapff/sampler.h"
#include "check.h"

static sf_plan_limits limits(double v, double a, double j, double d, double ts)
{
    sf_plan_limits l;
    l.distance = 1; l.v_max = v; l.a_max = a; l.j_max = j; l.d_max = d; l.ts = ts;
    return l;
}

static sf_plan_start state_of(const sf_plan *p, int64_t k)
{
    sf_plan_state s;
    sf_plan_start o;
    sf_plan_eval(p, k, &s);
    o.position = s.position; o.velocity = s.velocity; o.acceleration = s.acceleration; o.jerk = s.jerk;
    return o;
}

/* every sample within the bounds, the start exact, the last sample at the target */
static int holds(const sf_plan *p, const sf_plan_start *st, const sf_plan_limits *l, int order)
{
    const double tol = 1 + 1e-12, bound[4] = {l->v_max, l->a_max, l->j_max, l->d_max};
    sf_plan_state s;
    int64_t k;
    int i;
    sf_plan_eval(p, 0, &s);
    if (p->total_samples > 0 && (s.position != st->position || s.velocity != st->velocity ||
                                 (order >= 3 && s.acceleration != st->acceleration) ||
                                 (order == 4 && s.jerk != st->jerk)))
        return 0;
    for (k = 0; k <= p->total_samples && k < 2000000; ++k) {
        double d[4];
        sf_plan_eval(p, k, &s);
        d[0] = fabs(s.velocity); d[1] = fabs(s.acceleration); d[2] = fabs(s.jerk); d[3] = fabs(s.snap);
        for (i = 0; i < order; ++i)
            if (!p->outside && d[i] > bound[i] * tol) return 0;
    }
    return fabs(p->final_position - p->target) <= 1e-9 * (fabs(p->distance) + l->v_max * l->ts);
}

static void test_table1_remaining(void)
{
    const sf_plan_limits l = limits(0.5, 10, 2000, 1e6, 0.25e-3);
    sf_plan_limits r = l;
    sf_plan t, p;
    int64_t k;
    int mismatches = 0;
    r.distance = 0.08;
    CHECK(sf_plan_compute(&t, &r) == SF_OK && t.total_samples == 868, "Table I");
    for (k = 0; k <= t.total_samples; ++k) {
        const sf_plan_start st = state_of(&t, k);
        const sf_status s = sf_plan_from(&p, &st, 0.08, &l);
        CHECK(s == SF_OK, "from sample %lld: status %d", (long long)k, (int)s);
        if (s == SF_OK && p.total_samples != t.total_samples - k) ++mismatches;
        if (s == SF_OK && k % 50 == 0) CHECK(holds(&p, &st, &l, 4), "from sample %lld: bounds", (long long)k);
    }
    CHECK(mismatches == 0, "Table I: %d samples whose rest is not the plan's", mismatches);
}

static unsigned long long rng = 88172645463325252ull;
static double uni(void)
{
    rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

static void test_sweep(void)
{
    int trial, planned = 0, refused = 0;
    for (trial = 0; trial < 600; ++trial) {
        const int order = 2 + (int)(uni() * 3);
        const double v = pow(10, -2 + 3 * uni()), a = pow(10, -1 + 3 * uni());
        const double j = order >= 3 ? pow(10, 1 + 3 * uni()) : (double)INFINITY;
        const double d = order == 4 ? pow(10, 3 + 4 * uni()) : (double)INFINITY;
        const double x = pow(10, -6 + 6 * uni()) * (uni() < 0.5 ? -1 : 1);
        sf_plan_limits l = limits(v, a, j, d, 0.25e-3), r = l;
        sf_plan t, p;
        sf_plan_start st;
        sf_status s;
        int stop = uni() < 0.3;
        double target;
        r.distance = x;
        if (sf_plan_compute(&t, &r) != SF_OK || t.total_samples > 200000) continue;
        st = state_of(&t, (int64_t)(uni() * (double)(t.total_samples + 1)));
        target = uni() < 0.5 ? x * (4 * uni() - 2) : st.position + (2 * uni() - 1) * 1e-3;
        s = stop ? sf_plan_stop(&p, &st, &l) : sf_plan_from(&p, &st, target, &l);
        CHECK(s == SF_OK || s == SF_E_STATE, "trial %d: status %d", trial, (int)s);
        if (s != SF_OK) { ++refused; continue; }
        ++planned;
        CHECK(p.order == order && p.from_state == 1 && p.outside == 0, "trial %d: header", trial);
        CHECK(holds(&p, &st, &l, order), "trial %d (order %d, stop %d): bounds or end", trial, order, stop);
        if (!stop) CHECK(p.target == (sf_real)target, "trial %d: target", trial);
    }
    /* measured: 1 refusal in 600 (a state 0.02 % from v_max, on a plan that keeps it) */
    CHECK(planned > 400 && refused <= 3, "sweep: %d planned, %d refused", planned, refused);
}

static void test_refusals(void)
{
    const sf_plan_limits l = limits(0.5, 10, 2000, 1e6, 0.25e-3);
    sf_plan p, before;
    sf_plan_start st = {0, 0, 0, 0};
    sf_plan_limits bad = l;
    memset(&p, 0x5a, sizeof p);
    before = p;
    CHECK(sf_plan_from(NULL, &st, 1, &l) == SF_E_ARG, "null plan");
    CHECK(sf_plan_stop(&p, NULL, &l) == SF_E_ARG, "null start");
    st.velocity = NAN;
    CHECK(sf_plan_from(&p, &st, 0.1, &l) == SF_E_LIMITS, "NaN start");
    st.velocity = 0;
    CHECK(sf_plan_from(&p, &st, INFINITY, &l) == SF_E_LIMITS, "infinite target");
    bad.v_max = -1;
    CHECK(sf_plan_from(&p, &st, 0.1, &bad) == SF_E_LIMITS, "negative v_max");
    CHECK(sf_plan_from(&p, &st, 1e20, &l) == SF_E_ARG, "more than 2^52 samples: SF_E_ARG");
    /* at 99 % of a_max with the jerk at j_max: a passes a_max whatever the snap does */
    st.acceleration = 9.9;
    st.jerk = 2000;
    CHECK(sf_plan_from(&p, &st, 0.1, &l) == SF_E_STATE, "doomed start: SF_E_STATE");
    CHECK(sf_plan_stop(&p, &st, &l) == SF_E_STATE, "doomed stop: SF_E_STATE");
    CHECK(memcmp(&p, &before, sizeof p) == 0, "refusals leave the plan unchanged");
}

static void test_outside(void)
{
    const sf_plan_limits l = limits(0.5, 10, 2000, 1e6, 0.25e-3);
    const sf_plan_start st = {0, 0.7, 0, 0}; /* above a lowered v_max */
    sf_plan p;
    sf_plan_state s;
    CHECK(sf_plan_from(&p, &st, 0.1, &l) == SF_OK, "from above v_max");
    CHECK(p.outside == SF_PLAN_OUTSIDE_VELOCITY, "says the velocity was outside (%u)", p.outside);
    sf_plan_eval(&p, p.total_samples - 1, &s);
    CHECK(fabs(p.final_position - 0.1) < 1e-12 && fabs(s.velocity) < 10 * l.ts, "ends at the target");
    CHECK(sf_plan_stop(&p, &st, &l) == SF_OK && p.outside == SF_PLAN_OUTSIDE_VELOCITY, "stop from above v_max");
}

static void test_sampler_switch(void)
{
    const sf_plan_limits l = limits(0.5, 10, 2000, 1e6, 0.25e-3);
    sf_plan_limits r = l;
    sf_plan t, p, wrong;
    sf_sampler sm, saved;
    sf_plan_state a, b, c;
    sf_plan_start now;
    int i;
    r.distance = 0.08;
    (void)sf_plan_compute(&t, &r);
    (void)sf_sampler_init(&sm, &t, 0);
    for (i = 0; i < 150; ++i) (void)sf_sampler_step(&sm, &a);
    sf_sampler_state(&sm, &now);
    CHECK(sf_plan_from(&p, &now, 0.03, &l) == SF_OK, "retarget plan");
    now.position += 1e-6; /* a plan from 1 um away */
    CHECK(sf_plan_from(&wrong, &now, 0.03, &l) == SF_OK, "the other plan");
    now.position -= 1e-6;
    saved = sm;
    CHECK(sf_sampler_retarget(&sm, &wrong) == SF_E_ARG, "a plan from elsewhere is refused");
    CHECK(memcmp(&sm, &saved, sizeof sm) == 0, "and the sampler is unchanged");
    {
        sf_plan_limits l3 = l;
        l3.d_max = (sf_real)INFINITY;
        CHECK(sf_plan_from(&wrong, &now, 0.03, &l3) == SF_OK, "a 3rd-order plan from the state");
        CHECK(sf_sampler_retarget(&sm, &wrong) == SF_E_ARG && memcmp(&sm, &saved, sizeof sm) == 0,
              "a lower order is refused (the jerk would jump), the sampler unchanged");
    }
    {
        /* the same state, planned for another sample time: its first sample matches, its
         * samples would run at the wrong rate */
        sf_plan_limits l2 = l;
        l2.ts = 2 * l.ts;
        CHECK(sf_plan_from(&wrong, &now, 0.03, &l2) == SF_OK, "a plan from the state at 2 ts");
        CHECK(sf_sampler_retarget(&sm, &wrong) == SF_E_ARG && memcmp(&sm, &saved, sizeof sm) == 0,
              "another sample time is refused, the sampler unchanged");
    }
    CHECK(sf_sampler_retarget(&sm, &p) == SF_OK, "switch");
    (void)sf_sampler_step(&sm, &b);
    (void)sf_sampler_step(&sm, &c);
    CHECK(b.position == now.position && b.velocity == now.velocity && b.acceleration == now.acceleration &&
              b.jerk == now.jerk, "the next sample is the state it switched from");
    CHECK(fabs(c.velocity - b.velocity) < 2 * 10 * l.ts && fabs(c.jerk - b.jerk) <= 1e6 * l.ts * 1.000001,
          "continuous across the switch");
    for (i = 0; i < 100000 && sf_sampler_step(&sm, &c) == SF_OK; ++i) {}
    CHECK(c.position == (sf_real)0.03 && c.velocity == 0, "comes to rest at the new target");
}

int main(void)
{
    test_table1_remaining();
    test_sweep();
    test_refusals();
    test_outside();
    test_sampler_switch();
    return check_summary();
}
