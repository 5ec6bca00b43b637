/* The planner against another revision of itself: the same status and byte-identical plans
 * on N seeded inputs of eight kinds (wide log-uniform; phase lengths 1e-3..1e16 samples;
 * ordinary machine moves; the bench's random moves; phases of 0.3..1e4 samples, where chains
 * and ties are common; whole numbers of samples off by multiples of 1e-13; long moves; the
 * paper's move with special values). Built and run by scripts/plan-diff.sh, which compiles
 * the other revision's plan.c with its public names prefixed by ref_.
 *
 * Usage: plan_diff N [seed]   (exit status 1 if any plan differs) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "snapff/plan.h"

sf_status ref_sf_plan_compute(sf_plan *plan, const sf_plan_limits *limits);

#include "plan_random.h"

static sf_plan_limits gen(long i)
{
    sf_plan_limits l;
    const int kind = (int)(i % 8), order = 2 + (int)(u01() * 3.0);
    l.distance = 0.08; l.v_max = 0.5; l.a_max = 10; l.j_max = 2000; l.d_max = 1e6; l.ts = 0.25e-3;
    if (kind == 0) { /* wide log-uniform */
        l.distance = (u01() < 0.5 ? -1 : 1) * log_uniform(1e-12, 1e12);
        l.v_max = log_uniform(1e-30, 1e30); l.a_max = log_uniform(1e-30, 1e30); l.j_max = log_uniform(1e-30, 1e30);
        l.d_max = log_uniform(1e-30, 1e30); l.ts = log_uniform(1e-9, 1);
    } else if (kind == 1) { /* phase lengths 1e-3 .. 1e16 samples */
        const double h = log_uniform(1e-9, 1), x = log_uniform(1e-12, 1e12);
        l.distance = x; l.ts = h;
        l.v_max = x / (h * log_uniform(1e-3, 1e16)); l.a_max = l.v_max / (h * log_uniform(1e-3, 1e16));
        l.j_max = l.a_max / (h * log_uniform(1e-3, 1e16)); l.d_max = l.j_max / (h * log_uniform(1e-3, 1e16));
    } else if (kind == 2) { /* ordinary machine moves */
        l.distance = (u01() < 0.5 ? -1 : 1) * log_uniform(1e-7, 10);
        l.v_max = log_uniform(1e-3, 10); l.a_max = log_uniform(0.1, 1e3); l.j_max = log_uniform(1, 1e5); l.d_max = log_uniform(1e2, 1e9);
        l.ts = log_uniform(1e-5, 1e-2);
    } else if (kind == 3) { /* the bench's random moves */
        l.distance = 1e-4 * pow(3000, u01()); l.a_max = 10 * pow(4, u01() - 0.5);
        l.j_max = 2000 * pow(4, u01() - 0.5); l.d_max = log_uniform(1e4, 1e8);
    } else if (kind == 4) { /* phase lengths 0.3 .. 1e4 samples: many ties and chains */
        const double h = log_uniform(1e-5, 1e-2), x = log_uniform(1e-6, 1);
        l.distance = x; l.ts = h;
        l.v_max = x / (h * log_uniform(0.3, 1e4)); l.a_max = l.v_max / (h * log_uniform(0.3, 1e3));
        l.j_max = l.a_max / (h * log_uniform(0.3, 1e3)); l.d_max = l.j_max / (h * log_uniform(0.3, 1e3));
    } else if (kind == 5) { /* whole numbers of samples times 1 +- k 1e-13 (ties at the tolerance) */
        const double h = 0.25e-3, x = floor(log_uniform(1, 1e6)) * 1e-6;
        const double k1 = floor(log_uniform(1, 1e5)), k2 = floor(log_uniform(1, 1e3)), k3 = floor(log_uniform(1, 1e3)), k4 = floor(log_uniform(1, 100));
        const double o1 = 1 + 1e-13 * floor(u01() * 41 - 20), o2 = 1 + 1e-13 * floor(u01() * 41 - 20);
        const double o3 = 1 + 1e-13 * floor(u01() * 41 - 20), o4 = 1 + 1e-13 * floor(u01() * 41 - 20);
        l.distance = x; l.ts = h;
        l.v_max = x / (h * k1) * o1; l.a_max = l.v_max / (h * k2) * o2;
        l.j_max = l.a_max / (h * k3) * o3; l.d_max = l.j_max / (h * k4) * o4;
    } else if (kind == 6) { /* long moves: phase lengths up to 1e15 */
        const double h = log_uniform(1e-6, 1e-2), x = log_uniform(1e-3, 1e3);
        l.distance = x; l.ts = h;
        l.v_max = x / (h * log_uniform(1, 1e15)); l.a_max = l.v_max / (h * log_uniform(1, 1e10));
        l.j_max = l.a_max / (h * log_uniform(1, 1e8)); l.d_max = l.j_max / (h * log_uniform(1, 1e6));
    } else { /* the paper's move with special values */
        const double sc = any_special();
        with_special(&l, sc);
    }
    if (order < 4) l.d_max = (double)INFINITY;
    if (order < 3) l.j_max = (double)INFINITY;
    return l;
}

int main(int argc, char **argv)
{
    const long n = argc > 1 ? atol(argv[1]) : 1000000;
    long i, bad = 0, ok = 0, per_kind[8] = {0};
    if (argc > 2) xs ^= (unsigned long long)atoll(argv[2]) * 0x2545F4914F6CDD1Dull;
    for (i = 0; i < n; ++i) {
        const sf_plan_limits l = gen(i);
        sf_plan a, b;
        sf_status sa, sb;
        memset(&a, 0x5a, sizeof a);
        memset(&b, 0x5a, sizeof b);
        sa = sf_plan_compute(&a, &l);
        sb = ref_sf_plan_compute(&b, &l);
        if (sa != sb || memcmp(&a, &b, sizeof a) != 0) {
            if (bad < 20)
                printf("DIFF kind %ld: status %d / %d, samples %lld / %lld: x=%.17g v=%.17g a=%.17g j=%.17g "
                       "d=%.17g ts=%.17g\n", i % 8, (int)sa, (int)sb, (long long)a.total_samples,
                       (long long)b.total_samples, l.distance, l.v_max, l.a_max, l.j_max, l.d_max, l.ts);
            ++bad;
        }
        if (sb == SF_OK) {
            ++ok;
            per_kind[i % 8]++;
        }
    }
    printf("%ld inputs, %ld planned (by kind:", n, ok);
    for (i = 0; i < 8; ++i) printf(" %ld", per_kind[i]);
    printf("), %ld differ\n", bad);
    return bad != 0;
}
