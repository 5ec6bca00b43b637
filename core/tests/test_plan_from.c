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
 *   time;
 * - sf_plan_least_time: the closed forms of a rest-to-rest move and of a stop from a cruise,
 *   no plan of the sweep shorter (at 4th order, nor than the least time to bring velocity,
 *   acceleration and jerk to 0, one derivative up), and its refusals (Ruckig's durations:
 *   tests/test_least_time.py); its profile (sf__least_profile), run phase by phase from
 *   random states: as long as the least time, at rest at the target, within the bounds; and
 *   the stop's (sf__least_stop_profile);
 * - the 4th-order bound (sf__least_time4_near) against the LP on a finer grid, a closed form
 *   and its refusals; its profile (sf__least_profile4_near) run segment by segment. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "snapff/plan.h"
#include "snapff/sampler.h"
#include "check.h"
#include "../src/least_time.h"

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
        if (order >= 3) { /* no plan is shorter than the continuous least time (within a sample
                           * of the fastest stop's time, that: there the least time has a kink
                           * where a rounding of the state moves it by up to 1e-3 samples) */
            sf_real t_least = -1, t_stop = -1;
            const sf_status ls = sf_plan_least_time(&st, target, &l, stop, &t_least);
            CHECK(ls == SF_OK || ls == SF_E_STATE, "trial %d: least time status %d", trial, (int)ls);
            if (ls == SF_OK && sf_plan_least_time(&st, 0, &l, 1, &t_stop) == SF_OK && t_least - t_stop <= l.ts)
                t_least = t_stop;
            if (ls == SF_OK)
                CHECK((double)p.total_samples * l.ts >= t_least * (1 - 1e-9), "trial %d: %lld samples, under the least time %.9g s",
                      trial, (long long)p.total_samples, t_least);
        }
        if (order == 4) { /* nor than the least time to bring velocity, acceleration and jerk to 0:
                           * the same problem one derivative up (plan_from's other bound) */
            const sf_plan_start up = {0, st.acceleration, st.jerk, 0};
            const sf_plan_limits lu = limits(a, j, d, INFINITY, l.ts);
            sf_real t_rest = -1;
            const sf_status ls = sf_plan_least_time(&up, -st.velocity, &lu, 0, &t_rest);
            if (ls == SF_OK)
                CHECK((double)p.total_samples * l.ts >= t_rest * (1 - 1e-9),
                      "trial %d: %lld samples, under the least time to rest %.9g s", trial, (long long)p.total_samples, t_rest);
            if (!stop) { /* nor than the bound with the snap bounded (the search's own, less its slack) */
                const double R = target - (double)st.position;
                const double t4 = sf__least_time4_near(R, 1e-12 * fabs(R), st.velocity, st.acceleration, st.jerk, v, a, j, d);
                if (t4 > 0)
                    CHECK((double)p.total_samples >= t4 / l.ts * (1 - 1e-9) - 1e-6,
                          "trial %d: %lld samples, under the 4th-order bound %.9g s", trial, (long long)p.total_samples, t4);
            }
        }
    }
    /* measured: 1 refusal in 600 (a state 0.02 % from v_max, on a plan that keeps it) */
    CHECK(planned > 400 && refused <= 3, "sweep: %d planned, %d refused", planned, refused);
}

