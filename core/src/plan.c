/* Grid-optimal symmetric point-to-point profiles.
 *
 * With q_1..q_L as in plan.h (L = order), the move takes N = q_1 + ... + q_L samples, and the
 * constraints are
 *   ordering:  q_1 >= 1,  q_i >= q_1 + ... + q_{i-1}        (every phase length >= 0)
 *   bounds:    q_i q_{i+1} ... q_L >= X_i                   (X_i = x / (bound_i h^(L-i+1)))
 * The search is exact:
 *   - the last two levels (u = q_{L-1}, w = q_L) are solved in O(1): for fixed u the best w is
 *     max(S + u, C, ceil(Y/u)); the cost u + w is the max of a non-decreasing part and
 *     u + ceil(Y/u), which falls until u(u+1) >= Y and rises after, so its minimum is at the
 *     integer crossing of the two, at that turning point, or at the lower limit of u;
 *   - the levels above are enumerated over the range where a bound still depends on them
 *     (beyond it the cost only grows), pruned by the continuous relaxation, which is convex
 *     in each variable, so the candidates that can still win form an interval around its
 *     minimum.
 * All lengths are held in doubles (exact integers below 2^53). */
#include "snapff/plan.h"
#include "internal.h"
#include "plan_eval.h"

#define TOL SF_PLAN_TOLERANCE
#define MAX_SAMPLES 9007199254740992.0 /* 2^53 */
#define INF ((double)INFINITY)

static double ceil_tol(double z) { return ceil(z * (1.0 - TOL)); }
static double dmax(double a, double b) { return a > b ? a : b; }
static double dmin(double a, double b) { return a < b ? a : b; }

/* The two innermost levels: u >= ulo, w >= S + u, w >= C, u w >= Y (Y tolerance-scaled). */
typedef struct tail { double u, w, cost; } tail;

static double tail_w(double u, double S, double C, double Y)
{
    return dmax(dmax(S + u, C), ceil(Y / u));
}

static void tail_try(tail *best, double u, double ulo, double S, double C, double Y)
{
    double w, cost;
    if (u < ulo) return;
    w = tail_w(u, S, C, Y);
    cost = u + w;
    /* ties: the larger product u w (lower peaks), then the larger u */
    if (cost < best->cost || (cost == best->cost && (u * w > best->u * best->w ||
                                                     (u * w == best->u * best->w && u > best->u)))) {
        best->u = u;
        best->w = w;
        best->cost = cost;
    }
}

static tail tail_solve(double S, double ulo, double C, double Y)
{
    tail best = {0, 0, INF};
    double ut, uc;
    /* turning point: smallest u >= 1 with u (u + 1) >= Y */
    ut = dmax(1.0, ceil((sqrt(1.0 + 4.0 * Y) - 1.0) / 2.0));
    while (ut > 1.0 && (ut - 1.0) * ut >= Y) ut -= 1.0;
    while (ut * (ut + 1.0) < Y) ut += 1.0;
    /* crossing: smallest u >= 1 with u max(S + u, C) >= Y */
    uc = dmax(1.0, ceil(dmin((sqrt(S * S + 4.0 * Y) - S) / 2.0, Y / C)));
    while (uc > 1.0 && (uc - 1.0) * dmax(S + uc - 1.0, C) >= Y) uc -= 1.0;
    while (uc * dmax(S + uc, C) < Y) uc += 1.0;
    tail_try(&best, ulo, ulo, S, C, Y);
    if (uc <= ut) {
        tail_try(&best, uc - 1.0, ulo, S, C, Y);
        tail_try(&best, uc, ulo, S, C, Y);
        tail_try(&best, uc + 1.0, ulo, S, C, Y);
    }
    tail_try(&best, ut, ulo, S, C, Y);
    tail_try(&best, ut + 1.0, ulo, S, C, Y);
    return best;
}

/* Continuous relaxation of the tail: min u + max(S + u, C, Y/u) over real u >= ulo. Below
 * the crossing u_x = min(root of S + u = Y/u, Y/C) the cost is u + Y/u (convex, least at
 * sqrt(Y)); above it, it only grows. So the minimum is at clamp(sqrt(Y), ulo, u_x). */
static double tail_bound(double S, double ulo, double C, double Y)
{
    const double ux = dmin((sqrt(S * S + 4.0 * Y) - S) / 2.0, Y / C);
    const double u = dmax(ulo, dmin(sqrt(Y), ux));
    return u + dmax(dmax(S + u, C), Y / u);
}

typedef struct search {
    double X[4];      /* X_1..X_L (level 1 = highest derivative) */
    int L;
    double C;         /* ceil of X_L: the velocity level */
    double best;      /* best total so far */
    double q[4];      /* its levels */
} search;

