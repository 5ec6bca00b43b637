/* Grid-optimal symmetric point-to-point profiles.
 *
 * With q_1..q_L as in plan.h (L = order), the move takes N = q_1 + ... + q_L samples, and the
 * constraints are
 *   ordering:  q_1 >= 1,  q_i >= Q_{i-1} = q_1 + ... + q_{i-1}   (every phase length >= 0)
 *   bounds:    P_i = q_i q_{i+1} ... q_L >= Y_i                  (Y_i = X_i (1 - tol),
 *              X_i = x / (bound_i h^(L-i+1)); the last level: q_L >= C = ceil of Y_L)
 * The search is exact and takes a bounded number of steps, whatever the inputs:
 *   - the last two levels (u = q_{L-1}, w = q_L) are solved in O(1) for a given prefix: for
 *     fixed u the best w is max(S + u, C, ceil(Y/u)); the cost u + w is the max of a
 *     non-decreasing part and u + ceil(Y/u), which falls until u(u+1) >= Y and rises after,
 *     so its minimum is at the integer crossing of the two, at that turning point, or at the
 *     lower limit of u;
 *   - the levels above take only a few candidate values, from the structure of an optimum.
 *     Among the optimal profiles take one where no sample can move from level i to level
 *     i-1 (keeping the sum): that move keeps every ordering except q_i >= Q_{i-1} and every
 *     bound except P_i >= Y_i, and raises the other products, and it raises Q_{i-1}, so
 *     repeating it ends. In that optimum every level i >= 2 has a phase n_i = q_i - Q_{i-1}
 *     of 0 or 1 sample ("chained" to the levels before), or else its bound binds:
 *     q_i = ceil(Y_i / P_{i+1}), so Y_i <= P_i < Y_i (1 + 1/(Q_{i-1} + 1)) (q_L = C at the
 *     last level). And every level is as small as the others allow (else the move would be
 *     shorter): q_k = Q_{k-1} (q_1 = 1), or (q_k - 1) P_{k+1} < Y'_k <= q_k P_{k+1}, with
 *     Y'_k the largest of Y_i / (q_i ... q_{k-1}), i <= k. Followed from q_k through the
 *     chained levels after it to the first level m whose bound binds (or to the end), the
 *     product P_{k+1} is q_k's chain times P_m, and the two inequalities leave q_k an
 *     interval of at most about 3 integers for each m. So q_k is Q_{k-1} or in one of L+1-k
 *     such intervals, found by bisection on monotone conditions from a Newton estimate;
 *     after a chained level the next one is Q_k or Q_k + 1, after a binding one it is
 *     searched the same way. Some 10 (3rd order) to 60 (4th) prefixes, each O(1).
 * All lengths are held in doubles, exact integers below SF_PLAN_MAX_SAMPLES; every loop is
 * bounded by a fixed count (bisections over that range, at most 64 steps). */
#include <string.h>

#include <float.h>

#include "snapff/plan.h"
#include "internal.h"
#include "plan_eval.h"

#define TOL SF_PLAN_TOLERANCE
#define MAX_SAMPLES SF_PLAN_MAX_SAMPLES
#define INF ((double)INFINITY)
/* relative slack on the candidate conditions: their products carry at most 7 roundings
 * (< 8e-16); at q = 2^51 it widens a range by 5 values at most */
#define SLACK 1e-15

static double ceil_tol(double z) { return ceil(z * (1.0 - TOL)); }
static double dmax(double a, double b) { return a > b ? a : b; }
static double dmin(double a, double b) { return a < b ? a : b; }

/* A condition on integers u that is false below some point and true from it on. */
typedef int (*upred)(const void *ctx, double u);

/* The smallest integer u in [lo, hi] where p holds (hi + 1 if none; lo, hi integers below
 * 2^53), starting from a guess: gallop from the guess to a bracket, then bisect. At most
 * about 2 log2(hi - lo) + 2 evaluations of p; exact for any guess (NaN included). */
