#include "snapff/sampler.h"
#include "plan_eval.h"

sf_status sf_sampler_init(sf_sampler *sampler, const sf_plan *plan, int64_t start)
{
    if (sampler == NULL || plan == NULL) return SF_E_ARG;
    sampler->plan = plan;
    sampler->k = start;
    sampler->phase = sf_plan_phase_of(plan, start);
    return SF_OK;
}

sf_status sf_sampler_step(sf_sampler *sm, sf_plan_state *out)
{
    const sf_plan *p = sm->plan;
    /* move the cursor to the phase holding k (skipping empty phases) */
    while (sm->phase < p->n_phases &&
           (sm->phase < 0 ? sm->k >= 0 : sm->k >= p->phase_start[sm->phase] + p->phase_samples[sm->phase]))
        ++sm->phase;
    sf_plan_eval_phase(p, sm->phase, sm->k, out);
    /* k stops at INT64_MAX: that far past the end (a move has at most 2^52 samples) every
     * sample is the rest at the target, whatever k */
    if (sm->k < INT64_MAX) ++sm->k;
    return sm->phase >= p->n_phases ? SF_FINISHED : SF_OK;
}

void sf_sampler_process(sf_sampler *sm, sf_real *position, sf_real *velocity,
                        sf_real *acceleration, sf_real *jerk, sf_real *snap, size_t n)
{
    size_t i;
    sf_plan_state o;
    for (i = 0; i < n; ++i) {
        (void)sf_sampler_step(sm, &o);
        if (position) position[i] = o.position;
        if (velocity) velocity[i] = o.velocity;
        if (acceleration) acceleration[i] = o.acceleration;
        if (jerk) jerk[i] = o.jerk;
        if (snap) snap[i] = o.snap;
    }
}
