/* Native speed of the planner and the sampler: ns per plan (4th and 3rd order, the paper's
 * move and a sweep of random moves) and ns per sample, medians of repeats; and the planner's
 * worst case: p50, p99 and max ns over 1e6 random and adversarial inputs (bounds log-uniform
 * over 1e-30..1e30, ts 1e-9..1 s, distances 1e-12..1e12 m, infinities, denormals, values at
 * the rounding tolerance, phase lengths up to the sample cap), each input timed as the
 * least of 3 runs (the machine's other work is not the planner's).
 *
 * Plans from a state (sf_plan_from to a target, sf_plan_stop): p50, p99 and max ns per call
 * over 1e6 random inputs, each the least of 3 runs: the state at a random sample of a random
 * running rest-to-rest plan (orders 3 and 4, bounds log-uniform over two to four decades
 * around the paper's), to a random target (half of the calls) or a stop (the other half); and the sampler's
 * switch to such a plan (sf_sampler_retarget), ns per call, median of repeats.
 *
 * Same-target restarts: random samples of random running plans back to their own target, how
 * many plans take exactly the running plan's remaining samples (10,000 plans of each order,
 * 8 samples each, whatever N: about 5 s).
 *
 *     bench_plan [N]    N inputs for the plans from a state (default 1e6; e.g. 1e4 to try) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "snapff/plan.h"
#include "snapff/sampler.h"

#include "bench_util.h"

#define REPS 9
#define MOVES 4096
#define SWEEP 1000000

#include "../tests/plan_random.h"

/* One input of the worst-case sweep: a quarter each of wide log-uniform values, bounds set
 * from phase lengths of 1e-3..1e16 samples, ordinary moves, and special values. */
static sf_plan_limits sweep_input(long i)
{
    sf_plan_limits l;
    const int kind = (int)(i % 4), order = 2 + (int)(u01() * 3.0);
    if (kind == 0) {
        l.distance = (u01() < 0.5 ? -1 : 1) * log_uniform(1e-12, 1e12);
        l.v_max = log_uniform(1e-30, 1e30);
        l.a_max = log_uniform(1e-30, 1e30);
        l.j_max = log_uniform(1e-30, 1e30);
        l.d_max = log_uniform(1e-30, 1e30);
        l.ts = log_uniform(1e-9, 1);
    } else if (kind == 1) {
        const double h = log_uniform(1e-9, 1), x = log_uniform(1e-12, 1e12);
        l.distance = x;
        l.ts = h;
        l.v_max = x / (h * log_uniform(1e-3, 1e16));
        l.a_max = l.v_max / (h * log_uniform(1e-3, 1e16));
        l.j_max = l.a_max / (h * log_uniform(1e-3, 1e16));
        l.d_max = l.j_max / (h * log_uniform(1e-3, 1e16));
    } else if (kind == 2) {
        l.distance = (u01() < 0.5 ? -1 : 1) * log_uniform(1e-7, 10);
        l.v_max = log_uniform(1e-3, 10);
        l.a_max = log_uniform(0.1, 1e3);
        l.j_max = log_uniform(1, 1e5);
        l.d_max = log_uniform(1e2, 1e9);
        l.ts = log_uniform(1e-5, 1e-2);
    } else {
        /* the paper's move with one or two values replaced by special ones, or scaled to
         * land a phase exactly on a whole number of samples (times 1 +- 1e-12) */
        const double sc = any_special();
        l.distance = 0.08;
        l.v_max = 0.5;
        l.a_max = 10;
        l.j_max = 2000;
        l.d_max = 1e6;
        l.ts = 0.25e-3;
        with_special(&l, sc);
        if (u01() < 0.3) l.a_max = any_special();
    }
    if (order < 4) l.d_max = (double)INFINITY;
    if (order < 3) l.j_max = (double)INFINITY;
    return l;
}