static double first_true(upred p, const void *ctx, double lo, double hi, double guess)
{
    double a, b, step;
    if (!(lo <= hi) || !p(ctx, hi)) return hi + 1.0;
    if (p(ctx, lo)) return lo;
    /* from here: p(lo) false, p(hi) true; keep !p(a), p(b), galloping from the guess */
    guess = floor(guess);
    if (!(guess > lo)) guess = lo;
    if (guess > hi) guess = hi;
    if (guess > lo && p(ctx, guess)) {
        b = guess;
        for (step = 1.0; b - step > lo && p(ctx, b - step); step *= 2.0) b -= step;
        a = dmax(lo, b - step);
    } else {
        a = guess;
        for (step = 1.0; a + step < hi && !p(ctx, a + step); step *= 2.0) a += step;
        b = dmin(hi, a + step);
    }
    while (b - a > 1.0) {
        const double m = a + floor((b - a) / 2.0);
        if (p(ctx, m)) b = m; else a = m;
    }
    return b;
}

/* The two innermost levels: u >= ulo, w >= S + u, w >= C, u w >= Y (Y tolerance-scaled). */
typedef struct tail { double u, w, cost; } tail;
typedef struct tail_ctx { double S, C, Y; } tail_ctx;

static int turned(const void *ctx, double u)
{
    return u * (u + 1.0) >= ((const tail_ctx *)ctx)->Y;
}

static int crossed(const void *ctx, double u)
{
    const tail_ctx *t = (const tail_ctx *)ctx;
    return u * dmax(t->S + u, t->C) >= t->Y;
}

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
    tail_ctx t;
    double ut, uc;
    int i, j;
    /* u, w <= MAX_SAMPLES, so a larger Y cannot be met (this also rejects NaN) */
    if (!(Y <= MAX_SAMPLES * MAX_SAMPLES)) return best;
    t.S = S;
    t.C = C;
    t.Y = Y;
    /* turning point: smallest u >= 1 with u (u + 1) >= Y; the estimate is within a step or
     * two (up to 2^52), the bisection is a guard */
    ut = dmax(1.0, ceil((sqrt(1.0 + 4.0 * Y) - 1.0) / 2.0));
    for (i = 0; i < 4 && ut > 1.0 && (ut - 1.0) * ut >= Y; ++i) ut -= 1.0;
    for (j = 0; j < 4 && ut * (ut + 1.0) < Y; ++j) ut += 1.0;
    if (i == 4 || j == 4) ut = first_true(turned, &t, 1.0, MAX_SAMPLES, ut);
    /* crossing: smallest u >= 1 with u max(S + u, C) >= Y */
    uc = dmax(1.0, ceil(dmin(2.0 * Y / (sqrt(S * S + 4.0 * Y) + S), Y / C)));
    for (i = 0; i < 4 && uc > 1.0 && (uc - 1.0) * dmax(S + uc - 1.0, C) >= Y; ++i) uc -= 1.0;
    for (j = 0; j < 4 && uc * dmax(S + uc, C) < Y; ++j) uc += 1.0;
    if (i == 4 || j == 4) uc = first_true(crossed, &t, 1.0, MAX_SAMPLES, uc);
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

typedef struct search {
    double X[4];      /* X_1..X_L (level 1 = highest derivative) */
    int L;
    double C;         /* ceil of X_L: the velocity level */
    double best;      /* best total so far */
    double q[4];      /* its levels */
    double seen[8][2]; /* the last prefixes taken (the candidate sets overlap) */
    int n_seen;
} search;

/* Continuous relaxation of the tail: min u + max(S + u, C, Y/u) over real u >= ulo. Below
 * the crossing u_x = min(root of S + u = Y/u, Y/C) the cost is u + Y/u (convex, least at
 * sqrt(Y)); above it, it only grows. So the minimum is at clamp(sqrt(Y), ulo, u_x). */