/* sf_plan_least_time against closed forms; its refusals */
static void test_least_time(void)
{
    const double V = 0.5, A = 4, J = 100; /* V > A^2/J: the acceleration plateaus */
    sf_plan_limits l = limits(V, A, J, INFINITY, 1e-3);
    sf_plan_start st = {0.25, 0, 0, 0};
    sf_real t = -1;
    double D, v0;
    /* rest to rest, every bound reached: D/V + V/A + A/J */
    D = 2.0;
    CHECK(sf_plan_least_time(&st, 0.25 + D, &l, 0, &t) == SF_OK && fabs(t - (D / V + V / A + A / J)) <= 1e-12 * t,
          "rest to rest: %.15g s, closed form %.15g s", t, D / V + V / A + A / J);
    CHECK(sf_plan_least_time(&st, 0.25 - D, &l, 0, &t) == SF_OK && fabs(t - (D / V + V / A + A / J)) <= 1e-12 * t,
          "rest to rest, backwards: %.15g s", t);
    /* short, jerk only (D < 2 A^3/J^2): 4 arcs of (D / 2J)^(1/3) */
    D = 1e-4;
    CHECK(sf_plan_least_time(&st, 0.25 + D, &l, 0, &t) == SF_OK && fabs(t - 4 * cbrt(D / (2 * J))) <= 1e-12 * t,
          "rest to rest, short: %.15g s, closed form %.15g s", t, 4 * cbrt(D / (2 * J)));
    /* .. and far shorter, down to 1e-200 m: from rest the way grows as the first arc's time
     * cubed, and Newton's steps shrink that time by a third each (in_frame's Brent takes over
     * after 16; with Newton's 200 steps alone, 1e-120 m and less came out 1.3e-36 s) */
    for (D = 1e-20; D > 1e-201; D *= 1e-20) {
        const sf_plan_start at0 = {0, 0, 0, 0};
        CHECK(sf_plan_least_time(&at0, D, &l, 0, &t) == SF_OK && fabs(t - 4 * cbrt(D / (2 * J))) <= 1e-12 * t,
              "rest to rest over %.3g m: %.15g s, closed form %.15g s", D, t, 4 * cbrt(D / (2 * J)));
    }
    /* a stop from a cruise at v0 > A^2/J: v0/A + A/J; from rest: 0 */
    v0 = 0.3;
    st.velocity = -v0;
    CHECK(sf_plan_least_time(&st, 0, &l, 1, &t) == SF_OK && fabs(t - (v0 / A + A / J)) <= 1e-12 * t,
          "stop from a cruise: %.15g s, closed form %.15g s", t, v0 / A + A / J);
    st.velocity = 0;
    CHECK(sf_plan_least_time(&st, 0, &l, 1, &t) == SF_OK && t == 0, "stop from rest: %.3g s", t);
    CHECK(sf_plan_least_time(&st, 0.25, &l, 0, &t) == SF_OK && t == 0, "at the target: %.3g s", t);
    /* from a cruise at V with the target behind: the velocity from V to -V on the plateau
     * (2V/A + A/J, no net way), a cruise at -V, the stop from it (V/A + A/J over V (V/A + A/J)/2) */
    st.velocity = V;
    D = 0.1;
    {
        const double stop_way = V * (V / A + A / J) / 2;
        const double want = 2 * V / A + A / J + (D - stop_way) / V + V / A + A / J;
        CHECK(D > stop_way && sf_plan_least_time(&st, 0.25 - D, &l, 0, &t) == SF_OK && fabs(t - want) <= 1e-12 * t,
              "from a cruise, back: %.15g s, closed form %.15g s", t, want);
    }
    /* a target at the fastest stop's end, between its two frames' roundings (a review's case):
     * that stop's time, not a refusal; and bounds near double's least (1e-300) */
    {
        const sf_plan_limits ls = limits(1.6189870380259597, 1.071786086176638, 122.35384726529227, INFINITY, 1e-3);
        const sf_plan_start s0 = {0, 0.8878731460789138, 1.071786086176638, 0};
        const sf_plan_limits tiny = limits(1e-300, 1e-300, 1e-300, INFINITY, 1);
        const sf_plan_start s1 = {0, 0, -1e-300, 0};
        sf_real t_to = -1, t_stop = -1;
        CHECK(sf_plan_least_time(&s0, 0.38337266066012043, &ls, 0, &t_to) == SF_OK &&
                  sf_plan_least_time(&s0, 0, &ls, 1, &t_stop) == SF_OK && fabs(t_to - t_stop) <= 1e-12 * t_stop,
              "target at the stop's end: %.17g s, the stop %.17g s", t_to, t_stop);
        CHECK(sf_plan_least_time(&s1, 0, &tiny, 1, &t_stop) == SF_OK && fabs(t_stop - 1) <= 1e-12,
              "a stop at 1e-300: %.17g s (|a| / j_max = 1 s)", t_stop);
    }
    /* refusals: *seconds unchanged */
    t = 7;
    st.velocity = 1.01 * V;
    CHECK(sf_plan_least_time(&st, 0, &l, 0, &t) == SF_E_STATE && t == 7, "beyond v_max: SF_E_STATE");
    st.velocity = 0.9 * V;
    st.acceleration = A; /* braking it at once gains A^2/2J = 0.08 > 0.05 */
    CHECK(sf_plan_least_time(&st, 0, &l, 1, &t) == SF_E_STATE && t == 7, "doomed: SF_E_STATE");
    st.acceleration = 0;
    l.j_max = INFINITY;
    CHECK(sf_plan_least_time(&st, 0, &l, 0, &t) == SF_E_LIMITS && t == 7, "j_max infinite: SF_E_LIMITS");
    l.j_max = J;
    CHECK(sf_plan_least_time(&st, NAN, &l, 0, &t) == SF_E_LIMITS && t == 7, "NaN target: SF_E_LIMITS");
    CHECK(sf_plan_least_time(&st, NAN, &l, 1, &t) == SF_OK && t > 0, "a stop ignores the target");
    CHECK(sf_plan_least_time(NULL, 0, &l, 0, &t) == SF_E_ARG, "null start");
}