/* Candidate prefix (q_1..q_{L-2}) given as `pre` (sum S, product-dependent bound Y). */
static void take(search *s, const double *pre, int npre, double S, double Y)
{
    const tail t = tail_solve(S, dmax(S, 1.0), s->C, Y * (1.0 - TOL));
    const double total = S + t.cost;
    int i;
    if (total < s->best) {
        s->best = total;
        for (i = 0; i < npre; ++i) s->q[i] = pre[i];
        s->q[npre] = t.u;
        s->q[npre + 1] = t.w;
    }
}

/* Bound that q_L-1 q_L must meet, given the levels above. */
static double tail_product(const search *s, const double *pre, int npre)
{
    double Y = s->X[npre], prod = 1.0;
    int i;
    for (i = npre - 1; i >= 0; --i) {
        prod *= pre[i];
        Y = dmax(Y, s->X[i] / prod);
    }
    return Y;
}

static double prefix_bound(const search *s, const double *pre, int npre)
{
    double S = 0;
    int i;
    for (i = 0; i < npre; ++i) S += pre[i];
    return S + tail_bound(S, dmax(S, 1.0), s->C, tail_product(s, pre, npre) * (1.0 - TOL));
}

static void walk(search *s, double *pre, int npre, double S0, double from, double to, double step)
{
    double q;
    for (q = from; step > 0 ? q <= to : q >= to; q += step) {
        pre[npre - 1] = q;
        if (prefix_bound(s, pre, npre) > s->best - 0.5) break;
        take(s, pre, npre, S0 + q, tail_product(s, pre, npre));
    }
}

/* Enumerate the level `npre - 1` (the last of the prefix) over [lo, hi], the others fixed.
 * The relaxation is convex in it, so the values that can still beat the best form an
 * interval around its minimum: find the minimum, then walk out both ways. The minimum is
 * most often at hi (the bound of this level is reached): checked first. */
static void scan_last(search *s, double *pre, int npre, double lo, double hi)
{
    const int j = npre - 1;
    double a = lo, b = hi, m, f_hi, f_below;
    double S0 = 0;
    int i;
    for (i = 0; i < j; ++i) S0 += pre[i];
    if (hi < lo) return;
    pre[j] = hi;
    f_hi = prefix_bound(s, pre, npre);
    if (f_hi <= s->best - 0.5) take(s, pre, npre, S0 + hi, tail_product(s, pre, npre));
    if (hi == lo) return;
    pre[j] = hi - 1.0;
    f_below = prefix_bound(s, pre, npre);
    if (f_below >= f_hi) {
        /* the minimum is at hi: everything below only rises */
        if (f_below <= s->best - 0.5) walk(s, pre, npre, S0, hi - 1.0, lo, -1.0);
        return;
    }
    /* smallest m in [lo, hi - 1] with f(m + 1) >= f(m): the minimum of a convex sequence */
    b = hi - 1.0;
    while (a < b) {
        double f0, f1;
        m = floor((a + b) / 2.0);
        pre[j] = m;
        f0 = prefix_bound(s, pre, npre);
        pre[j] = m + 1.0;
        f1 = prefix_bound(s, pre, npre);
        if (f1 >= f0) b = m; else a = m + 1.0;
    }
    m = a;
    walk(s, pre, npre, S0, m, hi - 1.0, 1.0);
    walk(s, pre, npre, S0, m - 1.0, lo, -1.0);
}

/* The upper end of the q2 scan: above it, no bound depends on q2 (cost only grows). */
static double q2_top(const search *s, double q1)
{
    return dmax(q1, ceil_tol(dmax(s->X[1] / s->X[2], s->X[0] / (q1 * s->X[2]))));
}

/* All candidates with this q1 (4th order): an incumbent first if there is none, then q2. */
static void scan_q1(search *s, double q1)
{
    double pre[2];
    const double hi2 = q2_top(s, q1);
    if (8.0 * q1 > s->best - 0.5) return; /* q2 >= q1, q3 >= 2 q1, q4 >= 4 q1 */
    pre[0] = q1;
    if (s->best == INF) {
        pre[1] = hi2;
        take(s, pre, 2, q1 + hi2, tail_product(s, pre, 2));
    }
    scan_last(s, pre, 2, q1, dmin(hi2, floor((s->best - 0.5) / 4.0) - q1));
}

/* G(q1) = min over real q2 in [q1, top] of the relaxation: convex in q2 (golden section).
 * The estimate is at most a hair above the true minimum, far below the half sample the
 * pruning allows, so it is a safe bound for integer totals. */
