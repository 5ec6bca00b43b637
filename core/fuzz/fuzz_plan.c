/* Fuzz target: the planner (sf_plan_compute, sf_plan_scale), and sf_plan_eval, sf_plan_phase_of
 * and the sampler over the plans it returns; then plans from a state (sf_plan_from,
 * sf_plan_stop) and the sampler's switch to them (sf_sampler_state, sf_sampler_retarget).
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
 *     for an ordinary move and distance); a non-finite one SF_E_LIMITS, unchanged.
 *
 * Plans from a state, with the rest of the input (on every input, the refused limits too): a
 * start that is a sample of the plan just computed (under its bounds, or under bounds lowered
 * to 5-100 % of them, so that it may be beyond them), bound-scaled values (up to twice each
 * bound) or any doubles; a stop, or a move to the plan's distance, to any double, to within
 * twice the distance of the start, or to the start itself. Invariants:
 *   - one call takes at most FZ_CPU_LIMIT of CPU time;
 *   - refused limits (as above, the distance ignored) or a start or target that is not
 *     finite: SF_E_LIMITS, the plan unchanged;
 *   - otherwise SF_OK, or SF_E_STATE, SF_E_ARG or SF_E_LIMITS with the plan unchanged; never
 *     a refusal for a sample of a running plan under its own bounds in the handled range at
 *     ordinary magnitudes (continuing that plan keeps every bound, so a stop and a move exist);
 *   - every plan returned
 *       has the order of the limits, phases that add up to total_samples;
 *       starts exactly at the start (its fields, before the move, sample 0: position,
 *       velocity, and the acceleration and jerk the order keeps);
 *       has outside bits exactly for the derivatives the start was beyond;
 *       ends at rest at the target (the asked one; a stop's own): after the move exactly; its
 *       last phase's polynomial at the target to SF_PLAN_TOLERANCE of the excursion (plus 16
 *       DBL_EPSILON (|start| + |target|)), its derivatives at 0 to SF_PLAN_TOLERANCE of their bounds; a plan
 *       of no samples only from the target at rest (to the same tolerance);
 *       keeps every bound (relative SF_PLAN_TOLERANCE) at every sample of a plan of up to
 *       FROM_FULL samples, and around every phase boundary and at fuzzer-chosen samples of a
 *       longer one; a derivative the start was beyond is held from the first sample at which
 *       it is within, those above it that were beyond are back, and none above it drives it
 *       outward;
 *   - at 3rd and 4th order from a start within the bounds, no plan shorter than
 *     sf_plan_least_time's (its lower bound), less what the plan's tolerance at its end could
 *     save;
 *   - a sampler at the start's sample of the plan it came from has the start as its
 *     sf_sampler_state, takes the new plan (sf_sampler_retarget SF_OK) and continues with its
 *     samples bit for bit (SF_FINISHED from its total_samples on); NULL is refused, the
 *     sampler unchanged. */
#include "snapff/plan.h"
#include "snapff/sampler.h"

static void print_context(void);
static const void *current_limits; /* the input being run, for the failure message */
#define FZ_CONTEXT() print_context()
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

/* ---- plans from a state: sf_plan_from, sf_plan_stop ------------------------------------ */

/* The plan-from input being run, for the failure message */
static struct {
    int set, stop;
    sf_plan_start start;
    double target;
    sf_plan_limits lim;
} from_input;

static void print_context(void)
{
    print_limits(current_limits);
    if (from_input.set) {
        const sf_plan_limits *l = &from_input.lim;
        fprintf(stderr, "%s from p %.17g v %.17g a %.17g j %.17g", from_input.stop ? "stop" : "move",
                from_input.start.position, from_input.start.velocity, from_input.start.acceleration,
                from_input.start.jerk);
        if (!from_input.stop) fprintf(stderr, " to %.17g", from_input.target);
        fprintf(stderr, "\n  with v %.17g a %.17g j %.17g d %.17g ts %.17g\n", l->v_max, l->a_max,
                l->j_max, l->d_max, l->ts);
    }
}

/* Samples checked one by one in a plan from a state up to this length; longer plans at their
 * phase boundaries (and around them) and at fuzzer-chosen samples. */
