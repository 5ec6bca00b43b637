/* The least time of a jerk-limited move from a state to rest: continuous time, |v| <= V,
 * |a| <= A, |j| <= J, the jerk free to jump (3rd order). A plan on the sample grid from the
 * same state under the same bounds is one such profile (its jerk constant over each sample,
 * or at 4th order continuous and under J as well), so it takes at least this time: the
 * planner from a state (plan_from.c) stops its search at a plan of ceil(this / ts) samples.
 *
 * The time-optimal profile, in a frame mirrored so that its first arc's jerk is +J (the frame
 * a target past the fastest stop's end has; least()):
 *   1. +J for a time u, the acceleration held at +A once it gets there (u the time of both);
 *   2. the fastest velocity change from there to rest: -J, a plateau at -A where it reaches
 *      it, +J to a = 0 at v = 0;
 * and, where that profile would pass +V, a cruise at +V at the point of 2 where a = 0. The
 * velocity the acceleration is brought to 0 at from the state after 1,
 *   vb(u) = v(u) + a(u)|a(u)| / 2J,
 * never falls as u grows, so the u whose profile keeps 0 <= vb <= V are one interval, and the
 * end position rises with u across it: one root, found by Newton's method (in_frame); a
 * target beyond the interval's far end takes the cruise. Checked against Ruckig (tests/test_least_time.py):
 * the same duration to 1e-9 over random states of random plans and over random states in the
 * bounds.
 *
 * Everything here is in the caller's units (seconds or samples alike); doubles throughout. */
#include <math.h>
#include "least_time.h"
#include "chain.h"
#include "internal.h"
#include "snapff/plan.h"

static double dmax0(double x) { return x > 0 ? x : 0; }
static double dmin(double a, double b) { return a < b ? a : b; }

/* the velocity at which braking the acceleration at once (at J) leaves (v, a): v + a|a|/2J */
static double braked(double v, double a, double J)
{
    return v + 0.5 * (a / J) * fabs(a);
}

/* the state after the first arc's time u (its +J, then its plateau at +A): velocity,
 * acceleration, position; and the acceleration's rate in u (J, 0 on the plateau; the
 * velocity's is the acceleration, the position's the velocity) */
static void first_arc(double v0, double a0, double A, double J, double u, double *v, double *a, double *p, double *da)
{
    const double t1 = (A - a0) / J; /* time to +A */
    const double t = u < t1 ? u : t1;
    *a = a0 + J * t;
    *v = v0 + a0 * t + 0.5 * J * t * t;
    *p = v0 * t + 0.5 * a0 * t * t + J * t * t * t / 6;
    *da = u < t1 ? J : 0;
    if (u > t1) {
        const double h = u - t1;
        *p += *v * h + 0.5 * A * h * h;
        *v += A * h;
    }
}

/* The fastest change from (v, a), vb = v + a|a|/2J >= 0, to v = a = 0: -J for t[0] (to the
 * peak -ap), a plateau at -A for t[1] where the peak would pass it, +J for t[2]; and the
 * times' rates dt along a change (dv, da) of the state (NaN at a peak of 0, where they are
 * not finite) */
static void rest_times(double v, double a, double dv, double da, double A, double J, double *t, double *dt)
{
    const double q = J * v + 0.5 * a * a, dq = J * dv + a * da; /* the peak's square, without the plateau (>= 0) */
    double ap = sqrt(q > 0 ? q : 0), dap = q > 0 ? 0.5 * dq / ap : (double)NAN;
    t[1] = dt[1] = 0;
    if (ap > A) {
        ap = A;
        dap = 0;
        t[1] = (q / A - A) / J;
        dt[1] = dq / (A * J);
    }
    t[0] = (a + ap) / J;
    dt[0] = (da + dap) / J;
    t[2] = ap / J;
    dt[2] = dap / J;
}