static double relaxed_q1(const search *s, double q1)
{
    const double g = 0.6180339887498949;
    double pre[2], a = q1, b = q2_top(s, q1), c, d, fc, fd;
    int i;
    pre[0] = q1;
    c = b - g * (b - a);
    d = a + g * (b - a);
    pre[1] = c;
    fc = prefix_bound(s, pre, 2);
    pre[1] = d;
    fd = prefix_bound(s, pre, 2);
    for (i = 0; i < 80 && b - a > 1e-9 * b; ++i) {
        if (fc <= fd) {
            b = d; d = c; fd = fc;
            c = b - g * (b - a);
            pre[1] = c;
            fc = prefix_bound(s, pre, 2);
        } else {
            a = c; c = d; fc = fd;
            d = a + g * (b - a);
            pre[1] = d;
            fd = prefix_bound(s, pre, 2);
        }
    }
    pre[1] = a;
    fc = dmin(fc, prefix_bound(s, pre, 2)); /* the ends, where the minimum may sit */
    pre[1] = b;
    return dmin(dmin(fc, fd), prefix_bound(s, pre, 2));
}

/* Many q1 (a low snap bound): the relaxation minimised over q2 is convex in q1 (a partial
 * minimum of a jointly convex problem), so find its minimum over integer q1 and walk out
 * both ways while it can still beat the best; beyond, every q1 is worse. */
static void scan_q1_convex(search *s, double hi1)
{
    double a = 1.0, b = hi1, m, q;
    while (a < b) {
        m = floor((a + b) / 2.0);
        if (relaxed_q1(s, m + 1.0) >= relaxed_q1(s, m)) b = m; else a = m + 1.0;
    }
    m = a;
    scan_q1(s, m);
    for (q = m + 1.0; q <= hi1 && relaxed_q1(s, q) <= s->best - 0.5; q += 1.0) scan_q1(s, q);
    for (q = m - 1.0; q >= 1.0 && relaxed_q1(s, q) <= s->best - 0.5; q -= 1.0) scan_q1(s, q);
}

static void solve(search *s)
{
    double pre[2];
    s->best = INF;
    if (s->L == 2) {
        take(s, pre, 0, 0.0, s->X[0]);
    } else if (s->L == 3) {
        /* q1 above X1/X2 leaves every bound slack that it enters: cost only grows */
        const double hi = dmax(1.0, ceil_tol(s->X[0] / s->X[1]));
        pre[0] = hi;
        take(s, pre, 1, hi, tail_product(s, pre, 1)); /* an incumbent for the pruning */
        scan_last(s, pre, 1, 1.0, hi);
    } else {
        const double hi1 = dmax(1.0, ceil_tol(s->X[0] / s->X[1]));
        if (hi1 <= 32.0) {
            double q1;
            for (q1 = hi1; q1 >= 1.0; q1 -= 1.0) scan_q1(s, q1);
        } else {
            scan_q1_convex(s, hi1);
        }
    }
}

static int bad_bound(sf_real v) { return !(v > 0) || !sf__finite(v); }

/* Check the limits and set up the search: the order L, the levels' bounds X_1..X_L and the
 * velocity level C. Writes only *s. */
static sf_status check(const sf_plan_limits *lim, search *s)
{
    double x, h;
    int i, L;
    if (!sf__finite(lim->distance) || lim->distance == 0) return SF_E_LIMITS;
    if (bad_bound(lim->v_max) || bad_bound(lim->a_max) || bad_bound(lim->ts)) return SF_E_LIMITS;
    if (!(lim->j_max > 0) || !(lim->d_max > 0)) return SF_E_LIMITS; /* also NaN */
    if ((double)lim->j_max == INF && (double)lim->d_max != INF) return SF_E_LIMITS;
    L = (double)lim->j_max == INF ? 2 : (double)lim->d_max == INF ? 3 : 4;
    x = fabs((double)lim->distance);
    h = (double)lim->ts;
    s->L = L;
    {
        const double bound[4] = {(double)lim->d_max, (double)lim->j_max, (double)lim->a_max,
                                 (double)lim->v_max};
        const int first = 4 - L;
        double hp = h; /* h^(L - i), built from the velocity level up */
        for (i = L - 1; i >= 0; --i) {
            s->X[i] = x / (bound[first + i] * hp);
            hp *= h;
        }
    }
    for (i = 0; i < L; ++i)
        if (!sf__finite((sf_real)s->X[i])) return SF_E_ARG;
    s->C = dmax(1.0, ceil_tol(s->X[L - 1]));
    if (s->C * 8.0 > MAX_SAMPLES) return SF_E_ARG;
    return SF_OK;
}

