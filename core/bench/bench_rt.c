/* Real-time cost of one controller cycle: what a motion controller runs per sample with the
 * core, one sampler step (the paper's move, Table I with the snap bound, 4 kHz), one Fig. 8
 * feedforward step (the reference axis: m = 10 kg, delta from eq. 10) and one closed-loop
 * step (PD + low-pass as a 2-section cascade, the plant as rigid body + 3 modes: what the
 * loop object computes for a simulated axis; on a real axis the plant is the machine).
 *
 *   bench_rt [CYCLES]    each cycle timed alone (clock_gettime around it): p50, p99, p99.9
 *                        and max ns per sample, the clock read's own cost, and the mean of
 *                        cycles timed in blocks of 1000 (no clock in between)
 *   bench_rt --count N   N cycles, untimed: for valgrind --tool=callgrind
 *                        --toggle-collect=rt_cycle, which counts the instructions of the
 *                        cycles alone (make bench prints them per sample) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "snapff/feedforward.h"
#include "snapff/loop.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"

#include "bench_util.h"

#if defined(__GNUC__)
#define NOINLINE __attribute__((noinline))
#else
#define NOINLINE
#endif

static const double TS = 0.25e-3;
#define PRE 4
#define POST 128

typedef struct rt {
    sf_plan plan;
    sf_sampler sampler;
    sf_ff ff;
    sf_loop loop;
    double sink;
} rt;

static void setup(rt *c)
{
    const sf_plan_limits lim = {0.08, 0.5, 10.0, 2000.0, 1e6, 0.25e-3};
    const sf_ff_config ff = {10.0, -5.348065e-7, 0.25e-3, SF_FF_DIFFERENCE, 0, 0.0, 0.0, 0.0, 0.0, 0.0};
    sf_loop_config cfg;
    bench_loop_config(&cfg, TS);
    if (sf_plan_compute(&c->plan, &lim) != SF_OK || sf_ff_init(&c->ff, &ff) != SF_OK ||
        sf_loop_init(&c->loop, &cfg) != SF_OK)
        exit(1);
    c->sink = 0;
}

/* one move from rest: the sampler back to the start, filter and loop at rest (not timed) */
static void restart(rt *c)
{
    sf_sampler_init(&c->sampler, &c->plan, -PRE);
    sf_ff_reset(&c->ff);
    sf_loop_reset(&c->loop);
}

/* The controller's work of one sample. */
NOINLINE void rt_cycle(rt *c);
NOINLINE void rt_cycle(rt *c)
{
    sf_plan_state sp;
    sf_ff_out ff;
    sf_loop_out lo;
    (void)sf_sampler_step(&c->sampler, &sp);
    sf_ff_step(&c->ff, sp.acceleration, sp.snap, &ff);
    sf_loop_step(&c->loop, ff.position, ff.force, 0.0, &lo);
    c->sink += lo.error;
}

static double now_ns(void) { return 1e9 * now(); }

static double pct(const double *sorted, size_t n, double p)
{
    size_t i = (size_t)(p * (double)(n - 1) + 0.5);
    return sorted[i < n ? i : n - 1];
}

int main(int argc, char **argv)
{
    static rt c;
    const long per_move = 868 + PRE + POST;
    setup(&c);
    if (argc > 2 && strcmp(argv[1], "--count") == 0) {
        const long n = atol(argv[2]);
        long k;
        restart(&c);
        for (k = 0; k < n; ++k) {
            if (k % per_move == 0) restart(&c);
            rt_cycle(&c);
        }
        printf("%ld cycles (sink %g)\n", n, c.sink);
        return 0;
    }
    {
        const size_t n = argc > 1 ? (size_t)atof(argv[1]) : 300000u;
        double *t = malloc(sizeof(double) * n), *clk = malloc(sizeof(double) * n);
        double blocks[64];
        size_t k, b;
        if (t == NULL || clk == NULL) return 1;
        restart(&c);
        for (k = 0; k < 20000; ++k) { /* warm up */
            if (k % (size_t)per_move == 0) restart(&c);
            rt_cycle(&c);
        }
        for (k = 0; k < n; ++k) {
            double t0, t1;
            if (k % (size_t)per_move == 0) restart(&c);
            t0 = now_ns();
            rt_cycle(&c);
            t1 = now_ns();
            t[k] = t1 - t0;
        }
        for (k = 0; k < n; ++k) {
            const double t0 = now_ns();
            clk[k] = now_ns() - t0;
        }
        for (b = 0; b < 64; ++b) {
            const double t0 = now_ns();
            restart(&c);
            for (k = 0; k < 1000; ++k) rt_cycle(&c);
            blocks[b] = (now_ns() - t0) / 1000;
        }
        qsort(t, n, sizeof t[0], cmp_double);
        qsort(clk, n, sizeof clk[0], cmp_double);
        printf("native RT cycle (sampler step + Fig. 8 step + loop step: PD and 4-block plant), "
               "%zu cycles timed alone:\n", n);
        printf("native   p50 %6.1f ns  p99 %6.1f ns  p99.9 %6.1f ns  max %8.1f ns per sample "
               "(incl. the clock read: p50 %.1f ns)\n",
               pct(t, n, 0.5), pct(t, n, 0.99), pct(t, n, 0.999), t[n - 1], pct(clk, n, 0.5));
        printf("native   mean of blocks of 1000 cycles, no clock in between: median %.1f ns per "
               "sample (sink %g)\n", median(blocks, 64), c.sink);
        free(t);
        free(clk);
    }
    return 0;
}