/* .. its time; the way it goes into *dp, and that way's rate along (dv, da) into *ddp */
static double to_rest(double v, double a, double dv, double da, double A, double J, double *dp, double *ddp)
{
    double t[3], dt[3], p, vv, aa, d, dvv, daa;
    rest_times(v, a, dv, da, A, J, t, dt);
    /* -J for t[0] */
    p = v * t[0] + 0.5 * a * t[0] * t[0] - J * t[0] * t[0] * t[0] / 6;
    d = dv * t[0] + v * dt[0] + 0.5 * da * t[0] * t[0] + a * t[0] * dt[0] - 0.5 * J * t[0] * t[0] * dt[0];
    vv = v + a * t[0] - 0.5 * J * t[0] * t[0];
    dvv = dv + da * t[0] + a * dt[0] - J * t[0] * dt[0];
    aa = -J * t[2]; /* the peak, -ap */
    daa = -J * dt[2];
    /* the plateau */
    p += vv * t[1] + 0.5 * aa * t[1] * t[1];
    d += dvv * t[1] + vv * dt[1] + 0.5 * daa * t[1] * t[1] + aa * t[1] * dt[1];
    vv += aa * t[1];
    dvv += daa * t[1] + aa * dt[1];
    /* +J for t[2] */
    p += vv * t[2] + 0.5 * aa * t[2] * t[2] + J * t[2] * t[2] * t[2] / 6;
    d += dvv * t[2] + vv * dt[2] + 0.5 * daa * t[2] * t[2] + aa * t[2] * dt[2] + 0.5 * J * t[2] * t[2] * dt[2];
    *dp = p;
    *ddp = d;
    return t[0] + t[1] + t[2];
}

/* the first arc's time u at which vb reaches c (vb(0) <= c) */
static double u_at(double v0, double a0, double A, double J, double c)
{
    const double c0 = v0 - 0.5 * (a0 / J) * a0; /* vb while a < 0 (and its floor) */
    const double top = c0 + (A / J) * A;      /* vb once a = +A */
    if (c <= top) {
        const double d = J * (c - c0);
        return (sqrt(d > 0 ? d : 0) - a0) / J;
    }
    return (A - a0) / J + (c - top) / A;
}

/* the profile of first arc u: its end position (from 0) and that position's rate in u (NaN
 * where it is not finite), and its time */
static double profile(double v0, double a0, double A, double J, double u, double *pos, double *rate)
{
    double v, a, p, da, dp, ddp, t;
    first_arc(v0, a0, A, J, u, &v, &a, &p, &da);
    t = to_rest(v, a, a, da, A, J, &dp, &ddp);
    *pos = p + dp;
    *rate = v + ddp;
    return u + t;
}

/* The secant's point of the bracket [lo, hi] of a function rising through 0 (its values flo <
 * 0 <= fhi), the middle where that falls outside (in_frame's first point) */
static double secant_point(double lo, double hi, double flo, double fhi)
{
    const double m = hi - fhi * ((hi - lo) / (fhi - flo));
    return m > lo && m < hi ? m : 0.5 * (lo + hi);
}

/* brent_root's bisection step from b toward c: to the middle, or to the geometric mean where
 * both are positive and a factor of 4 or more apart (a bracket that spans decades, its near
 * end flat: in one of bench_plan's calls [0.14, 6615] around 36, halved from its far end 8
 * times; the roots apart, as b c can pass double's range) */
static double mid(double b, double c)
{
    return b > 0 && c > 0 && (c > 4 * b || b > 4 * c) ? sqrt(b) * sqrt(c) - b : 0.5 * (c - b);
}

/* Brent's method on a function f rising through 0 in the bracket [a, b] (fa < 0 <= fb): inverse
 * quadratic interpolation or the secant where they fall well inside the bracket and keep it
 * shrinking, the middle where not; to a bracket of 2e-15 of its end, 200 evaluations at most.
 * f(ctx, x, &t) is the miss at x (NaN where x has no profile: the search fails) and t what the
 * caller wants at the root (ta, tb: at a and b), returned there with the root in *x; -1 where
 * the search fails or does not converge */