/* The worst-case sweep: prints p50, p99 and max (and the slowest input). */
static void worst_case_sweep(void)
{
    static double t[SWEEP];
    sf_plan p;
    sf_plan_limits slowest = {0, 0, 0, 0, 0, 0};
    long i, n_ok = 0;
    int r;
    volatile int64_t sink = 0;
    for (i = 0; i < SWEEP; ++i) {
        const sf_plan_limits l = sweep_input(i);
        double best = 1e30;
        for (r = 0; r < 3; ++r) {
            const double t0 = now();
            const sf_status st = sf_plan_compute(&p, &l);
            const double dt = now() - t0;
            if (dt < best) best = dt;
            if (r == 0 && st == SF_OK) {
                ++n_ok;
                sink += p.total_samples;
            }
        }
        t[i] = best * 1e9;
        if (i == 0 || t[i] > t[0]) {
            /* keep the slowest at the front while collecting */
            const double tmp = t[0];
            t[0] = t[i];
            t[i] = tmp;
            slowest = l;
        }
    }
    (void)sink;
    {
        const double worst = t[0];
        qsort(t, SWEEP, sizeof t[0], cmp_double);
        printf("native plan, worst case over %d inputs (%ld planned, the rest refused):\n"
               "  p50 %.0f ns, p99 %.0f ns, max %.0f ns (each the least of 3 runs)\n", SWEEP, n_ok,
               t[SWEEP / 2], t[SWEEP * 99 / 100], worst);
        printf("  slowest: distance=%.17g v=%.17g a=%.17g j=%.17g d=%.17g ts=%.17g\n",
               slowest.distance, slowest.v_max, slowest.a_max, slowest.j_max, slowest.d_max, slowest.ts);
    }
}

static double median_ns_per_plan(const sf_plan_limits *lim, int n)
{
    double t[REPS];
    int r, i;
    sf_plan p;
    volatile int64_t sink = 0;
    for (r = 0; r < REPS; ++r) {
        const double t0 = now();
        for (i = 0; i < MOVES; ++i) {
            sf_plan_compute(&p, &lim[i % n]);
            sink += p.total_samples;
        }
        t[r] = (now() - t0) / MOVES * 1e9;
    }
    (void)sink;
    return median(t, REPS);
}

/* One input of the plans-from-a-state sweep: a random running plan (order 3 or 4) and the
 * state at a random sample of it, with the plan's bounds; *target a random position within
 * twice the move's distance of the start, or NaN for a stop. 0 when the plan was refused. */
static int from_input(sf_plan_limits *l, sf_plan_start *st, double *target)
{
    sf_plan p;
    sf_plan_state s;
    int64_t k;
    const int order = u01() < 0.5 ? 3 : 4;
    l->distance = (u01() < 0.5 ? -1 : 1) * log_uniform(1e-4, 1);
    l->v_max = log_uniform(0.05, 5);
    l->a_max = log_uniform(1, 100);
    l->j_max = log_uniform(100, 1e5);
    l->d_max = order == 4 ? log_uniform(1e4, 1e8) : (double)INFINITY;
    l->ts = log_uniform(1e-4, 1e-3);
    if (sf_plan_compute(&p, l) != SF_OK) return 0;
    k = (int64_t)(u01() * (double)p.total_samples);
    sf_plan_eval(&p, k, &s);
    st->position = s.position;
    st->velocity = s.velocity;
    st->acceleration = s.acceleration;
    st->jerk = s.jerk;
    *target = u01() < 0.5 ? s.position + l->distance * (4 * u01() - 2) : (double)NAN;
    return 1;
}

/* "a stop" or "to <target>" for a sweep input's line */
static const char *what(double target, char *buf, size_t n)
{
    if (isnan(target)) return "a stop";
    snprintf(buf, n, "to %.17g", target);
    return buf;
}

