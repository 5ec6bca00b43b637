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
 * bounded by a fixed count (bisections over that range, at most 64 steps).
 * That search (solve) is also the reference for a faster one (solve_fast) that most moves
 * take: it finds the same plan -- the same candidates, the same tie-break -- but examines
 * only the candidates inside windows where a convex lower bound does not rule them out,
 * around a guess near the relaxation's minimum (see above solve_fast). Where it cannot
 * show that, solve() runs. */
#include <float.h>
#include <string.h>

#include <float.h>

#include "snapff/plan.h"
#include "internal.h"
#include "plan_eval.h"

/* The rounding to whole samples accepts q >= X (1 - TOL), so a peak reaches at most
 * 1 / (1 - TOL) of its bound, plus the roundings of X itself (a few ulp). TOL sits 64 ulp
 * below SF_PLAN_TOLERANCE so that the bounds hold to SF_PLAN_TOLERANCE with them. */
#define TOL (SF_PLAN_TOLERANCE - 64 * DBL_EPSILON)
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

/* The tail (u, w) kept when it costs less than the best, or as much with (ties) the larger
 * product u w (lower peaks), then the larger u. */
static void tail_keep(tail *best, double u, double w)
{
    const double cost = u + w;
    if (cost < best->cost || (cost == best->cost && (u * w > best->u * best->w ||
                                                     (u * w == best->u * best->w && u > best->u)))) {
        best->u = u;
        best->w = w;
        best->cost = cost;
    }
}

static void tail_try(tail *best, double u, double ulo, double S, double C, double Y)
{
    if (u < ulo) return;
    tail_keep(best, u, tail_w(u, S, C, Y));
}

/* tail_try for a u at or past the crossing with Y < 2^52: there u max(S + u, C) >= Y holds
 * in exact arithmetic (the product is exact, or above 2^53 > Y), so ceil(Y/u) is at most
 * max(S + u, C) and w is that, with no division */
static void tail_try_past(tail *best, double u, double ulo, double S, double C)
{
    if (u < ulo) return;
    tail_keep(best, u, dmax(S + u, C));
}

static tail tail_solve_slow(double S, double ulo, double C, double Y);

/* The tail's best (u, w): the best of the u tried below (tail_solve_slow), by cost, then the
 * larger u w, then the larger u: a strict order, so the best of a set in any order. Where
 * Y < 2^52 the same best with fewer tries: past the crossing uc the cost is u + max(S + u,
 * C), rising by at least 1 a step, so of the tries at or past uc only the least counts, and
 * uc <= ut exactly when uc = 1 or (uc - 1) uc < Y (both are the first integers where a
 * monotone condition holds, however they are found). */
static tail tail_solve(double S, double ulo, double C, double Y)
{
    tail best = {0, 0, INF};
    double uc;
    if (!(Y < 4503599627370496.0)) return tail_solve_slow(S, ulo, C, Y); /* also NaN */
    /* the crossing, as tail_solve_slow() estimates it (its root only where S + u decides) */
    uc = Y / C;
    if (S + uc > C) uc = dmin(uc, 2.0 * Y / (sqrt(S * S + 4.0 * Y) + S));
    uc = dmax(1.0, ceil(uc));
    if (!(uc * dmax(S + uc, C) >= Y) || (uc > 1.0 && (uc - 1.0) * dmax(S + uc - 1.0, C) >= Y))
        return tail_solve_slow(S, ulo, C, Y);
    if (uc > 1.0 && (uc - 1.0) * (uc - 1.0 + 1.0) >= Y) return tail_solve_slow(S, ulo, C, Y); /* uc > ut */
    if (ulo >= uc) {
        tail_try_past(&best, ulo, ulo, S, C);
        return best;
    }
    tail_try(&best, ulo, ulo, S, C, Y);
    tail_try(&best, uc - 1.0, ulo, S, C, Y);
    tail_try_past(&best, uc, ulo, S, C);
    return best;
}

static tail tail_solve_slow(double S, double ulo, double C, double Y)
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

/* The best tail after a prefix of sum S into *t; 0 when the relaxation's lower bound on it
 * already exceeds the best so far. */
static int best_tail(const search *s, const double *pre, int npre, double S, tail *t)
{
    const double Y = tail_product(s, pre, npre) * (1.0 - TOL);
    /* the relaxation is a lower bound (integer totals: a hair of rounding is no matter) */
    if (S + tail_bound(S, dmax(S, 1.0), s->C, Y) * (1.0 - 1e-12) > s->best + 1e-6) return 0;
    *t = tail_solve(S, dmax(S, 1.0), s->C, Y);
    return 1;
}

/* The candidate prefix + tail t against the best so far: taken when its total S + t.cost is
 * lower, or as low and preferred(). Returns 1 for a candidate as low that differs from the
 * best where preferred() orders neither before the other (a tie), else 0. */
static int offer(search *s, const double *pre, int npre, double S, tail t)
{
    const double total = S + t.cost;
    double q[4] = {0, 0, 0, 0};
    int i;
    if (total > s->best) return 0;
    for (i = 0; i < npre; ++i) q[i] = pre[i];
    q[npre] = t.u;
    q[npre + 1] = t.w;
    if (total < s->best || preferred(q, s->q, s->L)) {
        s->best = total;
        for (i = 0; i < s->L; ++i) s->q[i] = q[i];
        return 0;
    }
    if (!preferred(s->q, q, s->L))
        for (i = 0; i < s->L; ++i)
            if (q[i] != s->q[i]) return 1;
    return 0;
}