typedef double (*rising_miss)(void *ctx, double x, double *t);
static double brent_root(rising_miss f, void *ctx, double a, double b, double fa, double fb, double ta,
                         double tb, double *x)
{
    double c = a, fc = fa, tc = ta, d = b - a, e = d;
    int i;
    for (i = 0; i < 200; ++i) {
        double tol, m;
        if ((fb > 0 && fc > 0) || (fb < 0 && fc < 0)) { /* c: the bracket's other end */
            c = a;
            fc = fa;
            tc = ta;
            d = e = b - a;
        }
        if (fabs(fc) < fabs(fb)) { /* b: the better end */
            double r = b;
            a = b;
            b = c;
            c = r;
            fa = fb;
            fb = fc;
            fc = fa;
            ta = tb;
            tb = tc;
            tc = ta;
        }
        tol = 1e-15 * fabs(b);
        m = 0.5 * (c - b);
        if (fb == 0 || fabs(m) <= tol) {
            *x = b;
            return tb;
        }
        if (fabs(e) >= tol && fabs(fa) > fabs(fb)) {
            const double s = fb / fa;
            double p, q;
            if (a == c) { /* the secant */
                p = 2 * m * s;
                q = 1 - s;
            } else { /* inverse quadratic interpolation through a, b, c */
                const double qa = fa / fc, r = fb / fc;
                p = s * (2 * m * qa * (qa - r) - (b - a) * (r - 1));
                q = (qa - 1) * (r - 1) * (s - 1);
            }
            if (p > 0) q = -q;
            else p = -p;
            if (2 * p < dmin(3 * m * q - fabs(tol * q), fabs(e * q))) {
                e = d;
                d = p / q;
            } else
                d = e = mid(b, c);
        } else
            d = e = mid(b, c);
        a = b;
        fa = fb;
        ta = tb;
        b += fabs(d) > tol ? d : m > 0 ? tol : -tol;
        fb = f(ctx, b, &tb);
        if (isnan(fb)) return -1;
    }
    return -1;
}

/* the end position's miss of D at first arc u (brent_root's f, in_frame's fallback) */
typedef struct arc3 {
    double v0, a0, A, J, D;
} arc3;

static double arc3_miss(void *ctx, double u, double *t)
{
    const arc3 *c = (const arc3 *)ctx;
    double pos, rate;
    *t = profile(c->v0, c->a0, c->A, c->J, u, &pos, &rate);
    return pos - c->D;
}

#define NEWTON_STEPS 16 /* in_frame's Newton steps before Brent's method takes over */

/* In the frame whose first arc is +J: the least time to rest at D, or -1 where this frame
 * has no profile there (D before the interval's near end); the first arc's time into *u and
 * the cruise's into *cruise (0: none). hint (where not NULL): a guess of the first arc's time,
 * Newton's start where it is inside the bracket, and the time found (a caller that solves
 * nearby problems in turn: change4's, from brent_root's points) */
static double in_frame(double D, double v0, double a0, double V, double A, double J, double *u, double *cruise,
                       double *hint)
{
    const double vb0 = braked(v0, a0, J);
    double lo = vb0 >= 0 ? 0 : u_at(v0, a0, A, J, 0), hi, plo, phi, t_lo, t_hi, rate;
    int i;
    *cruise = 0;
    if (vb0 > V) return -1; /* (the caller refuses such starts) */
    hi = u_at(v0, a0, A, J, V);
    if (hi < lo) hi = lo;
    *u = lo;
    t_lo = profile(v0, a0, A, J, lo, &plo, &rate);
    if (D <= plo) return D == plo ? t_lo : -1;
    t_hi = profile(v0, a0, A, J, hi, &phi, &rate);
    if (D >= phi) { /* the cruise at +V */
        *u = hi;
        *cruise = (D - phi) / V;
        return t_hi + *cruise;
    }
    /* the end position rises with u: Newton's method on it (the position's rate in u is
     * profile's), from the secant's point of the bracket, kept in the bracket: where a step
     * leaves it, or a Newton step's miss did not halve (at the kinks: where the acceleration
     * reaches +A, where the peak reaches -A), the bracket's middle; to a step of 1e-15 of u
     * (as a bisection's bracket), or of 1e-12 where a Newton step's miss no longer falls (the
     * rounding of the position's terms): 6 profiles where the regula falsi took 13 (the
     * median of bench_plan's mix). Where NEWTON_STEPS do not get there (a flat start: from
     * rest the position grows as u^3, and Newton's steps shrink u by a third each), Brent's
     * method on the bracket */
    {
        arc3 ctx = {v0, a0, A, J, D};
        double m = hint != NULL && *hint > lo && *hint < hi ? *hint : secant_point(lo, hi, plo - D, phi - D);
        double last = (double)INFINITY, flo = plo - D, fhi = phi - D;
        int bisected = 0;
        for (i = 0; i < NEWTON_STEPS; ++i) {
            double pm, fm, next, t = profile(v0, a0, A, J, m, &pm, &rate);
            fm = pm - D;
            if (isnan(fm)) return -1;
            if (fm < 0) {
                lo = m;
                flo = fm;
                t_lo = t;
            } else {
                hi = m;
                fhi = fm;
                t_hi = t;
            }
            next = m - fm / rate;
            if (fm == 0 || !(hi - lo > 1e-15 * hi) ||
                fabs(next - m) <= (bisected || fabs(fm) <= 0.5 * last ? 1e-15 : 1e-12) * m) {
                *u = m;
                if (hint != NULL) *hint = m;
                return t;
            }
            bisected = !(next > lo && next < hi) || (!bisected && !(fabs(fm) <= 0.5 * last));
            if (bisected) next = 0.5 * (lo + hi);
            last = fabs(fm);
            m = next;
        }
        return brent_root(arc3_miss, &ctx, lo, hi, flo, fhi, t_lo, t_hi, u);
    }
}