#define FROM_CPU_FACTOR 5.0 /* plans from a state: this many times the CPU limit of a compute */
#define FROM_FULL 4096
#define FROM_PICKS 24

/* The start of a plan from a state: a sample of the plan just computed (its own bounds, or
 * bounds lowered below it), bound-scaled values (up to twice a bound), or any doubles.
 * Returns whether the state is one the planner must plan from: a sample of a running plan
 * under its own bounds (continuing it keeps every bound, so a stop and a retarget exist);
 * *k is the sample (INT64_MIN when the start is not one). */
static int from_start(fz *z, const sf_plan *src, sf_plan_limits *l, sf_plan_start *s, int64_t *k)
{
    unsigned sel = fz_u8(z) % 4u;
    sf_plan_state ps;
    *k = INT64_MIN; /* not a sample of src */
    if (src == NULL && sel <= 1) sel = 2;
    if (sel <= 1) {
        const uint64_t span = (uint64_t)src->total_samples + 4u;
        *k = (int64_t)(fz_u64(z) % span) - 2;
        sf_plan_eval(src, *k, &ps);
        s->position = ps.position;
        s->velocity = ps.velocity;
        s->acceleration = ps.acceleration;
        s->jerk = ps.jerk;
        if (sel == 0) return 1;
        /* lowered bounds: the start may be beyond them */
        l->v_max *= fz_lin(z, 0.05, 1.0);
        l->a_max *= fz_lin(z, 0.05, 1.0);
        l->j_max *= fz_lin(z, 0.05, 1.0);
        l->d_max *= fz_lin(z, 0.05, 1.0);
        return 0;
    }
    if (sel == 2) {
        s->position = l->distance * fz_lin(z, -2.0, 2.0);
        s->velocity = l->v_max * fz_lin(z, -2.0, 2.0);
        s->acceleration = l->a_max * fz_lin(z, -2.0, 2.0);
        s->jerk = l->j_max * fz_lin(z, -2.0, 2.0);
        return 0;
    }
    s->position = fz_any(z);
    s->velocity = fz_any(z);
    s->acceleration = fz_any(z);
    s->jerk = fz_any(z);
    return 0;
}

/* The plan's derivatives at the end of its last phase (its polynomial, not the rest after it):
 * velocity, acceleration, jerk */
static void end_derivatives(const sf_plan *p, double *v, double *a, double *j)
{
    const int i = p->n_phases - 1;
    const double t = (double)p->phase_samples[i] * p->ts;
    *v = p->v0[i] + t * (p->a0[i] + t * (p->j0[i] / 2 + t * p->s0[i] / 6));
    *a = p->a0[i] + t * (p->j0[i] + t * p->s0[i] / 2);
    *j = p->j0[i] + t * p->s0[i];
}

/* One checked sample of a plan from a state: every derivative within its bound, except one the
 * start was beyond (plan->outside). That one is brought back: it is held to its bound from the
 * first sample at which it is within, every derivative above it that the start was beyond has
 * been brought back, and no derivative above it still drives it outward (before that, a
 * higher derivative may carry it on, or past the other side, as far as its own bound forces).
 * reached[i] records that for velocity (0), acceleration (1), jerk (2); samples come in
 * increasing order. */
