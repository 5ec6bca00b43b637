#include "snapff/sampler.h"
#include <math.h>

#include "plan_eval.h"

sf_status sf_sampler_init(sf_sampler *sampler, const sf_plan *plan, int64_t start)
{
    if (sampler == NULL || plan == NULL) return SF_E_ARG;
    sampler->plan = plan;
    sampler->k = start;
    sampler->phase = sf_plan_phase_of(plan, start);
    return SF_OK;
}

/* The phase holding sample k, from the cursor's phase on (skipping empty phases). */
static int phase_from(const sf_plan *p, int phase, int64_t k)
{
    while (phase < p->n_phases && (phase < 0 ? k >= 0 : k >= p->phase_start[phase] + p->phase_samples[phase]))
        ++phase;
    return phase;
}

sf_status sf_sampler_step(sf_sampler *sm, sf_plan_state *out)
{
    const sf_plan *p = sm->plan;
    sm->phase = phase_from(p, sm->phase, sm->k);
    sf_plan_eval_phase(p, sm->phase, sm->k, out);
    /* k stops at INT64_MAX: that far past the end (a move has at most 2^52 samples) every
     * sample is the rest at the target, whatever k */
    if (sm->k < INT64_MAX) ++sm->k;
    return sm->phase >= p->n_phases ? SF_FINISHED : SF_OK;
}

void sf_sampler_state(const sf_sampler *sm, sf_plan_start *out)
{
    sf_plan_state o;
    sf_plan_eval_phase(sm->plan, phase_from(sm->plan, sm->phase, sm->k), sm->k, &o);
    out->position = o.position;
    out->velocity = o.velocity;
    out->acceleration = o.acceleration;
    out->jerk = o.jerk;
}

/* |a - b| within the tolerance of scale */
static int near(sf_real a, sf_real b, sf_real scale)
{
    return fabs((double)a - (double)b) <= SF_PLAN_TOLERANCE * (double)scale + 1e-300;
}

sf_status sf_sampler_retarget(sf_sampler *sm, const sf_plan *plan)
{
    sf_plan_start now;
    sf_plan_state first;
    sf_real big;
    int phase;
    if (sm == NULL || plan == NULL) return SF_E_ARG;
    /* a lower order leaves the running plan's top derivative free to jump; another sample time
     * would run the new plan's samples at the wrong rate (its first sample may still match) */
    if (plan->order < sm->plan->order || plan->ts != sm->plan->ts) return SF_E_ARG;
    sf_sampler_state(sm, &now);
    phase = sf_plan_phase_of(plan, 0);
    sf_plan_eval_phase(plan, phase, 0, &first);
    big = (sf_real)fabs((double)now.position) + (sf_real)fabs((double)plan->distance);
    if (!near(first.position, now.position, big) ||
        !near(first.velocity, now.velocity, plan->peak_velocity) ||
        (plan->order >= 3 && !near(first.acceleration, now.acceleration, plan->peak_acceleration)) ||
        (plan->order == 4 && !near(first.jerk, now.jerk, plan->peak_jerk)))
        return SF_E_ARG;
    sm->plan = plan;
    sm->k = 0;
    sm->phase = phase;
    return SF_OK;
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