/* where the bounds can be kept from (v0, a0): within them, and the velocity that braking the
 * acceleration at once leaves within V */
static int keeps(double v0, double a0, double V, double A, double J)
{
    return fabs(v0) <= V && fabs(a0) <= A && fabs(braked(v0, a0, J)) <= V;
}

/* .. and the bounds positive and every value finite (x: the target's way, or 0) */
static int usable(double x, double v0, double a0, double V, double A, double J)
{
    return V > 0 && A > 0 && J > 0 && isfinite(x + v0 + a0 + V + A + J) && keeps(v0, a0, V, A, J);
}

/* the sign of the frame the fastest stop from (v0, a0) starts down in (+1: its first arc's
 * jerk -J) */
static double stop_frame(double v0, double a0, double J) { return braked(v0, a0, J) >= 0 ? 1 : -1; }

/* the fastest stop: its time, its way into *way, and into *frame its frame (stop_frame) */
static double fastest_stop(double v0, double a0, double A, double J, double *way, double *frame)
{
    const double f = stop_frame(v0, a0, J);
    double rate;
    const double t = to_rest(f * v0, f * a0, 0, 0, A, J, way, &rate);
    *way *= f;
    *frame = f;
    return t;
}

/* the fastest change to rest after the first arc (rest_times' t, in the frame of sign s),
 * appended to the phases at n; the new count */
static int rest_phases(double s, const double *t, double J, double *jerk, double *len, int n)
{
    jerk[n] = -s * J;
    len[n++] = t[0];
    if (t[1] > 0) {
        jerk[n] = 0;
        len[n++] = t[1];
    }
    jerk[n] = s * J;
    len[n++] = t[2];
    return n;
}

/* the least time and, where wanted (sign != NULL), its profile: the frame's sign (+1: the
 * first arc's jerk +J), its first arc's time u and its cruise's; and the fastest stop's time
 * and way (*stop_t, *stop_way; near_end's) */
static double least(double D, double v0, double a0, double V, double A, double J, double *sign, double *u,
                    double *cruise, double *stop_t, double *stop_way, double *hint)
{
    double t, fu = 0, fc = 0, way, f;
    int s;
    *stop_t = -1;
    if (!usable(D, v0, a0, V, A, J)) return -1;
    *stop_t = fastest_stop(v0, a0, A, J, &way, &f);
    *stop_way = way;
    /* the frame: the end position rises with the first arc's time from the fastest stop's
     * end (u = lo), so a target past that end (in the frame's direction) is the +J frame's
     * and one short of it the other's; the other frame too where the first has none there
     * (D within the two frames' roundings of that end) */
    s = D >= way ? 1 : -1;
    t = in_frame(s * D, s * v0, s * a0, V, A, J, &fu, &fc, hint);
    if (!(t >= 0)) { /* (NaN too) */
        s = -s;
        t = in_frame(s * D, s * v0, s * a0, V, A, J, &fu, &fc, hint);
    }
    if (t >= 0) {
        if (sign != NULL) {
            *sign = s;
            *u = fu;
            *cruise = fc;
        }
    } else {
        /* D between the two frames' roundings of the fastest stop's end (a few ulp apart):
         * that stop */
        t = *stop_t;
        if (sign != NULL) {
            *sign = f;
            *u = 0;
            *cruise = 0;
        }
    }
    return isfinite(t) ? t : -1;
}

double sf__least_time(double D, double v0, double a0, double V, double A, double J)
{
    double stop_t, stop_way;
    return least(D, v0, a0, V, A, J, NULL, NULL, NULL, &stop_t, &stop_way, NULL);
}

/* The least time t of a move to D (least's, -1: none) for a target anywhere within dd of D:
 * the fastest stop's time (t_stop, its way to its end) where D is within 1e6 dd of its end and
 * that stop is sooner (sf__least_time_near) */
static double near_end(double t, double D, double dd, double t_stop, double way)
{
    if (t < 0) return t;
    return fabs(D - way) <= 1e6 * dd && t_stop < t ? t_stop : t;
}