/* Candidate prefix q_1..q_{L-2} (given as `pre`): the best tail after it. */
static void take(search *s, const double *pre, int npre)
{
    double S = 0;
    tail t;
    int i;
    for (i = 0; i < npre; ++i) S += pre[i];
    if (!(S < s->best)) return;
    for (i = 0; i < s->n_seen && i < 8; ++i)
        if (s->seen[i][0] == pre[0] && (npre < 2 || s->seen[i][1] == pre[1])) return;
    s->seen[s->n_seen % 8][0] = npre > 0 ? pre[0] : 0;
    s->seen[s->n_seen % 8][1] = npre > 1 ? pre[1] : 0;
    s->n_seen += 1;
    if (best_tail(s, pre, npre, S, &t)) offer(s, pre, npre, S, t);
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

/* ---- The fast path: the same result as solve(), from windows around a guess. ----
 *
 * solve()'s result is the best of its candidate prefixes C (fewest samples, then
 * preferred()); take() of a prefix is a fixed function of the prefix. A prefix of C that
 * solve() leaves out (above a scan limit qhi) is longer than a move it has found. So the
 * best of a set M of prefixes of C is solve()'s result if M holds every prefix of C whose
 * move can be as short as that result.
 *  - The candidates: solve_level() takes a level's lowest value and, for each chain m, the
 *    values from lo_m, the first where chain_reaches() holds, to hi_m, the last before
 *    chain_passes() holds. Both conditions are monotone: chain_passes() is a product of
 *    non-decreasing roundings, chain_reaches() too where no factor falls (no slack); with
 *    the slack factor 1 + 1/(S + q + 1), which falls, the chain has at most one chained
 *    level and q < 2^51, so the product rises by at least 1/(q + 2) relative from q to
 *    q + 1, while the roundings move it by at most 10 ulp (and where 1/(S + q + 1) < 2^-26
 *    its rounding falls by one ulp at most). That needs the X_i normal and far from
 *    underflow (X_i >= 2^-900 is checked); with moves of at most about 2^36 samples here,
 *    q stays far below 2^51. So the bisections find the same lo_m and hi_m
 *    from any guess and in any subrange, chain_passes() holds within c + 5 values of lo_m
 *    (the guard of 16 never binds), and the candidates of a chain in [a, b] are found by
 *    bisection in [a, b].
 *  - Windows: prefix_lb() (the relaxation take() prunes on) bounds a prefix's move from
 *    below and is convex in each level (the partial minimum of a convex problem); for the
 *    first level of 4th order, level1_excluded() tests two such bounds of the relaxation
 *    minimised over the second level. From a value whose bound is at most Theta, a value
 *    found with a bound above Theta (by take()'s margins) has every value beyond it above
 *    Theta too. Theta is the move of a prefix near the relaxation's minimum; if the best
 *    candidate found is at most Theta, every candidate that can tie it was examined.
 *  - Order: the best of M is the same in any order when preferred() orders the moves that
 *    tie; two different moves whose compared products round equal are reported (tie) and
 *    solve() decides.
 * A second level with no point at most Theta to start a window from is searched whole
 * (each candidate pruned on its bound). X_i near underflow, a move of more than about 2^32
 * samples (whose windows span many values), Theta beyond the cap, no candidate at most
 * Theta or a tie return 0, and solve() runs. */

typedef struct fast {
    search *s;
    int tie;         /* two different tying moves that preferred() cannot order */
    int fail;
    double theta;    /* the windows' threshold */
    double cpre[2];  /* the last prefix_total(), reused by ftake() */
    int cn;
    tail ct;
    /* 4th order: the guess (s1, s2), the bounds at s2 and next to it, the last q1 whose
     * chained pairs were taken */
    double s1, s2, fq, fl, fr, last_chained;
} fast;

/* tail_bound() in fewer steps: the minimum of u + max(S + u, C, Y/u) over u >= ulo is at
 * u = clamp(sqrt(Y), ulo, ux); past the crossing ux the cost is u + max(S + u, C), below it
 * u + Y/u. The crossing is Y/C where S + Y/C <= C (then u (S + u) <= Y there). Rounding
 * moves the result by a few ulp, within the margins of above(). */
static double tail_bound_fast(double S, double ulo, double C, double Y)
{
    const double yc = Y / C;
    const double ux = S + yc <= C ? yc : dmin(yc, 2.0 * Y / (sqrt(S * S + 4.0 * Y) + S));
    if (ulo >= ux) return ulo + dmax(S + ulo, C);
    if (ux * ux <= Y) return ux + dmax(S + ux, C);
    if (ulo * ulo >= Y) return ulo + Y / ulo;
    return 2.0 * sqrt(Y);
}

/* take()'s relaxation bound of a prefix */
static double prefix_lb(const search *s, const double *pre, int npre)
{
    double S = 0;
    int i;
    for (i = 0; i < npre; ++i) S += pre[i];
    return S + tail_bound_fast(S, dmax(S, 1.0), s->C, tail_product(s, pre, npre) * (1.0 - TOL));
}

/* the bound b exceeds t for sure (take()'s margins) */
static int above(double b, double t) { return b * (1.0 - 1e-12) > t + 1e-6; }

static int same_prefix(const fast *f, const double *pre, int npre)
{
    return f->cn == npre && f->cpre[0] == pre[0] && (npre < 2 || f->cpre[1] == pre[1]);
}

/* take()'s move for a prefix, unrecorded (kept for ftake()) */
static double prefix_total(fast *f, const double *pre, int npre)
{
    const search *s = f->s;
    double S = 0;
    int i;
    for (i = 0; i < npre; ++i) S += pre[i];
    f->ct = tail_solve(S, dmax(S, 1.0), s->C, tail_product(s, pre, npre) * (1.0 - TOL));
    f->cn = npre;
    f->cpre[0] = pre[0];
    f->cpre[1] = npre > 1 ? pre[1] : 0;
    return S + f->ct.cost;
}

/* take() without the memory of seen prefixes, reporting ties preferred() cannot order */
static void ftake(fast *f, const double *pre, int npre)
{
    search *s = f->s;
    double S = 0;
    tail t;
    int i;
    for (i = 0; i < npre; ++i) S += pre[i];
    if (!(S < s->best)) return;
    if (same_prefix(f, pre, npre))
        t = f->ct;
    else if (!best_tail(s, pre, npre, S, &t))
        return;
    if (offer(s, pre, npre, S, t)) f->tie = 1;
}

/* a rough cube root of a positive normal x: a guess only */
static double rough_cbrt(double x)
{
    uint64_t b;
    double y;
    int i;
    memcpy(&b, &x, sizeof b);
    b = b / 3u + 0x2A9F7893782DA1CEull;
    memcpy(&y, &b, sizeof y);
    for (i = 0; i < 2; ++i) y -= (y * y * y - x) / (3.0 * y * y);
    return y;
}

/* a guess made whole and kept in [lo, 2^50] */
static double whole_guess(double e, double lo)
{
    e = ceil(e * (1.0 - TOL));
    return e >= lo ? dmin(e, 1125899906842624.0) : lo; /* also NaN */
}

/* A guess of the best value of the last prefix level after pre (lo its least): the first
 * value of the cheapest-looking chain (binding bound, one chained level, all chained). */
static double guess_last(const search *s, const double *pre, int npre, double lo)
{
    const int L = s->L;
    const double Yp = tail_product(s, pre, npre) * (1.0 - TOL), S = npre > 0 ? lo : 0.0;
    double e = Yp / (s->X[L - 2] * (1.0 - TOL)), t;
    /* one chained level, then the cruise at C: q (S + q) C = Yp */
    if (e * (S + e) * s->C > Yp) {
        t = 2.0 * Yp / s->C / (sqrt(S * S + 4.0 * Yp / s->C) + S);
        e = dmin(e, t);
    }
    /* all chained: q (S + q) 2 (S + q) = Yp, roughly */
    if (e * (S + e) * 2.0 * (S + e) > Yp) {
        t = rough_cbrt(Yp / 2.0) - S * (2.0 / 3.0);
        if (t > 0) e = dmin(e, t);
    }
    return whole_guess(e, lo);
}

/* Toward the least of the convex sequence f(q) = prefix_lb(pre with q at the last level),
 * q >= lo, from q, stopping early where f(q) <= stop: a few steps while f falls, then
 * doubling steps, then a golden-section search between the last three points (on values:
 * differences of neighbours are lost in the rounding at 1e15, so the steps are h, 2^-24 q
 * or 1). A guess only (nothing below depends on its being the least), at most about 150
 * evaluations. The values at q - 1 and q + 1 are left in *fl and *fr (INF below lo). */
static double least_lb(const search *s, double *pre, int npre, double q, double lo, double stop,
                       double *fq, double *fl, double *fr)
{
    const int j = npre - 1;
    const double h = dmax(1.0, floor(q * 0x1p-24));
    double f0, fa, fb, d, x, fx, xp, fp, xn, fn, x0, x2, step;
    int n;
#define LB_AT(v) (pre[j] = (v), prefix_lb(s, pre, npre))
    f0 = LB_AT(q);
    fb = LB_AT(q + h);
    fa = q - h >= lo ? LB_AT(q - h) : INF;
    if (f0 <= stop || !(fb < f0 || fa < f0)) {
        if (h == 1.0) goto known;
        if (f0 <= stop) goto neighbours;
        x0 = dmax(lo, q - h);
        x2 = q + h;
        goto golden;
    }
    /* falling in direction d: steps of h */
    d = fb < f0 ? 1.0 : -1.0;
    xp = q;
    fp = f0;
    x = q + d * h;
    fx = d > 0 ? fb : fa;
    for (n = 0; n < 4; ++n) {
        if (fx <= stop) { q = x; f0 = fx; goto neighbours; }
        xn = x + d * h;
        fn = xn >= lo ? LB_AT(xn) : INF;
        if (!(fn < fx)) {
            q = x;
            f0 = fx;
            if (h == 1.0) {
                fa = d > 0 ? fp : fn;
                fb = d > 0 ? fn : fp;
                goto known;
            }
            x0 = dmax(lo, x - h);
            x2 = x + h;
            goto golden;
        }
        xp = x;
        fp = fx;
        x = xn;
        fx = fn;
    }
    /* still falling: doubling steps from x until it no longer falls */
    x0 = xp;
    for (n = 0, step = 2.0 * h; ; ++n, step *= 2.0) {
        x2 = x + d * step;
        if (x2 < lo) x2 = lo;
        if (x2 > 4503599627370496.0) x2 = 4503599627370496.0;
        fn = LB_AT(x2);
        if (fn <= stop) { q = x2; f0 = fn; goto neighbours; }
        if (!(fn < fx) || x2 == lo || n == 52) break;
        x0 = x;
        x = x2;
        fx = fn;
    }
golden:
    /* the least is between x0 and x2: golden section */
    {
        double lo_x = dmin(x0, x2), hi_x = dmax(x0, x2), c, e, fc, fe;
        c = hi_x - floor(0.6180339887498949 * (hi_x - lo_x));
        e = lo_x + floor(0.6180339887498949 * (hi_x - lo_x));
        if (c > e) { const double t = c; c = e; e = t; }
        fc = LB_AT(c);
        fe = c == e ? fc : LB_AT(e);
        for (n = 0; n < 80 && hi_x - lo_x > 3.0 && !(dmin(fc, fe) <= stop); ++n) {
            if (fc <= fe) {
                hi_x = e;
                e = c;
                fe = fc;
                c = hi_x - floor(0.6180339887498949 * (hi_x - lo_x));
                if (c >= e) c = e - 1.0;
                if (c <= lo_x) c = lo_x;
                fc = LB_AT(c);
            } else {
                lo_x = c;
                c = e;
                fc = fe;
                e = lo_x + floor(0.6180339887498949 * (hi_x - lo_x));
                if (e <= c) e = c + 1.0;
                if (e >= hi_x) e = hi_x;
                fe = LB_AT(e);
            }
        }
        q = dmax(lo, fc <= fe ? c : e);
        f0 = LB_AT(q);
    }
neighbours:
    fb = LB_AT(q + 1.0);
    fa = q > lo ? LB_AT(q - 1.0) : INF;
known:
    pre[j] = q;
    *fq = f0;
    *fl = fa;
    *fr = fb;
#undef LB_AT
    return q;
}

/* 4th order: a lower bound on take()'s move for every prefix with q_1 = q1, convex in q1.
 * The relaxation of q2..q4 (A, B, D) that keeps every bound and, of the orderings, only
 * A >= q1, B >= 2 q1, D >= 4 q1: with P = B D, B + D >= D0 + P/D0 for P <= D0^2 and
 * 2 sqrt(P) above (D0 = max(4 q1, C)), A >= max(q1, R/P); each piece bounded below by
 * its value at its lower end where it rises from there, else by AM-GM. */
static double level1_bound(const search *s, double q1)
{
    const double Y3 = s->X[2] * (1.0 - TOL), R = dmax(s->X[1], s->X[0] / q1) * (1.0 - TOL);
    const double a0 = q1, d0 = dmax(4.0 * q1, s->C);
    const double P0 = dmax(Y3, 2.0 * q1 * d0), D2 = d0 * d0, P2 = dmax(P0, D2);
    double l1 = INF, l2;
    if (P0 < D2) {
        if (P0 * P0 >= R * d0) l1 = d0 + P0 / d0 + dmax(a0, R / P0);
        else l1 = d0 + dmax(P0 / d0 + a0, 2.0 * sqrt(R / d0));
    }
    if (P2 * P2 * P2 >= R * R) l2 = 2.0 * sqrt(P2) + dmax(a0, R / P2);
    else l2 = dmax(2.0 * sqrt(P2) + a0, 3.0 * cbrt(R) * (1.0 - 1e-12));
    return q1 + dmin(l1, l2);
}

/* 4th order: every prefix with q_1 = q1 has a move above theta for sure. Two convex lower
 * bounds: level1_bound(), and the relaxation that keeps every ordering and the products
 * A B D >= R only, whose least is chained, q3 = q1 + A, q4 = 2 (q1 + A) (its KKT
 * conditions hold there: growing A is worth more per sample than either phase after it),
 * so it is 4 (q1 + max(q1, A)) with 2 A (q1 + A)^2 = R; above t' when the A that reaches
 * t', (t' - 4 q1) / 4, is below q1 or short of R. */
static int level1_excluded(const fast *f, double q1)
{
    const search *s = f->s;
    const double R = dmax(s->X[1], s->X[0] / q1) * (1.0 - TOL);
    const double t = (f->theta + 1e-6) / (1.0 - 1e-12) * (1.0 + 1e-14);
    const double A = (t - 4.0 * q1) / 4.0;
    if (A < q1 || 2.0 * A * (q1 + A) * (q1 + A) * (1.0 + 1e-14) < R) return 1;
    return above(level1_bound(s, q1), f->theta);
}

/* Is q excluded (its bound above theta for sure)? level 1 of 4th order (npre == -1), or
 * the last prefix level after pre */
typedef struct excl {
    const fast *f;
    double pre[2];
    int npre;
} excl;

static int excluded(const excl *e, double q)
{
    double pre[2];
    if (e->npre < 0) return level1_excluded(e->f, q);
    pre[0] = e->pre[0];
    pre[1] = e->pre[1];
    pre[e->npre - 1] = q;
    return above(prefix_lb(e->f->s, pre, e->npre), e->f->theta);
}

/* The window around q0 (not excluded), within [lo, hi]: *a <= q0 <= *b with a - 1 and
 * b + 1 excluded (or a == lo, b == hi); by convexity everything beyond is excluded too.
 * Doubling steps out, then bisection. ex_below / ex_above: whether q0 - 1 / q0 + 1 are
 * excluded, if known (else -1). */
static void window(const excl *e, double q0, double lo, double hi, int ex_below, int ex_above,
                   double *a, double *b)
{
    int dir;
    for (dir = -1; dir <= 1; dir += 2) {
        const double lim = dir < 0 ? dmin(lo, q0) : dmax(hi, q0);
        const int known = dir < 0 ? ex_below : ex_above;
        double in = q0, out = lim, step = 1.0;
        int n, found = 0;
        for (n = 0; n < 64 && in != lim; ++n, step *= 2.0) {
            double c = in + dir * step;
            if (dir < 0 ? c < lim : c > lim) c = lim;
            if (n == 0 && known >= 0 ? known : excluded(e, c)) {
                out = c;
                found = 1;
                break;
            }
            in = c;
        }
        if (found) {
            /* out excluded, in not: bisect between */
            while (fabs(out - in) > 1.0) {
                const double m = in + dir * floor(fabs(out - in) / 2.0);
                if (excluded(e, m)) out = m; else in = m;
            }
        } else {
            in = lim; /* (reached) */
        }
        if (dir < 0) *a = in; else *b = in;
    }
}

/* Every candidate of level k = npre + 1 after pre in [a, b] (as solve_level() takes them),
 * handed to visit(f, q, bit): bit 1 for the lowest value and chain k + 1, bit 2 for the
 * chains after it. */
typedef void (*visitor)(fast *f, const double *pre, double q, int bit);

static void candidates(fast *f, const double *pre, int npre, double a, double b, visitor visit)
{
    const search *s = f->s;
    const int k = npre + 1, L = s->L;
    double S = 0, qlo;
    chain ch;
    int i, m, n, done = 0;
    for (i = 0; i < npre; ++i) S += pre[i];
    qlo = dmax(S, 1.0);
    if (a <= qlo && qlo <= b) visit(f, pre, qlo, 1);
    a = dmax(a, qlo + 1.0);
    if (a > b) return;
    ch.S = S;
    ch.Yp = tail_product(s, pre, npre) * (1.0 - TOL);
    for (m = k + 1; m <= L + 1 && !done; ++m) {
        double q;
        ch.c = m - k - 1;
        ch.slack = m < L;
        ch.Z = m < L ? s->X[m - 1] * (1.0 - TOL) : m == L ? s->C : 1.0;
        if (b - a < 2.0) {
            /* one or two values: the conditions at each (the same as bisection gives) */
            q = chain_reaches(&ch, a) ? a : a < b && chain_reaches(&ch, b) ? b : b + 1.0;
        } else {
            /* far from a, the Newton guess of solve_level() saves most of the bisection */
            q = first_true(chain_reaches, &ch, a, b, b - a > 64.0 ? chain_guess(&ch) : a);
        }
        for (n = 0; q <= b && !chain_passes(&ch, q); q += 1.0, ++n) {
            if (n == 16) { f->fail = 1; return; } /* not reached (see above) */
            visit(f, pre, q, m == k + 1 ? 1 : 2);
            /* at the last prefix level one chain is as good as another for the one value */
            done = a == b && k == L - 2;
        }
    }
}

static void visit_take(fast *f, const double *pre, double q, int bit)
{
    double p[2];
    (void)bit;
    p[0] = pre ? pre[0] : q;
    p[1] = q;
    ftake(f, p, f->s->L - 2);
}

static int fast3(fast *f)
{
    search *s = f->s;
    const double Y1 = s->X[0] * (1.0 - TOL), Y2 = s->X[1] * (1.0 - TOL);
    double e = Y1 / Y2, t, pre[1], q, fq, fl, fr, a, b;
    excl ex;
    t = Y1 / s->C;
    if (t < e * e) e = sqrt(t);
    t = Y1 / 2.0;
    if (t < e * e * e) e = rough_cbrt(t);
    q = least_lb(s, pre, 1, whole_guess(e, 1.0), 1.0, -INF, &fq, &fl, &fr);
    pre[0] = q;
    f->theta = prefix_total(f, pre, 1);
    if (!(f->theta <= MAX_SAMPLES)) return 0;
    ex.f = f;
    ex.npre = 1;
    ex.pre[0] = ex.pre[1] = 0;
    window(&ex, q, 1.0, floor(f->theta / 4.0), fl == INF ? 1 : above(fl, f->theta),
           above(fr, f->theta), &a, &b);
    candidates(f, NULL, 0, a, b, visit_take);
    return !f->fail;
}

/* q1's second level, from q2 = hint; interior: the bound there is at most theta, and the
 * bounds next to it are fl, fr. Without a point at most theta, every candidate of the level
 * is examined (each pruned on its bound). */
static void slice(fast *f, double q1, double hint, int interior, double fq, double fl, double fr)
{
    search *s = f->s;
    double pre[2], q, a, b;
    excl ex;
    pre[0] = q1;
    a = q1;
    b = floor(f->theta / 4.0);
    if (!interior) {
        if (level1_excluded(f, q1)) return;
        q = least_lb(s, pre, 2, dmax(hint, q1), q1, f->theta, &fq, &fl, &fr);
        if (!(fq <= f->theta)) {
            const double m = 1e-12 * fq + 1e-6;
            /* a least value above theta, its neighbours higher for sure: nothing here */
            if (above(fq, f->theta) && fr > fq + m && (fl == INF || fl > fq + m)) return;
            candidates(f, pre, 1, a, b, visit_take);
            return;
        }
    } else {
        q = hint;
    }
    ex.f = f;
    ex.npre = 2;
    ex.pre[0] = q1;
    ex.pre[1] = 0;
    window(&ex, q, a, b, fl == INF ? 1 : above(fl, f->theta), above(fr, f->theta), &a, &b);
    candidates(f, pre, 1, a, b, visit_take);
}

static void visit_level1(fast *f, const double *pre, double q1, int bit)
{
    (void)pre;
    if (f->fail) return;
    if (bit == 1) {
        const int in = q1 == f->s1;
        slice(f, q1, f->s2, in, f->fq, f->fl, f->fr);
    } else if (q1 != f->last_chained) {
        double p[2];
        p[0] = q1;
        p[1] = q1;
        ftake(f, p, 2);
        p[1] = q1 + 1.0;
        ftake(f, p, 2);
        f->last_chained = q1;
    }
}

static int fast4(fast *f)
{
    search *s = f->s;
    const double Y1 = s->X[0] * (1.0 - TOL), Y2 = s->X[1] * (1.0 - TOL), Y3 = s->X[2] * (1.0 - TOL);
    double e = Y1 / Y2, t, pre[2], a, b;
    excl ex;
    t = Y1 / Y3;
    if (t < e * e) e = sqrt(t);
    t = Y1 / (2.0 * s->C);
    if (t < e * e * e) e = rough_cbrt(t);
    t = Y1 / 8.0;
    if (t < e * e * e * e) e = sqrt(sqrt(t));
    f->s1 = whole_guess(e, 1.0);
    pre[0] = f->s1;
    f->s2 = least_lb(s, pre, 2, guess_last(s, pre, 1, f->s1), f->s1, -INF, &f->fq, &f->fl, &f->fr);
    pre[1] = f->s2;
    f->last_chained = -1.0;
    f->theta = prefix_total(f, pre, 2);
    if (!(f->theta <= MAX_SAMPLES)) return 0;
    ex.f = f;
    ex.npre = -1;
    ex.pre[0] = ex.pre[1] = 0;
    window(&ex, f->s1, 1.0, floor(f->theta / 8.0), -1, -1, &a, &b);
    candidates(f, NULL, 0, a, b, visit_level1);
    return !f->fail;
}

/* The result of solve() if the fast path can show it (1), else 0 (then s is to be solved). */
static int solve_fast(search *s)
{
    fast f;
    int i, ok;
    if (s->L == 2) return 0;
    /* X_i near underflow; or a move of more than about 2^32 samples (N >= X_i^(1/k) for
     * the last k levels; below these, N < 2^36): solve() takes those */
    for (i = 0; i < s->L; ++i) {
        static const double big[5] = {0, 0x1p32, 0x1p64, 0x1p96, 0x1p128};
        if (!(s->X[i] >= 0x1p-900 && s->X[i] <= big[s->L - i])) return 0;
    }
    s->best = MAX_SAMPLES + 1.0;
    for (i = 0; i < 4; ++i) s->q[i] = 0;
    s->n_seen = 0;
    f.s = s;
    f.tie = 0;
    f.fail = 0;
    f.theta = INF;
    f.cn = -1;
    ok = s->L == 3 ? fast3(&f) : fast4(&f);
    return ok && !f.tie && s->best <= f.theta;
}

static int bad_bound(sf_real v) { return !(v > 0) || !sf__finite(v); }

/* x / (bound h^k) with no overflow or underflow on the way (mantissas and exponents apart;
 * the same roundings as the plain product where that stays in range). The plain product
 * first: where every value it forms is a normal number, scaling by powers of two is exact,
 * so it rounds exactly as the mantissas do. */
static double level_ratio(double x, double bound, double h, int k)
{
    int ex, eb, eh, i;
    double hp = h, mx, mb, mh;
    int normal = 1;
    for (i = 1; i < k; ++i) {
        hp *= h;
        normal = normal && hp >= DBL_MIN && hp <= DBL_MAX;
    }
    {
        const double d = bound * hp, r = x / d;
        if (normal && d >= DBL_MIN && d <= DBL_MAX && r >= DBL_MIN && r <= DBL_MAX) return r;
    }
    mx = frexp(x, &ex);
    mb = frexp(bound, &eb);
    mh = frexp(h, &eh);
    hp = mh;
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
        /* y = X (1 - tol) / k^k well below (N/k)^k: no root needed (it is then below
         * 0.99999 N/k however it rounds) */
        static const double far[5] = {0, 0x1p52 * 0.99999, 0x1p104 * 0.99999, 0x1p156 * 0.99999,
                                      0x1p208 * 0.99999};
        const int k = L - i;
        if (!(s->X[i] * (1.0 - TOL) <= far[k])) {
            const double y = s->X[i] * (1.0 - TOL) / (k == 1 ? 1.0 : k == 2 ? 4.0 : k == 3 ? 27.0 : 256.0);
            const double root = k == 1 ? y : k == 2 ? sqrt(y) : k == 3 ? cbrt(y) : sqrt(sqrt(y));
            if (!(root * (double)k <= MAX_SAMPLES)) return SF_E_ARG; /* also NaN */
        }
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
 * n[level] and the amplitude A of the highest derivative; the peaks and P->order must be
 * set. Inline, so that fill_phases() below has one copy per order with its tests of L
 * folded away (the same arithmetic in each). */
static inline void fill_phases_order(sf_plan *P, const sf_plan_limits *lim, const double *n, double A,
                                     const int L)
{
    /* top-derivative sign per phase (snap 4th, jerk 3rd, acceleration 2nd), phase lengths
     * by level, and the phases after which the lower derivatives are known exactly */
    static const int pat4[15] = {1, 0, -1, 0, -1, 0, 1, 0, -1, 0, 1, 0, 1, 0, -1};
    static const int len4[15] = {0, 1, 0, 2, 0, 1, 0, 3, 0, 1, 0, 2, 0, 1, 0};
    static const int pat3[7] = {1, 0, -1, 0, -1, 0, 1};
    static const int len3[7] = {0, 1, 0, 2, 0, 1, 0};
    static const int pat2[3] = {1, 0, -1};
    static const int len2[3] = {0, 1, 0};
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

static void fill_phases(sf_plan *P, const sf_plan_limits *lim, const double *n, double A)
{
    if (P->order == 4) fill_phases_order(P, lim, n, A, 4);
    else if (P->order == 3) fill_phases_order(P, lim, n, A, 3);
    else fill_phases_order(P, lim, n, A, 2);
}

/* Write the plan of a solved search: header, peaks (from pk, filled by fill_peaks), phases. */
static void fill(sf_plan *P, const sf_plan_limits *lim, const search *s, const sf_plan *pk)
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
    P->peak_velocity = pk->peak_velocity;
    P->peak_acceleration = pk->peak_acceleration;
    P->peak_jerk = pk->peak_jerk;
    P->peak_snap = pk->peak_snap;
    P->from_state = 0;
    P->outside = 0;
    P->start_position = P->start_velocity = P->start_acceleration = P->start_jerk = 0;
    P->target = lim->distance;
    fill_phases(P, lim, n, A);
}

/* A filled plan is what it claims: every derivative it holds a normal double (no overflow,
 * no underflow: at ts = 1e195 the acceleration of a 2nd-order move is 1e-390, zero in
 * double, and the profile would jump), the peaks within the bounds, the first half ending
 * at half the distance and the last phase at the distance, to the tolerance. */
/* a plan held in float (SF_SINGLE_PRECISION) is rounded to float's 6e-8 in every entry */
#define PLAN_OK_TOL (sizeof(sf_real) < sizeof(double) ? 64.0 * (double)FLT_EPSILON : 4.0 * TOL)

static int peaks_ok(const sf_plan *P, const sf_plan_limits *lim, int order)
{
    const double tol = PLAN_OK_TOL;
    const double peak[4] = {(double)P->peak_velocity, (double)P->peak_acceleration,
                            (double)P->peak_jerk, (double)P->peak_snap};
    const double bound[4] = {(double)lim->v_max, (double)lim->a_max, (double)lim->j_max,
                             (double)lim->d_max};
    int i;
    for (i = 0; i < order; ++i)
        if (!isnormal(peak[i]) || !(peak[i] <= bound[i] * (1.0 + tol))) return 0;
    return 1;
}

static int plan_ok(const sf_plan *P, const sf_plan_limits *lim)
{
    const double x = (double)lim->distance, tol = PLAN_OK_TOL;
    const int mid = P->n_phases / 2;
    double half;
    /* the peaks: checked before the plan was filled (peaks_ok) */
    /* the middle of the cruise: half the distance (by symmetry the rest follows) */
    half = (double)P->p0[mid] + (double)P->v0[mid] * (double)P->ts * ((double)P->phase_samples[mid] / 2.0);
    return fabs(half - x / 2.0) <= tol * fabs(x) && fabs((double)P->final_position - x) <= tol * fabs(x);
}

/* try solve_fast() first (sf_plan_compute), or the full search only (the tests) */
static sf_status compute(sf_plan *plan, const sf_plan_limits *lim, int use_fast)
{
    search s;
    sf_plan before, peaks;
    sf_status st;
    if (plan == NULL || lim == NULL) return SF_E_ARG;
    st = check(lim, &s);
    if (st != SF_OK) return st;
    if (!use_fast || !solve_fast(&s)) solve(&s);
    if (!(s.best <= MAX_SAMPLES)) return SF_E_ARG; /* nothing within the cap */
    /* the peaks first: a plan whose peaks fail is refused before its phases are filled
     * (their arithmetic on subnormal numbers would take microseconds) */
    fill_peaks(&peaks, s.q, s.L, fabs((double)lim->distance), (double)lim->ts);
    if (!peaks_ok(&peaks, lim, s.L)) return SF_E_LIMITS;
    /* filled in place, put back if it does not hold (copying a plan just written would
     * wait for every store of it); zeroed first where the fill leaves bytes unwritten (the
     * phases past n_phases, padding): the same input, the same bytes */
    before = *plan;
    memset(plan, 0, sizeof *plan);
    fill(plan, lim, &s, &peaks);
    if (!plan_ok(plan, lim)) {
        *plan = before;
        return SF_E_LIMITS;
    }
    return SF_OK;
}

sf_status sf_plan_compute(sf_plan *plan, const sf_plan_limits *lim)
{
    return compute(plan, lim, 1);
}

sf_status sf__plan_compute_full(sf_plan *plan, const sf_plan_limits *lim)
{
    return compute(plan, lim, 0);
}

/* k v into *out; false when a nonzero v does not scale to a normal number (overflow, or
 * underflow into the subnormals, where the profile would lose its precision) */
static int scale_one(double k, sf_real v, sf_real *out)
{
    *out = (sf_real)(k * (double)v);
    return v == 0 || k == 0 || isnormal(*out);
}

sf_status sf_plan_scale(sf_plan *dst, const sf_plan *src, sf_real distance)
{
    sf_plan p;
    double k;
    int i, ok = 1;
    if (src == NULL || dst == NULL) return SF_E_ARG;
    if (!sf__finite(distance)) return SF_E_LIMITS;
    if (src->from_state) return SF_E_ARG; /* its start state does not scale */
    k = (double)distance / (double)src->distance;
    /* a ratio that overflows, is subnormal or underflows to 0 has lost its precision before
     * any product */
    if (!isfinite(k) || (distance != 0 && !isnormal(k))) return SF_E_LIMITS;
    p = *src;
    p.distance = distance;
    p.target = distance;
    for (i = 0; i < p.n_phases; ++i) {
        ok &= scale_one(k, src->p0[i], &p.p0[i]);
        ok &= scale_one(k, src->v0[i], &p.v0[i]);
        ok &= scale_one(k, src->a0[i], &p.a0[i]);
        ok &= scale_one(k, src->j0[i], &p.j0[i]);
        ok &= scale_one(k, src->s0[i], &p.s0[i]);
    }
    ok &= scale_one(k, src->final_position, &p.final_position);
    ok &= scale_one(fabs(k), src->peak_velocity, &p.peak_velocity);
    ok &= scale_one(fabs(k), src->peak_acceleration, &p.peak_acceleration);
    if (p.order >= 3) ok &= scale_one(fabs(k), src->peak_jerk, &p.peak_jerk);
    if (p.order == 4) ok &= scale_one(fabs(k), src->peak_snap, &p.peak_snap);
    if (!ok) return SF_E_LIMITS;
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

/* The polynomial of phase `phase`, t seconds into it (at a sample: since_start). */
static void eval_poly(const sf_plan *plan, int phase, sf_real t, sf_plan_state *out)
{
    const sf_real v = plan->v0[phase], a = plan->a0[phase], j = plan->j0[phase];
    const sf_real s = plan->s0[phase];
    out->position = plan->p0[phase] + t * (v + t * (a / 2 + t * (j / 6 + t * s / 24)));
    out->velocity = v + t * (a + t * (j / 2 + t * s / 6));
    out->acceleration = a + t * (j + t * s / 2);
    out->jerk = j + t * s;
    out->snap = s;
}

void sf__plan_poly(const sf_plan *plan, int phase, sf_real t, sf_plan_state *out) { eval_poly(plan, phase, t, out); }

/* The time of sample k from the start of phase `phase` (k may be the phase's end). */
static sf_real since_start(const sf_plan *plan, int phase, int64_t k)
{
    return sf__from_i64(k - plan->phase_start[phase]) * plan->ts;
}

/* The second half is the first, point-mirrored about the midpoint, sample by sample:
 * p[N - k] = x - p[k], v and jerk even, acceleration and snap odd. Evaluating it that way
 * (rather than by its own rounded polynomials) makes a[N - k] = -a[k] exactly, so the
 * accelerations of a move sum to exactly zero and an exact double integrator (block I of
 * Fig. 8) comes back to rest exactly; the last sample is exactly the distance. */
void sf_plan_eval_phase(const sf_plan *plan, int phase, int64_t k, sf_plan_state *out)
{
    if (phase < 0) {
        if (plan->from_state) { /* before the move: its start, held */
            out->position = plan->start_position;
            out->velocity = plan->start_velocity;
            out->acceleration = plan->start_acceleration;
            out->jerk = plan->start_jerk;
            out->snap = 0;
        } else {
            out->position = out->velocity = out->acceleration = out->jerk = out->snap = 0;
        }
    } else if (phase >= plan->n_phases) {
        out->position = plan->from_state ? plan->target : plan->distance;
        out->velocity = out->acceleration = out->jerk = out->snap = 0;
    } else if (plan->from_state) {
        eval_poly(plan, phase, since_start(plan, phase, k), out);
    } else if (phase > plan->n_phases / 2) {
        /* the mirrored sample, evaluated in the phase that holds it (as sf_plan_eval does:
         * the end of phase n - 1 - phase is the start of the next non-empty one), so that the
         * continuous derivatives are exact negatives (or equals) of the first half's samples */
        const int mid = plan->n_phases / 2;
        const int64_t km = plan->total_samples - k;
        int pm = plan->n_phases - 1 - phase;
        sf_plan_state m;
        while (pm < mid && km >= plan->phase_start[pm] + plan->phase_samples[pm]) ++pm;
        eval_poly(plan, pm, since_start(plan, pm, km), &m);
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
        eval_poly(plan, phase, since_start(plan, phase, k), out);
    }
}

void sf_plan_eval(const sf_plan *plan, int64_t k, sf_plan_state *out)
{
    sf_plan_eval_phase(plan, sf_plan_phase_of(plan, k), k, out);
}
