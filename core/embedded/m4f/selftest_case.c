/* The single-precision reference case of the M4F self-test: the paper's move (Table I with the
 * snap bound, 4 kHz, from 4 samples of rest to 1000 after) through the sampler, the Fig. 8
 * filter with each snap source and the closed loop of the reference axis with snap
 * feedforward, every output written as the bits of its float (so the host's run, built from
 * the same source with the same flags, can be compared bit for bit), and the instructions of
 * each per-sample call counted on the target (m4f_count.h). Built with SF_SINGLE_PRECISION. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "m4f_count.h"
#include "ref_loop.h"
#include "snapff/feedforward.h"
#include "snapff/loop.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"

#define PRE 4
#define POST 1000
#define MAX_N 2000

int run_case(void);

static unsigned long bits(sf_real x)
{
    uint32_t u;
    memcpy(&u, &x, sizeof u);
    return (unsigned long)u;
}

static long counts[3][MAX_N];   /* sampler, Fig. 8 (difference), loop */

int run_case(void)
{
    static sf_loop loop;
    static sf_loop_config lc;
    const sf_plan_limits lim = {(sf_real)0.08, (sf_real)0.5, (sf_real)10, (sf_real)2000, (sf_real)1e6,
                                (sf_real)0.25e-3};
    sf_ff_config fc = {0};
    sf_plan plan;
    sf_sampler smp;
    sf_ff diff, exact;
    size_t i, n, k;
    int ok = 1;
    uint32_t base, t;
    if (sf_plan_compute(&plan, &lim) != SF_OK) return 10;
    fc.mass = (sf_real)10;
    fc.snap_gain = (sf_real)-5.348065e-7;
    fc.ts = (sf_real)0.25e-3;
    fc.snap_source = SF_FF_DIFFERENCE;
    if (sf_ff_init(&diff, &fc) != SF_OK) return 11;
    fc.snap_source = SF_FF_EXACT;
    if (sf_ff_init(&exact, &fc) != SF_OK) return 11;
    lc.plant.n_blocks = REF_N_BLOCKS;
    for (i = 0; i < REF_N_BLOCKS; ++i) {
        sf_plant_block *b = &lc.plant.block[i];
        const double *c = REF_BLOCKS[i];
        b->a11 = (sf_real)c[0]; b->a12 = (sf_real)c[1]; b->a21 = (sf_real)c[2]; b->a22 = (sf_real)c[3];
        b->b1 = (sf_real)c[4]; b->b2 = (sf_real)c[5]; b->c1 = (sf_real)c[6]; b->c2 = (sf_real)c[7];
    }
    lc.controller.n_sections = REF_N_SECTIONS;
    for (i = 0; i < REF_N_SECTIONS; ++i) {
        sf_sos_section *q = &lc.controller.section[i];
        const double *c = REF_SECTIONS[i];
        q->b0 = (sf_real)c[0]; q->b1 = (sf_real)c[1]; q->b2 = (sf_real)c[2]; q->a1 = (sf_real)c[3];
        q->a2 = (sf_real)c[4];
    }
    lc.force_limit = (sf_real)INFINITY;
    if (sf_loop_init(&loop, &lc) != SF_OK) return 12;
    if (sf_sampler_init(&smp, &plan, -PRE) != SF_OK) return 13;
    n = (size_t)plan.total_samples + PRE + POST;
    if (n > MAX_N) return 14;
    m4f_timer_start();
    M4F_MEASURE(base, (void)0);
    printf("case %lu %lu %lu\n", (unsigned long)plan.total_samples, bits(plan.final_position), (unsigned long)n);
    for (k = 0; k < n; ++k) {
        sf_plan_state s;
        sf_ff_out a, b;
        sf_loop_out o;
        M4F_MEASURE(t, sf_sampler_step(&smp, &s));
        counts[0][k] = (m4f_instructions(t, &ok) - m4f_instructions(base, &ok));
        M4F_MEASURE(t, sf_ff_step(&diff, s.acceleration, s.snap, &a));
        counts[1][k] = (m4f_instructions(t, &ok) - m4f_instructions(base, &ok));
        sf_ff_step(&exact, s.acceleration, s.snap, &b);
        M4F_MEASURE(t, sf_loop_step(&loop, a.position, a.force, 0, &o));
        counts[2][k] = (m4f_instructions(t, &ok) - m4f_instructions(base, &ok));
        printf("s %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx %08lx\n", bits(s.position),
               bits(s.velocity), bits(s.acceleration), bits(s.jerk), bits(s.snap), bits(a.force), bits(a.position),
               bits(b.force), bits(b.position), bits(o.error), bits(o.control));
    }
#ifdef SF_M4F
    {   /* over the move's samples: from its first to its last (the rest before and after aside) */
        static const char *const names[3] = {"sf_sampler_step", "sf_ff_step", "sf_loop_step"};
        const size_t first = PRE, count = (size_t)plan.total_samples + 1;
        static long both[MAX_N];
        long stats[3];
        for (k = 0; k < count; ++k) both[k] = counts[0][first + k] + counts[1][first + k];
        for (i = 0; i < 3; ++i) {
            m4f_stats(counts[i] + first, count, stats);
            printf("instructions %s %ld %ld %ld\n", names[i], stats[0], stats[1], stats[2]);
        }
        m4f_stats(both, count, stats);
        printf("instructions sf_sampler_step+sf_ff_step %ld %ld %ld\n", stats[0], stats[1], stats[2]);
        printf("bytes sf_sampler %lu sf_ff %lu sf_loop %lu sf_plan %lu\n", (unsigned long)sizeof(sf_sampler),
               (unsigned long)sizeof(sf_ff), (unsigned long)sizeof(sf_loop), (unsigned long)sizeof(sf_plan));
        printf("exact_counts %d\n", ok);
    }
#endif
    return 0;   /* the counts' exactness is report.py's to judge: without -icount they mean nothing */
}

#ifdef SELFTEST_HOST_MAIN
int main(void) { return run_case(); }
#endif