/* sf__least_profile_near's, with in_frame's hint */
static int profile_near(double D, double dd, double v0, double a0, double V, double A, double J, double *jerk,
                        double *len, double *t_near, double *hint)
{
    double s = 1, u = 0, cruise = 0, v, a, p, da, t[3], dt[3], stop_t, stop_way;
    const double least_t = least(D, v0, a0, V, A, J, &s, &u, &cruise, &stop_t, &stop_way, hint);
    int n = 0;
    if (t_near != NULL) *t_near = near_end(least_t, D, dd, stop_t, stop_way);
    if (least_t < 0) return 0;
    /* in the frame: +J for u (to +A, then held), -J to the peak -ap (through a = 0: the cruise
     * there), held at -A where the peak would pass it, +J to 0 */
    {
        const double to_a = (A - s * a0) / J;
        jerk[n] = s * J;
        len[n++] = u < to_a ? u : to_a;
        if (u > to_a) {
            jerk[n] = 0;
            len[n++] = u - to_a;
        }
    }
    first_arc(s * v0, s * a0, A, J, u, &v, &a, &p, &da);
    rest_times(v, a, 0, 0, A, J, t, dt);
    if (cruise > 0) { /* -J to a = 0 at +V, the cruise, then -J on */
        a = a > 0 ? a : 0;
        jerk[n] = -s * J;
        len[n++] = a / J;
        jerk[n] = 0;
        len[n++] = cruise;
        t[0] -= a / J;
    }
    return rest_phases(s, t, J, jerk, len, n);
}

int sf__least_profile(double D, double v0, double a0, double V, double A, double J, double *jerk, double *len)
{
    return profile_near(D, 0, v0, a0, V, A, J, jerk, len, NULL, NULL);
}

int sf__least_profile_near(double D, double dd, double v0, double a0, double V, double A, double J, double *jerk,
                           double *len, double *t_near)
{
    return profile_near(D, dd, v0, a0, V, A, J, jerk, len, t_near, NULL);
}

double sf__least_time_near(double D, double dd, double v0, double a0, double V, double A, double J)
{
    double stop_t, stop_way;
    const double t = least(D, v0, a0, V, A, J, NULL, NULL, NULL, &stop_t, &stop_way, NULL);
    return near_end(t, D, dd, stop_t, stop_way);
}

int sf__least_stop_profile(double v0, double a0, double V, double A, double J, double *jerk, double *len)
{
    const double f = stop_frame(v0, a0, J);
    double t[3], dt[3];
    if (!usable(0, v0, a0, V, A, J)) return 0;
    rest_times(f * v0, f * a0, 0, 0, A, J, t, dt); /* in the frame where it starts down (fastest_stop's) */
    return isfinite(t[0] + t[1] + t[2]) ? rest_phases(f, t, J, jerk, len, 0) : 0;
}

double sf__least_stop_time(double v0, double a0, double V, double A, double J)
{
    double way, f, t;
    if (!usable(0, v0, a0, V, A, J)) return -1;
    t = fastest_stop(v0, a0, A, J, &way, &f);
    return isfinite(t) ? t : -1;
}

/* ---- 4th order: the snap bounded too (|s| <= S), the jerk continuous --------------------
 * A lower bound on the least time of a move from (v0, a0, j0) to rest, D away: the larger of
 *   - the least time with the velocity's bound dropped. Its time-optimal profile, in a frame
 *     mirrored so that its first arc's snap is +S (both frames tried, the sooner taken): the
 *     fastest raise of the acceleration to +A, held there (+S to +J, +J held, -S to a = +A
 *     with j = 0), for a time u; then the fastest stop of (v, a, j), which is the 3rd-order
 *     problem one derivative up (least() above on the velocity). The end position never falls
 *     as u grows (checked over 2 x 400 values of u of each of 2046 random retargets), so one
 *     root, by Brent's method (free_in_frame4). This is the 3rd-order profile's form (+J for u,
 *     then the fastest velocity change) one derivative up.
 *   - where the move cruises at V (its way is at least that of the fastest change to +V and
 *     of the fastest stop from there): those two changes' times and the cruise's.
 * Neither is proven the optimum here, and a bound above the optimum would make plans longer
 * (the planner stops its searches at it). Against the fewest samples of the LP on a grid 4
 * times finer (tests/lp_oracle.py) over 160 random 4th-order retargets where this bound is
 * above the others, it came 0.006 to 0.59 of a sample under, never over; over 2046 random
 * 4th-order retargets no plan came out longer with it than without. */

