/* Timing helpers shared by the C benchmarks (POSIX clock_gettime), and the loop they time. */
#ifndef SNAPFF_BENCH_UTIL_H
#define SNAPFF_BENCH_UTIL_H

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "snapff/loop.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median of n timings (sorts them). */
static double median(double *t, size_t n)
{
    qsort(t, n, sizeof t[0], cmp_double);
    return t[n / 2];
}

/* The mode at f_hz [Hz], damping zeta, gain over mass g [1/kg], at ts; exits on error. */
static inline sf_plant_block bench_mode(double f_hz, double zeta, double g, double ts)
{
    sf_plant_block b;
    if (sf_plant_mode_block(&b, 2 * 3.14159265358979323846 * f_hz, zeta, g, ts) != SF_OK) exit(1);
    return b;
}

/* The benchmarks' loop: the reference axis (10 kg rigid body, modes at 600, 1100 and 2500 Hz)
 * under a 2-section PD-like controller (fixed sections, so that runs stay comparable), no
 * force limit, no delay. */
static inline void bench_loop_config(sf_loop_config *cfg, double ts)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->plant.n_blocks = 4;
    if (sf_plant_rigid_block(&cfg->plant.block[0], 10, ts) != SF_OK) exit(1);
    cfg->plant.block[1] = bench_mode(600, 0.02, 0.1, ts);
    cfg->plant.block[2] = bench_mode(1100, 0.02, -0.1, ts);
    cfg->plant.block[3] = bench_mode(2500, 0.02, 0.1, ts);
    cfg->controller.n_sections = 2;
    cfg->controller.section[0].b0 = 1.4e6; cfg->controller.section[0].b1 = -1.3e6;
    cfg->controller.section[0].a1 = -0.6;
    cfg->controller.section[1].b0 = 0.2; cfg->controller.section[1].b1 = 0.4;
    cfg->controller.section[1].b2 = 0.2; cfg->controller.section[1].a1 = -0.5;
    cfg->controller.section[1].a2 = 0.3;
    cfg->force_limit = (double)INFINITY;
}

#endif
