/* Fuzz target: the planner (sf_plan_compute, sf_plan_scale), and sf_plan_eval, sf_plan_phase_of
 * and the sampler over the plans it returns.
 *
 * Input: a mode byte, then the values of that mode.
 *   mode 0-4  a move in the handled range, built from its dimensionless sample counts (below)
 *   mode 5-6  decimal bounds (m 10^e, m = 1..1000), as a person types them
 *   mode 7    every field any double (NaN, infinities, subnormals, raw bits): a limit the
 *             contract refuses must give SF_E_LIMITS and leave the plan as it was
 * then bytes that pick the samples to check and a second distance for sf_plan_scale.
 *
 * Invariants:
 *   - one sf_plan_compute takes at most FZ_CPU_LIMIT of CPU time (else: a hang);
 *   - refused limits: SF_E_LIMITS, the plan byte for byte unchanged;
 *   - valid limits: SF_OK, or SF_E_ARG (more than SF_PLAN_MAX_SAMPLES samples) or
 *     SF_E_LIMITS (derivatives leaving double precision) with the plan unchanged; SF_OK in
 *     the handled range at ordinary magnitudes (plan_inputs.h);
 *   - every plan returned
 *       has the order the limits ask for, phases that add up to total_samples and are
 *       symmetric, peaks within the bounds (relative SF_PLAN_TOLERANCE), final_position at
 *       the distance (relative SF_PLAN_TOLERANCE);
 *       at every phase boundary (and around it) and at fuzzer-chosen samples: velocity,
 *       acceleration, jerk and snap within their bounds, no motion backwards, position
 *       within [0, distance]; sf_plan_phase_of holds the sample; before the move at rest
 *       at 0, after it at rest at the distance (exactly);
 *       the sampler started at such a sample returns, step by step, bit for bit what
 *       sf_plan_eval returns, and SF_FINISHED exactly from total_samples on;
 *   - sf_plan_scale: a finite distance gives the same phases ending there (or SF_E_LIMITS
 *     with the destination unchanged when a scaled value would leave double precision, never
 *     for an ordinary move and distance); a non-finite one SF_E_LIMITS, unchanged. */
#include "snapff/plan.h"
#include "snapff/sampler.h"

static inline void print_limits(const void *lim);
static const void *current_limits; /* the input being run, for the failure message */
#define FZ_CONTEXT() print_limits(current_limits)
#include "fuzz_util.h"
#include "plan_inputs.h"

#define TOL SF_PLAN_TOLERANCE



static void fill_pattern(void *p, size_t n)
{
    memset(p, 0xA5, n);
}

/* The state at sample k against the bounds and the direction of the move. */
static void check_state(const sf_plan *p, const sf_plan_limits *l, int64_t k)
{
    sf_plan_state s;
    const double x = fabs(l->distance), sgn = l->distance > 0 ? 1.0 : -1.0;
    const int ph = sf_plan_phase_of(p, k);
    sf_plan_eval(p, k, &s);
    if (k < 0) {
        FZ_CHECK(ph == -1, "k %lld: phase %d before the move", (long long)k, ph);
        FZ_CHECK(s.position == 0 && s.velocity == 0 && s.acceleration == 0 && s.jerk == 0 &&
                     s.snap == 0, "k %lld: not at rest before the move", (long long)k);
        return;
    }
    if (k >= p->total_samples) {
        FZ_CHECK(ph == p->n_phases, "k %lld: phase %d after the move", (long long)k, ph);
        FZ_CHECK(s.position == l->distance && s.velocity == 0 && s.acceleration == 0 &&
                     s.jerk == 0 && s.snap == 0, "k %lld: not at rest at the target", (long long)k);
        return;
    }
    FZ_CHECK(ph >= 0 && ph < p->n_phases && p->phase_samples[ph] > 0 &&
                 p->phase_start[ph] <= k && k < p->phase_start[ph] + p->phase_samples[ph],
             "k %lld: sf_plan_phase_of gives %d", (long long)k, ph);
    FZ_CHECK(fabs(s.velocity) <= l->v_max * (1 + TOL), "k %lld: velocity %.17g > v_max %.17g",
             (long long)k, s.velocity, l->v_max);
    FZ_CHECK(fabs(s.acceleration) <= l->a_max * (1 + TOL),
             "k %lld: acceleration %.17g > a_max %.17g", (long long)k, s.acceleration, l->a_max);
    FZ_CHECK(fabs(s.jerk) <= l->j_max * (1 + TOL) || (p->order == 2 && s.jerk == 0),
             "k %lld: jerk %.17g > j_max %.17g", (long long)k, s.jerk, l->j_max);
    FZ_CHECK(fabs(s.snap) <= l->d_max * (1 + TOL) || (p->order <= 3 && s.snap == 0),
             "k %lld: snap %.17g > d_max %.17g", (long long)k, s.snap, l->d_max);
    FZ_CHECK(sgn * s.velocity >= -TOL * l->v_max, "k %lld: velocity %.17g against the move",
             (long long)k, s.velocity);
    FZ_CHECK(sgn * s.position >= -TOL * x && sgn * s.position <= x * (1 + TOL),
             "k %lld: position %.17g outside [0, distance %.17g]", (long long)k, s.position,
             l->distance);
}