/* sf__least_profile's phases, run from random states in the bounds */
static void test_least_profile(void)
{
    int trial, n_ok = 0;
    for (trial = 0; trial < 3000; ++trial) {
        const double V = pow(10, -1.3 + 2 * uni()), A = pow(10, 2 * uni()), J = pow(10, 2 + 3 * uni());
        const double v0 = V * (2 * uni() - 1), a0 = uni() < 0.2 ? A * (uni() < 0.5 ? -1 : 1) : A * (2 * uni() - 1);
        const double D = (uni() < 0.5 ? -1 : 1) * pow(10, -6 + 6.5 * uni());
        double jerk[8], len[8], p = 0, v = v0, a = a0, t = 0, vpeak = fabs(v0), apeak = fabs(a0), T;
        int n, i;
        if (fabs(v0 + 0.5 * a0 * fabs(a0) / J) > V) continue;
        T = sf__least_time(D, v0, a0, V, A, J);
        n = sf__least_profile(D, v0, a0, V, A, J, jerk, len);
        CHECK(T > 0 && n > 0 && n <= 7, "trial %d: least time %.3g s, %d phases", trial, T, n);
        for (i = 0; i < n; ++i) {
            const double h = len[i], j = jerk[i];
            CHECK(h >= -1e-12 * T && (j == 0 || fabs(j) == J), "trial %d: phase %d of %.3g s, jerk %.3g", trial, i, h, j);
            if (j != 0 && a * (a + j * h) < 0) vpeak = fmax(vpeak, fabs(v - a * a / (2 * j))); /* a passes 0 */
            p += v * h + a * h * h / 2 + j * h * h * h / 6;
            v += a * h + j * h * h / 2;
            a += j * h;
            t += h;
            vpeak = fmax(vpeak, fabs(v));
            apeak = fmax(apeak, fabs(a));
        }
        CHECK(fabs(t - T) <= 1e-12 * T, "trial %d: phases %.17g s, least time %.17g s", trial, t, T);
        CHECK(fabs(p - D) <= 1e-9 * (fabs(D) + V * T) && fabs(v) <= 1e-9 * V && fabs(a) <= 1e-9 * A,
              "trial %d: ends at %.3g (of %.3g), v %.3g, a %.3g", trial, p, D, v, a);
        CHECK(vpeak <= V * (1 + 1e-12) && apeak <= A * (1 + 1e-12), "trial %d: peaks v %.17g a %.17g", trial, vpeak / V,
              apeak / A);
        /* and the stop's (sf__least_stop_profile): as long as sf__least_stop_time, at rest */
        T = sf__least_stop_time(v0, a0, V, A, J);
        n = sf__least_stop_profile(v0, a0, V, A, J, jerk, len);
        v = v0;
        a = a0;
        t = 0;
        for (i = 0; i < n; ++i) {
            v += a * len[i] + jerk[i] * len[i] * len[i] / 2;
            a += jerk[i] * len[i];
            t += len[i];
        }
        CHECK(n > 0 && fabs(t - T) <= 1e-12 * T + 1e-300 && fabs(v) <= 1e-9 * V && fabs(a) <= 1e-9 * A,
              "trial %d: the stop's phases %.17g s of %.17g s, v %.3g, a %.3g", trial, t, T, v, a);
        ++n_ok;
    }
    CHECK(n_ok > 2000, "least profile: %d trials", n_ok);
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

/* The 4th-order bound (sf__least_time4_near): against the fewest samples of the LP
 * (tests/lp_oracle.py) on a grid 4 times finer, from states of random 4th-order retargets
 * where it is above the other bounds (the first five with the velocity free, the last four
 * where the move cruises at V): no more than a fine sample (a quarter) over it (the LP holds
 * the bounds at its samples only), and within a sample under it (measured: 0.006 to 0.59
 * under over 160 such cases); the closed form of a rest-to-rest move that reaches every
 * bound, D / V + V / A + A / J + J / S; and its refusals. */
static void test_least_time4(void)
{
    /* D, v0, a0, j0, V, A, J, S, ts, the LP's samples / 4 */
    static const double c[9][10] = {
        {5.797018984516364e-05, -0.025775450920195696, 6.5730881118762463, 0, 0.25964503315239285, 7.0341498106446405, 25065.01113700405, 3053829.5885472768, 0.00049017011641804724, 27.000},
        {0.0016245029398318258, -0.074059382156359543, 5.1933180358663478, 967.01752706189473, 1.2669802090146591, 15.725497027114587, 1550.3036056888041, 228864.74026901962, 0.00091024554496333451, 46.750},
        {-0.00014883306559546571, 0.0076928339786486288, -2.7154323762092365, -334.89491986721953, 4.0918799843173677, 19.206060622253812, 1099.1877614324192, 873489.19820053969, 0.00039552739696727558, 44.000},
        {0.00031291279341644343, -0.0023485761987818879, 6.248476658249432, -10236.265415531314, 0.74487344433731328, 11.639125373105646, 47586.219805129425, 10345636.316479415, 0.00010173757069592855, 131.000},
        {-0.00022186795167322435, -0.026411673351693796, 2.7111802782725243, 1307.0683090865014, 0.081582719767517742, 11.176706653125997, 1353.7556259071985, 7920396.8906611474, 0.0001659396228597934, 81.250},
        {0.040149217755929764, 0.00011310645061119823, 0.38887684619108964, 891.34439687183317, 0.37198662173184255, 90.681159829855929, 28578.627837977245, 1097781.6715236832, 0.00087256249673156681, 148.250},
        {-0.0026499923689657793, 0.010792028765789547, 21.974484258450552, 23200.564885577689, 0.19096941301093584, 63.014050039126694, 23229.890450676383, 56650838.698486306, 0.00063143532256868125, 36.500},
        {0.0058468685136473433, 0.056957022573148539, -12.292958647647453, 0, 0.15804353163441354, 12.408507415668701, 4351.1736747551322, 3381050.1375852264, 0.00035640805068047632, 149.500},
        {-0.016448066404356858, 0.027331717968910874, -9.4783934278887294, 2191.3476027140546, 0.34401778439103958, 81.569537036996351, 97906.315397374754, 254963.28636009991, 0.00072089532305367955, 127.250},
    };
    const double V = 0.08, A = 0.5, J = 10, S = 2000, D = 0.3;
    double t;
    int i;
    for (i = 0; i < 9; ++i) {
        const double h = c[i][8], lp = c[i][9];
        t = sf__least_time4_near(c[i][0], 1e-12 * fabs(c[i][0]), c[i][1], c[i][2], c[i][3], c[i][4], c[i][5], c[i][6],
                                 c[i][7]) / h;
        CHECK(t <= lp + 0.25 && t >= lp - 1, "4th-order least time, case %d: %.6f samples, the LP's %.2f", i, t, lp);
    }
    t = sf__least_time4_near(D, 0, 0, 0, 0, V, A, J, S);
    CHECK(fabs(t - (D / V + V / A + A / J + J / S)) <= 1e-12 * t, "4th order, rest to rest: %.15g s", t);
    t = sf__least_time4_near(-D, 0, 0, 0, 0, V, A, J, S);
    CHECK(fabs(t - (D / V + V / A + A / J + J / S)) <= 1e-12 * t, "4th order, rest to rest back: %.15g s", t);
    CHECK(sf__least_time4_near(D, 0, 2 * V, 0, 0, V, A, J, S) == -1, "4th order: beyond V refused");
    CHECK(sf__least_time4_near(D, 0, 0, 0.99 * A, J, V, A, J, S) == -1, "4th order: braked past A refused");
    CHECK(sf__least_time4_near(D, 0, 0, 0, 0, V, A, J, INFINITY) == -1, "4th order: S infinite refused");
    CHECK(sf__least_time4_near(NAN, 0, 0, 0, 0, V, A, J, S) == -1, "4th order: NaN refused");
    /* its profile (sf__least_profile4_near), run segment by segment from the nine states: as
     * long as the bound, at rest at the target, within the bounds (8 points per segment) */
    for (i = 0; i < 9; ++i) {
        double sn[16], ln[16], x[4], peak[4] = {0, 0, 0, 0}, dur = 0, t4;
        int n, k, q, m;
        const double *b = c[i] + 4;
        n = sf__least_profile4_near(c[i][0], 1e-12 * fabs(c[i][0]), c[i][1], c[i][2], c[i][3], b[0], b[1], b[2], b[3], sn,
                                    ln, &t4);
        CHECK(n > 0 && n <= 16, "4th-order profile, case %d: %d segments", i, n);
        x[0] = 0;
        x[1] = c[i][1];
        x[2] = c[i][2];
        x[3] = c[i][3];
        for (k = 0; k < n && k < 16; ++k) {
            CHECK(sn[k] == 0 || fabs(fabs(sn[k]) - b[3]) <= 1e-12 * b[3], "case %d: snap %g", i, sn[k]);
            for (m = 1; m <= 8; ++m) {
                const double tt = ln[k] * m / 8;
                const double y[3] = {x[1] + tt * (x[2] + tt / 2 * (x[3] + tt / 3 * sn[k])), x[2] + tt * (x[3] + tt / 2 * sn[k]),
                                     x[3] + tt * sn[k]};
                for (q = 0; q < 3; ++q) peak[q + 1] = fmax(peak[q + 1], fabs(y[q]));
            }
            x[0] += ln[k] * (x[1] + ln[k] / 2 * (x[2] + ln[k] / 3 * (x[3] + ln[k] / 4 * sn[k])));
            x[1] += ln[k] * (x[2] + ln[k] / 2 * (x[3] + ln[k] / 3 * sn[k]));
            x[2] += ln[k] * (x[3] + ln[k] / 2 * sn[k]);
            x[3] += ln[k] * sn[k];
            dur += ln[k];
        }
        CHECK(fabs(dur - t4) <= 1e-9 * t4, "case %d: %.12g s of segments, the bound %.12g s", i, dur, t4);
        CHECK(fabs(x[0] - c[i][0]) <= 1e-9 * fabs(c[i][0]) && fabs(x[1]) <= 1e-9 * b[0] && fabs(x[2]) <= 1e-9 * b[1] &&
                  fabs(x[3]) <= 1e-9 * b[2],
              "case %d: ends at %g (target %g), %g %g %g", i, x[0], c[i][0], x[1], x[2], x[3]);
        CHECK(peak[1] <= b[0] * (1 + 1e-9) && peak[2] <= b[1] * (1 + 1e-9) && peak[3] <= b[2] * (1 + 1e-9),
              "case %d: peaks %g %g %g of the bounds", i, peak[1] / b[0], peak[2] / b[1], peak[3] / b[2]);
    }
}

int main(void)
{
    test_table1_remaining();
    test_sweep();
    test_refusals();
    test_least_time();
    test_least_profile();
    test_least_time4();
    test_outside();
    test_sampler_switch();
    return check_summary();
}