/* the snap segments of the fastest raise of the acceleration to +A from (a0, j0), its
 * braked value a0 + j0|j0|/2S at most A, held there: +S until the jerk reaches J or the braked
 * acceleration reaches A, the jerk held until that does, -S to j = 0; into snap/len, their
 * count (up to 3; the hold at A after them) */
static int raise4(double a0, double j0, double A, double J, double S, double *snap, double *len)
{
    const double to_J = (J - j0) / S;
    double t1, a1, j1, t2;
    int n = 0;
    /* +S: the braked acceleration is a0 - j0^2/2S while j < 0, then rises as S t'^2 (t' the
     * time since j = 0) */
    if (j0 >= 0) {
        const double q = a0 + 0.5 * j0 * j0 / S - A; /* (<= 0) */
        t1 = (-j0 + sqrt(dmax0(j0 * j0 - S * q))) / S;
    } else {
        const double t0 = -j0 / S, q = a0 + j0 * t0 + 0.5 * S * t0 * t0 - A;
        t1 = t0 + sqrt(dmax0(-q / S));
    }
    if (t1 > to_J) t1 = to_J;
    if (!(t1 > 0)) t1 = 0;
    j1 = t1 == to_J ? J : j0 + S * t1;
    a1 = a0 + j0 * t1 + 0.5 * S * t1 * t1;
    snap[n] = S;
    len[n++] = t1;
    /* the jerk held until the braked acceleration is A */
    t2 = j1 > 0 ? (A - 0.5 * j1 * j1 / S - a1) / j1 : 0;
    snap[n] = 0;
    len[n++] = t2 > 0 ? t2 : 0;
    snap[n] = -S;
    len[n++] = j1 > 0 ? j1 / S : 0;
    return n;
}

/* The fastest change of (v, a, j) to (v1, 0, 0) from the state x (p, v, a, j), x taken
 * through it: its time (-1: none); where snap is not NULL its segments appended there and to
 * len at *k */
static double change4(double *x, double v1, double A, double J, double S, double *snap, double *len, int *k,
                      double *hint)
{
    double ss[8], sl[8], t = 0;
    int i;
    const int m = profile_near(v1 - x[1], 0, x[2], x[3], A, J, S, ss, sl, NULL, hint);
    if (m <= 0) return -1;
    for (i = 0; i < m; ++i) {
        sf__advance(4, x, ss[i], sl[i]);
        t += sl[i];
        if (snap != NULL) {
            snap[*k] = ss[i];
            len[(*k)++] = sl[i];
        }
    }
    return t;
}

/* The profile of first arc u in the frame (x: p = 0, v, a, j of the frame): the raise for u
 * (then held), then the fastest stop; its segments into snap/len (where not NULL), their
 * count into *n; its time, -1 where the stop has none; the end position into *pos */
static double arc_then_stop4(const double *x0, double A, double J, double S, double u, double *pos, double *snap,
                             double *len, int *n, double *hint)
{
    double rs[3], rl[3], x[4], left = u, t;
    int i, k = 0;
    const int nr = raise4(x0[2], x0[3], A, J, S, rs, rl);
    for (i = 0; i < 4; ++i) x[i] = x0[i];
    for (i = 0; i < nr && left > 0; ++i) {
        const double d = rl[i] < left ? rl[i] : left;
        sf__advance(4, x, rs[i], d);
        left -= d;
        if (snap != NULL && d > 0) {
            snap[k] = rs[i];
            len[k++] = d;
        }
        if (d == rl[i]) { /* (the segment's end exactly: its rounding off the bounds) */
            if (i == 0 && x[3] > J) x[3] = J;
            if (i == nr - 1) {
                x[3] = 0;
                x[2] = A;
            }
        }
    }
    if (left > 0) { /* held at +A */
        sf__advance(4, x, 0, left);
        if (snap != NULL) {
            snap[k] = 0;
            len[k++] = left;
        }
    }
    /* (the raise keeps j <= J and the braked acceleration within A: its rounding off them) */
    if (x[3] > J) x[3] = J;
    for (i = 0; i < 2 && braked(x[2], x[3], S) > A; ++i) x[2] -= 2 * (braked(x[2], x[3], S) - A);
    for (i = 0; i < 2 && braked(x[2], x[3], S) < -A; ++i) x[2] += 2 * (-A - braked(x[2], x[3], S));
    t = change4(x, 0, A, J, S, snap, len, &k, hint);
    if (t < 0) return -1;
    if (n != NULL) *n = k;
    *pos = x[0];
    return u + t;
}