/* From sample k0 on, m sampler steps equal sf_plan_eval, bit for bit. */
static void check_sampler(const sf_plan *p, int64_t k0, int m)
{
    sf_sampler sm;
    int i;
    FZ_CHECK(sf_sampler_init(&sm, p, k0) == SF_OK, "sampler init");
    for (i = 0; i < m; ++i) {
        sf_plan_state a, b;
        const int64_t k = k0 + i;
        const sf_status st = sf_sampler_step(&sm, &a);
        sf_plan_eval(p, k, &b);
        FZ_CHECK(FZ_SAME(a, b), "k %lld: sampler (p %.17g v %.17g) != eval (p %.17g v %.17g)",
                 (long long)k, a.position, a.velocity, b.position, b.velocity);
        FZ_CHECK(st == (k >= p->total_samples ? SF_FINISHED : SF_OK),
                 "k %lld of %lld: sampler status %d", (long long)k, (long long)p->total_samples,
                 (int)st);
    }
}

static void check_plan(fz *z, const sf_plan *p, const sf_plan_limits *l)
{
    const int order = order_of(l);
    const double x = fabs(l->distance);
    int64_t sum = 0;
    int i, picks;
    FZ_CHECK(p->order == order && p->n_phases == (1 << order) - 1, "order %d, %d phases (want %d)",
             p->order, p->n_phases, order);
    FZ_CHECK(p->ts == l->ts && p->distance == l->distance, "ts or distance not copied");
    for (i = 0; i < p->n_phases; ++i) {
        FZ_CHECK(p->phase_samples[i] >= 0 && p->phase_start[i] == sum, "phase %d: %lld at %lld", i,
                 (long long)p->phase_samples[i], (long long)p->phase_start[i]);
        FZ_CHECK(p->phase_samples[i] == p->phase_samples[p->n_phases - 1 - i], "phase %d not symmetric", i);
        sum += p->phase_samples[i];
    }
    FZ_CHECK(sum == p->total_samples && sum >= 1, "phases add up to %lld, total %lld", (long long)sum,
             (long long)p->total_samples);
    FZ_CHECK((double)p->total_samples <= SF_PLAN_MAX_SAMPLES, "%lld samples", (long long)p->total_samples);
    if (in_handled_range(l))
        FZ_CHECK((double)p->total_samples < N_HI + 64, "%lld samples", (long long)p->total_samples);
    FZ_CHECK(p->peak_velocity <= l->v_max * (1 + TOL), "peak velocity %.17g > %.17g", p->peak_velocity, l->v_max);
    FZ_CHECK(p->peak_acceleration <= l->a_max * (1 + TOL), "peak acceleration %.17g > %.17g",
             p->peak_acceleration, l->a_max);
    if (order >= 3)
        FZ_CHECK(p->peak_jerk <= l->j_max * (1 + TOL), "peak jerk %.17g > %.17g", p->peak_jerk, l->j_max);
    if (order == 4)
        FZ_CHECK(p->peak_snap <= l->d_max * (1 + TOL), "peak snap %.17g > %.17g", p->peak_snap, l->d_max);
    FZ_CHECK(fabs(p->final_position - l->distance) <= TOL * x,
             "final position %.17g, distance %.17g (off by %.3g relative)", p->final_position,
             l->distance, fabs(p->final_position - l->distance) / x);

    /* the samples around every phase boundary, and the first and last */
    check_state(p, l, -1);
    check_state(p, l, p->total_samples);
    for (i = 0; i < p->n_phases; ++i) {
        const int64_t s = p->phase_start[i], e = s + p->phase_samples[i];
        check_state(p, l, s);
        if (s > 0) check_state(p, l, s - 1);
        if (s + 1 < p->total_samples) check_state(p, l, s + 1);
        if (e - 1 > s) check_state(p, l, e - 1);
    }
    /* fuzzer-chosen samples, and a sampler run from some of them */
    picks = (int)(fz_u8(z) % 17u);
    for (i = 0; i < picks; ++i) {
        const uint64_t span = (uint64_t)p->total_samples + 4u;
        const int64_t k = (int64_t)(fz_u64(z) % span) - 2;
        check_state(p, l, k);
        if (i < 4) check_sampler(p, k, 1 + (int)(fz_u8(z) % 48u));
    }
    check_sampler(p, -2, 3);
    if (p->total_samples <= 4096)
        check_sampler(p, -1, (int)p->total_samples + 2); /* the whole move */
    else
        check_sampler(p, p->phase_start[p->n_phases / 2] - 8, 16);
}