static double tail_bound(double S, double ulo, double C, double Y)
{
    const double ux = dmin(2.0 * Y / (sqrt(S * S + 4.0 * Y) + S), Y / C);
    const double u = dmax(ulo, dmin(sqrt(Y), ux));
    return u + dmax(dmax(S + u, C), Y / u);
}

/* Bound that the product of the levels after the prefix must meet, given the prefix. */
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

/* Of two moves of equal length, the better: the tail's rule for the whole profile, the
 * larger P_{L-1} = q_{L-1} q_L (lower peak acceleration), then the larger q_{L-1}, then the
 * larger products above (lower jerk, then snap). */
static int preferred(const double *q, const double *r, int L)
{
    double pq = q[L - 1], pr = r[L - 1];
    int i;
    pq *= q[L - 2];
    pr *= r[L - 2];
    if (pq != pr) return pq > pr;
    if (q[L - 2] != r[L - 2]) return q[L - 2] > r[L - 2];
    for (i = L - 3; i >= 0; --i) {
        pq *= q[i];
        pr *= r[i];
        if (pq != pr) return pq > pr;
    }
    return 0;
}

/* Candidate prefix q_1..q_{L-2} (given as `pre`): the best tail after it. */
static void take(search *s, const double *pre, int npre)
{
    double S = 0, total, q[4], Y;
    tail t;
    int i;
    for (i = 0; i < npre; ++i) S += pre[i];
    if (!(S < s->best)) return;
    for (i = 0; i < s->n_seen && i < 8; ++i)
        if (s->seen[i][0] == pre[0] && (npre < 2 || s->seen[i][1] == pre[1])) return;
    s->seen[s->n_seen % 8][0] = npre > 0 ? pre[0] : 0;
    s->seen[s->n_seen % 8][1] = npre > 1 ? pre[1] : 0;
    s->n_seen += 1;
    Y = tail_product(s, pre, npre) * (1.0 - TOL);
    /* the relaxation is a lower bound (integer totals: a hair of rounding is no matter) */
    if (S + tail_bound(S, dmax(S, 1.0), s->C, Y) * (1.0 - 1e-12) > s->best + 1e-6) return;
    t = tail_solve(S, dmax(S, 1.0), s->C, Y);
    total = S + t.cost;
    if (total > s->best) return;
    for (i = 0; i < npre; ++i) q[i] = pre[i];
    q[npre] = t.u;
    q[npre + 1] = t.w;
    if (total < s->best || preferred(q, s->q, s->L)) {
        s->best = total;
        for (i = 0; i < s->L; ++i) s->q[i] = q[i];
    }
}

/* A candidate q for level k: after it, c chained levels (q_{k+i} = Q_{k+i-1} + e, e 0 or 1),
 * then a level whose product P_m lies in [Z, Z (1 + 1/(Q_{m-1} + 1))) if `slack` (a binding
 * bound), or equals Z (the cruise at C, or Z = 1: the chain runs to the end). q is pinned
 * if (q - 1) P_{k+1} < Yp <= q P_{k+1}, P_{k+1} = (chained levels) P_m. */
typedef struct chain {
    double S;   /* Q_{k-1} */
    double Yp;  /* Y'_k */
    double Z;
    int c, slack;
} chain;

/* `first` times the chained levels after q, each chained phase e samples long */
static double chain_prod(const chain *ch, double q, double e, double first)
{
    double Q = ch->S + q, p = first;
    int i;
    for (i = 0; i < ch->c; ++i) {
        const double r = Q + e;
        p *= r;
        Q += r;
    }
    return p;
}

/* q P_{k+1} >= Yp is possible: with chained phases of one sample and P_m at its largest */
static int chain_reaches(const void *ctx, double q)
{
    const chain *ch = (const chain *)ctx;
    double z = ch->Z;
    if (ch->slack) z *= 1.0 + 1.0 / (ch->S + q + 1.0);
    return chain_prod(ch, q, 1.0, q) * z * (1.0 + SLACK) >= ch->Yp;
}