/* arc_then_stop4's end position's miss of D (brent_root's f; NaN where it has no profile) */
typedef struct arc4 {
    const double *x0;
    double A, J, S, D;
    double hint; /* the last stop's first arc (in_frame's hint) */
} arc4;

static double arc4_miss(void *ctx, double u, double *t)
{
    arc4 *c = (arc4 *)ctx;
    double pos;
    *t = arc_then_stop4(c->x0, c->A, c->J, c->S, u, &pos, NULL, NULL, NULL, &c->hint);
    return *t < 0 ? (double)NAN : pos - c->D;
}

/* In the frame (x0), the least time to rest at D with the velocity free, -1 where the
 * frame has none (D short of the fastest stop's end); its first arc's time into *u */
static double free_in_frame4(double D, const double *x0, double A, double J, double S, double *u)
{
    arc4 ctx = {x0, A, J, S, D, -1};
    double lo = 0, hi, plo, phi, t, t_lo, t_hi = -1;
    int i;
    t = arc_then_stop4(x0, A, J, S, 0, &plo, NULL, NULL, NULL, &ctx.hint);
    *u = 0;
    if (t < 0 || D < plo) return -1;
    if (D == plo) return t;
    t_lo = t;
    /* hi: from the stop's time, doubled until its end passes D (the way grows as u^2 once
     * the acceleration is held, so u as the square root of D: 1100 doublings span double's
     * range) */
    hi = t + A / J + J / S;
    for (i = 0; i < 1100; ++i) {
        t_hi = arc_then_stop4(x0, A, J, S, hi, &phi, NULL, NULL, NULL, &ctx.hint);
        if (t_hi < 0) return -1;
        if (phi >= D) break;
        lo = hi;
        plo = phi;
        t_lo = t_hi;
        hi *= 2;
    }
    if (!(phi >= D)) return -1;
    /* the end position rises with u (the interval's near end may be flat for a while, the far
     * one far off): Brent's method, 7 to 9 profiles where the regula falsi took 9 to 49 */
    return brent_root(arc4_miss, &ctx, lo, hi, plo - D, phi - D, t_lo, t_hi, u);
}


/* the largest |v| along the segments from x (p = 0), its extremes inside them included */
static double peak_speed4(const double *x0, const double *snap, const double *len, int n)
{
    double x[4], peak = fabs(x0[1]);
    int i, k;
    for (i = 0; i < 4; ++i) x[i] = x0[i];
    for (i = 0; i < n; ++i) {
        /* a(t) = a + j t + s t^2 / 2 = 0 inside: the velocity's extremes */
        const double a = x[2], j = x[3], s = snap[i];
        double r[2];
        int nr = 0;
        if (s != 0) {
            const double disc = j * j - 2 * s * a;
            if (disc >= 0) {
                r[nr++] = (-j + sqrt(disc)) / s;
                r[nr++] = (-j - sqrt(disc)) / s;
            }
        } else if (j != 0)
            r[nr++] = -a / j;
        for (k = 0; k < nr; ++k)
            if (r[k] > 0 && r[k] < len[i]) {
                double y[4] = {x[0], x[1], x[2], x[3]};
                sf__advance(4, y, s, r[k]);
                peak = peak > fabs(y[1]) ? peak : fabs(y[1]);
            }
        sf__advance(4, x, s, len[i]);
        peak = peak > fabs(x[1]) ? peak : fabs(x[1]);
    }
    return peak;
}

/* The bound and, where snap is not NULL, the profile it is the time of (up to 16 segments of
 * snap snap[i] for len[i], into *n; 0 where that profile passes V: the velocity-free one) */
