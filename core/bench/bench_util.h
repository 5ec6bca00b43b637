/* Timing helpers shared by the C benchmarks (POSIX clock_gettime). */
#ifndef SNAPFF_BENCH_UTIL_H
#define SNAPFF_BENCH_UTIL_H

#include <stdlib.h>
#include <time.h>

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

#endif
