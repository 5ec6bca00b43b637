/* Fuzz target: the sampler (sf_sampler_init, sf_sampler_step, sf_sampler_process) as a cursor
 * over a plan: any start, any mix of single steps and blocks with any outputs left out.
 *
 * Input: the plan's limits (in the planner's handled range, see plan_inputs.h), optionally a
 * sf_plan_scale to another distance (0 included: an axis at rest), the start sample, then up
 * to 48 operations: a step, or a block of 0..64 samples with a mask of the arrays wanted.
 *
 * Invariants:
 *   - sf_sampler_init refuses null pointers with SF_E_ARG and leaves the sampler unchanged;
 *   - every sample, by step or in a block, is bit for bit sf_plan_eval at its index (which
 *     stops at INT64_MAX, as the sampler says), and a
 *     step returns SF_FINISHED exactly from total_samples on;
 *   - a block equals as many steps: same outputs, and the cursor ends where the steps end
 *     (byte for byte); outputs left out (NULL) are not written. */
#include "snapff/plan.h"
#include "snapff/sampler.h"

static inline void print_limits(const void *lim);
static const void *current_limits;
#define FZ_CONTEXT() print_limits(current_limits)
#include "fuzz_util.h"
#include "plan_inputs.h"

#define MAX_BLOCK 64
#define MAX_OPS 48

/* The longest run of samples one input can ask for. */
#define MAX_STEPS ((int64_t)MAX_OPS * MAX_BLOCK)

static int64_t pick_start(fz *z, const sf_plan *p)
{
    const unsigned sel = fz_u8(z) % 5u;
    const int64_t off = (int64_t)(fz_u8(z) % 9u) - 4;
    switch (sel) {
    case 0: return (int64_t)fz_u64(z); /* anything, INT64_MIN .. INT64_MAX */
    case 1: return p->phase_start[fz_u8(z) % (unsigned)p->n_phases] + off;
    case 2: return -(int64_t)fz_u16(z);
    case 3: return p->total_samples + off;
    default: return (int64_t)(fz_u64(z) % ((uint64_t)p->total_samples + 1u));
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz z = {data, size};
    sf_plan_limits l;
    sf_plan plan;
    sf_sampler a, b, before;
    int64_t k0, k;
    int ops, i;
    double t0;

    if (fz_u8(&z) & 1u) from_counts(&z, &l);
    else from_decimals(&z, &l);
    current_limits = &l;
    if (!contract_valid(&l) || !in_handled_range(&l) || !ordinary_magnitudes(&l)) return 0;
    t0 = fz_cpu();
    FZ_CHECK(sf_plan_compute(&plan, &l) == SF_OK, "plan refused");
    FZ_CHECK(fz_cpu() - t0 <= fz_cpu_limit(), "sf_plan_compute took %.3f s", fz_cpu() - t0);
    if (fz_u8(&z) % 4u == 0) {
        const double d = (fz_u8(&z) & 1u) ? 0.0 : fz_log(&z, 1e-9, 1e3);
        FZ_CHECK(sf_plan_scale(&plan, &plan, d) == SF_OK, "scale");
    }

    k0 = pick_start(&z, &plan);

    memset(&before, 0x5A, sizeof before);
    memcpy(&a, &before, sizeof a);
    FZ_CHECK(sf_sampler_init(NULL, &plan, k0) == SF_E_ARG, "null sampler");
    FZ_CHECK(sf_sampler_init(&a, NULL, k0) == SF_E_ARG && FZ_SAME(a, before),
             "null plan: status, or the sampler changed");
    FZ_CHECK(sf_sampler_init(&a, &plan, k0) == SF_OK && sf_sampler_init(&b, &plan, k0) == SF_OK,
             "init");

    k = k0;
    ops = (int)(fz_u8(&z) % (MAX_OPS + 1));
    for (i = 0; i < ops; ++i) {
        const unsigned op = fz_u8(&z);
        if ((op & 3u) == 0) { /* one step of each */
            sf_plan_state sa, sb, se;
            const sf_status st = sf_sampler_step(&a, &sa);
            (void)sf_sampler_step(&b, &sb);
            sf_plan_eval(&plan, k, &se);
            FZ_CHECK(FZ_SAME(sa, se) && FZ_SAME(sb, se), "k %lld: step != eval", (long long)k);
            FZ_CHECK(st == (k >= plan.total_samples ? SF_FINISHED : SF_OK), "k %lld: status %d",
                     (long long)k, (int)st);
            if (k < INT64_MAX) ++k; /* as the sampler: its index stops there */
        } else { /* a block on b, steps on a */
            static sf_real out[5][MAX_BLOCK + 1];
            sf_real *arr[5];
            const size_t n = fz_u8(&z) % (MAX_BLOCK + 1u);
            const unsigned mask = op >> 2;
            size_t j;
            int q;
            for (q = 0; q < 5; ++q) {
                arr[q] = (mask >> q) & 1u ? out[q] : NULL;
                for (j = 0; j <= MAX_BLOCK; ++j) out[q][j] = (sf_real)NAN;
                out[q][MAX_BLOCK] = 12345; /* a guard past any block */
            }
            sf_sampler_process(&b, arr[0], arr[1], arr[2], arr[3], arr[4], n);
            for (j = 0; j < n; ++j) {
                sf_plan_state sa, se;
                sf_real got[5];
                (void)sf_sampler_step(&a, &sa);
                sf_plan_eval(&plan, k, &se);
                FZ_CHECK(FZ_SAME(sa, se), "k %lld: step != eval", (long long)k);
                got[0] = sa.position;
                got[1] = sa.velocity;
                got[2] = sa.acceleration;
                got[3] = sa.jerk;
                got[4] = sa.snap;
                for (q = 0; q < 5; ++q)
                    if (arr[q] != NULL)
                        FZ_CHECK(FZ_SAME(out[q][j], got[q]), "k %lld: block output %d != step",
                                 (long long)k, q);
                if (k < INT64_MAX) ++k;
            }
            for (q = 0; q < 5; ++q) {
                FZ_CHECK(out[q][MAX_BLOCK] == 12345, "block wrote past its end");
                if (arr[q] == NULL)
                    for (j = 0; j < n; ++j) FZ_CHECK(isnan(out[q][j]), "an output left out was written");
            }
        }
        FZ_CHECK(a.plan == b.plan && a.k == b.k && a.phase == b.phase && a.k == k, "k %lld: block cursor != step cursor (k %lld / %lld, phase %d / %d)",
                 (long long)k, (long long)b.k, (long long)a.k, b.phase, a.phase);
    }
    current_limits = NULL;
    return 0;
}