/* The plans-from-a-state sweep over n inputs, and the sampler's switch. */
static void from_state_sweep(long n)
{
    double *t = malloc((size_t)n * sizeof *t);
    sf_plan p;
    sf_plan_limits slowest_l = {0, 0, 0, 0, 0, 0}, refused_l = {0, 0, 0, 0, 0, 0}, l;
    sf_plan_start slowest_s = {0, 0, 0, 0}, refused_s = {0, 0, 0, 0}, st;
    double slowest_target = 0, refused_target = 0, target, worst = 0;
    long i, n_ok = 0, n_stop = 0, n_state = 0;
    char buf[40];
    int r;
    volatile int64_t sink = 0;
    if (t == NULL) exit(1);
    for (i = 0; i < n; ++i) {
        double best = 1e30;
        while (!from_input(&l, &st, &target)) {
        }
        if (isnan(target)) ++n_stop;
        for (r = 0; r < 3; ++r) {
            double t0, dt;
            sf_status s;
            t0 = now();
            s = isnan(target) ? sf_plan_stop(&p, &st, &l) : sf_plan_from(&p, &st, target, &l);
            dt = now() - t0;
            if (dt < best) best = dt;
            if (r == 0 && s == SF_OK) {
                ++n_ok;
                sink += p.total_samples;
            }
            if (r == 0 && s == SF_E_STATE && n_state++ == 0) {
                refused_l = l;
                refused_s = st;
                refused_target = target;
            }
        }
        t[i] = best * 1e9;
        if (t[i] > worst) {
            worst = t[i];
            slowest_l = l;
            slowest_s = st;
            slowest_target = target;
        }
    }
    (void)sink;
    qsort(t, (size_t)n, sizeof t[0], cmp_double);
    printf("native plan from a state (3rd and 4th order, %ld inputs: %ld stops, the rest retargets;\n"
           "  %ld planned, %ld SF_E_STATE): p50 %.0f ns, p99 %.0f ns, max %.0f ns (each the least of 3 runs)\n",
           n, n_stop, n_ok, n_state, t[n / 2], t[n * 99 / 100], worst);
    printf("  slowest: from p=%.17g v=%.17g a=%.17g j=%.17g, %s\n"
           "           v_max=%.17g a_max=%.17g j_max=%.17g d_max=%.17g ts=%.17g\n",
           slowest_s.position, slowest_s.velocity, slowest_s.acceleration, slowest_s.jerk,
           what(slowest_target, buf, sizeof buf), slowest_l.v_max, slowest_l.a_max, slowest_l.j_max, slowest_l.d_max, slowest_l.ts);
    if (n_state > 0) /* a state on a running plan can always stop and move: the planner should not refuse */
        printf("  first SF_E_STATE: from p=%.17g v=%.17g a=%.17g j=%.17g, %s\n"
               "           v_max=%.17g a_max=%.17g j_max=%.17g d_max=%.17g ts=%.17g\n",
               refused_s.position, refused_s.velocity, refused_s.acceleration, refused_s.jerk,
               what(refused_target, buf, sizeof buf), refused_l.v_max, refused_l.a_max, refused_l.j_max, refused_l.d_max, refused_l.ts);
    free(t);
    {
        /* the switch: a sampler on the paper's move at its middle sample, switched again and
         * again to the stop from there (each call checks the plan's first sample against the
         * sampler's state) */
        const sf_plan_limits paper = {0.08, 0.5, 10, 2000, 1e6, 0.25e-3};
        sf_plan run, stop;
        sf_sampler sm;
        double tr[REPS];
        long m;
        volatile int ok = 0;
        sf_plan_compute(&run, &paper);
        sf_sampler_init(&sm, &run, 434);
        sf_sampler_state(&sm, &st);
        if (sf_plan_stop(&stop, &st, &paper) != SF_OK) exit(1);
        for (r = 0; r < REPS; ++r) {
            const double t0 = now();
            for (m = 0; m < 1000000; ++m) ok += sf_sampler_retarget(&sm, &stop) == SF_OK;
            tr[r] = (now() - t0) / 1e6 * 1e9;
        }
        if (ok != REPS * 1000000) exit(1);
        printf("native sampler switch (sf_sampler_retarget), 1e6 calls: %7.2f ns/call\n", median(tr, REPS));
    }
}

/* Same-target restarts: 8 random samples each of `plans` random running plans (orders 3 and 4
 * in turn, the sweep's bounds), each planned again to its own target; per order, how many
 * plans take exactly the running plan's remaining samples, fewer, more, or are refused. The
 * generator is seeded here, so the tally does not depend on the sweeps before it. */