static void check_scale(fz *z, const sf_plan *p, const sf_plan_limits *l)
{
    sf_plan dst, before;
    const double d = fz_u8(z) & 1u ? fz_any(z) : fz_log(z, 1e-9, 1e3) * (fz_u8(z) & 1u ? -1.0 : 1.0);
    sf_status st;
    fill_pattern(&dst, sizeof dst);
    memcpy(&before, &dst, sizeof before);
    st = sf_plan_scale(&dst, p, d);
    if (!fz_finite(d)) {
        FZ_CHECK(st == SF_E_LIMITS, "scale to %g: status %d", d, (int)st);
        FZ_CHECK(FZ_SAME(dst, before), "scale to %g: destination changed on error", d);
        return;
    }
    if (st != SF_OK) {
        /* refused only when a scaled quantity would leave double precision: never for an
         * ordinary move scaled to an ordinary distance, or to 0 */
        FZ_CHECK(st == SF_E_LIMITS && FZ_SAME(dst, before), "scale to %.17g: status %d, or destination changed",
                 d, (int)st);
        FZ_CHECK(!(d == 0 || (fabs(d) >= 1e-9 && fabs(d) <= 1e3 && in_handled_range(l) && ordinary_magnitudes(l))),
                 "scale to %.17g refused", d);
        return;
    }
    FZ_CHECK(dst.distance == d && dst.total_samples == p->total_samples, "scale: header");
    if (d != 0) {
        /* k = d / x rounds once more than the plan: two tolerances */
        FZ_CHECK(fabs(dst.final_position - d) <= 2 * TOL * fabs(d), "scale to %.17g: ends at %.17g", d,
                 dst.final_position);
    }
    /* in place gives the same bytes */
    {
        sf_plan same = *p;
        FZ_CHECK(sf_plan_scale(&same, &same, d) == SF_OK && FZ_SAME(same, dst), "scale in place differs");
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    fz z = {data, size};
    const unsigned mode = fz_u8(&z) % 8u;
    sf_plan_limits l;
    sf_plan plan, before;
    sf_status st;
    double t0, dt;
    int valid;
    if (mode <= 4) from_counts(&z, &l);
    else if (mode <= 6) from_decimals(&z, &l);
    else from_anything(&z, &l);
    valid = contract_valid(&l);
    current_limits = &l;

    fill_pattern(&plan, sizeof plan);
    memcpy(&before, &plan, sizeof before);
    t0 = fz_cpu();
    st = sf_plan_compute(&plan, &l);
    dt = fz_cpu() - t0;
    FZ_CHECK(dt <= fz_cpu_limit(), "sf_plan_compute took %.3f s of CPU (limit %.3f s)", dt, fz_cpu_limit());
    if (!valid) {
        FZ_CHECK(st == SF_E_LIMITS, "refused limits gave status %d", (int)st);
        FZ_CHECK(FZ_SAME(plan, before), "plan changed on error");
        return 0;
    }
    if (st != SF_OK) {
        /* a valid move is refused only when it needs more than SF_PLAN_MAX_SAMPLES samples
         * (SF_E_ARG) or its derivatives would leave double precision (SF_E_LIMITS), never in
         * the handled range at ordinary magnitudes */
        FZ_CHECK(!(in_handled_range(&l) && ordinary_magnitudes(&l)), "handled limits gave status %d", (int)st);
        FZ_CHECK((st == SF_E_ARG || st == SF_E_LIMITS) && FZ_SAME(plan, before),
                 "status %d, or plan changed on error", (int)st);
        return 0;
    }
    FZ_CHECK(sf_plan_compute(NULL, &l) == SF_E_ARG && sf_plan_compute(&before, NULL) == SF_E_ARG &&
                 FZ_SAME(plan, plan), "null pointers");
    check_plan(&z, &plan, &l);
    check_scale(&z, &plan, &l);
    current_limits = NULL;
    return 0;
}
