/* The double-precision planner part of the M4F self-test: sf_plan_compute on the paper's move
 * (4th and 3rd order) and on the slowest input of the planner's worst-case sweep (`make
 * bench`'s bench_plan: 1e6 random and adversarial inputs; its 4th-order slowest, and the same
 * bounds without the snap bound), every field of each plan written as the bits of its doubles,
 * and the instructions of each call counted on the target (m4f_count.h). Built without
 * SF_SINGLE_PRECISION; on the target its symbols and the double library's are renamed
 * (dbl_*) so that the image holds both precisions. On an FPU for single precision only, the
 * double arithmetic is the compiler's soft float (libgcc's __aeabi_d*). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "m4f_count.h"
#include "snapff/plan.h"

int run_plan(void);

static void put_int(int64_t x)
{
    const uint64_t u = (uint64_t)x;
    printf(" %08lx%08lx", (unsigned long)(u >> 32), (unsigned long)(u & 0xFFFFFFFFu));
}

/* a double as its 64 bits */
static void put(double x)
{
    int64_t u;
    memcpy(&u, &x, sizeof u);
    put_int(u);
}

int run_plan(void)
{
    static const struct { const char *name; int order; sf_plan_limits lim; } cases[] = {
        {"table1", 4, {0.08, 0.5, 10.0, 2000.0, 1e6, 0.25e-3}},
        {"table1", 3, {0.08, 0.5, 10.0, 2000.0, INFINITY, 0.25e-3}},
        {"sweep_slowest", 4, {35817.82276056859, 1064.6847794142059, 0.0095842826229677602,
                              9.4408232906961788e-06, 0.39813548753166234, 8.5605989858510024e-07}},
        {"sweep_slowest", 3, {35817.82276056859, 1064.6847794142059, 0.0095842826229677602,
                              9.4408232906961788e-06, INFINITY, 8.5605989858510024e-07}},
    };
    size_t c;
    int i, ok = 1;
    uint32_t base, t;
    m4f_timer_start();
    M4F_MEASURE(base, (void)0);
    for (c = 0; c < sizeof cases / sizeof cases[0]; ++c) {
        sf_plan p;
        sf_status st;
        M4F_MEASURE(t, st = sf_plan_compute(&p, &cases[c].lim));
        printf("plan %s %d status %d order %d samples", cases[c].name, cases[c].order, (int)st, p.order);
        if (st != SF_OK) return 20;
        put_int(p.total_samples);   /* as hexadecimal: long is 32 bits on the target */
        for (i = 0; i < p.n_phases; ++i) put_int(p.phase_samples[i]);
        for (i = 0; i < p.n_phases; ++i) {
            put(p.p0[i]); put(p.v0[i]); put(p.a0[i]); put(p.j0[i]); put(p.s0[i]);
        }
        put(p.peak_velocity); put(p.peak_acceleration); put(p.peak_jerk); put(p.peak_snap);
        put(p.final_position);
        printf("\n");
#ifdef SF_M4F
        printf("instructions sf_plan_compute %s %d %ld\n", cases[c].name, cases[c].order,
               (m4f_instructions(t, &ok) - m4f_instructions(base, &ok)));
#else
        (void)t;
        (void)base;
        (void)ok;
#endif
    }
#ifdef SF_M4F
    printf("exact_counts %d\n", ok);
#endif
    return 0;   /* likewise */
}

#ifdef SELFTEST_HOST_MAIN
int main(void) { return run_plan(); }
#endif