/* Peaks from the levels q (fewest roundings): v = x/(q_L h), a = v/(q_{L-1} h), ... */
static void fill_peaks(sf_plan *P, const double *q, int L, double x, double h)
{
    double pk = x / (q[L - 1] * h);
    P->peak_velocity = (sf_real)pk;
    pk /= q[L - 2] * h;
    P->peak_acceleration = (sf_real)pk;
    if (L >= 3) pk /= q[L - 3] * h;
    P->peak_jerk = L >= 3 ? (sf_real)pk : (sf_real)INF;
    if (L == 4) pk /= q[0] * h;
    P->peak_snap = L == 4 ? (sf_real)pk : (sf_real)INF;
}

/* The phase table and the closed-form state at every phase start, from the phase lengths
 * n[level] and the amplitude A of the highest derivative; the peaks must be set. */
static void fill_phases(sf_plan *P, const sf_plan_limits *lim, const double *n, double A)
{
    /* top-derivative sign per phase (snap 4th, jerk 3rd, acceleration 2nd), phase lengths
     * by level, and the phases after which the lower derivatives are known exactly */
    static const int pat4[15] = {1, 0, -1, 0, -1, 0, 1, 0, -1, 0, 1, 0, 1, 0, -1};
    static const int len4[15] = {0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0};
    static const int pat3[7] = {1, 0, -1, 0, -1, 0, 1};
    static const int len3[7] = {0, 1, 0, 2, 0, 1, 0};
    static const int pat2[3] = {1, 0, -1};
    static const int len2[3] = {0, 1, 0};
    const int L = P->order;
    const int *pat = L == 4 ? pat4 : L == 3 ? pat3 : pat2;
    const int *len = L == 4 ? len4 : L == 3 ? len3 : len2;
    const int mid = P->n_phases / 2; /* the constant-velocity phase */
    const double sgn = lim->distance > 0 ? 1.0 : -1.0;
    const double h = (double)lim->ts;
    double pp = 0, vv = 0, aa = 0, jj = 0;
    int64_t start = 0;
    int i;
    for (i = 0; i < P->n_phases; ++i) {
        P->phase_samples[i] = (int64_t)n[len[i]];
        P->phase_start[i] = start;
        start += P->phase_samples[i];
    }
    /* first half: closed-form state at each phase end */
    for (i = 0; i < mid; ++i) {
        const double tau = n[len[i]] * h;
        const double top = sgn * A * pat[i];
        const double s4 = L == 4 ? top : 0, j3 = L == 4 ? jj : L == 3 ? top : 0;
        const double a2 = L == 2 ? top : aa;
        P->p0[i] = (sf_real)pp;
        P->v0[i] = (sf_real)vv;
        P->a0[i] = (sf_real)a2;
        P->j0[i] = (sf_real)j3;
        P->s0[i] = (sf_real)s4;
        pp = pp + tau * (vv + tau * (a2 / 2 + tau * (j3 / 6 + tau * s4 / 24)));
        vv = vv + tau * (a2 + tau * (j3 / 2 + tau * s4 / 6));
        aa = a2 + tau * (j3 + tau * s4 / 2);
        jj = j3 + tau * s4;
        /* where the structure fixes a value, use it, not its rounded sum */
        if (L == 4 && (i == 2 || i == 6)) jj = 0;
        if ((L == 4 && i == 2) || (L == 3 && i == 0)) aa = sgn * (double)P->peak_acceleration;
        if ((L == 4 && i == 6) || (L == 3 && i == 2)) aa = 0;
    }
    /* cruise: exactly the peak velocity, nothing above it */
    P->p0[mid] = (sf_real)pp;
    P->v0[mid] = (sf_real)(sgn * (double)P->peak_velocity);
    P->a0[mid] = P->j0[mid] = P->s0[mid] = 0;
    /* second half by point symmetry about the midpoint: the start of phase i mirrors the
     * end of phase n-1-i, which is the start of phase n-i; so the move ends at x */
    for (i = mid + 1; i < P->n_phases; ++i) {
        const int m = P->n_phases - i; /* phase whose start mirrors this one's */
        const double top = sgn * A * pat[i];
        P->p0[i] = (sf_real)((double)lim->distance - (double)P->p0[m]);
        P->v0[i] = P->v0[m];
        P->a0[i] = L == 2 ? (sf_real)top : -P->a0[m];
        P->j0[i] = L == 4 ? P->j0[m] : L == 3 ? (sf_real)top : 0;
        P->s0[i] = L == 4 ? (sf_real)top : 0;
    }
    {
        sf_plan_state end;
        const int last = P->n_phases - 1;
        sf_plan_eval_phase(P, last, P->phase_start[last] + P->phase_samples[last], &end);
        P->final_position = end.position;
    }
}

