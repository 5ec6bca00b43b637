/* What runs on the motion controller: plan once, then per control cycle one sampler step
 * and one Fig. 8 feedforward step -- no heap, no globals, O(1) per cycle.
 *
 * Build (from the repository root):
 *   cc -std=c99 -O2 -Icore/include examples/c/embed_feedforward.c core/src/[a-z]*.c -lm
 */
#include <math.h>
#include <stdio.h>

#include "snapff/feedforward.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"

int main(void)
{
    /* Table I with a snap bound, 4 kHz; the axis's mass and snap gain (eq. 10) */
    const sf_plan_limits limits = {0.08, 0.5, 10.0, 2000.0, 1e6, 0.25e-3};
    sf_ff_config ff_cfg = {0};                          /* every other term 0 */
    sf_plan plan;
    sf_sampler sampler;
    sf_ff ff;
    sf_plan_state sp;
    sf_ff_out out;
    sf_status st;
    double peak_force = 0, last_position = 0;
    long cycles = 0;

    ff_cfg.mass = 10.0;
    ff_cfg.snap_gain = -5.348065e-7;
    ff_cfg.ts = 0.25e-3;
    ff_cfg.snap_source = SF_FF_DIFFERENCE;
    if (sf_plan_compute(&plan, &limits) != SF_OK || sf_ff_init(&ff, &ff_cfg) != SF_OK) return 1;
    sf_sampler_init(&sampler, &plan, -4);              /* four rest samples first */
    printf("plan: %ld samples, peaks v %.3g a %.3g j %.3g d %.3g\n", (long)plan.total_samples,
           plan.peak_velocity, plan.peak_acceleration, plan.peak_jerk, plan.peak_snap);
    do {                                               /* the control interrupt, once per cycle */
        st = sf_sampler_step(&sampler, &sp);
        sf_ff_step(&ff, sp.acceleration, sp.snap, &out);
        /* here: servo error = out.position - measured position; force = PD(error) + out.force */
        peak_force = fabs(out.force) > peak_force ? fabs(out.force) : peak_force;
        last_position = out.position;
        ++cycles;
    } while (st != SF_FINISHED || cycles < plan.total_samples + 10);
    printf("cycles %ld, peak feedforward force %.4f N, position reference at the end %.9f m\n", cycles,
           peak_force, last_position);
    return (fabs(last_position - 0.08) < 1e-9 && peak_force > 100.0 && peak_force < 101.0) ? 0 : 1;
}
