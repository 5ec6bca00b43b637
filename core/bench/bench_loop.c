/* Native speed of the closed-loop kernel on the reference axis (rigid body + 3 modes,
 * a 2-section controller): one loop through sf_loop_process, and many through
 * sf_loop_batch. Prints the median over repeats, in ns per sample and samples per second. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "snapff/loop.h"

static const double TS = 0.25e-3;

#include "bench_util.h"

int main(int argc, char **argv)
{
    const size_t n = argc > 1 ? (size_t)atof(argv[1]) : 1000000u;
    const size_t lanes = 64, nb = n / 16; /* batch: 64 lanes of n/16 samples each */
    double *r = malloc(sizeof(double) * lanes * nb), *f = malloc(sizeof(double) * lanes * nb);
    double *e = malloc(sizeof(double) * lanes * nb), *u = malloc(sizeof(double) * lanes * nb);
    double t_one[7], t_batch[7];
    sf_loop_config cfg, cfgs[64];
    sf_loop lp;
    sf_loop_signals sig;
    size_t k, rep;
    if (!r || !f || !e || !u) return 1;
    bench_loop_config(&cfg, TS);
    for (k = 0; k < lanes; ++k) cfgs[k] = cfg;
    for (k = 0; k < lanes * nb; ++k) {
        r[k] = 1e-3 * sin(1e-3 * (double)k);
        f[k] = 0.1 * cos(3e-4 * (double)k);
    }
    memset(&sig, 0, sizeof sig);
    sig.error = e;
    sig.control = u;
    for (rep = 0; rep < 7; ++rep) {
        double t0;
        sf_loop_init(&lp, &cfg);
        t0 = now();
        sf_loop_process(&lp, r, f, NULL, &sig, n < lanes * nb ? n : lanes * nb);
        t_one[rep] = now() - t0;
        t0 = now();
        sf_loop_batch(cfgs, lanes, r, f, NULL, &sig, nb);
        t_batch[rep] = now() - t0;
    }
    median(t_one, 7);
    median(t_batch, 7);
    {
        const double n1 = (double)(n < lanes * nb ? n : lanes * nb), n2 = (double)(lanes * nb);
        printf("native sf_loop_process  N=%.0e: %6.2f ns/sample  %.3g samples/s (median of 7)\n",
               n1, 1e9 * t_one[3] / n1, n1 / t_one[3]);
        printf("native sf_loop_batch %zux%zu: %6.2f ns/sample  %.3g samples/s (median of 7)\n",
               lanes, nb, 1e9 * t_batch[3] / n2, n2 / t_batch[3]);
    }
    free(r); free(f); free(e); free(u);
    return 0;
}