static void check_from_state(const sf_plan *p, const sf_plan_limits *l, int64_t k, int *reached)
{
    const double bound[4] = {l->v_max, l->a_max, l->j_max, l->d_max};
    sf_plan_state s;
    double d[4];
    int in[4], i;
    sf_plan_eval(p, k, &s);
    d[0] = s.velocity;
    d[1] = s.acceleration;
    d[2] = s.jerk;
    d[3] = s.snap;
    FZ_CHECK(isfinite(d[0]) && isfinite(d[1]) && isfinite(d[2]) && isfinite(d[3]) && isfinite(s.position),
             "k %lld: a non-finite state", (long long)k);
    for (i = 0; i < 4; ++i) in[i] = fabs(d[i]) <= bound[i] * (1 + TOL);
    for (i = 2; i >= 0; --i) {
        int j, held = in[i] && d[i] != 0;
        if (i >= p->order - 1 || !(p->outside & (1u << i)) || reached[i]) continue;
        for (j = i + 1; j < p->order - 1; ++j) {
            if (p->outside & (1u << j)) held = held && reached[j];
            held = held && d[j] * d[i] <= 0;
        }
        if (held) reached[i] = 1;
    }
    for (i = 0; i < 4; ++i) {
        if (i >= p->order) {
            FZ_CHECK(d[i] == 0, "k %lld: derivative %d is %.17g at order %d", (long long)k, i + 1, d[i],
                     p->order);
            continue;
        }
        if (i < p->order - 1 && (p->outside & (1u << i)) && !reached[i]) continue;
        FZ_CHECK(in[i], "k %lld: derivative %d at %.17g exceeds its bound %.17g (outside bits %u)", (long long)k,
                 i + 1, d[i], bound[i], p->outside);
    }
}

