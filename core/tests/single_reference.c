/* The double-precision reference of test_single_precision: the paper's move (Table I with the
 * snap bound, 4 kHz) through the sampler and the Fig. 8 filter of the reference axis, both
 * snap sources, written sample by sample to the file named on the command line.
 *
 * Usage: single_reference FILE */
#include <stdio.h>

#include "snapff/feedforward.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"

#include "single_case.h"

int main(int argc, char **argv)
{
    sf_plan plan;
    sf_sampler sm;
    sf_ff diff, exact;
    sf_ff_config cfg = SINGLE_CASE_FF;
    const sf_plan_limits lim = SINGLE_CASE_LIMITS;
    FILE *out;
    long k, n;
    if (argc != 2 || (out = fopen(argv[1], "w")) == NULL) return 2;
    if (sf_plan_compute(&plan, &lim) != SF_OK) return 1;
    if (sf_ff_init(&diff, &cfg) != SF_OK) return 1;
    cfg.snap_source = SF_FF_EXACT;
    if (sf_ff_init(&exact, &cfg) != SF_OK) return 1;
    sf_sampler_init(&sm, &plan, -SINGLE_CASE_PRE);
    n = (long)plan.total_samples + SINGLE_CASE_PRE + SINGLE_CASE_POST;
    fprintf(out, "%ld %.17g %ld\n", (long)plan.total_samples, plan.final_position, n);
    for (k = 0; k < n; ++k) {
        sf_plan_state s;
        sf_ff_out a, b;
        sf_sampler_step(&sm, &s);
        sf_ff_step(&diff, s.acceleration, s.snap, &a);
        sf_ff_step(&exact, s.acceleration, s.snap, &b);
        fprintf(out, "%.17g %.17g %.17g %.17g %.17g\n", s.position, a.force, a.position, b.force,
                b.position);
    }
    return fclose(out) == 0 ? 0 : 1;
}