/* (q - 1) P_{k+1} >= Yp for sure: with chained phases of zero samples and P_m = Z */
static int chain_passes(const void *ctx, double q)
{
    const chain *ch = (const chain *)ctx;
    return chain_prod(ch, q, 0.0, q - 1.0) * ch->Z * (1.0 - SLACK) >= ch->Yp;
}

/* Estimate of q with q (chained levels, phases of half a sample) Z = Yp: Newton on this
 * convex increasing product from an upper bound of its root. Only a guess for first_true. */
static double chain_guess(const chain *ch)
{
    double al[4], be[4], K = 1.0, B = 1.0, q, aQ = 1.0, bQ = ch->S;
    const double rho = ch->Yp / ch->Z;
    int i, d = ch->c + 1, it;
    al[0] = 1.0;
    be[0] = 0.0;
    for (i = 1; i < d; ++i) {
        al[i] = aQ;
        be[i] = bQ + 0.5;
        K *= al[i];
        B *= be[i];
        aQ += al[i];
        bQ += be[i];
    }
    if (!(rho > 1.0) || !(rho < INF)) return 1.0; /* q >= 1 (and no subnormal arithmetic) */
    q = rho / K;
    q = d == 1 ? q : d == 2 ? sqrt(q) : d == 3 ? cbrt(q) : sqrt(sqrt(q));
    q = dmin(q, rho / B); /* F(q) >= K q^d and F(q) >= q (product of the constant parts) */
    for (it = 0; it < 12; ++it) {
        double F = 1.0, G = 0.0, step;
        for (i = 0; i < d; ++i) {
            const double f = al[i] * q + be[i];
            F *= f;
            G += al[i] / f;
        }
        if (!(F < INF)) { q *= 0.5; continue; }
        step = (1.0 - rho / F) / G;
        q -= step;
        if (!(fabs(step) > 0.25)) break;
    }
    return q;
}

static void solve_level(search *s, double *pre, int npre);

/* q_k = q; the next level is searched (after a level whose successor binds) or chained. */
static void descend(search *s, double *pre, int npre, double q, int chained)
{
    pre[npre] = q;
    if (npre + 1 == s->L - 2) {
        take(s, pre, npre + 1);
    } else if (!chained) {
        solve_level(s, pre, npre + 1);
    } else { /* npre + 2 == L - 2 for L <= 4 */
        double Q = q;
        int i;
        for (i = 0; i < npre; ++i) Q += pre[i];
        pre[npre + 1] = Q;
        take(s, pre, npre + 2);
        pre[npre + 1] = Q + 1.0;
        take(s, pre, npre + 2);
    }
}

/* Every candidate of level k = npre + 1 (k <= L - 2), the levels before it in pre. */
static void solve_level(search *s, double *pre, int npre)
{
    const int k = npre + 1, L = s->L;
    double S = 0, qlo, qhi, scale = 1.0;
    chain ch;
    int i, m;
    for (i = 0; i < npre; ++i) S += pre[i];
    qlo = dmax(S, 1.0);
    for (i = k; i < L; ++i) scale *= 2.0; /* the move is at least 2^(L-k) q_k long */
    qhi = floor(dmin(MAX_SAMPLES, s->best) / scale);
    if (qlo > qhi) return;
    descend(s, pre, npre, qlo, 0);
    ch.S = S;
    ch.Yp = tail_product(s, pre, npre) * (1.0 - TOL);
    for (m = k + 1; m <= L + 1; ++m) {
        double lo, hi, q;
        ch.c = m - k - 1;
        ch.slack = m < L;
        ch.Z = m < L ? s->X[m - 1] * (1.0 - TOL) : m == L ? s->C : 1.0;
        if (!(ch.Z > 0)) continue;
        q = chain_guess(&ch);
        lo = first_true(chain_reaches, &ch, qlo, qhi, q);
        if (lo > qhi) continue;
        /* at most about 3 values (see the top of the file); the limit is a guard only */
        hi = first_true(chain_passes, &ch, lo, dmin(qhi, lo + 16.0), lo + 2.0) - 1.0;
        for (q = dmax(lo, qlo + 1.0); q <= hi; q += 1.0) descend(s, pre, npre, q, m > k + 1);
    }
}