static void restart_tally(long plans)
{
    long tally[2][4] = {{0, 0, 0, 0}, {0, 0, 0, 0}}; /* exact, fewer, more, refused */
    long i;
    int j, o;
    xs = 0x9E3779B97F4A7C15ull;
    for (i = 0; i < plans; ++i) {
        sf_plan_limits l;
        sf_plan run, p;
        sf_plan_state s;
        sf_plan_start st;
        const int order = 3 + (int)(i % 2);
        l.distance = (u01() < 0.5 ? -1 : 1) * log_uniform(1e-4, 1);
        l.v_max = log_uniform(0.05, 5);
        l.a_max = log_uniform(1, 100);
        l.j_max = log_uniform(100, 1e5);
        l.d_max = order == 4 ? log_uniform(1e4, 1e8) : (double)INFINITY;
        l.ts = log_uniform(1e-4, 1e-3);
        if (sf_plan_compute(&run, &l) != SF_OK) continue;
        for (j = 0; j < 8; ++j) {
            const int64_t k = 1 + (int64_t)(u01() * (double)(run.total_samples - 1)), left = run.total_samples - k;
            sf_plan_eval(&run, k, &s);
            st.position = s.position;
            st.velocity = s.velocity;
            st.acceleration = s.acceleration;
            st.jerk = s.jerk;
            o = order - 3;
            if (sf_plan_from(&p, &st, l.distance, &l) != SF_OK) ++tally[o][3];
            else ++tally[o][p.total_samples == left ? 0 : p.total_samples < left ? 1 : 2];
        }
    }
    for (o = 0; o < 2; ++o)
        printf("native same-target restarts, %d%s order, %ld plans x 8 samples: %ld exact, %ld fewer, %ld more, %ld refused\n",
               o + 3, o ? "th" : "rd", (plans + 1 - o) / 2, tally[o][0], tally[o][1], tally[o][2], tally[o][3]);
}

int main(int argc, char **argv)
{
    const long n_from = argc > 1 ? (long)atof(argv[1]) : 1000000L;
    static sf_plan_limits sweep4[MOVES], sweep3[MOVES];
    sf_plan_limits paper4 = {0.08, 0.5, 10, 2000, 1e6, 0.25e-3}, paper3 = paper4;
    unsigned s = 7u;
    int i;
    paper3.d_max = (double)INFINITY;
    for (i = 0; i < MOVES; ++i) {
        double u[3];
        int k;
        for (k = 0; k < 3; ++k) {
            s = s * 1664525u + 1013904223u;
            u[k] = (double)(s >> 8) / 16777216.0;
        }
        /* distances 0.1 mm .. 0.3 m, bounds around the paper's */
        sweep4[i] = paper4;
        sweep4[i].distance = 1e-4 * pow(3000, u[0]);
        sweep4[i].a_max = 10 * pow(4, u[1] - 0.5);
        sweep4[i].j_max = 2000 * pow(4, u[2] - 0.5);
        sweep3[i] = sweep4[i];
        sweep3[i].d_max = (double)INFINITY;
    }
    printf("native plan, paper move (Table I), 4th order d=1e6: %7.1f ns/plan\n", median_ns_per_plan(&paper4, 1));
    printf("native plan, paper move (Table I), 3rd order:       %7.1f ns/plan\n", median_ns_per_plan(&paper3, 1));
    printf("native plan, 4096 random moves,    4th order:       %7.1f ns/plan\n", median_ns_per_plan(sweep4, MOVES));
    printf("native plan, 4096 random moves,    3rd order:       %7.1f ns/plan\n", median_ns_per_plan(sweep3, MOVES));
    {
        sf_plan p;
        sf_sampler sm;
        static double pos[1000], vel[1000], acc[1000], jrk[1000], snp[1000];
        double t[REPS];
        int r, b;
        sf_plan_compute(&p, &paper4);
        for (r = 0; r < REPS; ++r) {
            const double t0 = now();
            sf_sampler_init(&sm, &p, -100);
            for (b = 0; b < 1000; ++b) sf_sampler_process(&sm, pos, vel, acc, jrk, snp, 1000);
            t[r] = (now() - t0) / 1e6 * 1e9;
        }
        printf("native sampler (5 signals), 1e6 samples:            %7.2f ns/sample\n", median(t, REPS));
    }
    worst_case_sweep();
    if (n_from < 1) return 2;
    from_state_sweep(n_from);
    restart_tally(20000);
    return 0;
}
