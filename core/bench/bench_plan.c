/* Native speed of the planner and the sampler: ns per plan (4th and 3rd order, the paper's
 * move and a sweep of random moves) and ns per sample. Median of repeats. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include "snapff/plan.h"
#include "snapff/sampler.h"

#include "bench_util.h"

#define REPS 9
#define MOVES 4096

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

int main(void)
{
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
    return 0;
}