static void solve(search *s)
{
    double pre[2] = {0, 0};
    int i;
    /* the cap is the first incumbent: nothing longer is searched */
    s->best = MAX_SAMPLES + 1.0;
    for (i = 0; i < 4; ++i) s->q[i] = 0;
    s->n_seen = 0;
    if (s->L == 2) take(s, pre, 0);
    else solve_level(s, pre, 0);
}

static int bad_bound(sf_real v) { return !(v > 0) || !sf__finite(v); }

/* x / (bound h^k) with no overflow or underflow on the way (mantissas and exponents apart;
 * the same roundings as the plain product where that stays in range) */
static double level_ratio(double x, double bound, double h, int k)
{
    int ex, eb, eh, i;
    const double mx = frexp(x, &ex), mb = frexp(bound, &eb), mh = frexp(h, &eh);
    double hp = mh;
    for (i = 1; i < k; ++i) hp *= mh;
    return ldexp(mx / (mb * hp), ex - eb - k * eh);
}

/* Check the limits and set up the search: the order L, the levels' bounds X_1..X_L and the
 * velocity level C. Writes only *s. */
static sf_status check(const sf_plan_limits *lim, search *s)
{
    double x, h;
    int i, L;
    /* a subnormal distance has no precision left for the positions of its profile */
    if (!isnormal((double)lim->distance)) return SF_E_LIMITS;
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
        for (i = 0; i < L; ++i) s->X[i] = level_ratio(x, bound[first + i], h, L - i);
    }
    /* k levels of sum at most N have a product at most (N/k)^k: so N >= k Y^(1/k) for the
     * product of the last k levels; beyond the cap, the move is refused at once */
    for (i = 0; i < L; ++i) {
        const int k = L - i;
        const double y = s->X[i] * (1.0 - TOL) / (k == 1 ? 1.0 : k == 2 ? 4.0 : k == 3 ? 27.0 : 256.0);
        const double root = k == 1 ? y : k == 2 ? sqrt(y) : k == 3 ? cbrt(y) : sqrt(sqrt(y));
        if (!(root * (double)k <= MAX_SAMPLES)) return SF_E_ARG; /* also NaN */
    }
    s->C = dmax(1.0, ceil_tol(s->X[L - 1]));
    if (!(s->C < MAX_SAMPLES)) return SF_E_ARG;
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

/* A filled plan is what it claims: every derivative it holds a normal double (no overflow,
 * no underflow: at ts = 1e195 the acceleration of a 2nd-order move is 1e-390, zero in
 * double, and the profile would jump), the peaks within the bounds, the first half ending
 * at half the distance and the last phase at the distance, to the tolerance. */
static int plan_ok(const sf_plan *P, const sf_plan_limits *lim)
{
    /* a plan held in float (SF_SINGLE_PRECISION) is rounded to float's 6e-8 in every entry */
    const double tol = sizeof(sf_real) < sizeof(double) ? 64.0 * (double)FLT_EPSILON : 4.0 * TOL;
    const double x = (double)lim->distance;
    const double peak[4] = {(double)P->peak_velocity, (double)P->peak_acceleration,
                            (double)P->peak_jerk, (double)P->peak_snap};
    const double bound[4] = {(double)lim->v_max, (double)lim->a_max, (double)lim->j_max,
                             (double)lim->d_max};
    const int mid = P->n_phases / 2;
    double half;
    int i;
    for (i = 0; i < P->order; ++i)
        if (!isnormal(peak[i]) || !(peak[i] <= bound[i] * (1.0 + tol))) return 0;
    /* the middle of the cruise: half the distance (by symmetry the rest follows) */
    half = (double)P->p0[mid] + (double)P->v0[mid] * (double)P->ts * ((double)P->phase_samples[mid] / 2.0);
    return fabs(half - x / 2.0) <= tol * fabs(x) && fabs((double)P->final_position - x) <= tol * fabs(x);
}

