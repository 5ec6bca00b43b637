/* SF_SINGLE_PRECISION (float, for single-precision FPUs such as the Cortex-M4F's) against the
 * double build, on the paper's move and the reference axis's Fig. 8 filter (single_case.h):
 *   - the plan has the double plan's 868 samples and ends at the distance;
 *   - the sampler's position, the Fig. 8 force and position reference (both snap sources)
 *     stay within stated bounds of the double build's, sample by sample.
 * The bounds are the measured errors with a margin (docs/reliability.md has the figures).
 *
 * Usage: test_single_precision FILE   (written by single_reference, the double build) */
#include <math.h>
#include <stdio.h>

#include "check.h"
#include "single_case.h"

/* Measured (x86-64 SSE, IEEE float; the Cortex-M4F's FPU rounds the same way), with the bound
 * held here:
 *   |final_position - distance|              1.8e-9 m                (bound 1e-8 m)
 *   sampler position vs double               6.3e-9 m                (bound 5e-8 m)
 *   force vs double, difference snap         1.1e-7 of the peak      (bound 1e-6)
 *   force vs double, exact snap              8.8e-8 of the peak      (bound 1e-6)
 *   position reference vs double (both)      7.0e-9 m                (bound 5e-8 m)
 * Block I sums in exact integers (feedforward.h), so its float position reference is within
 * about one float ulp near 0.08 m (7.5e-9 m) of the double build's (the float sum it replaced
 * ended 0.5 um short). */
#define END_BOUND 1e-8
#define SAMPLER_BOUND 5e-8
#define FORCE_DIFF_BOUND 1e-6
#define FORCE_EXACT_BOUND 1e-6
#define POSITION_BOUND 5e-8

int main(int argc, char **argv)
{
    single_case c;
    FILE *in;
    long total_d, n_d, k;
    double final_d, peak_f = 0, e_sampler = 0, e_fd = 0, e_fe = 0, e_pd = 0, e_pe = 0, e_end;
    if (argc != 2 || (in = fopen(argv[1], "r")) == NULL) {
        printf("usage: test_single_precision FILE (from single_reference)\n");
        return 2;
    }
    CHECK(sizeof(sf_real) == sizeof(float), "built without SF_SINGLE_PRECISION");
    CHECK(fscanf(in, "%ld %lf %ld", &total_d, &final_d, &n_d) == 3, "reference header");
    CHECK(single_case_init(&c) == SF_OK, "plan, Fig. 8 filters and sampler");
    CHECK(c.plan.total_samples == total_d && total_d == 868, "%ld samples in single, %ld in double",
          (long)c.plan.total_samples, total_d);
    e_end = fabs((double)c.plan.final_position - 0.08);
    CHECK(e_end <= END_BOUND, "final position %.9g, distance 0.08 (off %.3g m)",
          (double)c.plan.final_position, e_end);
    CHECK(n_d == c.n, "reference length");
    for (k = 0; k < n_d; ++k) {
        double ref[5];
        sf_plan_state s;
        sf_ff_out a, b;
        if (fscanf(in, "%lf %lf %lf %lf %lf", &ref[0], &ref[1], &ref[2], &ref[3], &ref[4]) != 5) {
            CHECK(0, "reference sample %ld", k);
            break;
        }
        single_case_step(&c, &s, &a, &b);
        e_sampler = fmax(e_sampler, fabs((double)s.position - ref[0]));
        e_fd = fmax(e_fd, fabs((double)a.force - ref[1]));
        e_pd = fmax(e_pd, fabs((double)a.position - ref[2]));
        e_fe = fmax(e_fe, fabs((double)b.force - ref[3]));
        e_pe = fmax(e_pe, fabs((double)b.position - ref[4]));
        peak_f = fmax(peak_f, fmax(fabs(ref[1]), fabs(ref[3])));
    }
    fclose(in);
    printf("single vs double: end %.3g m, sampler position %.3g m, force %.3g (difference snap) "
           "%.3g (exact snap) of the peak %.4g N, position reference %.3g / %.3g m\n",
           e_end, e_sampler, e_fd / peak_f, e_fe / peak_f, peak_f, e_pd, e_pe);
    CHECK(peak_f > 100 && peak_f < 101, "peak force %.6g N", peak_f);
    CHECK(e_sampler <= SAMPLER_BOUND, "sampler position off by %.3g m", e_sampler);
    CHECK(e_fd <= FORCE_DIFF_BOUND * peak_f, "force (difference snap) off by %.3g N", e_fd);
    CHECK(e_fe <= FORCE_EXACT_BOUND * peak_f, "force (exact snap) off by %.3g N", e_fe);
    CHECK(e_pd <= POSITION_BOUND && e_pe <= POSITION_BOUND, "position reference off by %.3g / %.3g m",
          e_pd, e_pe);
    return check_summary();
}
