/* The double-precision reference of test_single_precision: the paper's move (Table I with the
 * snap bound, 4 kHz) through the sampler and the Fig. 8 filter of the reference axis, both
 * snap sources, written sample by sample to the file named on the command line.
 *
 * Usage: single_reference FILE */
#include <stdio.h>

#include "single_case.h"

int main(int argc, char **argv)
{
    single_case c;
    FILE *out;
    long k;
    if (argc != 2 || (out = fopen(argv[1], "w")) == NULL) return 2;
    if (single_case_init(&c) != SF_OK) return 1;
    fprintf(out, "%ld %.17g %ld\n", (long)c.plan.total_samples, c.plan.final_position, c.n);
    for (k = 0; k < c.n; ++k) {
        sf_plan_state s;
        sf_ff_out a, b;
        single_case_step(&c, &s, &a, &b);
        fprintf(out, "%.17g %.17g %.17g %.17g %.17g\n", s.position, a.force, a.position, b.force,
                b.position);
    }
    return fclose(out) == 0 ? 0 : 1;
}