sf_status sf_plan_compute(sf_plan *plan, const sf_plan_limits *lim)
{
    search s;
    sf_plan P;
    sf_status st;
    if (plan == NULL || lim == NULL) return SF_E_ARG;
    st = check(lim, &s);
    if (st != SF_OK) return st;
    solve(&s);
    if (!(s.best <= MAX_SAMPLES)) return SF_E_ARG; /* nothing within the cap */
    memset(&P, 0, sizeof P); /* the phases past n_phases too: the same input, the same bytes */
    fill(&P, lim, &s);
    if (!plan_ok(&P, lim)) return SF_E_LIMITS;
    *plan = P;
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

/* The polynomial of phase `phase` at sample k (k may be the phase's end). */
static void eval_poly(const sf_plan *plan, int phase, int64_t k, sf_plan_state *out)
{
    const sf_real t = (sf_real)(k - plan->phase_start[phase]) * plan->ts;
    const sf_real v = plan->v0[phase], a = plan->a0[phase], j = plan->j0[phase];
    const sf_real s = plan->s0[phase];
    out->position = plan->p0[phase] + t * (v + t * (a / 2 + t * (j / 6 + t * s / 24)));
    out->velocity = v + t * (a + t * (j / 2 + t * s / 6));
    out->acceleration = a + t * (j + t * s / 2);
    out->jerk = j + t * s;
    out->snap = s;
}

/* The second half is the first, point-mirrored about the midpoint, sample by sample:
 * p[N - k] = x - p[k], v and jerk even, acceleration and snap odd. Evaluating it that way
 * (rather than by its own rounded polynomials) makes a[N - k] = -a[k] exactly, so the
 * accelerations of a move sum to exactly zero and an exact double integrator (block I of
 * Fig. 8) comes back to rest exactly; the last sample is exactly the distance. */
void sf_plan_eval_phase(const sf_plan *plan, int phase, int64_t k, sf_plan_state *out)
{
    if (phase < 0) {
        out->position = out->velocity = out->acceleration = out->jerk = out->snap = 0;
    } else if (phase >= plan->n_phases) {
        out->position = plan->distance;
        out->velocity = out->acceleration = out->jerk = out->snap = 0;
    } else if (phase > plan->n_phases / 2) {
        /* the mirrored sample, evaluated in the phase that holds it (as sf_plan_eval does:
         * the end of phase n - 1 - phase is the start of the next non-empty one), so that the
         * continuous derivatives are exact negatives (or equals) of the first half's samples */
        const int mid = plan->n_phases / 2;
        const int64_t km = plan->total_samples - k;
        int pm = plan->n_phases - 1 - phase;
        sf_plan_state m;
        while (pm < mid && km >= plan->phase_start[pm] + plan->phase_samples[pm]) ++pm;
        eval_poly(plan, pm, km, &m);
        out->position = plan->distance - m.position;
        out->velocity = m.velocity;
        out->acceleration = -m.acceleration;
        out->jerk = m.jerk;
        out->snap = -m.snap;
        /* the top derivative is constant over a phase and jumps at its ends: the phase's own */
        if (plan->order == 4) {
            out->snap = plan->s0[phase];
        } else if (plan->order == 3) {
            out->jerk = plan->j0[phase];
            out->snap = 0;
        } else {
            out->acceleration = plan->a0[phase];
            out->jerk = out->snap = 0;
        }
    } else {
        eval_poly(plan, phase, k, out);
    }
}

void sf_plan_eval(const sf_plan *plan, int64_t k, sf_plan_state *out)
{
    sf_plan_eval_phase(plan, sf_plan_phase_of(plan, k), k, out);
}