static double least4(double D, double dd, double v0, double a0, double j0, double V, double A, double J, double S,
                     double *snap, double *len, int *n)
{
    double best = -1, f, u = 0, best_f = 1, best_u = 0, cruise = -1;
    const double g = D > 0 ? 1 : -1; /* the cruise's frame */
    int i, k, q = 0;
    if (n != NULL) *n = 0;
    if (!(V > 0 && A > 0 && J > 0 && S > 0) || !isfinite(D + v0 + a0 + j0 + V + A + J + S)) return -1;
    if (!(fabs(v0) <= V && fabs(a0) <= A && fabs(j0) <= J && fabs(a0 + 0.5 * j0 * fabs(j0) / S) <= A)) return -1;
    /* the velocity free: near the fastest stop's end (the kink, as near_end's) none: the
     * caller's stop bound holds there. Else the frame as least()'s: the end position rises
     * with the first arc's time from that stop's end, so a target past it is the +S frame's;
     * the other frame where the first has none */
    {
        double x[4] = {0, v0, a0, j0};
        if (change4(x, 0, A, J, S, NULL, NULL, NULL, NULL) < 0) return -1;
        if (fabs(D - x[0]) <= 1e6 * dd) return -1;
        f = D >= x[0] ? 1 : -1;
    }
    for (i = 0; i < 2 && !(best >= 0); ++i, f = -f) {
        const double x0[4] = {0, f * v0, f * a0, f * j0};
        best = free_in_frame4(f * D, x0, A, J, S, &u);
        best_f = f;
        best_u = u;
    }
    if (!(best >= 0)) best = -1;
    /* the cruise at V (in D's direction, frame g), where the way allows one; its two changes'
     * segments (up to 7 each) with the cruise between, in the frame, where wanted */
    if (D != 0) {
        double x[4] = {0, g * v0, g * a0, g * j0}, top[4] = {0, V, 0, 0};
        const double up = change4(x, V, A, J, S, snap, len, &q, NULL);
        const int at = q; /* (the cruise's segment) */
        if (snap != NULL) {
            snap[q] = 0;
            len[q++] = 0;
        }
        if (up >= 0) {
            const double down = change4(top, 0, A, J, S, snap, len, &q, NULL);
            cruise = (g * D - x[0] - top[0]) / V;
            if (down >= 0 && cruise >= 0 && up + down + cruise > best) {
                best = up + down + cruise;
                if (snap != NULL) len[at] = cruise;
            } else
                cruise = -1;
        }
    }
    if (!isfinite(best)) return -1;
    if (snap == NULL || !(best >= 0)) return best;
    if (cruise >= 0) { /* up, the cruise, down */
        for (i = 0; i < q; ++i) snap[i] *= g;
        *n = q;
        return best;
    }
    {
        const double x0[4] = {0, best_f * v0, best_f * a0, best_f * j0};
        double pos;
        if (arc_then_stop4(x0, A, J, S, best_u, &pos, snap, len, &k, NULL) < 0) return best;
        if (peak_speed4(x0, snap, len, k) > V * (1 + 1e-12)) return best; /* (not a profile of the move) */
        for (i = 0; i < k; ++i) snap[i] *= best_f;
        *n = k;
    }
    return best;
}

double sf__least_time4_near(double D, double dd, double v0, double a0, double j0, double V, double A, double J,
                            double S)
{
    return least4(D, dd, v0, a0, j0, V, A, J, S, NULL, NULL, NULL);
}

int sf__least_profile4_near(double D, double dd, double v0, double a0, double j0, double V, double A, double J,
                            double S, double *snap, double *len, double *t)
{
    int n = 0;
    *t = least4(D, dd, v0, a0, j0, V, A, J, S, snap, len, &n);
    return n;
}

sf_status sf_plan_least_time(const sf_plan_start *start, sf_real target, const sf_plan_limits *limits, int stop,
                             sf_real *seconds)
{
    double V, A, J, t;
    if (start == NULL || limits == NULL || seconds == NULL) return SF_E_ARG;
    V = (double)limits->v_max;
    A = (double)limits->a_max;
    J = (double)limits->j_max;
    if (!(V > 0 && A > 0 && J > 0) || !sf__finite(limits->v_max) || !sf__finite(limits->a_max) ||
        !sf__finite(limits->j_max))
        return SF_E_LIMITS;
    if (!sf__finite(start->position) || !sf__finite(start->velocity) || !sf__finite(start->acceleration) ||
        (!stop && !sf__finite(target)))
        return SF_E_LIMITS;
    t = stop ? sf__least_stop_time((double)start->velocity, (double)start->acceleration, V, A, J)
             : sf__least_time((double)target - (double)start->position, (double)start->velocity,
                              (double)start->acceleration, V, A, J);
    if (!(t >= 0)) /* a start that cannot keep the bounds, or a time past double's range */
        return keeps((double)start->velocity, (double)start->acceleration, V, A, J) ? SF_E_LIMITS : SF_E_STATE;
    *seconds = (sf_real)t;
    return SF_OK;
}