static int cmp_i64(const void *a, const void *b)
{
    const int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* A plan sf_plan_from or sf_plan_stop returned from start s (to `target` unless stop). */
static void check_from_plan(fz *z, const sf_plan *p, const sf_plan_start *s, double target, int stop,
                            const sf_plan_limits *l)
{
    const int order = order_of(l);
    const double bound[3] = {l->v_max, l->a_max, l->j_max};
    const double sd[3] = {s->velocity, s->acceleration, s->jerk};
    int64_t sum = 0, ks[4 * SF_PLAN_MAX_PHASES + FROM_PICKS + 4];
    int reached[3] = {0, 0, 0};
    double excursion = 0, ve, ae, je;
    sf_plan_state st;
    int i, nk = 0;
    FZ_CHECK(p->order == order && p->from_state == 1 && p->ts == l->ts && p->n_phases >= 1 &&
                 p->n_phases <= SF_PLAN_MAX_PHASES, "order %d (want %d), from_state %d, %d phases",
             p->order, order, p->from_state, p->n_phases);
    for (i = 0; i < p->n_phases; ++i) {
        FZ_CHECK(p->phase_samples[i] >= 0 && p->phase_start[i] == sum, "phase %d: %lld at %lld", i,
                 (long long)p->phase_samples[i], (long long)p->phase_start[i]);
        sum += p->phase_samples[i];
        excursion = fmax(excursion, fabs(p->p0[i] - s->position));
    }
    FZ_CHECK(sum == p->total_samples && (double)sum <= SF_PLAN_MAX_SAMPLES, "phases add up to %lld, total %lld",
             (long long)sum, (long long)p->total_samples);
    /* the outside bits: set exactly for the derivatives the start was beyond (below the
     * input's order; roundings of the bound to samples allowed for) */
    for (i = 0; i < 3; ++i) {
        const int bit = (p->outside >> i) & 1u;
        if (i >= order - 1) {
            FZ_CHECK(!bit, "outside bit %d at order %d", i, order);
            continue;
        }
        FZ_CHECK(bit ? fabs(sd[i]) > bound[i] : fabs(sd[i]) <= bound[i] * (1 + 2 * TOL),
                 "outside bit %d is %d for derivative %.17g, bound %.17g", i, bit, sd[i], bound[i]);
    }
    FZ_CHECK(p->outside <= 7u, "outside bits %u", p->outside);
    /* the start exactly: the plan's fields, before the move, and at sample 0 */
    FZ_CHECK(p->start_position == s->position && p->start_velocity == s->velocity &&
                 p->start_acceleration == (order >= 3 ? s->acceleration : 0) &&
                 p->start_jerk == (order == 4 ? s->jerk : 0), "start fields differ from the start");
    sf_plan_eval(p, -1, &st);
    FZ_CHECK(st.position == s->position && st.velocity == s->velocity &&
                 st.acceleration == p->start_acceleration && st.jerk == p->start_jerk && st.snap == 0,
             "before the move: not the start");
    if (p->total_samples > 0) {
        sf_plan_eval(p, 0, &st);
        FZ_CHECK(st.position == s->position && st.velocity == s->velocity &&
                     (order < 3 || st.acceleration == s->acceleration) && (order < 4 || st.jerk == s->jerk),
                 "sample 0: p %.17g v %.17g a %.17g j %.17g, not the start", st.position, st.velocity,
                 st.acceleration, st.jerk);
    }
    /* the end: at rest at the target, the last phase's polynomial ending there */
    if (!stop) FZ_CHECK(p->target == target, "target %.17g, asked %.17g", p->target, target);
    FZ_CHECK(isfinite(p->target) && p->distance == p->target - p->start_position, "target %.17g, distance %.17g",
             p->target, p->distance);
    sf_plan_eval(p, p->total_samples, &st);
    FZ_CHECK(st.position == p->target && st.velocity == 0 && st.acceleration == 0 && st.jerk == 0 &&
                 st.snap == 0, "after the move: not at rest at the target");
    excursion = fmax(excursion, fabs(p->target - s->position));
    FZ_CHECK(fabs(p->final_position - p->target) <=
                 TOL * excursion + 16 * DBL_EPSILON * (fabs(p->target) + fabs(s->position)),
             "last sample %.17g, target %.17g: off by %.3g of the excursion %.3g", p->final_position,
             p->target, fabs(p->final_position - p->target) / excursion, excursion);
    if (p->total_samples > 0) {
        /* to the tolerance of the bounds, or of the plan's own peaks where a start beyond a
         * bound took a derivative further out on the way back (their roundings) */
        end_derivatives(p, &ve, &ae, &je);
        FZ_CHECK(fabs(ve) <= TOL * fmax(l->v_max, p->peak_velocity) &&
                     (order < 3 || fabs(ae) <= TOL * fmax(l->a_max, p->peak_acceleration)) &&
                     (order < 4 || fabs(je) <= TOL * fmax(l->j_max, p->peak_jerk)),
                 "the last phase ends at v %.17g a %.17g j %.17g, not at rest (peaks %.3g %.3g %.3g)", ve,
                 ae, je, p->peak_velocity, p->peak_acceleration, p->peak_jerk);
    } else {
        /* no sample to take: the start is at rest at the target, to the tolerance of the bounds */
        FZ_CHECK(fabs(s->velocity) <= TOL * l->v_max && (order < 3 || fabs(s->acceleration) <= TOL * l->a_max) &&
                     (order < 4 || fabs(s->jerk) <= TOL * l->j_max) && s->position == p->target,
                 "an empty plan from a moving start, or away from the target");
    }
    /* the bounds at every sample of a short plan; else around the phase boundaries and at
     * fuzzer-chosen samples (in increasing order: check_from_state follows the outside
     * derivatives from sample to sample) */
    if (p->total_samples <= FROM_FULL) {
        int64_t k;
        for (k = 0; k < p->total_samples; ++k) check_from_state(p, l, k, reached);
    } else {
        const int picks = (int)(fz_u8(z) % (FROM_PICKS + 1u));
        for (i = 0; i < p->n_phases; ++i) {
            const int64_t b = p->phase_start[i];
            if (b > 0) ks[nk++] = b - 1;
            ks[nk++] = b;
            if (b + 1 < p->total_samples) ks[nk++] = b + 1;
            if (p->phase_samples[i] > 2) ks[nk++] = b + p->phase_samples[i] / 2;
        }
        for (i = 0; i < picks; ++i) ks[nk++] = (int64_t)(fz_u64(z) % (uint64_t)p->total_samples);
        ks[nk++] = p->total_samples - 1;
        qsort(ks, (size_t)nk, sizeof ks[0], cmp_i64);
        for (i = 0; i < nk; ++i)
            if (ks[i] >= 0 && ks[i] < p->total_samples) check_from_state(p, l, ks[i], reached);
    }
}

/* sf_plan_from or sf_plan_stop from a start decoded from the rest of the input, under the
 * limits l (any: refused ones must be refused) or bounds lowered below them; src is the plan
 * of l when there is one (its samples are starts). */
static void check_from(fz *z, const sf_plan *src, const sf_plan_limits *l0)
{
    sf_plan_limits l = *l0;
    sf_plan_start s;
    sf_plan plan, before;
    sf_status st;
    int64_t k_src;
    const int must = from_start(z, src, &l, &s, &k_src), stop = (int)(fz_u8(z) & 1u);
    const unsigned tsel = fz_u8(z) % 4u;
    double target, t0, dt;
    int valid;
    if (tsel == 0) target = src != NULL ? src->distance : s.position;
    else if (tsel == 1) target = fz_any(z);
    else if (tsel == 2) target = s.position + l.distance * fz_lin(z, -2.0, 2.0);
    else target = s.position;
    /* the contract: the distance is ignored, the start and target must be finite */
    l.distance = 1.0;
    valid = contract_valid(&l) && isfinite(s.position) && isfinite(s.velocity) &&
            isfinite(s.acceleration) && isfinite(s.jerk) && (stop || isfinite(target));
    from_input.set = 1;
    from_input.stop = stop;
    from_input.start = s;
    from_input.target = target;
    from_input.lim = l;

    fill_pattern(&plan, sizeof plan);
    memcpy(&before, &plan, sizeof before);
    t0 = fz_cpu();
    st = stop ? sf_plan_stop(&plan, &s, &l) : sf_plan_from(&plan, &s, target, &l);
    dt = fz_cpu() - t0;
    /* bounded, not fast: a plan from a state runs at most 700 fitted candidates and a few
     * hundred steps of its continuous guides (plan_from.c), about 5 ms natively at worst and
     * ten times that under ASan; the limit catches a loop that does not end */
    FZ_CHECK(dt <= FROM_CPU_FACTOR * fz_cpu_limit(), "plan from a state took %.3f s of CPU (limit %.3f s)", dt,
             FROM_CPU_FACTOR * fz_cpu_limit());
    if (!valid) {
        FZ_CHECK(st == SF_E_LIMITS && FZ_SAME(plan, before), "refused input gave status %d, or changed the plan",
                 (int)st);
        from_input.set = 0;
        return;
    }
    if (st != SF_OK) {
        /* SF_E_STATE: a start that must pass a bound; SF_E_ARG: more than SF_PLAN_MAX_SAMPLES
         * samples; SF_E_LIMITS: bounds double cannot hold in samples. A sample of a running plan
         * under its own handled bounds, to a target within the move's scale, is never refused. */
        FZ_CHECK((st == SF_E_STATE || st == SF_E_ARG || st == SF_E_LIMITS) && FZ_SAME(plan, before),
                 "status %d, or the plan changed on error", (int)st);
        FZ_CHECK(!(must && tsel != 1 && in_handled_range(l0) && ordinary_magnitudes(l0)),
                 "a sample of a running plan refused: status %d", (int)st);
        from_input.set = 0;
        return;
    }
    FZ_CHECK((stop ? sf_plan_stop(NULL, &s, &l) : sf_plan_from(NULL, &s, target, &l)) == SF_E_ARG &&
                 (stop ? sf_plan_stop(&before, NULL, &l) : sf_plan_from(&before, NULL, target, &l)) == SF_E_ARG,
             "null pointers");
    check_from_plan(z, &plan, &s, target, stop, &l);
    /* no plan is shorter than the continuous least time of the jerk-limited move (the
     * planner's lower bound: one over the optimum would cut its search short) */
    if (plan.order >= 3 && plan.outside == 0) {
        /* (less the time the plan's tolerance at its end could save: a plan that ends within
         * it, its velocity and acceleration within 2 tolerances of their bounds and its
         * position within 2 of its excursion and 16 DBL_EPSILON (|start| + |target|), plus
         * the stop's way, is a stop from there and a move over that way short
         * of the exact one; where a_max is 1e6 j_max ts or more, the acceleration's tolerance
         * alone is thousands of samples, and at positions of 1e300 the ulp are 1e285 m) */
        sf_real least = -1, t_stop = 0, t_way = 0;
        const double tol = 2 * SF_PLAN_TOLERANCE;
        const sf_plan_start end = {0, (sf_real)(tol * (double)l.v_max), (sf_real)(tol * (double)l.a_max), 0};
        const sf_plan_start rest = {0, 0, 0, 0};
        sf_real least_stop = -1;
        const sf_status ls = sf_plan_least_time(&s, target, &l, stop, &least);
        FZ_CHECK(ls == SF_OK || ls == SF_E_STATE || ls == SF_E_LIMITS, "sf_plan_least_time: status %d", (int)ls);
        /* within a sample of the fastest stop's time, that: there the least time has a kink
         * (it grows as the cube root of the distance from the stop's end), where a rounding of
         * the state or the target moves it by far more than the rounding */
        if (ls == SF_OK && sf_plan_least_time(&s, 0, &l, 1, &least_stop) == SF_OK && least - least_stop <= l.ts)
            least = least_stop;
        if (ls == SF_OK && sf_plan_least_time(&end, 0, &l, 1, &t_stop) == SF_OK) {
            const double way = tol * fabs((double)plan.target - (double)s.position) +
                               16 * DBL_EPSILON * (fabs((double)plan.target) + fabs((double)s.position)) +
                               (double)end.velocity * (double)t_stop; /* (the stop's way, at most) */
            (void)sf_plan_least_time(&rest, (sf_real)way, &l, 0, &t_way);
            FZ_CHECK((double)plan.total_samples * (double)l.ts >=
                         (double)least * (1 - 1e-9) - 1e-6 * (double)l.ts - (double)t_stop - (double)t_way,
                     "%lld samples of %.17g s, under the least time %.17g s (less %.3g s and %.3g s)",
                     (long long)plan.total_samples, (double)l.ts, (double)least, (double)t_stop, (double)t_way);
        }
    }
    /* the sampler's switch: a sampler on src at that sample gives the start as its state,
     * takes the plan, and continues with its samples bit for bit */
    if (k_src != INT64_MIN) {
        sf_sampler sm, kept;
        sf_plan_start now;
        sf_plan_state a, b;
        int i;
        FZ_CHECK(sf_sampler_init(&sm, src, k_src) == SF_OK, "sampler init");
        sf_sampler_state(&sm, &now);
        FZ_CHECK(now.position == s.position && now.velocity == s.velocity &&
                     now.acceleration == s.acceleration && now.jerk == s.jerk,
                 "sf_sampler_state at %lld differs from sf_plan_eval", (long long)k_src);
        kept = sm;
        FZ_CHECK(sf_sampler_retarget(&sm, &plan) == SF_OK, "sf_sampler_retarget refused the plan from its state");
        for (i = 0; i < 8; ++i) {
            const sf_status r = sf_sampler_step(&sm, &a);
            sf_plan_eval(&plan, i, &b);
            FZ_CHECK(FZ_SAME(a, b) && (r == SF_FINISHED) == (i >= plan.total_samples),
                     "retargeted sampler at %d differs from sf_plan_eval, or status %d", i, (int)r);
        }
        FZ_CHECK(sf_sampler_retarget(&kept, NULL) == SF_E_ARG && kept.plan == src, "retarget to NULL");
    }
    from_input.set = 0;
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
        check_from(&z, NULL, &l);
        return 0;
    }
    if (st != SF_OK) {
        /* a valid move is refused only when it needs more than SF_PLAN_MAX_SAMPLES samples
         * (SF_E_ARG) or its derivatives would leave double precision (SF_E_LIMITS), never in
         * the handled range at ordinary magnitudes */
        FZ_CHECK(!(in_handled_range(&l) && ordinary_magnitudes(&l)), "handled limits gave status %d", (int)st);
        FZ_CHECK((st == SF_E_ARG || st == SF_E_LIMITS) && FZ_SAME(plan, before),
                 "status %d, or plan changed on error", (int)st);
        check_from(&z, NULL, &l);
        return 0;
    }
    FZ_CHECK(sf_plan_compute(NULL, &l) == SF_E_ARG && sf_plan_compute(&before, NULL) == SF_E_ARG &&
                 FZ_SAME(plan, plan), "null pointers");
    check_plan(&z, &plan, &l);
    check_scale(&z, &plan, &l);
    check_from(&z, &plan, &l);
    current_limits = NULL;
    return 0;
}
