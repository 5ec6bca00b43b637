/* Retargeting a running move on a motion controller: the control cycle only steps the sampler
 * and switches plans; the planning (sf_plan_from: tens of us to a few ms) runs in a background
 * task, from the state the sampler will reach LEAD samples later, into a second sf_plan.
 *
 * Here the "background task" is a function called in the same loop, and it completes at once;
 * on a controller it is a lower-priority thread or the main loop, and the cycle only looks at
 * whether its result is ready. Choose LEAD >= the planner's worst time / ts plus a margin
 * (docs/online-planning.md, Speed): a plan that arrives after its sample is refused by the
 * switch (SF_E_ARG, the sampler unchanged), and is planned again from a later sample.
 *
 * Build (from the repository root):
 *   cc -std=c99 -O2 -Icore/include examples/c/retarget.c core/src/[a-z]*.c -lm
 */
#include <math.h>
#include <stdio.h>

#include "snapff/plan.h"
#include "snapff/sampler.h"

#define LEAD 40 /* samples between the request and the switch: 10 ms at 4 kHz */

/* The background task: a plan from the state the running plan reaches at sample `at` (the
 * running plan's own state there; the sampler counts from 0 again after each switch). */
static sf_status plan_ahead(const sf_plan *running, int64_t at, double target, const sf_plan_limits *lim,
                            sf_plan *out)
{
    sf_plan_state s;
    sf_plan_start from;
    sf_plan_eval(running, at, &s);
    from.position = s.position;
    from.velocity = s.velocity;
    from.acceleration = s.acceleration;
    from.jerk = s.jerk;
    return sf_plan_from(out, &from, (sf_real)target, lim);
}

int main(void)
{
    /* Table I (0.08 m) with a snap bound at 4 kHz; the same bounds for the new target */
    const sf_plan_limits limits = {0.08, 0.5, 10.0, 2000.0, 1e6, 0.25e-3};
    sf_plan plans[2]; /* the running one and the next: never write the one the sampler reads */
    sf_sampler sampler;
    sf_plan_state sp;
    int running = 0, pending = 0;
    int64_t switch_at = -1, cycle;
    double last = 0, v_peak = 0;
    if (sf_plan_compute(&plans[0], &limits) != SF_OK) return 1;
    sf_sampler_init(&sampler, &plans[0], 0);
    for (cycle = 0; cycle < 4000; ++cycle) {
        /* the control interrupt: switch once a plan is due, then one sample. A plan that came
         * too late (the sampler is past its sample) does not start at the sampler's state: the
         * switch refuses it, the running plan goes on, and the task plans again from later. */
        if (pending && sampler.k >= switch_at) {
            if (sf_sampler_retarget(&sampler, &plans[1 - running]) == SF_OK) {
                running = 1 - running;
                pending = 0;
            } else {
                printf("cycle %ld: the new plan was late; planning again\n", (long)cycle);
                switch_at = sampler.k + LEAD; /* (on a controller: handed to the task again) */
                pending = plan_ahead(&plans[running], switch_at, 0.05, &limits, &plans[1 - running]) == SF_OK;
            }
        }
        (void)sf_sampler_step(&sampler, &sp);
        last = sp.position;
        v_peak = fabs(sp.velocity) > v_peak ? fabs(sp.velocity) : v_peak;
        /* an operator asks for 0.05 m instead at cycle 300 (mid-cruise) */
        if (cycle == 300) {
            switch_at = sampler.k + LEAD;
            pending = plan_ahead(&plans[running], switch_at, 0.05, &limits, &plans[1 - running]) == SF_OK;
            if (pending)
                printf("cycle %ld: retarget to 0.05 m planned from sample %ld: %ld samples\n", (long)cycle,
                       (long)switch_at, (long)plans[1 - running].total_samples);
        }
    }
    printf("at rest at %.9f m, peak velocity %.4f m/s\n", last, v_peak);
    return fabs(last - 0.05) < 1e-12 && v_peak <= 0.5 * (1 + 1e-12) ? 0 : 1;
}
