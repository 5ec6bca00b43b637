/* The case test_single_precision and single_reference share: the paper's move (0.08 m,
 * 0.5 m/s, 10 m/s^2, 2000 m/s^3, 1e6 m/s^4, ts 0.25 ms: 868 samples in double) and the
 * reference axis's Fig. 8 filter (m = 10 kg, delta = -5.348065e-7 kg s^2, eq. 10). */
#ifndef SNAPFF_TEST_SINGLE_CASE_H
#define SNAPFF_TEST_SINGLE_CASE_H

#define SINGLE_CASE_LIMITS {(sf_real)0.08, (sf_real)0.5, (sf_real)10, (sf_real)2000, (sf_real)1e6, (sf_real)0.25e-3}
#define SINGLE_CASE_FF {(sf_real)10, (sf_real)-5.348065e-7, (sf_real)0.25e-3, SF_FF_DIFFERENCE, 0, 0, 0, 0, 0, 0}
#define SINGLE_CASE_PRE 4
#define SINGLE_CASE_POST 1000

#include "snapff/feedforward.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"

/* The case's objects: the plan, its sampler from SINGLE_CASE_PRE samples before the move, and
 * the Fig. 8 filter with each snap source. */
typedef struct single_case {
    sf_plan plan;
    sf_sampler sampler;
    sf_ff diff, exact;
    long n; /* samples to run: pre + move + post */
} single_case;

/* Plan and set up the case; the status of the first step that fails (SF_OK when all hold). */
static sf_status single_case_init(single_case *c)
{
    sf_ff_config cfg = SINGLE_CASE_FF;
    const sf_plan_limits lim = SINGLE_CASE_LIMITS;
    sf_status st = sf_plan_compute(&c->plan, &lim);
    if (st == SF_OK) st = sf_ff_init(&c->diff, &cfg);
    cfg.snap_source = SF_FF_EXACT;
    if (st == SF_OK) st = sf_ff_init(&c->exact, &cfg);
    if (st == SF_OK) st = sf_sampler_init(&c->sampler, &c->plan, -SINGLE_CASE_PRE);
    c->n = (long)c->plan.total_samples + SINGLE_CASE_PRE + SINGLE_CASE_POST;
    return st;
}

/* One sample: the setpoint, and the Fig. 8 outputs with difference (a) and exact (b) snap. */
static void single_case_step(single_case *c, sf_plan_state *s, sf_ff_out *a, sf_ff_out *b)
{
    sf_sampler_step(&c->sampler, s);
    sf_ff_step(&c->diff, s->acceleration, s->snap, a);
    sf_ff_step(&c->exact, s->acceleration, s->snap, b);
}

#endif