/* Write the plan of a solved search: header, peaks, phases. */
static void fill(sf_plan *P, const sf_plan_limits *lim, const search *s)
{
    const int L = s->L;
    const double x = fabs((double)lim->distance), h = (double)lim->ts;
    double A, n[4] = {0, 0, 0, 0}, S = 0;
    int i;
    /* phase lengths n[level] from the levels: n_i = q_i - (q_1 + ... + q_{i-1}), n_1 = q_1 */
    for (i = 0; i < L; ++i) {
        n[i] = s->q[i] - S;
        S += s->q[i];
    }
    /* amplitude of the highest derivative: x / (q_1 ... q_L h^L) */
    A = x;
    for (i = 0; i < L; ++i) A /= s->q[i] * h;
    P->order = L;
    P->n_phases = L == 4 ? 15 : L == 3 ? 7 : 3;
    P->ts = lim->ts;
    P->distance = lim->distance;
    P->total_samples = (int64_t)s->best;
    fill_peaks(P, s->q, L, x, h);
    fill_phases(P, lim, n, A);
}

sf_status sf_plan_compute(sf_plan *plan, const sf_plan_limits *lim)
{
    search s;
    sf_status st;
    if (plan == NULL || lim == NULL) return SF_E_ARG;
    st = check(lim, &s);
    if (st != SF_OK) return st;
    solve(&s);
    if (!(s.best < MAX_SAMPLES)) return SF_E_ARG;
    /* every check has passed: from here on the plan is written in place */
    fill(plan, lim, &s);
    return SF_OK;
}

sf_status sf_plan_scale(sf_plan *dst, const sf_plan *src, sf_real distance)
{
    sf_plan p;
    double k;
    int i;
    if (src == NULL || dst == NULL) return SF_E_ARG;
    if (!sf__finite(distance)) return SF_E_LIMITS;
    k = (double)distance / (double)src->distance;
    p = *src;
    p.distance = distance;
    for (i = 0; i < p.n_phases; ++i) {
        p.p0[i] = (sf_real)(k * (double)p.p0[i]);
        p.v0[i] = (sf_real)(k * (double)p.v0[i]);
        p.a0[i] = (sf_real)(k * (double)p.a0[i]);
        p.j0[i] = (sf_real)(k * (double)p.j0[i]);
        p.s0[i] = (sf_real)(k * (double)p.s0[i]);
    }
    p.final_position = (sf_real)(k * (double)p.final_position);
    p.peak_velocity = (sf_real)(fabs(k) * (double)p.peak_velocity);
    p.peak_acceleration = (sf_real)(fabs(k) * (double)p.peak_acceleration);
    if (p.order >= 3) p.peak_jerk = (sf_real)(fabs(k) * (double)p.peak_jerk);
    if (p.order == 4) p.peak_snap = (sf_real)(fabs(k) * (double)p.peak_snap);
    *dst = p;
    return SF_OK;
}

int sf_plan_phase_of(const sf_plan *plan, int64_t k)
{
    int i;
    if (k < 0) return -1;
    if (k >= plan->total_samples) return plan->n_phases;
    for (i = 0; i < plan->n_phases; ++i)
        if (k < plan->phase_start[i] + plan->phase_samples[i]) return i;
    return plan->n_phases; /* not reached */
}

void sf_plan_eval_phase(const sf_plan *plan, int phase, int64_t k, sf_plan_state *out)
{
    if (phase < 0) {
        out->position = out->velocity = out->acceleration = out->jerk = out->snap = 0;
    } else if (phase >= plan->n_phases) {
        out->position = plan->distance;
        out->velocity = out->acceleration = out->jerk = out->snap = 0;
    } else {
        const sf_real t = (sf_real)(k - plan->phase_start[phase]) * plan->ts;
        const sf_real v = plan->v0[phase], a = plan->a0[phase], j = plan->j0[phase];
        const sf_real s = plan->s0[phase];
        out->position = plan->p0[phase] + t * (v + t * (a / 2 + t * (j / 6 + t * s / 24)));
        out->velocity = v + t * (a + t * (j / 2 + t * s / 6));
        out->acceleration = a + t * (j + t * s / 2);
        out->jerk = j + t * s;
        out->snap = s;
    }
}

void sf_plan_eval(const sf_plan *plan, int64_t k, sf_plan_state *out)
{
    sf_plan_eval_phase(plan, sf_plan_phase_of(plan, k), k, out);
}
