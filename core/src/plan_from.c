/* Plans from any state: sf_plan_from (to rest at a target) and sf_plan_stop (to rest
 * anywhere), orders 2 to 4, on the sample grid.
 *
 * Units. Time is in samples (h the sample time), length in v_max h, the way at v_max over a
 * sample: x_i is the i-th derivative times h^i / (v_max h), so a phase of n samples lasts n,
 * the bounds are B_i = bound_i h^i / (v_max h) (B_1 = 1), and the position is counted from
 * the start (x_0 = 0 there). The bounds' ratios then stay within double's range where their
 * products are taken (j^2 at a velocity extreme), however small h is. The chain of order L
 * has states x_0 (position) .. x_{L-1} and input x_L, constant over each phase.
 *
 * The profile is a nest of "nodes". Node 1 is a ramp of x_{L-1} to a value: r samples of
 * constant x_L. Node l >= 2 takes x_{L-l} to its target: node l-1 takes x_{L-l+1} to a peak
 * W_l, a cruise of c_l samples holds it, and R_{l-1}(W_l), the symmetric rest-to-rest
 * profile of the (l-1)-chain (the deceleration of sf_plan_compute one order down), takes it
 * from W_l back to 0. The top node is node L for a move to a target (15 phases at 4th
 * order: ramp | c2 R1 | c3 R2 | c4 R3), node L-1 for a stop. From rest this is the
 * rest-to-rest profile of sf_plan_compute; from a state on such a profile, that profile's
 * rest is one of the template's (rest_of_running, below, recognises it first).
 *
 * The phase lengths are "count variables": r; then per node l >= 2 the cruise c_l and the
 * lengths of R_{l-1} (R1: e; R2: m1, m2 as m1 m2 m1; R3: nd, nj, na as in plan.h). For
 * given counts every x_L is affine in the peaks W_2 .. W_top, and so is the end state: the
 * peaks that end exactly at the target solve a (top-1)-square linear system (fit). A peak
 * whose phases are empty is fixed (to 0, or W_2 to the start's x_{L-1} when r = 0) and the
 * system is solved in the others, its residual checked.
 *
 * The counts come from a continuous guide (each node's time-optimal peak at the bounds,
 * found by closed forms and a bracketed root search on the distance), rounded up; then a
 * repair adds or moves samples, guided by how far the fitted profile passes its bounds,
 * until it keeps every bound (check), and a descent takes samples away while it does.
 * More starts for the same search:
 *   - corners: where a node is empty (the start already at its peak, e.g. in a plateau of
 *     the acceleration) its peak is fixed, one free amplitude short of the end conditions,
 *     and a whole-sample cruise cannot take up the fraction of a sample the guide asks. The
 *     node opened around the cruise (a slight change of its level over the cruise) can.
 *   - the merged template (below): at 4th order the nest holds the jerk at 0 where the
 *     acceleration crosses 0 at a velocity peak without a cruise; time-optimal profiles do
 *     not, and on moves that do not reach v_max that costs up to a third of the samples.
 *     Also from the start's acceleration plateau held (node 2 empty).
 *   - a start at a plateau near its bound (a cruise just under v_max): the guide under that
 *     bound lowered by a sample's worth of the plan, whose node that leaves the plateau is
 *     long enough for the level the grid needs; and the plateau held as it is (the nodes
 *     below it empty, the fractional switch free: see add_switch).
 *   - a stop that lands on the target (a target about a stopping distance ahead): the
 *     stop's counts and the top node's R empty (the fractional switch free) or at one
 *     sample (its peak free), and from a plateau held.
 *   - the arcs template (below): bang-bang where no other bound is reached (short moves),
 *     with a hold where x_{L-1} reaches its bound (or two); an amplitude per arc, and (BANG) the arcs
 *     at their bound with a switch sample of free amplitude after each; with two holds, also
 *     their levels as rows of the fit (pf.level); and with a plateau of the acceleration at its
 *     bound between two arcs and three (pf.plat), its level and the jerk's 0 rows of the fit.
 *   - the plateau turn (turn_from_plateau): from an acceleration plateau near its bound, the
 *     plateau held, one transition to the opposite bound, that held, back to 0; with whole
 *     transition lengths (the merged template), and at the bounds (SHAPED arcs: the bang
 *     form in a given order of signs, with holds between).
 *   - from a cruise (acceleration and jerk 0) towards a target past the stopping distance:
 *     the cruise held, then the stop at the bounds in SHAPED arcs (cruise_at_the_bounds).
 *   - a target about a stopping distance ahead: the search's stop in SHAPED arcs, as it is and
 *     with its end turned (near_the_stop).
 *   - the arcs' bang-bang guide where it passes x_{L-2}'s bound inside an arc: that arc split
 *     there by a hold, in SHAPED arcs (guide_at_the_bounds).
 *   - the best plan's own shape in SHAPED arcs, and variants of it (shape_the_best); a hold
 *     at x_{L-1}'s bound, or at x_{L-2}'s (x_{L-1} 0), with its level rows of the fit.
 *   - the fallbacks: the search's stop, then a rest-to-rest move; stopping the acceleration,
 *     then the velocity, then a rest-to-rest move. From rest it is sf_plan_compute's plan.
 * The shortest that holds is the plan. A lower bound ends the search early: the least time
 * of the move in continuous time with the jerk free to jump (least_time.c; at 4th order also
 * the least time to bring velocity, acceleration and jerk to 0, one derivative up), and with
 * only the top derivative bounded the arcs' guide; no plan on the grid is shorter. Once the
 * best reaches it, no more starts are searched, no descent goes on and no fallback is built.
 * Before the searches the least time's own profile is laid on the grid (least_on_the_grid:
 * SHAPED, or MANY with every level a row): where that reaches the bound, it is the plan and
 * no search runs. Next, a start that is a sample of a running rest-to-rest plan to the same
 * target gets that plan's rest (rest_of_running). Then the profile on the grid within
 * CLOSE_ENOUGH samples of the bound is the plan too (86-97 % of random calls from a moving
 * state end at one of the two, by kind).
 * Every loop has a fixed cap (fitted candidates per call and per start, iterations), so a
 * call is bounded whatever its input; the call remembers the candidates that did not hold
 * and its continuous solves (memo), as the searches come back to them. */
#include <float.h>
#include <string.h>

#include "snapff/plan.h"
#include "internal.h"
#include "least_time.h"
#include "plan_eval.h"
#include "chain.h"

#define TOL (SF_PLAN_TOLERANCE - 64 * DBL_EPSILON)
/* the searches (and a running plan's rest) hold the bounds to half the plan's tolerance in
 * samples: the plan's physical values, propagated over phases of up to 2^52 samples from a
 * start that may be far beyond the bounds, differ from them by more than a few ulp (the
 * fuzzer: 70 ulp over 8.6e7 samples, 5e-13 over 2.3e13); a fallback, which appends
 * sf_plan_compute's moves, is held to the tolerance those keep */
#define TOL_BOUND (0.5 * SF_PLAN_TOLERANCE)
#define NVAR 16       /* count variables at most: a 4-node template's 10, MANY's segments */
#define SHAPED_SEGS 10 /* SHAPED's segments at most (5 arcs and the holds between) */
#define NPH SF_PLAN_MAX_PHASES
#define INF ((double)INFINITY)
#define DESCENT_STEPS 96
#define DESCENT_ROUNDS 4
#define REPAIR_STEPS 40
#define REPAIR_FITS 16 /* many_repair's fits at most */
#define SEARCH_BUDGET 700 /* fitted candidates per call at most, over all its searches */
#define SEED_BUDGET 250    /* .. and per search */
#define RESERVE_BUDGET 60  /* .. and for each late start (consider_own: the call's may be gone) */
#define NEAR_BUDGET 250    /* .. and for each of near_the_stop's shapes */
#define SHAPE_BUDGET 120   /* .. and for the search from the best plan's own shape at the bound
                              (shape_the_best; its roundings take 4 x 16 more) */
#define LEAST_BUDGET 16    /* .. and for the search from the least time's own profile on the grid */
#define CLOSE_ENOUGH 2     /* samples over the lower bound at which the least time's profile on
                              the grid is the plan, without the searches (the issue's tolerance:
                              1 % + 2 over the grid optimum at 4th order, 4 over the continuous
                              time-optimal at 3rd; the lower bound is below both) .. */
#define CLOSE_ENOUGH_FROM 32 /* .. in plans of this lower bound and more where the start moves
                                toward the target (as a sample of a running plan to it does):
                                near the end of a running plan (9 to 20 samples left) its rest
                                is not always recognised (rest_of_running), and the searches
                                find it; any stop */
#define EASE_BUDGET 80     /* .. and for the lengths that ease x_L's steps (ease_the_steps) */
#define NW 7 /* amplitudes: peaks W_2 .. W_4 at 2..4, the fractional switch at SWITCH (the
                arcs': their last arc at SWITCH, the switch at 1; with their holds' levels
                rows of the fit (pf.level), the switch samples before the holds at 1 and
                LEVEL2; with a plateau (pf.plat), the switch sample at 1, the last arc at
                LEVEL2; in SHAPED, a level hold's switch sample at 1, with an x_{L-2} level
                the last of its top + 1 arcs at LEVEL2) */
#define FIT_ROWS 6 /* the fit's rows at most: 4 end conditions and 2 levels, or 3 and 3 */
#define SWITCH 5
#define LEVEL2 6
#define ARCS_SLACK 1.5 /* the arcs' guide may pass a bound by this factor and be searched */
#define MEMO 256           /* slots of the candidates a call remembers that do not hold */
#define SOLVES 8           /* slots of the continuous solves a call remembers (shaped_solve) */
#define BANG 2             /* P->arcs: the arcs at their bound, a switch sample after each */
#define SHAPED 3           /* P->arcs: as BANG, in the order and signs of P->seg, holds between */
#define MANY 4             /* P->arcs: as SHAPED, every arc's switch sample and every level free (many_fit) */
#define BACK_SLACK(t) (1.25 * (t) + 4) /* the deadline of a start beyond a bound (back_by) */
#define TURN_PAIRS 8       /* a transition's whole lengths the plateau turn tries (turn_from_plateau) */
#define RELAX_SAMPLES 256 /* a phase in which a derivative the start was beyond comes back is checked
                              sample by sample up to this long (check()) */

static double dmax(double a, double b) { return a > b ? a : b; }
static double dmin(double a, double b) { return a < b ? a : b; }
static double sgn(double a) { return a > 0 ? 1.0 : a < 0 ? -1.0 : 0.0; }

typedef struct pf {
    int L;          /* order */
    int top;        /* level of the top node: L (target) or L - 1 (stop) */
    double x0[4];   /* start, in samples */
    double B[5];    /* B[i]: bound of x_i, i = 1..L, in samples */
    double T;       /* the top node's target: position (move) or 0 (stop: x_1) */
    double unit;    /* the unit of length, v_max h [m] */
    double rounding; /* the rounding of a position (in units): a few ulp of the start's, target's */
    int outside[4]; /* x_i starts beyond B[i] */
    double least[4];   /* where x_i starts beyond B[i]: the least time back within it that the
                          bounds above allow (least_back; INF: not beyond, or not known) */
    double back_by[4]; /* .. and the sample by which it must be back (INF: none) */
    int *budget;    /* fitted candidates left to the searches of a call (they stop at 0) */
    int relax[4];   /* x_i is not held to B[i] in the phases before relax[i] (it starts beyond) */
    int free_end;   /* check() leaves the end state to the caller */
    double btol;    /* check() holds |x_i| to B_i (1 + btol) */
    int quick;      /* only whether a candidate holds is wanted (the descent): check() stops at
                       the first bound passed, its verdict's worst and excess left INF (the
                       memo keeps such a failure's excess as NaN: unknown) */
    int merged;     /* the merged template (below), not the nest */
    int switches;   /* the fit may take a fractional switch (add_switch) */
    int arcs;       /* the arcs template (below), not the nest: 1 an amplitude per arc, 2 (BANG)
                       the arcs at +-B_L and a switch sample after each, 3 (SHAPED) as BANG
                       in the signs and order of seg, with holds; 4 (MANY) as SHAPED with
                       every switch sample free and every level rows (many_fit) */
    double sigma;   /* in the arcs template but SHAPED, the first arc's sign (arc_sign) */
    int moving;     /* the start's velocity, acceleration or jerk is not 0 (in physical units: in
                       samples it may underflow to 0) */
    double lower;   /* a lower bound on the plan's samples (0: none): a start is not
                       searched once the best found so far reaches it */
    int smooth;     /* .. but for this template's where the best's snap steps by more than
                       1.5 d_max within 2 samples (sooner's jump): the merged template and the
                       best's own shape find plans of as many samples that step by less (the servo
                       error with snap feedforward follows the snap's steps: 1.6 times the
                       rest-to-rest peak on the reference axis where it steps from -d_max to
                       +d_max, 1.0 with the acceleration's turn in one transition) */
    int hold;       /* in it, x_{L-1} held at its bound after arc hold - 1 (0: no hold) */
    int hold2;      /* .. and again after arc hold2 - 1 (0: no second hold; else > hold) */
    int level;      /* in the arcs template with an amplitude per arc and two holds: x_{L-1} at
                       its bound through each hold is a row of the fit, a switch sample of free
                       amplitude before each hold its column (1, LEVEL2) */
    int plat;       /* in the arcs template with an amplitude per arc: top + 1 arcs, a plateau
                       of x_{L-2} at its bound after the second (x_{L-1} 0 and x_{L-2} +-B_{L-2}
                       at its start rows of the fit; a switch sample of free amplitude after the
                       first arc, column 1; the last arc's column LEVEL2); its length the count
                       after the arcs' */
    int nseg;       /* in SHAPED, its segments (count variables): seg[i] +-1 an arc at +-B_L and
                       its switch sample, +-2 the same with the switch sample at
                       +-fixed_switch B_L (not free), 0 a hold (x_L = 0); exactly top arcs of
                       +-1 (the fit's columns, arc_col), which its makers
                       (turn_at_the_bounds, cruise_at_the_bounds, near_the_stop,
                       shape_search_one) keep; top + 1 with an x_{L-2} level (slevel_x) */
    int seg[NVAR];
    double fixed_switch;
    signed char lvl[NVAR]; /* in MANY, per hold: +-k where it holds x_k at its level (+-B_k, x_{k+1}
                              .. x_{L-1} 0 at its start: rows of the fit, a switch sample after
                              the hold their column), 0 a free hold (none) */
    double many_jerk;      /* .. x_{L-1}'s level, of B_{L-1} (a profile under a lowered bound) */
    int slevel;     /* in SHAPED, 1 + the index of a hold whose x_{L-1} level (slevel_sign B_{L-1})
                       is a row of the fit, a switch sample of free amplitude after the hold
                       its column (1); 0: none */
    double slevel_sign;
    int slevel_x;   /* .. that level's state: L - 1, or L - 2 (x_{L-2} at slevel_sign B_{L-2} and
                       x_{L-1} 0 at the hold's start, two rows; the segments' top + 1 arcs all
                       free, the last's column LEVEL2) */
    int slevel2;    /* .. and 1 + the index of another hold whose x_{L-1} level (slevel2_sign
                       B_{L-1}) is a row too, a switch sample of free amplitude after it its
                       column: with slevel_x L - 1 a later hold (LEVEL2; two plateaus of the
                       acceleration at 3rd order), with L - 2 at top 3 any (column 4, which no
                       arc takes there; a plateau beside a cruise); 0: none */
    double slevel2_sign;
    struct memo *memo; /* the call's candidates that did not hold (NULL: none) */
} pf;

/* The call's candidates that did not hold, by a hash of their counts and of what else
 * their verdict depends on (template, top node, relaxations, the top node's target, whether
 * the end is checked; the start and the bounds are the call's): the searches come back to the
 * same counts often (a repair step's neighbours are the last step's; the starts meet). A hit
 * gives the verdict (worst and excess) without the fit; where the failure was found by a quick
 * check (pf.quick), only that it failed: a caller that wants its worst and excess fits it
 * again. A table of MEMO slots by the hash's
 * high bits, a candidate taking its slot from the one before (key 0: empty; a key is never
 * 0: its bit 0 is set). Only candidates that did not hold are remembered, so a hash collision could
 * only make a search miss a candidate, never pass one.
 * And the call's continuous solves of SHAPED segments (shaped_solve), by a hash of what they
 * depend on (the start, the bounds, the target, the segments and the guess), with their
 * lengths: a third of them come again (a shape searched with a hold's level row and without
 * solves the same lengths; the variants meet), and a solve that fails takes many iterations.
 * A collision could only give the grid search a wrong guide: every candidate is checked. */
typedef struct memo {
    uint64_t key[MEMO];
    double worst[MEMO], excess[MEMO];
    uint64_t solve_key[SOLVES];
    double solved[SOLVES][NVAR]; /* the lengths; solved[.][0] NaN where the solve failed */
    int next_solve;              /* the slot the next new solve takes (round robin) */
} memo;

/* first count variable of node l: node 1 has one, node l >= 2 has l */
static int off(int l) { return (l - 1) * l / 2; }

/* The merged template (4th order, to a target, no cruise at the velocity peak). The nest
 * holds the jerk at 0 where the acceleration crosses 0 at the velocity peak (R2 ends there,
 * R3 starts); a time-optimal profile keeps the jerk going. Here the acceleration goes to a
 * plateau W3 (node 2, as in the nest), holds it for c3, moves by D to a second plateau
 * W3 + D in one symmetric transition S2 (as R2, through 0 where the signs differ), holds it
 * for c3', and R2(W3 + D) takes it back to 0:
 *   r | c2 e | c3 | S2: s1 s2 s1 | c3' | R2: m1 m2 m1
 * Count variables r c2 e c3 s1 s2 c3' m1 m2; peaks W[2] (jerk), W[3] (W3), W[4] (D). */
#define MERGED_VARS 9

/* The arcs template: top arcs of x_L (L to a target, L - 1 for a stop), each a count of
 * samples and its own amplitude, the signs alternating. Where no bound but x_L's is reached
 * (short moves) the time-optimal profile is bang-bang with at most top - 1 switches
 * (an integrator chain's); the nest, which holds each level at 0 where the one below peaks,
 * takes up to twice as many. With an amplitude per arc the fit is square in all top end
 * conditions (x_{L-1}'s too: no structure sets it). Arc i's amplitude is W[2 + i], the last
 * arc's W[SWITCH] (with a plateau, the one before the last's; the last's W[LEVEL2]). Where the bang-bang profile would pass x_{L-1}'s bound (the jerk at 4th
 * order, the acceleration at 3rd), a hold (x_L = 0) keeps it there between two arcs: its
 * length is one more count variable (after the arcs'); a second hold, after a later arc, one
 * more (the last).
 * Its BANG form is the LP optima's shape: each arc's samples at +-B_L exactly, then one
 * switch sample whose value is free (the amplitude that column held), so that every switch
 * may fall between samples; the fit stays square.
 * With two holds, a level form too (pf.level): an amplitude per arc, and x_{L-1} at its bound
 * through each hold two rows more, a switch sample of free amplitude before each hold their
 * columns (1, LEVEL2). The amplitude form leaves the holds' levels to the end conditions, so
 * whole lengths rarely put them at the bound; the bang form puts the arcs at B_L, which may
 * pass another bound where the optimum's arcs are gentler. */
static int arc_col(const pf *P, int i) { return i < P->top - 1 ? 2 + i : i == P->top - 1 ? SWITCH : LEVEL2; }

/* arc i's sign: the first arc's (sigma), then alternating; with a plateau (at sigma's side),
 * from the arc after it again, -sigma first */
static double arc_sign(const pf *P, int i)
{
    if (P->plat && i >= P->plat) i -= P->plat - 1;
    return i % 2 ? -P->sigma : P->sigma;
}

/* the arcs template's arcs: top, or one more with a plateau */
static int n_arcs(const pf *P) { return P->top + (P->plat > 0); }

/* the fit's level rows: two with the holds' levels (pf.level) or a plateau (pf.plat); with a
 * SHAPED hold's level (pf.slevel), one at x_{L-1}, two at x_{L-2} (pf.slevel_x) */
static int level_rows(const pf *P)
{
    return P->level || P->plat ? 2
           : P->arcs == SHAPED && P->slevel ? 1 + (P->slevel_x == P->L - 2) + (P->slevel2 > 0) : 0;
}

static int nvars(const pf *P)
{
    return P->arcs >= SHAPED ? P->nseg
           : P->arcs       ? n_arcs(P) + (P->hold > 0) + (P->hold2 > 0) + (P->plat > 0)
           : P->merged     ? MERGED_VARS
                           : off(P->top) + P->top;
}

/* How many phases count variable k is the length of (a plan's length is the weighted sum of
 * its counts): a cruise or a ramp once; R_m's lengths 2^(m-1) .. 2, 1 times, in the merged
 * template S2's and R2's as R2's */
static int weight(const pf *P, int k)
{
    static const int merged[NVAR] = {1, 1, 1, 1, 2, 1, 1, 2, 1}; /* (MERGED_VARS of them) */
    static const int nest[NVAR] = {1, 1, 1, 1, 2, 1, 1, 4, 2, 1};
    return P->arcs ? 1 : P->merged ? merged[k] : nest[k];
}

/* the bound a peak is scaled by in the fit */
static double peak_scale(const pf *P, int l)
{
    return l == SWITCH || P->arcs ? P->B[P->L] : P->merged && l == 4 ? P->B[2] : P->B[P->L - l + 1];
}

/* The phases of a template: lengths n[] and x_L affine in the amplitudes, u = u0 + sum
 * uw[l] W_l (l = 1 .. NW - 1: the peaks, the arcs', the fractional switch's). The lengths may
 * be real (the guide) or whole (the plan). */
typedef struct phases {
    int n, L;
    int plateau;      /* in the merged template, c3's phase (the acceleration's first plateau) */
    int level_at[3];  /* with the holds' levels rows (pf.level), the holds' phases; with a
                         plateau (pf.plat) or a SHAPED level hold (pf.slevel), its phase
                         (both); a SHAPED second level's (pf.slevel2) after them */
    int rest[NPH];    /* x_rest .. x_{L-1} are 0 at the phase's start by the structure (0: none):
                         the state takes those zeros, not its rounded sums, which a long
                         cruise would multiply by its length squared */
    double len[NPH];
    double u0[NPH];
    double uw[NPH][NW];
} phases;

/* src into dst, its first src->n phases only, or its first where it has none (fill takes that
 * one as the empty phase of a plan at rest at the target); no phase after those is read:
 * every maker of phases clears them or writes whole rows (a whole copy is 2.4 kB) */
static void copy_phases(phases *dst, const phases *src)
{
    const size_t n = (size_t)(src->n > 0 ? src->n : 1);
    dst->n = src->n;
    dst->L = src->L;
    dst->plateau = src->plateau;
    memcpy(dst->level_at, src->level_at, sizeof dst->level_at);
    memcpy(dst->rest, src->rest, n * sizeof dst->rest[0]);
    memcpy(dst->len, src->len, n * sizeof dst->len[0]);
    memcpy(dst->u0, src->u0, n * sizeof dst->u0[0]);
    memcpy(dst->uw, src->uw, n * sizeof dst->uw[0]);
}

/* R_m's x_L pattern and its lengths, from its count variables v; its amplitude per unit
 * peak: R_m moves the first state of the m-chain by -W with x_L = k W pattern[i] */
static int r_phases(int m, const double *v, double *len, double *pat, double *k)
{
    if (m == 1) {
        len[0] = v[0];
        pat[0] = -1.0;
        *k = v[0] > 0 ? 1.0 / v[0] : 0.0;
        return 1;
    }
    if (m == 2) {
        const double q1 = v[0], q2 = v[0] + v[1];
        len[0] = v[0]; len[1] = v[1]; len[2] = v[0];
        pat[0] = -1.0; pat[1] = 0.0; pat[2] = 1.0;
        *k = q1 > 0 ? 1.0 / (q1 * q2) : 0.0;
        return 3;
    } else {
        static const double p3[7] = {-1, 0, 1, 0, 1, 0, -1};
        const double q1 = v[0], q2 = v[0] + v[1], q3 = 2 * v[0] + v[1] + v[2];
        int i;
        len[0] = v[0]; len[1] = v[1]; len[2] = v[0]; len[3] = v[2];
        len[4] = v[0]; len[5] = v[1]; len[6] = v[0];
        for (i = 0; i < 7; ++i) pat[i] = p3[i];
        *k = q1 > 0 ? 1.0 / (q1 * q2 * q3) : 0.0;
        return 7;
    }
}

static void expand_merged(const pf *P, const double *n, phases *ph);

/* The phases of nodes 1..top from counts n. Node 1's target is W_2, or T when top = 1. */
static void expand(const pf *P, const double *n, phases *ph)
{
    int l, i;
    if (P->merged) {
        expand_merged(P, n, ph);
        return;
    }
    if (P->arcs == SHAPED) {
        int arc = 0;
        memset(ph, 0, sizeof *ph);
        ph->L = P->L;
        for (i = 0; i < P->nseg; ++i) {
            const int sg = P->seg[i] > 0 ? 1 : P->seg[i] < 0 ? -1 : 0;
            if (P->slevel == i + 1) ph->level_at[0] = ph->level_at[1] = ph->n; /* the level at the hold's start */
            /* an x_{L-2} level: x_{L-1} is 0 at the hold's start by the structure (a row of the
             * fit, so to rounding; settled, it stays 0 through a hold of 1e7 samples and more,
             * where its rounding would carry x_{L-2} past its bound) */
            if (P->slevel == i + 1 && P->slevel_x == P->L - 2) ph->rest[ph->n] = P->L - 1;
            if (P->slevel2 == i + 1) ph->level_at[1 + (P->slevel_x == P->L - 2)] = ph->n;
            ph->len[ph->n] = n[i];
            ph->u0[ph->n] = sg * P->B[P->L];
            ph->n += 1;
            if (P->slevel == i + 1 || P->slevel2 == i + 1) { /* its free switch sample */
                ph->len[ph->n] = 1;
                ph->uw[ph->n][P->slevel == i + 1 ? 1 : P->slevel_x == P->L - 2 ? 4 : LEVEL2] = 1.0;
                ph->n += 1;
            }
            if (sg != 0) { /* the arc's switch sample: free, or fixed */
                ph->len[ph->n] = 1;
                if (P->seg[i] == sg) ph->uw[ph->n][arc_col(P, arc++)] = 1.0;
                else ph->u0[ph->n] = sg * P->fixed_switch * P->B[P->L];
                ph->n += 1;
            }
        }
        return;
    }
    if (P->arcs) {
        memset(ph, 0, sizeof *ph);
        ph->L = P->L;
        for (i = 0; i < n_arcs(P); ++i) {
            ph->len[ph->n] = n[i];
            if (P->arcs == BANG) {
                ph->u0[ph->n] = arc_sign(P, i) * P->B[P->L];
                ph->len[++ph->n] = 1; /* the switch sample */
            }
            ph->uw[ph->n][arc_col(P, i)] = 1.0;
            ph->n += 1;
            if (P->level && (P->hold == i + 1 || P->hold2 == i + 1)) { /* the level's switch sample */
                const int q = P->hold2 == i + 1;
                ph->len[ph->n] = 1;
                ph->uw[ph->n][q ? LEVEL2 : 1] = 1.0;
                ph->n += 1;
                ph->level_at[q] = ph->n;
            }
            if (P->plat && i == 0) { /* the plateau's switch sample */
                ph->len[ph->n] = 1;
                ph->uw[ph->n][1] = 1.0;
                ph->n += 1;
            }
            if (P->plat == i + 1) { /* the plateau: x_L = 0 (its count after the arcs') */
                ph->level_at[0] = ph->level_at[1] = ph->n;
                ph->len[ph->n++] = n[n_arcs(P)];
            }
            /* x_L = 0: x_{L-1} held (the holds' counts after the arcs') */
            if (P->hold == i + 1 || P->hold2 == i + 1) ph->len[ph->n++] = n[P->top + (P->hold2 == i + 1)];
        }
        return;
    }
    memset(ph, 0, sizeof *ph);
    ph->L = P->L;
    /* node 1: ramp of x_{L-1} from its start to its target */
    ph->len[0] = n[0];
    if (n[0] > 0) {
        ph->u0[0] = -P->x0[P->L - 1] / n[0];
        if (P->top == 1) ph->u0[0] += P->T / n[0];
        else ph->uw[0][2] = 1.0 / n[0];
    }
    ph->n = 1;
    for (l = 2; l <= P->top; ++l) {
        double len[7], pat[7], k;
        const int m = r_phases(l - 1, n + off(l) + 1, len, pat, &k);
        ph->len[ph->n] = n[off(l)]; /* cruise */
        ph->rest[ph->n] = P->L - l + 2 < P->L ? P->L - l + 2 : 0;
        ph->n += 1;
        for (i = 0; i < m; ++i) {
            ph->len[ph->n] = len[i];
            ph->uw[ph->n][l] = k * pat[i];
            ph->n += 1;
        }
    }
}

/* The merged template's phases (4th order): as the nest's nodes 1 and 2, then the two
 * plateaus and the transitions S2 (by D) and R2 (by -(W3 + D)) */
static void expand_merged(const pf *P, const double *n, phases *ph)
{
    double len[7], pat[7], k;
    int i, m, q = 0;
    memset(ph, 0, sizeof *ph);
    ph->L = P->L;
    ph->len[q] = n[0]; /* node 1: the jerk to W2 */
    if (n[0] > 0) {
        ph->u0[q] = -P->x0[3] / n[0];
        ph->uw[q][2] = 1.0 / n[0];
    }
    ph->len[++q] = n[1];                     /* c2: the jerk at W2 */
    ph->len[++q] = n[2];                     /* R1(W2) */
    if (n[2] > 0) ph->uw[q][2] = -1.0 / n[2];
    ph->len[++q] = n[3];                     /* c3: the acceleration at W3 */
    ph->rest[q] = 3;
    ph->plateau = q;
    m = r_phases(2, n + 4, len, pat, &k);    /* S2: the acceleration by D */
    for (i = 0; i < m; ++i) {
        ph->len[++q] = len[i];
        ph->uw[q][4] = -k * pat[i];
    }
    ph->len[++q] = n[6];                     /* c3': at W3 + D */
    ph->rest[q] = 3;
    m = r_phases(2, n + 7, len, pat, &k);    /* R2(W3 + D) */
    for (i = 0; i < m; ++i) {
        ph->len[++q] = len[i];
        ph->uw[q][3] = k * pat[i];
        ph->uw[q][4] = k * pat[i];
    }
    ph->n = q + 1;
}

/* x_L over phase p for the peaks W (W[2..top]) */
static double phase_u(const phases *ph, int p, const double *W)
{
    double u = ph->u0[p];
    int l;
    for (l = 1; l < NW; ++l) u += ph->uw[p][l] * W[l];
    return u;
}

/* The phases' x_L for the peaks W into their constants (u0; no peak columns left) */
static void bake(phases *ph, const double *W)
{
    int p;
    for (p = 0; p < ph->n; ++p) {
        ph->u0[p] = phase_u(ph, p, W);
        memset(ph->uw[p], 0, sizeof ph->uw[p]);
    }
}

/* Whether the structure's zeros at phase p's start (phases.rest) are the sums' rounding: each
 * x_i it sets to 0 within 1e-6 of the smaller of its bound and what x_{i+1}'s changes it by
 * in a sample (B in samples; sc: their physical units, NULL in samples). Else the profile
 * does not hold: a step of x_i the bounds forbid, which a check at the samples cannot see
 * (4.7e-12 of it at most over 8000 random plans; 1e4 samples' worth in one from the fuzz
 * target, at bounds 1e-16 apart). */
static int zeros_hold(const pf *P, const double *x, const phases *ph, int p, const double *sc)
{
    int i;
    if (ph->rest[p] > 0)
        for (i = ph->rest[p]; i < P->L; ++i)
            if (!(fabs(x[i]) <= 1e-6 * dmin(P->B[i], P->B[i + 1]) * (sc != NULL ? sc[i] : 1))) return 0;
    return 1;
}

/* The structure's zeros at the start of phase p (ph->rest) set. */
static void settle(int L, double *x, const phases *ph, int p)
{
    int i;
    if (ph->rest[p] > 0)
        for (i = ph->rest[p]; i < L; ++i) x[i] = 0;
}

/* How run() takes a profile: as its sums give it (the fit's affine model), or with the
 * structure's zeros (the plan). */
enum { AFFINE, SETTLED };

/* The state x (in place) through phases [from, to) of ph. */
static void run(int L, double *x, const phases *ph, int from, int to, const double *W, int how)
{
    int p;
    for (p = from; p < to; ++p) {
        if (how == SETTLED) settle(L, x, ph, p);
        if (ph->len[p] > 0) sf__advance(L, x, phase_u(ph, p, W), ph->len[p]);
    }
}

/* The fit's linear model in one run over the phases: the end state e0 for peaks W from the
 * start (AFFINE), and col[l], the end state's response from rest to W_l = peak_scale(l), for
 * each free l (from where W_l first acts; rest before). Returns how many are free, their
 * indices in cols. */
static int responses(const pf *P, const phases *ph, const double *W, const int *is_free, double *e0,
                     double col[NW][4], int *cols, const int *lvx, double *lv0, double lvcol[3][NW])
{
    double scale[NW];
    int started[NW], nc = 0, p, i, l;
    const int leveled = level_rows(P); /* the level rows' snapshots to take */
    for (i = 0; i < P->L; ++i) e0[i] = P->x0[i];
    for (l = 1; l < NW; ++l) {
        started[l] = 0;
        if (!is_free[l]) continue;
        scale[l] = peak_scale(P, l);
        for (i = 0; i < 4; ++i) col[l][i] = 0;
        cols[nc++] = l;
    }
    for (p = 0; p < ph->n; ++p) {
        double c[5];
        int q;
        for (q = 0; q < leveled; ++q)
            if (p == ph->level_at[q]) { /* x_lvx[q] at a hold or plateau with its level a row */
                lv0[q] = e0[lvx[q]];
                for (i = 0; i < nc; ++i) lvcol[q][cols[i]] = started[cols[i]] ? col[cols[i]][lvx[q]] : 0.0;
            }
        if (!(ph->len[p] > 0)) continue;
        sf__steps(ph->len[p], c);
        sf__advance_by(P->L, e0, phase_u(ph, p, W), c);
        for (i = 0; i < nc; ++i) {
            l = cols[i];
            started[l] = started[l] || ph->uw[p][l] != 0;
            if (started[l]) sf__advance_by(P->L, col[l], ph->uw[p][l] * scale[l], c);
        }
    }
    return nc;
}

/* The end state for peaks W from the start (how: AFFINE or SETTLED). */
static void end_state(const pf *P, const phases *ph, const double *W, double *x, int how)
{
    int i;
    for (i = 0; i < P->L; ++i) x[i] = P->x0[i];
    run(P->L, x, ph, 0, ph->n, W, how);
}

/* The LU's matrices are row-major with `ld` entries a row (M and mult alike): M(r, c) is
 * M[r * ld + c]. The callers' sizes differ (the fit's 6 rows, MANY's 16, the LM's 10). */
#define AT(A, r, c) (A)[(r) * ld + (c)]

/* LU with partial pivoting of the first nc columns of M (rows >= nc; a column past them, a
 * right-hand side, is left as it is): row swaps into perm, multipliers into mult, the upper
 * triangle in M; 0 when a pivot is not above tiny */
static int lu_factor(double *M, int ld, int rows, int nc, int *perm, double *mult, double tiny)
{
    int i, j, r;
    for (j = 0; j < nc; ++j) {
        int piv = j;
        for (r = j + 1; r < rows; ++r)
            if (fabs(AT(M, r, j)) > fabs(AT(M, piv, j))) piv = r;
        if (!(fabs(AT(M, piv, j)) > tiny)) return 0;
        perm[j] = piv;
        for (i = 0; i < nc; ++i) {
            const double t = AT(M, j, i);
            AT(M, j, i) = AT(M, piv, i);
            AT(M, piv, i) = t;
        }
        for (r = j + 1; r < rows; ++r) {
            AT(mult, r, j) = AT(M, r, j) / AT(M, j, j);
            for (i = j; i < nc; ++i) AT(M, r, i) -= AT(mult, r, j) * AT(M, j, i);
        }
    }
    return 1;
}

/* rhs through the LU factors of fit (row swaps perm, multipliers mult, upper triangle in M),
 * swaps and eliminations in the order the factorisation made them (so the multipliers stay
 * where they were computed): the first nc entries become the solution, the rest the
 * residuals of the other rows */
static void lu_apply(const double *M, int ld, const int *perm, const double *mult, int rows, int nc, double *rhs)
{
    int j, r, i;
    for (j = 0; j < nc; ++j) {
        const double t = rhs[j];
        rhs[j] = rhs[perm[j]];
        rhs[perm[j]] = t;
        for (r = j + 1; r < rows; ++r) rhs[r] -= AT(mult, r, j) * rhs[j];
    }
    for (j = nc - 1; j >= 0; --j) {
        double s = rhs[j];
        for (i = j + 1; i < nc; ++i) s -= AT(M, j, i) * rhs[i];
        rhs[j] = s / AT(M, j, j);
    }
}
#undef AT

/* The fractional switch. Where a peak is fixed (its node empty: the start at that level's
 * plateau, or the top node's peak 0 for a stop that lands on the target) the fit is one free
 * amplitude short of the end conditions, and whole-sample phases rarely meet them. The
 * fewest-sample profiles (the LP's) take up the fraction at a switch: the sample where the
 * input changes has a value in between. Here: the last sample of the last nonempty phase
 * but one gets +z, the first of the last gets -z (a doublet: the top derivative is as
 * before after it, the ones below shift; as a switch that comes a fraction of a sample
 * earlier or later). Its z is the free amplitude W[col]. Only after the last point where
 * the structure sets states to 0 (ph->rest) that a later phase runs from: those zeros must
 * hold. Or, at >= 0, at the switch after phase `at` (nonempty), where no structure's zero
 * comes before the doublet has passed (the later ones then hold: only the states below the
 * top derivative's shift). 0 (ph unchanged) where there is no such place. */
static int add_switch(phases *ph, int col, int relax_end, int at)
{
    int i, p = -1, q = -1, settle_at = 0, pending = -1;
    phases out;
    for (i = 0; i < ph->n && at < 0; ++i) {
        if (ph->rest[i] > 0) pending = i;
        if (ph->len[i] > 0) {
            if (pending >= 0) settle_at = pending;
            p = q;
            q = i;
        }
    }
    if (at >= 0) {
        if (!(at < ph->n && ph->len[at] > 0)) return 0;
        p = settle_at = at;
        for (i = at + 1; i < ph->n && q < 0; ++i) {
            if (ph->rest[i] > 0) return 0;
            if (ph->len[i] > 0) q = i;
        }
        if (q < 0) return 0;
    }
    /* not before the phases a start beyond a bound is relaxed in (check() counts them by
     * index, which the split would shift) */
    if (p < settle_at || p < relax_end || p < 0 || ph->n + 2 > NPH) return 0;
    out.L = ph->L;
    out.plateau = ph->plateau;
    memcpy(out.level_at, ph->level_at, sizeof out.level_at);
    out.n = 0;
    for (i = 0; i < ph->n; ++i) {
        const int k = out.n;
        out.len[k] = ph->len[i];
        out.rest[k] = ph->rest[i];
        out.u0[k] = ph->u0[i];
        memcpy(out.uw[k], ph->uw[i], sizeof out.uw[k]);
        out.n += 1;
        if (i == p || i == q) {
            /* the phase's last sample (p) or first (q) apart, with the doublet's part */
            const int one = i == p ? (ph->len[i] > 1 ? k + 1 : k) : k;
            if (ph->len[i] > 1) {
                out.len[k + 1] = i == p ? 1 : ph->len[i] - 1;
                out.len[k] = i == p ? ph->len[i] - 1 : 1;
                out.rest[k + 1] = 0;
                out.u0[k + 1] = ph->u0[i];
                memcpy(out.uw[k + 1], ph->uw[i], sizeof out.uw[k + 1]);
                out.n += 1;
            }
            out.uw[one][col] = i == p ? 1.0 : -1.0;
        }
    }
    copy_phases(ph, &out);
    return 1;
}

/* the first phase every derivative is held to its bound in (relax) */
static int relax_end(const pf *P)
{
    int i, e = 0;
    for (i = 1; i < 4; ++i) e = P->relax[i] > e ? P->relax[i] : e;
    return e;
}

/* The MANY template (least_on_the_grid: the least time's profile where it has more arcs than
 * SHAPED holds, or where SHAPED's roundings miss the lower bound). Its segments as SHAPED's,
 * arcs at +-B_L with a switch sample after each and holds between, but every arc's switch
 * sample free and every hold at a level (pf.lvl) a set of rows: x_k at its level, x_{k+1} ..
 * x_{L-1} 0 at the hold's start, with a switch sample after the hold. A hold the start itself
 * is on (before any phase) keeps its switch sample but has no rows: nothing acts before it.
 * Together with the end's rows the fit is square where every hold of the profile is at a
 * bound, as a time-optimal one's are; elsewhere (more columns than rows, or fewer) there is
 * none. At most NPH phases: a long move's 8 arcs and 7 plateaus take 30 (SF_PLAN_MAX_PHASES
 * is 32). The peaks W stay 0: the switch samples' values are the phases' constants. */

/* MANY's rows at the state x (the level holds' at their starts, the end's at the end): the
 * misses of row r (its state index xi[r], its value want[r]) over its scale sc[r] into F */
static void many_misses(int rows, const int *xi, const int *at, const double *want, const double *sc,
                        double states[NVAR + 1][4], double *F)
{
    int r;
    for (r = 0; r < rows; ++r) F[r] = (want[r] - states[at[r]][xi[r]]) / sc[r];
}

/* the state at the start of each of MANY's level holds (obs[0 .. nobs - 1]: their phases)
 * and at the end (states[nobs]), from the start through ph (how: AFFINE or SETTLED) */
static void many_states(const pf *P, const phases *ph, const int *obs, int nobs, int how,
                        double states[NVAR + 1][4])
{
    const double W[NW] = {0, 0, 0, 0, 0, 0, 0};
    double x[4];
    int i, o, from = 0;
    for (i = 0; i < P->L; ++i) x[i] = P->x0[i];
    for (o = 0; o <= nobs; ++o) {
        const int to = o < nobs ? obs[o] : ph->n;
        run(P->L, x, ph, from, to, W, how); /* (to the hold's start, before its zeros) */
        for (i = 0; i < 4; ++i) states[o][i] = i < P->L ? x[i] : 0;
        from = to;
    }
}

static int many_fit(const pf *P, const double *n, phases *ph, double *W)
{
    const int L = P->L;
    double M[NVAR][NVAR + 1], mult[NVAR][NVAR + 1], want[NVAR], sc[NVAR], F[NVAR], t_at[NPH + 1];
    double states[NVAR + 1][4], best[NVAR], least;
    int sw[NVAR], obs[NVAR] = {0}, xi[NVAR], at[NVAR], perm[NVAR], nsw = 0, nobs = 0, rows = 0, i, j, k, p, r;
    memset(ph, 0, sizeof *ph);
    ph->L = L;
    for (i = 0; i < NW; ++i) W[i] = 0;
    /* the phases, the switch samples' constants 0 (the unknowns), and the level rows */
    for (i = 0; i < P->nseg; ++i) {
        const int sg = P->seg[i], lk = P->lvl[i] < 0 ? -P->lvl[i] : P->lvl[i];
        if (sg == 0 && lk > 0 && ph->n > 0) {
            if (nobs >= NVAR || rows + (L - lk) > NVAR - L) return 0;
            obs[nobs] = ph->n;
            for (k = lk; k < L; ++k) { /* x_k at its level, those above it 0 */
                xi[rows] = k;
                at[rows] = nobs;
                want[rows] = k == lk ? (P->lvl[i] > 0 ? 1.0 : -1.0) * P->B[k] * (k == L - 1 ? P->many_jerk : 1.0) : 0.0;
                sc[rows] = P->B[k];
                rows += 1;
            }
            nobs += 1;
        }
        if (n[i] > 0) {
            if (ph->n >= NPH) return 0;
            ph->len[ph->n] = n[i];
            ph->u0[ph->n] = sg * P->B[L];
            /* a level below x_{L-1}: the ones above it 0 at its start by the structure (rows
             * of the fit, so to rounding; settled, they stay 0 through a long hold) */
            if (sg == 0 && lk > 0 && lk < L - 1 && ph->n > 0) ph->rest[ph->n] = lk + 1;
            ph->n += 1;
        }
        if (sg != 0 || lk > 0) {
            if (ph->n >= NPH || nsw >= NVAR) return 0;
            ph->len[ph->n] = 1;
            sw[nsw++] = ph->n;
            ph->n += 1;
        }
    }
    for (k = L - P->top; k < L; ++k) { /* the end: x_{L-top} at T (the position, or a stop's x_1 at 0), those above 0 */
        xi[rows] = k;
        at[rows] = nobs;
        want[rows] = k == L - P->top ? P->T : 0.0;
        sc[rows] = k == 0 ? dmax(fabs(P->T - P->x0[0]), P->rounding / 1e-11) : P->B[k];
        if (!(sc[rows] > 0)) sc[rows] = 1.0;
        rows += 1;
    }
    if (rows != nsw) return 0;
    /* the linear model: the states with the unknowns 0, and each unknown's response (a sample
     * of B_L from rest, then the chain's drift to each row's instant) */
    t_at[0] = 0;
    for (p = 0; p < ph->n; ++p) t_at[p + 1] = t_at[p] + ph->len[p];
    many_states(P, ph, obs, nobs, AFFINE, states);
    many_misses(rows, xi, at, want, sc, states, F);
    for (j = 0; j < nsw; ++j) {
        double y0[4] = {0, 0, 0, 0};
        sf__advance(L, y0, P->B[L], 1.0);
        for (r = 0; r < rows; ++r) {
            const double when = at[r] < nobs ? t_at[obs[at[r]]] : t_at[ph->n], dt = when - t_at[sw[j] + 1];
            double y[4];
            for (i = 0; i < 4; ++i) y[i] = y0[i];
            if (dt < 0) {
                M[r][j] = 0;
                continue;
            }
            if (dt > 0) sf__advance(L, y, 0.0, dt);
            M[r][j] = y[xi[r]] / sc[r];
        }
    }
    if (!lu_factor(&M[0][0], NVAR + 1, rows, nsw, perm, &mult[0][0], 1e-13)) return 0;
    lu_apply(&M[0][0], NVAR + 1, perm, &mult[0][0], rows, nsw, F);
    for (j = 0; j < nsw; ++j) ph->u0[sw[j]] = F[j] * P->B[L];
    /* up to three steps of refinement on the exact states (the long holds make the system
     * ill-conditioned, as the other templates' cruise), the least miss of them kept: at the
     * solve's rounding a step can raise it (the structure's zeros at a level, which the linear
     * model does not have: 4.7e-14, then 2.2e-13 and 1.4e-12 of v_max at the end after a cruise
     * of 1297 samples, past the plan's tolerance of 1e-12) */
    for (k = 0, least = INF; k < 4; ++k) {
        double miss = 0;
        many_states(P, ph, obs, nobs, SETTLED, states);
        many_misses(rows, xi, at, want, sc, states, F);
        for (r = 0; r < rows && !isnan(miss); ++r) miss = isnan(F[r]) ? F[r] : dmax(miss, fabs(F[r])); /* (NaN: not kept) */
        if (miss < least) {
            least = miss;
            for (j = 0; j < nsw; ++j) best[j] = ph->u0[sw[j]];
        }
        if (!(miss > 1e-15) || k == 3) break;
        lu_apply(&M[0][0], NVAR + 1, perm, &mult[0][0], rows, nsw, F);
        for (j = 0; j < nsw; ++j) ph->u0[sw[j]] += F[j] * P->B[L];
    }
    for (j = 0; j < nsw && least < INF; ++j) ph->u0[sw[j]] = best[j];
    for (j = 0; j < nsw; ++j)
        if (!isfinite(ph->u0[sw[j]])) return 0;
    return 1;
}

/* The peaks that end at the target, for whole counts n: 0 when the system has no solution
 * (a fixed peak's equation not met, a singular system); MANY's: many_fit. */
static int fit(const pf *P, const double *n, phases *ph, double *W)
{
    /* rows: x_{L-top} .. x_{L-2} (x_{L-1} ends at 0 by the structure), in the arcs template
     * .. x_{L-1}, and with the holds' levels (pf.level) x_{L-1} at each hold's start; with a
     * plateau or a SHAPED hold at x_{L-2}'s level, x_{L-1} (0) and x_{L-2} at its start; with a
     * SHAPED hold at x_{L-1}'s level, x_{L-1} at its start */
    const int L = P->L, top = P->top,
              rows = (P->arcs ? top : top - 1) + level_rows(P);
    double level[3] = {0, 0, 0}, lv0[3] = {0, 0, 0}, lvcol[3][NW];
    int lvx[3] = {L - 1, L - 1, L - 1}; /* the level rows' states: x_{L-1} at the holds, or at
                                           the plateau (or a SHAPED hold at x_{L-2}'s level)
                                           x_{L-1} (0) and x_{L-2}; a SHAPED second level's
                                           x_{L-1} after them */
    double M[FIT_ROWS][NW], e0[4], col[NW][4], scale[FIT_ROWS], rhs[FIT_ROWS], mult[FIT_ROWS][NW]; /* (nc < NW) */
    /* is_free[l]: W[l] is a free amplitude (the peaks W_2 .. W_top, or the arcs', and the
     * fractional switch's where it is taken, or the holds' switch samples) */
    int is_free[NW] = {0, 0, 0, 0, 0, 0, 0}, cols[NW], perm[FIT_ROWS] = {0, 0, 0, 0, 0, 0}, nc = 0, nfree = 0, i, j, k, l, r;
    int from_plateau;
    const int sw = P->arcs ? 1 : SWITCH; /* the fractional switch's column */
    /* the level forms as their makers lay them (the arcs with an amplitude per arc; the
     * levels with two holds, the plateau after the second arc without holds) */
    if (P->arcs == MANY) return many_fit(P, n, ph, W);
    if ((P->level && !(P->arcs == 1 && P->hold && P->hold2 && !P->plat)) ||
        (P->plat && !(P->arcs == 1 && P->plat == 2 && !P->hold && !P->level && P->top == P->L)))
        return 0;
    expand(P, n, ph);
    for (l = 0; l < NW; ++l) W[l] = 0;
    if (top == 1) return 1;
    /* fixed peaks: empty R (W = 0), or no ramp at node 1 (W_2 = the start's x_{L-1}); in the
     * merged template W3 without R2 has no effect, D without S2 is 0; an empty arc's 0 */
    for (l = 2; l <= top && !P->arcs; ++l) {
        const double *v = n + (P->merged ? (l == 2 ? 2 : l == 3 ? 7 : 4) : off(l) + 1);
        is_free[l] = v[0] > 0;
    }
    for (i = 0; i < n_arcs(P) && P->arcs; ++i) is_free[arc_col(P, i)] = P->arcs >= BANG || n[i] > 0;
    if (P->level) {
        is_free[1] = is_free[LEVEL2] = 1;
        level[0] = arc_sign(P, P->hold - 1) * P->B[L - 1];
        level[1] = arc_sign(P, P->hold2 - 1) * P->B[L - 1];
    }
    if (P->plat) {
        is_free[1] = 1;
        lvx[1] = L - 2;
        level[1] = P->sigma * P->B[L - 2];
    }
    if (P->arcs == SHAPED && P->slevel && P->slevel_x == L - 2) { /* x_{L-1} 0, x_{L-2} at its bound */
        is_free[1] = is_free[LEVEL2] = 1;
        lvx[1] = L - 2;
        level[1] = P->slevel_sign * P->B[L - 2];
        if (P->slevel2) { /* and a hold at x_{L-1}'s bound (top 3: column 4 is no arc's) */
            if (P->top > 3) return 0;
            is_free[4] = 1;
            level[2] = P->slevel2_sign * P->B[L - 1];
        }
    } else if (P->arcs == SHAPED && P->slevel) {
        is_free[1] = 1;
        level[0] = P->slevel_sign * P->B[L - 1];
        if (P->slevel2) {
            is_free[LEVEL2] = 1;
            level[1] = P->slevel2_sign * P->B[L - 1];
        }
    }
    if (!P->arcs && !(n[0] > 0)) {
        if (!is_free[2] && P->x0[L - 1] != 0) return 0;
        is_free[2] = 0;
        W[2] = P->x0[L - 1];
    }
    /* one free amplitude short: the fractional switch, where there is one; in the merged
     * template from the start's plateau (node 2 empty), at the plateau's end, where the
     * LP's optima have it (the last switch, in R2, acts there almost as W3 does) */
    for (l = 0; l < NW; ++l) nfree += is_free[l];
    from_plateau = P->merged && n[0] == 0 && n[1] == 0 && n[2] == 0 && n[3] > 0;
    if (P->switches && !P->level && !P->plat && nfree == rows - 1 && add_switch(ph, sw, relax_end(P), from_plateau ? ph->plateau : -1))
        is_free[sw] = 1;
    /* the end state's constant part and its response to each free peak */
    nc = responses(P, ph, W, is_free, e0, col, cols, lvx, lv0, lvcol);
    /* rows: x_{L-top} .. x_{L-2} at the end = (T, 0, ..), each scaled to its largest entry */
    for (r = 0; r < rows; ++r) {
        const int xi = L - top + r;
        double big = xi == 0 ? dmax(fabs(P->T - P->x0[0]), P->rounding / 1e-11) : 0.0;
        if (r >= top) { /* a level row, x_lvx at a hold or the plateau (the end's rows are top) */
            for (j = 0; j < nc; ++j) M[r][j] = lvcol[r - top][cols[j]];
            M[r][nc] = level[r - top] - lv0[r - top];
            scale[r] = P->B[lvx[r - top]];
            for (j = 0; j <= nc; ++j) M[r][j] /= scale[r];
            continue;
        }
        for (j = 0; j < nc; ++j) {
            M[r][j] = col[cols[j]][xi];
            big = dmax(big, fabs(M[r][j]));
        }
        M[r][nc] = (r == 0 ? P->T : 0.0) - e0[xi];
        /* a derivative's row in units of its bound (rounding noise stays noise); the
         * position's in units of its largest entry or the move (not of its miss: with every
         * peak fixed, that would make any miss a whole one), or so that the positions'
         * rounding passes the residual check */
        if (xi > 0) big = P->B[xi];
        scale[r] = big > 0 ? big : 1.0;
        for (j = 0; j <= nc; ++j) M[r][j] /= scale[r];
    }
    /* LU with partial pivoting on the free columns (the multipliers kept for the refinement) */
    for (r = 0; r < rows; ++r) rhs[r] = M[r][nc];
    if (!lu_factor(&M[0][0], NW, rows, nc, perm, &mult[0][0], 1e-13)) return 0;
    lu_apply(&M[0][0], NW, perm, &mult[0][0], rows, nc, rhs);
    /* rows past the free columns: their equations must hold already */
    for (r = nc; r < rows; ++r)
        if (!(fabs(rhs[r]) <= 1e-11)) return 0;
    for (j = 0; j < nc; ++j) W[cols[j]] = rhs[j] * peak_scale(P, cols[j]);
    /* the cruise makes the system ill-conditioned (the position's row grows with its length):
     * two steps of refinement on the exact end state bring the peaks to rounding */
    for (k = 0; k < 2; ++k) {
        double x[4], miss = 0;
        end_state(P, ph, W, x, SETTLED);
        for (r = 0; r < rows; ++r) {
            const int xi = L - top + r;
            if (r >= top) { /* a level row: x_lvx at the hold's or plateau's start */
                double y[4];
                for (i = 0; i < L; ++i) y[i] = P->x0[i];
                run(L, y, ph, 0, ph->level_at[r - top], W, SETTLED);
                rhs[r] = (level[r - top] - y[lvx[r - top]]) / scale[r];
            } else
                rhs[r] = ((r == 0 ? P->T : 0.0) - x[xi]) / scale[r];
            miss = dmax(miss, fabs(rhs[r]));
        }
        if (!(miss > 1e-15)) break; /* at rounding already (and a NaN stays for the check) */
        lu_apply(&M[0][0], NW, perm, &mult[0][0], rows, nc, rhs);
        for (j = 0; j < nc; ++j) W[cols[j]] += rhs[j] * peak_scale(P, cols[j]);
    }
    for (l = 1; l < NW; ++l)
        if (!isfinite(W[l])) return 0;
    return 1;
}

/* The peaks of a fitted profile, and whether it keeps every bound at every sample and
 * between them: `worst` is the largest |x_i| / B_i over the held quantities (INF for a
 * profile that is not finite or misses its end), ok when it is within the tolerance;
 * `excess` sums how far each phase's values pass their bounds (the repair's measure: it
 * falls with every bound a move mends, where the largest may not). A
 * derivative that starts beyond its bound is not held to it while the node that brings it
 * back runs (phases before relax[i]); it must be within it where that node ends. */
typedef struct verdict {
    int ok;
    double total;
    double worst;
    double excess;
    double excursion; /* the largest distance of the position from the start */
    double outside;   /* how long and how far a derivative the start was beyond stays beyond:
                         the sum over phases of its length times |x_i| / B_i - 1 at its start,
                         while not back (0 for a start within its bounds) */
    double back_at[4]; /* where x_i started beyond its bound: the phase end it was back at */
    double jump;       /* x_L's largest change within 2 samples (between phases, to the rest
                          after), of B_L */
    double peak[5];
} verdict;

/* a holds and comes sooner than b: fewer samples, or as many and back within the bounds
 * sooner (a start beyond a bound is to be brought back as fast as the others allow), or as
 * many and as soon with x_L stepping by less. The last: where two velocity changes meet
 * without a cruise, the nest's x_L steps from -B_L to +B_L at once, and a servo loop with
 * snap feedforward sees that step (its error is driven by the snap's steps): on the reference
 * axis 1.6x the peak of a move whose steps are B_L; the merged template's plan of as many
 * samples steps by B_L. */
static int sooner(const verdict *a, const verdict *b)
{
    /* (a step of x_L over less than 2 samples counts as a step: with one sample of cruise
     * between, 1.6x too; two samples, 1.38x; and only a quarter of B_L less counts, so that
     * rounding-sized differences keep the first found) */
    if (a->total != b->total) return a->total < b->total;
    if (a->outside != b->outside) return a->outside < b->outside;
    return a->jump < b->jump - 0.25;
}

/* v is at the call's lower bound: no plan is shorter, so the searches stop; at 4th order in a
 * template that looks for smoother plans (pf.smooth) only where its snap steps by 1.5 d_max at
 * most */
static int at_lower(const pf *P, const verdict *v)
{
    return v->total <= P->lower && !(P->smooth && P->L == 4 && v->jump > 1.5);
}

static int within(double v, double b, double tol) { return fabs(v) <= b * (1.0 + tol); }

/* x_i's extreme value e inside a phase: into the peaks; into the worst ratio and the
 * excess (w[0], w[1]) when held */
static void extreme(double *peak, double *w, int held, double e, double b)
{
    *peak = dmax(*peak, fabs(e));
    if (!held) return;
    w[0] = dmax(w[0], fabs(e) / b);
    w[1] += dmax(0.0, fabs(e) / b - 1.0);
}

/* The first instant in (0, t] at which x_i, beyond its bound b at the start of a phase of
 * x_L = u from state x, is back within it (x_i linear or quadratic over the phase: i = L-1,
 * L-2); 0 where it is within at the start, INF where it stays beyond */
static double entry_time(int L, const double *x, double u, int i, double t, double b)
{
    const double s = x[i] > 0 ? 1.0 : -1.0, c0 = x[i] - s * b;
    double c1 = u, c2 = 0, r = INF;
    if (fabs(x[i]) <= b) return 0;
    if (i == L - 2) {
        c1 = x[L - 1];
        c2 = u / 2;
    }
    if (c2 == 0) {
        if (c1 != 0 && -c0 / c1 > 0) r = -c0 / c1;
    } else {
        const double disc = c1 * c1 - 4 * c2 * c0;
        if (disc >= 0) { /* both roots, cancellation-safe; the least positive */
            const double q = -(c1 + (c1 >= 0 ? sqrt(disc) : -sqrt(disc))) / 2, r1 = q / c2, r2 = q != 0 ? c0 / q : INF;
            if (r1 > 0) r = r1;
            if (r2 > 0 && r2 < r) r = r2;
        }
    }
    return r <= t ? r : INF;
}

/* Whether the velocity at 4th order (v, a, j at a phase's start, snap s), monotone over
 * [ta, tb] and 0 in it, crosses 0 there where a sample just before would hold it to its bound
 * (fuzz_plan.c's invariant): after `above` (the derivatives above it the start was beyond are
 * within theirs) and with the jerk not driving it outward (j a >= 0 at the crossing: just
 * before it v has the sign of -a). The crossing by bisection (60 steps at most). */
static int reachable_crossing(double v, double a, double j, double s, double ta, double tb, double above)
{
    const double va = v + ta * (a + ta * (j / 2 + ta * s / 6));
    double lo = ta, hi = tb, tc;
    int k;
    for (k = 0; k < 60 && hi - lo > 1e-12 * (1 + hi); ++k) {
        const double m = (lo + hi) / 2, vm = v + m * (a + m * (j / 2 + m * s / 6));
        if (vm * va > 0) lo = m;
        else hi = m;
    }
    tc = (lo + hi) / 2;
    return tc > above && (j + s * tc) * (a + tc * (j + tc * s / 2)) >= 0;
}

/* Whether the derivatives above x_i (in state x) are back (back[]: those the start was beyond
 * that came within) and none drives x_i outward: a derivative the start was beyond is back
 * once it is within its bound and this holds (check(), relaxed_samples) */
static int above_lets_back(int L, const double *x, const int *back, int i)
{
    int j, ok = 1;
    for (j = i + 1; j < L && ok; ++j) ok = back[j] && x[j] * x[i] <= 0;
    return ok;
}

/* check()'s samples of a phase (x_L = u for t samples from state x, at `total` samples into
 * the plan) in which a derivative the start was beyond may come back: each such derivative
 * back (back, back_at) at the first sample at which it is within its bound, those above it
 * the start was beyond are back, and none above drives it outward; every derivative back at
 * a sample into the peaks and the worst ratio there. 0 where a value is not finite. */
static int relaxed_samples(const pf *P, const double *x, double u, double t, double total, int *back,
                           double *back_at, double *peak, double *w)
{
    const int L = P->L, n = (int)t;
    double xs[4], c[5];
    int k, i;
    /* a sample at a time (the state's rounding over 256 samples is some 1e-14 of it, the bounds'
     * tolerance 1e-9): a third fewer instructions than from the phase's start each time, which
     * kept a start 2x beyond v_max under bounds of 1e-5 inside the fuzz target's CPU limit */
    sf__steps(1.0, c);
    for (i = 0; i < 4; ++i) xs[i] = x[i]; /* (all four: check() sets them) */
    for (k = 1; k <= n; ++k) {
        sf__advance_by(L, xs, u, c);
        for (i = L - 1; i >= 1; --i) {
            if (!back[i] && within(xs[i], P->B[i], P->btol) && xs[i] != 0 && above_lets_back(L, xs, back, i)) {
                back[i] = 1;
                back_at[i] = total + k;
            }
        }
        for (i = 1; i < L; ++i) {
            if (!isfinite(xs[i])) return 0;
            if (back[i]) extreme(&peak[i], w, 1, xs[i], P->B[i]);
        }
    }
    return 1;
}

static void check(const pf *P, const phases *ph, const double *W, verdict *out)
{
    const int L = P->L;
    double x[4], peak[5] = {0, 0, 0, 0, 0}, total = 0, w[2] = {0, 0}, excursion = fabs(P->T - P->x0[0]);
    double outside = 0;
    int p, i, back[4] = {1, 1, 1, 1}, due[4] = {0, 0, 0, 0};
    double back_at[4] = {0, 0, 0, 0}, from[4] = {INF, INF, INF, INF};
    int relaxed = 0; /* a derivative the start was beyond: the deadlines and the time outside */
    /* x_L's largest change from a phase to one that starts less than 2 samples after it ends
     * (or to the rest after the plan): the last 4 phases' x_L and end */
    double jump = 0, hu[4] = {0, 0, 0, 0}, hend[4] = {-INF, -INF, -INF, -INF};
    int nh = 0;
    for (i = 0; i < 4; ++i) x[i] = i < L ? P->x0[i] : 0.0; /* (all four: relaxed_samples copies them) */
    for (i = 1; i < L; ++i) {
        back[i] = !P->relax[i];
        relaxed = relaxed || !back[i];
    }
    out->ok = 0;
    out->worst = out->excess = INF;
    for (p = 0; p < ph->n; ++p) {
        const double t = ph->len[p], u = phase_u(ph, p, W);
        int held[4], free_to_cross[4], sampled, crossed_in[4] = {0, 0, 0, 0}; /* x_i crossed 0 inside the phase */
        double above[4] = {0, 0, 0, 0}; /* .. once the derivatives above it that the start was
                                            beyond are within their bounds: from then on */
        if (!zeros_hold(P, x, ph, p, NULL)) return;
        settle(L, x, ph, p);
        if (!(t > 0)) continue;
        for (i = 1; i < L; ++i) held[i] = back[i] || !(p < P->relax[i]);
        /* free: x_i is not held yet, and is back from where it crosses 0 inside the phase (its
         * extremes after that count), where the derivatives above it the start was beyond are
         * back (a start at -2 v_max, 3rd order: the velocity crossed 0 and peaked at +2.9
         * v_max in the same phase, and only the phase's end was held) */
        for (i = 1; i < L; ++i) {
            int j;
            free_to_cross[i] = relaxed && !held[i];
            for (j = i + 1; j < L && free_to_cross[i]; ++j) free_to_cross[i] = back[j] || !P->outside[j];
        }
        /* A derivative the start was beyond is held to its bound from the first sample at which
         * it is within it, the derivatives above it the start was beyond are back, and none
         * above drives it outward (before that a higher one may carry it on, or past the other
         * side, as far as its own bound forces: fuzz_plan.c's invariant). In a phase of up to
         * RELAX_SAMPLES samples that is checked at each sample; in a longer one at the phase's
         * end and at the crossings of 0 inside it (below) */
        sampled = 0;
        for (i = 1; i < L && relaxed && t <= RELAX_SAMPLES; ++i) sampled = sampled || !held[i];
        for (i = 1; i < L && sampled; ++i) free_to_cross[i] = 0; /* (the samples instead, below) */
        if (!isfinite(u)) return;
        for (i = L - 2; i >= 1 && relaxed; --i) {
            const int j = i + 1;
            above[i] = above[j];
            if (!back[j] && P->outside[j]) above[i] = dmax(above[i], entry_time(L, x, u, j, t, P->B[j]));
        }
        for (i = 0; i < 4; ++i)
            if (total - hend[i] < 2) jump = dmax(jump, fabs(u - hu[i]));
        hu[nh % 4] = u;
        hend[nh % 4] = total + t;
        nh += 1;
        /* a derivative the start was beyond is held from the sample it must be back by on:
         * from[i] in the phase (its extremes after it count; INF: not in this phase) */
        for (i = 1; i < L && relaxed; ++i) {
            due[i] = !back[i] && P->back_by[i] > total && P->back_by[i] <= total + t;
            from[i] = due[i] ? P->back_by[i] - total : INF;
            if (due[i]) {
                double xc[4];
                int q;
                for (q = 0; q < L; ++q) xc[q] = x[q];
                sf__advance(L, xc, u, from[i]);
                extreme(&peak[i], w, 1, xc[i], P->B[i]);
            }
        }
        /* (after the deadlines, which are the phase's start's: a derivative not back by then) */
        if (sampled && !relaxed_samples(P, x, u, t, total, back, back_at, peak, w)) return;
        extreme(&peak[L], w, 1, u, P->B[L]);
        /* x_{L-2} is quadratic over the phase: its extremum where x_{L-1} crosses zero */
        if (L >= 3 && u != 0) {
            const double tc = -x[L - 1] / u, e = x[L - 2] + tc * x[L - 1] / 2;
            if (tc > 0 && tc < t) {
                const double after = x[L - 2] + t * (x[L - 1] + t * u / 2); /* (its end) */
                /* (in a phase too long for the samples: x_{L-2} back where it comes within its
                 * bound, moving inward, after the derivative above it came back; or at that
                 * instant where it is within then: its extremum after that counts) */
                double reach = INF;
                if (relaxed && !sampled && !held[L - 2] && P->outside[L - 2]) {
                    const double te = entry_time(L, x, u, L - 2, t, P->B[L - 2]), ta = above[L - 2];
                    if (te >= ta) reach = te;
                    else if (ta <= t && fabs(x[L - 2] + ta * (x[L - 1] + ta * u / 2)) <= P->B[L - 2]) reach = ta;
                }
                extreme(&peak[L - 2], w,
                        held[L - 2] || (free_to_cross[L - 2] && x[L - 2] * e <= 0) || tc >= from[L - 2] || tc > reach,
                        e, P->B[L - 2]);
                crossed_in[L - 2] = (x[L - 2] * e <= 0 && tc > above[L - 2]) || (e * after <= 0 && t > above[L - 2]) ||
                                    reach <= t;
            }
        }
        /* x_{L-3} (velocity at 4th order) is cubic: extrema where x_{L-2} = 0 */
        if (L == 4) {
            const double a = x[2], j = x[3], s = u;
            double roots[2], prev = x[1], prev_t = 0;
            int nr = 0, q, crossed = 0, reached = 0;
            if (s != 0) {
                const double disc = j * j - 2 * s * a;
                if (disc >= 0) {
                    const double sq = sqrt(disc), qq = -(j + (j >= 0 ? sq : -sq));
                    if (qq != 0) { roots[nr++] = qq / s; roots[nr++] = 2 * a / qq; }
                    else roots[nr++] = 0;
                }
            } else if (j != 0) {
                roots[nr++] = -a / j;
            }
            if (nr == 2 && roots[1] < roots[0]) {
                const double r = roots[0];
                roots[0] = roots[1];
                roots[1] = r;
            }
            for (q = 0; q < nr; ++q) {
                const double tc = roots[q], e = x[1] + tc * (a + tc * (j / 2 + tc * s / 6));
                if (tc > 0 && tc < t) {
                    /* monotone between the extremes: crossed 0 before this one */
                    crossed = crossed || prev * e <= 0;
                    /* (held from a reachable crossing on, in the phase too) */
                    reached = reached || (relaxed && !held[1] && prev * e <= 0 &&
                                          reachable_crossing(x[1], a, j, s, prev_t, tc, above[1]));
                    extreme(&peak[1], w, held[1] || (free_to_cross[1] && crossed) || reached || tc >= from[1], e,
                            P->B[1]);
                    prev = e;
                    prev_t = tc;
                }
            }
            /* (and between the last extreme and the end) */
            reached = reached || (relaxed && !held[1] && prev * (x[1] + t * (a + t * (j / 2 + t * s / 6))) <= 0 &&
                                  reachable_crossing(x[1], a, j, s, prev_t, t, above[1]));
            crossed_in[1] = reached;
        }
        {
            double before[4];
            before[0] = x[0];
            before[1] = x[1];
            before[2] = x[2];
            before[3] = x[3];
            for (i = 1; i < L && relaxed; ++i)
                if (!back[i]) outside += t * dmax(0.0, fabs(x[i]) / P->B[i] - 1.0);
            sf__advance(L, x, u, t);
            total += t;
            excursion = dmax(excursion, fabs(x[0] - P->x0[0]));
            /* a derivative the start was beyond is back (and held from then on) once it is
             * within its bound, those above it the start was beyond are back, and none above
             * drives it outward; or once it has crossed 0 in the phase (it was within there:
             * twice too, back to the sign it had, as a fallback from a jerk 20 times its bound
             * swung the velocity through 0 and back, and then to twice v_max), after the
             * derivatives above it the start was beyond came within theirs (before that, they
             * may carry it past its bound again: entry_time) */
            for (i = L - 1; i >= 1; --i) {
                const int now = !back[i] && (within(x[i], P->B[i], P->btol) || x[i] * before[i] < 0) &&
                                above_lets_back(L, x, back, i);
                if (!back[i] && (due[i] || (!sampled && (now || x[i] * before[i] < 0 || crossed_in[i])))) {
                    back[i] = 1;
                    back_at[i] = total;
                }
            }
            for (i = 1; i < L; ++i) {
                if (!isfinite(x[i])) return;
                /* held, or where the node that brings it back ends */
                extreme(&peak[i], w, held[i] || back[i] || p == P->relax[i] - 1, x[i], P->B[i]);
            }
        }
        if (P->quick && !(w[0] <= 1.0 + P->btol)) return; /* (it does not hold: out as set above) */
    }
    /* at the top node's end state (the fit makes it so; this catches what it cannot):
     * x_{L-top} at T, the derivatives above it at 0 */
    for (i = L - P->top > 1 ? L - P->top : 1; i < L && !P->free_end; ++i)
        if (!(fabs(x[i] - (i == L - P->top ? P->T : 0.0)) <= TOL * P->B[i])) return;
    /* no samples only from rest at the target (else the plan's first sample, the rest,
     * would not continue the start: a sampler could not switch to it) */
    if (!(total > 0)) {
        if (P->moving) return;
        if (P->top == L && P->T != P->x0[0]) return;
    }
    /* the position to the plan's tolerance of its excursion */
    if (!P->free_end && P->top == L && !(fabs(x[0] - P->T) <= TOL * excursion + P->rounding))
        return;
    out->worst = w[0];
    out->excess = w[1];
    out->excursion = excursion;
    out->outside = outside;
    for (i = 0; i < 4; ++i)
        if (total - hend[i] < 2) jump = dmax(jump, fabs(hu[i]));
    out->jump = jump / P->B[L];
    for (i = 0; i < 4; ++i) out->back_at[i] = i < L && !back[i] ? INF : back_at[i];
    out->ok = w[0] <= 1.0 + P->btol;
    out->total = total;
    for (i = 0; i < 5; ++i) out->peak[i] = peak[i];
}

/* (MANY's templates have no memo: the key would not tell them apart by seg and lvl) */
static uint64_t memo_key(const pf *P, const double *n)
{
    const int nv = nvars(P);
    int ints[5] = {P->top + 8 * P->hold + 64 * P->arcs + 256 * (P->sigma > 0) + 512 * P->hold2 + 4096 * P->level + 8192 * P->plat
                       + 65536 * (P->arcs == SHAPED ? P->slevel * 4 + (P->slevel_sign > 0) + 2 * (P->slevel_x == P->L - 2) : 0)
                       + 4194304 * (P->arcs == SHAPED ? 2 * P->slevel2 + (P->slevel2_sign > 0) : 0),
                   P->merged + 2 * P->switches + 16 * P->free_end, P->relax[1], P->relax[2], P->relax[3]};
    uint64_t h = 0x243f6a8885a308d3u, t;
    int i, code = 0, fixed = 0;
    for (i = 0; i < nv && P->arcs == SHAPED; ++i) {
        code = 5 * code + P->seg[i] + 2;
        fixed = fixed || P->seg[i] == 2 || P->seg[i] == -2;
    }
    ints[1] += 32 * code;
    memcpy(&t, &P->T, sizeof t);
    if (fixed) { /* the fixed switch's value too */
        uint64_t f;
        memcpy(&f, &P->fixed_switch, sizeof f);
        t ^= f * 0x9e3779b97f4a7c15u;
    }
    for (i = 0; i < nv + 6; ++i) {
        h ^= i < nv ? (uint64_t)n[i] : i < nv + 5 ? (uint64_t)(int64_t)ints[i - nv] : t;
        h *= 0x9e3779b97f4a7c15u;
        h ^= h >> 29;
    }
    return h | 1; /* never 0, the empty slot's key */
}

static int evaluate(pf *P, const double *n, phases *ph, double *W, verdict *v)
{
    memo *m = P->memo;
    uint64_t key = 0;
    int slot = 0;
    v->ok = 0;
    v->worst = v->excess = INF;
    if (*P->budget <= 0) return 0;
    *P->budget -= 1; /* a remembered one too: the searches go as they would without the memo */
    if (m != NULL) {
        key = memo_key(P, n);
        slot = (int)((key >> 32) % MEMO);
        /* (a quick failure's verdict is unknown: a caller that wants it fits again) */
        if (m->key[slot] == key && (P->quick || !isnan(m->excess[slot]))) {
            v->worst = m->worst[slot];
            v->excess = m->excess[slot];
            v->total = INF;
            return 0;
        }
    }
    if (fit(P, n, ph, W)) check(P, ph, W, v);
    if (!v->ok && m != NULL) {
        m->key[slot] = key;
        m->worst[slot] = v->worst;
        m->excess[slot] = P->quick && v->worst == INF ? (double)NAN : v->excess;
    }
    return v->ok;
}

/* ---- the continuous guide ------------------------------------------------------------ */

/* R_m's time-optimal continuous lengths for a move of |W| (its count variables) */
static void guide_r(const pf *P, int m, double W, double *v)
{
    const int L = P->L;
    const double w = fabs(W);
    if (m == 1) {
        v[0] = w / P->B[L];
    } else if (m == 2) {
        const double Z = P->B[L - 1], b = P->B[L];
        const double q1 = dmin(Z / b, sqrt(w / b));
        v[0] = q1;
        v[1] = q1 > 0 ? dmax(0, w / (b * q1) - q1) : 0;
    } else {
        const double A = P->B[L - 2], J = P->B[L - 1], d = P->B[L];
        double q1, q2, q3;
        q1 = dmin(dmin(J / d, cbrt(w / (2 * d))), sqrt(A / d));
        if (!(q1 > 0)) { v[0] = v[1] = v[2] = 0; return; }
        q2 = dmax(q1, dmin(A / (d * q1), (-q1 + sqrt(q1 * q1 + 4 * w / (d * q1))) / 2));
        q3 = dmax(q1 + q2, w / (d * q1 * q2));
        v[0] = q1;
        v[1] = q2 - q1;
        v[2] = q3 - q1 - q2;
    }
}

static void guide(const pf *P, int l, double target, double *n, double *W);

/* The change of x_{L-l} over node l-1 taking x_{L-l+1} to W, then R_{l-1}(W), no cruise. */
static double node_distance(const pf *P, int l, double Wl, double *n, double *W)
{
    phases ph;
    double x[4];
    pf S = *P;
    int i;
    guide(P, l - 1, Wl, n, W);
    guide_r(P, l - 1, Wl, n + off(l) + 1);
    n[off(l)] = 0;
    W[l] = Wl;
    S.top = l;
    expand(&S, n, &ph);
    for (i = 0; i < P->L; ++i) x[i] = P->x0[i];
    run(P->L, x, &ph, 0, ph.n, W, AFFINE);
    return x[P->L - l] - P->x0[P->L - l];
}

/* Node l's time-optimal continuous counts to take x_{L-l} to `target` (and W_2..W_l). */
static void guide(const pf *P, int l, double target, double *n, double *W)
{
    const int L = P->L;
    if (l == 1) {
        n[0] = fabs(target - P->x0[L - 1]) / P->B[L];
        return;
    }
    if (l == 2) {
        const double y0 = P->x0[L - 2], z0 = P->x0[L - 1], Z = P->B[L - 1], b = P->B[L];
        const double D = target - y0, R = D - z0 * fabs(z0) / (2 * b);
        const double s = sgn(R), zs = s * z0;
        double zp, area;
        if (s == 0) {
            n[0] = fabs(z0) / b;
            n[1] = n[2] = 0;
            W[2] = 0;
            return;
        }
        if (zs > Z) {
            zp = Z;
            area = (zs + Z) * (zs - Z) / (2 * b);
        } else {
            zp = dmin(Z, sqrt(dmax(0, s * D * b + zs * zs / 2)));
            area = (zp - zs) * (zp + zs) / (2 * b);
        }
        n[0] = fabs(zp - zs) / b;
        n[1] = zp > 0 ? dmax(0, (s * D - area - zp * zp / (2 * b)) / zp) : 0;
        n[2] = zp / b;
        W[2] = s * zp;
        return;
    }
    {
        const double B1 = P->B[L - l + 1];
        const double need = target - P->x0[L - l];
        const double g0 = node_distance(P, l, 0, n, W) - need;
        double s, lo, hi, glo, ghi, Wm, g;
        int it, side = 0;
        if (g0 == 0) return; /* stops on the target: W = 0 */
        s = g0 < 0 ? 1.0 : -1.0;
        Wm = s * B1;
        g = node_distance(P, l, Wm, n, W) - need;
        if (s * g <= 0) { /* the bound is reached: cruise there */
            n[off(l)] = -g / Wm;
            return;
        }
        /* root of g on (0, Wm): Illinois, bisection every third step at the latest */
        lo = 0; glo = g0; hi = Wm; ghi = g;
        for (it = 0; it < 100 && fabs(hi - lo) > 1e-14 * B1; ++it) {
            double m = (it % 3 == 2) ? (lo + hi) / 2 : lo - glo * (hi - lo) / (ghi - glo);
            double gm;
            if (!(m > dmin(lo, hi) && m < dmax(lo, hi))) m = (lo + hi) / 2;
            gm = node_distance(P, l, m, n, W) - need;
            if (gm == 0) { lo = hi = m; break; }
            if ((gm < 0) == (glo < 0)) {
                lo = m; glo = gm;
                if (side == -1) ghi /= 2;
                side = -1;
            } else {
                hi = m; ghi = gm;
                if (side == 1) glo /= 2;
                side = 1;
            }
        }
        /* the end where the cruise is not negative */
        (void)node_distance(P, l, s > 0 ? dmin(lo, hi) : dmax(lo, hi), n, W);
    }
}

/* ---- the search ----------------------------------------------------------------------- */


/* Round the guide up to whole counts. The slack takes the guide's rounding (its root
 * searches end within about 1e-7 of a sample) off a whole count (11.9999999 is 12, 2e-9 is
 * 0): 1e-6 relative, at most a quarter sample, so that a long cruise is never shortened by
 * whole samples its peaks would have to take up. */
static void round_up(const pf *P, const double *g, double *n)
{
    int i;
    for (i = 0; i < nvars(P); ++i) {
        const double v = g[i];
        n[i] = v > 0 ? ceil(v - dmin(1e-6 * dmax(v, 1.0), 0.25)) : 0;
        if (!(n[i] <= SF_PLAN_MAX_SAMPLES)) n[i] = SF_PLAN_MAX_SAMPLES;
    }
    for (; i < NVAR; ++i) n[i] = 0; /* the variables the template does not have */
}

/* evaluate() where only whether the candidate holds is asked (pf.quick) */
static int holds_quick(pf *P, const double *n, phases *ph, double *W, verdict *v)
{
    int ok;
    P->quick = 1;
    ok = evaluate(P, n, ph, W, v);
    P->quick = 0;
    return ok;
}

/* base with `by` samples less in variable k, into (n, W, best) if it holds and is shorter */
static int take_less(pf *P, const double *base, int k, double by, double *n, double *W, verdict *best)
{
    double t[NVAR], tw[NW];
    phases ph;
    verdict v;
    if (!(base[k] >= by)) return 0;
    memcpy(t, base, sizeof t);
    t[k] -= by;
    if (!holds_quick(P, t, &ph, tw, &v) || !(v.total < best->total)) return 0;
    memcpy(n, t, sizeof t);
    memcpy(W, tw, sizeof tw);
    *best = v;
    return 1;
}

/* a is better than b on the way to a profile that holds: it holds and is shorter, or
 * neither holds and a passes its bounds by less in all */
static int better(const verdict *a, const verdict *b)
{
    if (a->ok != b->ok) return a->ok;
    if (a->ok) return a->total < b->total;
    return a->excess < b->excess;
}

/* n with d samples more in variable i (d < 0: fewer), into (bn, bv) if better than bv */
static int try_move(pf *P, const double *n, int i, double d, int j, double dj, double *bn, verdict *bv)
{
    double t[NVAR], tw[NW];
    phases ph;
    verdict v;
    memcpy(t, n, sizeof t);
    t[i] += d;
    if (j >= 0) t[j] += dj;
    if (!(t[i] >= 0) || (j >= 0 && !(t[j] >= 0))) return 0;
    (void)evaluate(P, t, &ph, tw, &v);
    if (!better(&v, bv)) return 0;
    *bv = v;
    memcpy(bn, t, sizeof t);
    return 1;
}

/* The search from the rounded guide: repair until the profile holds, then descend (take
 * samples away) while it does. A repair step takes the best move of a sample into or out
 * of one variable (or, where none helps, from one variable to another) by how far the
 * profile passes its bounds, and goes on in its direction while that helps, 2, 4, ..
 * samples at a time; where no move helps, the empty variables get a sample (a fixed peak
 * freed), then every variable. The descent takes samples away, as many at a time as hold,
 * or moves one from a variable to another and takes one away elsewhere; where such a move
 * held on its own and was shorter than where the descent ended, it goes on from there.
 * Returns 1 with the best counts in n. */
static int search(pf *P, double *n, double *W, verdict *best)
{
    const int nv = nvars(P);
    phases ph;
    double t[NVAR], tw[NW], an[NVAR], aw[NW];
    verdict v, aside; /* the shortest move that held on its own in the descent (below) */
    int step, i, j, round, stuck = 0;
    (void)evaluate(P, n, &ph, W, best);
    for (step = 0; step < REPAIR_STEPS && !best->ok && *P->budget > 0; ++step) {
        double bn[NVAR], d, bd = 0;
        verdict bv = *best;
        int bi = -1, bj = -1;
        for (d = -1; d <= 1; d += 2)
            for (i = 0; i < nv; ++i)
                if (try_move(P, n, i, d, -1, 0, bn, &bv)) { bi = i; bd = d; }
        for (i = 0; i < nv && bi < 0; ++i)
            for (j = 0; j < nv; ++j)
                if (j != i && try_move(P, n, i, -1, j, 1, bn, &bv)) { bi = i; bj = j; bd = -1; }
        /* on in that direction while it helps, 2, 4, .. 64 samples at a time */
        for (d = 2 * bd; bi >= 0 && fabs(d) <= 64 && *P->budget > 0; d *= 2) {
            double tn[NVAR];
            memcpy(tn, bn, sizeof tn);
            if (!try_move(P, tn, bi, d / 2, bj, -d / 2, bn, &bv)) break;
        }
        if (bi < 0) {
            /* no move helps: a sample in each empty variable, then in every one */
            for (i = 0; i < nv; ++i) n[i] += (stuck || n[i] == 0) ? 1 : 0;
            stuck = 1;
            (void)evaluate(P, n, &ph, W, best);
            continue;
        }
        stuck = 0;
        memcpy(n, bn, sizeof bn);
        *best = bv;
    }
    /* the repair's best holds; its peaks again (the fit is deterministic: no candidate of the
     * budget, which the repair may have used up) */
    if (!best->ok || !fit(P, n, &ph, W)) return 0;
    /* descent: samples less in one variable (as many as hold, doubling), or one moved from
     * one variable to another and then one less in a variable that can make the plan
     * shorter; where such a move alone was shorter than where the descent ends, on from it
     * (again, at most DESCENT_ROUNDS times: the descent only shortens, so the plan is never
     * longer than the first round's) */
    for (round = 0; round < DESCENT_ROUNDS; ++round) {
        aside.total = INF;
        for (step = 0; step < DESCENT_STEPS && !(best->total <= P->lower); ++step) { /* (fewer only) */
            int moved = 0;
            for (i = 0; i < nv && !(best->total <= P->lower); ++i) {
                double by = 1;
                while (take_less(P, n, i, by, n, W, best)) {
                    moved = 1;
                    by *= 2;
                }
            }
            for (i = 0; i < nv && !moved; ++i) {
                if (!(n[i] >= 1)) continue;
                for (j = 0; j < nv && !moved; ++j) {
                    /* the moved sample costs rise = w_j - w_i; only a variable k that weighs more
                     * can make the plan shorter (k = j undoes the move: tried above) */
                    const int rise = weight(P, j) - weight(P, i);
                    int k, any = 0;
                    if (j == i) continue;
                    memcpy(t, n, sizeof t);
                    t[i] -= 1;
                    t[j] += 1;
                    for (k = 0; k < nv; ++k) any = any || (k != j && weight(P, k) > rise && t[k] >= 1);
                    /* the move that holds, then one less where it can shorten the plan */
                    if (!any || !holds_quick(P, t, &ph, tw, &v)) continue;
                    if (v.total < aside.total) { /* the move alone is shorter (rise < 0): kept */
                        memcpy(an, t, sizeof t);
                        memcpy(aw, tw, sizeof tw);
                        aside = v;
                    }
                    for (k = 0; k < nv && !moved; ++k)
                        if (k != j && weight(P, k) > rise) moved = take_less(P, t, k, 1, n, W, best);
                }
            }
            if (!moved) break;
        }
        if (!(aside.total < best->total)) break;
        memcpy(n, an, sizeof an);
        memcpy(W, aw, sizeof aw);
        *best = aside;
    }
    return 1;
}

/* The merged template's continuous counts m and peaks W for plateaus y[0] = W3, y[1] =
 * W3 + D held for y[2], y[3] samples: node 2 and the transitions at their time-optimal
 * lengths (closed forms) */
static void merged_counts(const pf *P, const double *y, double *m, double *W)
{
    guide(P, 2, y[0], m, W);
    m[3] = y[2];
    guide_r(P, 2, y[1] - y[0], m + 4);
    m[6] = y[3];
    guide_r(P, 2, y[1], m + 7);
    W[3] = y[0];
    W[4] = y[1] - y[0];
}

/* the merged profile's miss of the end for plateaus y: velocity (in B1) and position */
static void merged_miss(const pf *P, const double *y, double *F)
{
    phases ph;
    double m[NVAR], W[NW] = {0, 0, 0, 0, 0, 0}, x[4];
    merged_counts(P, y, m, W);
    expand(P, m, &ph);
    end_state(P, &ph, W, x, AFFINE);
    F[0] = x[1] / P->B[1];
    F[1] = (x[0] - P->T) / dmax(fabs(P->T - P->x0[0]), P->B[1]);
}

/* The merged template's continuous optimum from plateaus y (holds y[2], y[3]): the plateaus
 * that end at rest at the target, by Levenberg-Marquardt on (W3, W3 + D) with the bound as an
 * active set (a plateau at +-A is held instead: its hold becomes the unknown). 0 when the
 * iteration does not converge. */
static int merged_solve(const pf *P, double *y, double *m)
{
    const double A = P->B[2];
    double F[2], Wm[NW] = {0, 0, 0, 0, 0, 0}, lambda = 1e-6;
    int sat[2] = {0, 0}, it, i;
    for (i = 0; i < 2; ++i) {
        sat[i] = fabs(y[i]) >= A * (1 - 1e-12) ? (y[i] > 0 ? 1 : -1) : 0;
        if (sat[i]) y[i] = sat[i] * A;
        else y[2 + i] = 0;
    }
    merged_miss(P, y, F);
    for (it = 0; it < 25; ++it) {
        double Jm[2][2], step[2], f0 = F[0] * F[0] + F[1] * F[1];
        int k, tries;
        if (!(f0 >= 1e-26)) break;
        for (k = 0; k < 2; ++k) { /* unknown k: the plateau, or its hold when at the bound */
            double yy[4], Fk[2];
            const int idx = sat[k] ? 2 + k : k;
            const double d = sat[k] ? 1e-6 * dmax(1.0, y[idx]) : 1e-7 * A;
            memcpy(yy, y, sizeof yy);
            yy[idx] += d;
            merged_miss(P, yy, Fk);
            Jm[0][k] = (Fk[0] - F[0]) / d;
            Jm[1][k] = (Fk[1] - F[1]) / d;
        }
        /* Levenberg-Marquardt: (J'J + lambda diag(J'J)) step = -J'F, lambda raised until the
         * miss falls */
        for (tries = 0; tries < 8; ++tries, lambda *= 10) {
            const double a11 = (Jm[0][0] * Jm[0][0] + Jm[1][0] * Jm[1][0]) * (1 + lambda);
            const double a22 = (Jm[0][1] * Jm[0][1] + Jm[1][1] * Jm[1][1]) * (1 + lambda);
            const double a12 = Jm[0][0] * Jm[0][1] + Jm[1][0] * Jm[1][1];
            const double b1 = -(Jm[0][0] * F[0] + Jm[1][0] * F[1]);
            const double b2 = -(Jm[0][1] * F[0] + Jm[1][1] * F[1]);
            const double det = a11 * a22 - a12 * a12;
            double yy[4], Ft[2];
            int j;
            if (!(fabs(det) > 0) || !isfinite(det)) continue;
            step[0] = (a22 * b1 - a12 * b2) / det;
            step[1] = (a11 * b2 - a12 * b1) / det;
            memcpy(yy, y, sizeof yy);
            for (j = 0; j < 2; ++j) {
                const int idx = sat[j] ? 2 + j : j;
                yy[idx] += step[j];
                if (!sat[j] && fabs(yy[j]) > A) yy[j] = yy[j] > 0 ? A : -A; /* onto the bound */
                if (sat[j] && yy[idx] < 0) yy[idx] = 0;
            }
            merged_miss(P, yy, Ft);
            if (Ft[0] * Ft[0] + Ft[1] * Ft[1] < f0) {
                memcpy(y, yy, sizeof yy);
                memcpy(F, Ft, sizeof F);
                lambda = dmax(lambda / 100, 1e-12);
                break;
            }
        }
        if (tries == 8) return 0;
        /* the active set: a plateau that reached its bound is held there; a hold that fell to
         * 0 frees its plateau */
        for (k = 0; k < 2; ++k) {
            if (!sat[k] && fabs(y[k]) >= A) sat[k] = y[k] > 0 ? 1 : -1;
            else if (sat[k] && y[2 + k] <= 0) { sat[k] = 0; y[k] *= 1 - 1e-9; }
        }
    }
    if (!(dmax(fabs(F[0]), fabs(F[1])) < 1e-9)) return 0;
    merged_counts(P, y, m, Wm);
    return 1;
}

/* The merged template's continuous counts near the nest's guide (counts g, peaks W): from
 * the nest's plateau and R3's (-W4 / q3, held na), else from the nest's plateau and half or
 * a quarter of it (a two-step return, no velocity peak). 0 when the nest cruises at its
 * velocity peak (there it holds a = j = 0 anyway) or no start converges. */
static int merged_guide(const pf *P, const double *g, const double *W, double *m)
{
    const double q3 = 2 * g[7] + g[8] + g[9];
    const double second[3] = {q3 > 0 ? -W[4] / q3 : 0, W[3] / 2, W[3] / 4};
    int i;
    if (!(g[6] < 0.5)) return 0;
    for (i = 0; i < 3; ++i) {
        double y[4];
        y[0] = W[3];
        y[1] = second[i];
        y[2] = g[3];
        y[3] = i == 0 ? g[9] : 0;
        if (y[1] != y[0] && merged_solve(P, y, m)) return 1;
    }
    return 0;
}

/* The arcs template's end miss for real lengths t (the arcs', then the hold's) at amplitudes
 * +-B_L (signs arc_sign): the rows of the fit, each over its scale sc; with a hold, also how
 * far x_{L-1} is from its bound where the hold starts */
/* ---- Levenberg-Marquardt on a guide's lengths ------------------------------------------ */

#define LM_VARS SHAPED_SEGS /* lengths at most: SHAPED's segments, the arcs' and holds' */
#define LM_ROWS (4 + 3 * LM_VARS)
#define LM_STALL 5 /* steps of under 1 % less sum of squares that make a stall (lm_solve) */

/* a guide's misses (each row scaled) at lengths t into F; returns how many rows */
typedef int (*lm_miss)(const void *ctx, const double *t, double *F);

/* Levenberg-Marquardt on the n lengths t (in place, kept >= 0) for misses of 0: a forward-
 * difference Jacobian (steps of 1e-7 of the longer of the length and tau), at most 40 steps,
 * the damping raised tenfold until a step lowers the sum of squares (at most 10 times), and
 * lowered 30-fold after one that does. Where the sum falls by under 1 % a step for
 * LM_STALL steps in a row, the iteration has stalled: most often a length at 0 that the
 * step would take below it, so that the clamp to 0 leaves the step little of its way (the
 * sum then stays on a plateau for 15 steps and more before it finds a way off, or for the
 * 40 steps of a solve that fails). From there such lengths are held at 0 for each step (the
 * step solved in the others); a second stall ends the solve. 1 where the misses end under
 * tol each. */
static int lm_solve(int n, double *t, double tau, double tol, lm_miss miss, const void *ctx)
{
    double F[LM_ROWS], lambda = 1e-3, f_was = INF;
    int rows, i, j, k, it, stalled = 0, hold = 0;
    if (n > LM_VARS) return 0;
    rows = miss(ctx, t, F);
    for (it = 0; it < 40; ++it) {
        double Jm[LM_ROWS][LM_VARS], A[LM_VARS][LM_VARS + 1], mult[LM_VARS][LM_VARS + 1], d[LM_VARS], g[LM_VARS], tt[LM_VARS];
        double Ft[LM_ROWS], f0 = 0, ft;
        int tries, perm[LM_VARS], fr[LM_VARS], nf = 0; /* fr: the lengths the step moves */
        for (i = 0; i < rows; ++i) f0 += F[i] * F[i];
        if (f0 <= 1e-26) return 1; /* (a NaN goes on, to fail the test below) */
        stalled = f0 > 0.99 * f_was ? stalled + 1 : 0;
        f_was = f0;
        if (stalled >= LM_STALL) {
            if (hold) break;
            hold = 1;
            stalled = 0;
        }
        for (j = 0; j < n; ++j) {
            double tj[LM_VARS], Fj[LM_ROWS];
            const double h = 1e-7 * dmax(t[j], tau);
            memcpy(tj, t, sizeof(double) * (size_t)n);
            tj[j] += h;
            (void)miss(ctx, tj, Fj);
            for (i = 0; i < rows; ++i) Jm[i][j] = (Fj[i] - F[i]) / h;
        }
        for (j = 0; j < n; ++j) { /* the descent's direction, and the lengths it moves */
            d[j] = 0;
            for (k = 0; k < rows; ++k) d[j] -= Jm[k][j] * F[k];
            if (!hold || !(t[j] <= 0 && d[j] <= 0)) fr[nf++] = j;
        }
        if (nf == 0) break; /* every length at 0, the descent below it */
        for (tries = 0; tries < 10; ++tries, lambda *= 10) {
            for (i = 0; i < nf; ++i) {
                g[i] = d[fr[i]];
                for (j = 0; j < nf; ++j) {
                    A[i][j] = 0;
                    for (k = 0; k < rows; ++k) A[i][j] += Jm[k][fr[i]] * Jm[k][fr[j]];
                }
                A[i][i] *= 1 + lambda;
                A[i][i] += 1e-30;
            }
            if (!lu_factor(&A[0][0], LM_VARS + 1, nf, nf, perm, &mult[0][0], 0.0)) continue;
            lu_apply(&A[0][0], LM_VARS + 1, perm, &mult[0][0], nf, nf, g);
            memcpy(tt, t, sizeof(double) * (size_t)n);
            for (i = 0; i < nf; ++i) tt[fr[i]] = dmax(0.0, t[fr[i]] + g[i]);
            (void)miss(ctx, tt, Ft);
            ft = 0;
            for (i = 0; i < rows; ++i) ft += Ft[i] * Ft[i];
            if (ft < f0) {
                memcpy(t, tt, sizeof(double) * (size_t)n);
                memcpy(F, Ft, sizeof(double) * (size_t)rows);
                lambda = dmax(lambda / 30, 1e-12);
                break;
            }
        }
        if (tries == 10) break;
    }
    for (i = 0; i < rows; ++i)
        if (!(fabs(F[i]) < tol)) return 0;
    return 1;
}

static void arcs_miss(const pf *P, const double *t, const double *sc, double *F)
{
    const int L = P->L;
    double x[4];
    int i;
    for (i = 0; i < L; ++i) x[i] = P->x0[i];
    for (i = 0; i < n_arcs(P); ++i) {
        const double s = arc_sign(P, i);
        if (t[i] > 0) sf__advance(L, x, s * P->B[L], t[i]);
        if (P->hold == i + 1 || P->hold2 == i + 1) { /* the first hold's row and length, or the second's */
            const int r = P->top + (P->hold2 == i + 1);
            F[r] = (x[L - 1] - s * P->B[L - 1]) / P->B[L - 1];
            if (t[r] > 0) sf__advance(L, x, 0.0, t[r]);
        }
        if (P->plat == i + 1) { /* the plateau's rows (x_{L-1} 0, x_{L-2} at its bound), its length */
            F[P->top] = x[L - 1] / P->B[L - 1];
            F[P->top + 1] = (x[L - 2] - P->sigma * P->B[L - 2]) / P->B[L - 2];
            if (t[n_arcs(P)] > 0) sf__advance(L, x, 0.0, t[n_arcs(P)]);
        }
    }
    for (i = 0; i < P->top; ++i) {
        const int xi = L - P->top + i;
        F[i] = (x[xi] - (i == 0 ? P->T : 0.0)) / sc[i];
    }
}

/* How far the arcs template takes x_{L-top+i}: from its start to the end condition (T or 0) */
static double arcs_way(const pf *P, int i)
{
    const int xi = P->L - P->top + i;
    return fabs((i == 0 ? P->T : 0.0) - P->x0[xi]);
}

/* The arcs template's continuous time-optimal lengths t: bang-bang at +-B_L from the start
 * to the end conditions (with a hold: x_{L-1} at its bound through it), by
 * Levenberg-Marquardt on the lengths (kept >= 0) from t0, with the first arc's sign
 * P->sigma. 0 when it does not converge. */
typedef struct arcs_ctx {
    const pf *P;
    const double *sc;
} arcs_ctx;

static int arcs_rows(const void *ctx, const double *t, double *F)
{
    const arcs_ctx *c = (const arcs_ctx *)ctx;
    arcs_miss(c->P, t, c->sc, F);
    return nvars(c->P);
}

/* The end conditions' row scales of a guide whose lengths are about tau: what an arc of B_L
 * that long changes each by, or its own way (arcs_way); 0 where one is not positive and finite */
static int end_scales(const pf *P, double tau, double *sc)
{
    const int L = P->L;
    int i, k;
    for (i = 0; i < P->top; ++i) {
        const int xi = L - P->top + i;
        double m = P->B[L];
        for (k = 1; k <= L - xi; ++k) m *= tau / k;
        sc[i] = dmax(m, arcs_way(P, i));
        if (!(sc[i] > 0) || !isfinite(sc[i])) return 0;
    }
    return 1;
}

static int arcs_guide(const pf *P, const double *t0, double *t)
{
    const int n = nvars(P);
    double sc[4], tau = 0;
    const arcs_ctx ctx = {P, sc};
    int i;
    for (i = 0; i < n; ++i) {
        t[i] = t0[i];
        tau = dmax(tau, t0[i]);
    }
    if (!end_scales(P, tau, sc)) return 0;
    return lm_solve(n, t, tau, 1e-9, arcs_rows, &ctx); /* (the lower bound's: tight) */
}

/* ---- the plan -------------------------------------------------------------------------- */

static int bad_bound(sf_real v) { return !(v > 0) || isnan(v); }

/* ---- the least time back within a bound ----------------------------------------------- */

/* The first t in [0, tau] where y + r t + q t^2 / 2 + c t^3 / 6 falls to `level`, from above
 * at t = 0 (INF where it does not): bisection, where the end is below */
static double first_fall(double y, double r, double q, double c, double tau, double level)
{
    double lo = 0, hi = tau;
    int it;
    if (!(y + tau * (r + tau * (q / 2 + tau * c / 6)) <= level)) return INF;
    for (it = 0; it < 60; ++it) {
        const double m = 0.5 * (lo + hi);
        if (y + m * (r + m * (q / 2 + m * c / 6)) <= level) hi = m;
        else lo = m;
    }
    return hi;
}

/* The least time (samples) in which x_i, beyond its bound at the start, can be back within
 * it: every derivative above driven the fastest way back (each at its own bound in turn),
 * the bounds' future dropped; so a lower bound, exact where one level is involved, except
 * where a derivative above starts beyond its own bound on the helpful side: it is taken at
 * its bound, so the time is an over-estimate there (the deadline only looser). Signs
 * folded so that x_i > B_i. y[0] = x_i, y[1..] the derivatives above, n of them (the last
 * is driven by the input, bounded by b[n]; b[k] bounds y[k], k = 1..n-1; b[0] = B_i). */
static double least_back(const double *y, int n, const double *b)
{
    if (n == 1) return (y[0] - b[0]) / b[1]; /* driven directly */
    if (n == 2) {
        /* the rate to -b[1] at the input's -b[2], then held there */
        const double r0 = dmax(y[1], -b[1]), t1 = (r0 + b[1]) / b[2];
        const double t = first_fall(y[0], r0, -b[2], 0, t1, b[0]);
        const double y1 = y[0] + t1 * (r0 - b[2] * t1 / 2);
        return t < INF ? t : t1 + (y1 - b[0]) / b[1];
    }
    {
        /* n == 3 (the velocity at 4th order): the acceleration to -b[1] the fastest way (the
         * jerk to its bound -b[2] at the snap's -b[3], held, back to 0 as the acceleration
         * arrives), then held; the velocity's fall found phase by phase */
        const double A = b[1], J = b[2], S = b[3], a0 = dmax(y[1], -A), j0 = dmin(dmax(y[2], -J), J);
        const double d = -A - a0; /* the acceleration's change, <= 0 */
        double t1, t2 = 0, t3, ph[3][2], x[3], t = 0;
        int k;
        if (!(d < 0)) return (y[0] - b[0]) / A; /* at -A already: held */
        t1 = dmax(0.0, (j0 + sqrt(dmax(0.0, j0 * j0 / 2 - S * d))) / S);
        if (j0 - S * t1 < -J) { /* with a plateau of the jerk at -J */
            t1 = (j0 + J) / S;
            t3 = J / S;
            t2 = (d - (j0 * t1 - S * t1 * t1 / 2) + J * J / (2 * S)) / -J;
            if (t2 < 0) t2 = 0;
        } else {
            t3 = dmax(0.0, t1 - j0 / S);
        }
        ph[0][0] = t1; ph[0][1] = -S;
        ph[1][0] = t2; ph[1][1] = 0;
        ph[2][0] = t3; ph[2][1] = S;
        x[0] = y[0]; x[1] = a0; x[2] = j0;
        for (k = 0; k < 3; ++k) {
            const double tau = ph[k][0], c = ph[k][1];
            const double f = first_fall(x[0], x[1], x[2], c, tau, b[0]);
            if (f < INF) return t + f;
            sf__advance(3, x, c, tau); /* the velocity's 3-chain: acceleration, jerk, snap c */
            t += tau;
        }
        return x[1] < 0 ? t + (x[0] - b[0]) / -x[1] : INF;
    }
}

/* Each derivative the start is beyond: the least time back within its bound (least), and no
 * deadline yet (back_by: plan_from sets them) */
static void least_times(pf *P)
{
    int i, k;
    for (i = 0; i < 4; ++i) P->least[i] = P->back_by[i] = INF;
    for (i = 1; i < P->L; ++i) {
        double y[4], b[4], t;
        const double sg = P->x0[i] > 0 ? 1.0 : -1.0;
        if (!P->outside[i]) continue;
        for (k = 0; k < P->L - i; ++k) {
            y[k] = sg * P->x0[i + k];
            b[k] = P->B[i + k];
        }
        b[P->L - i] = P->B[P->L];
        t = least_back(y, P->L - i, b);
        if (t >= 0 && t < INF) P->least[i] = t;
    }
}

static sf_status setup(pf *P, const sf_plan_start *st, const sf_plan_limits *lim, int stop, sf_real target)
{
    double h, hp;
    double bound[5];
    int i;
    if (bad_bound(lim->v_max) || bad_bound(lim->a_max) || bad_bound(lim->j_max) ||
        bad_bound(lim->d_max) || bad_bound(lim->ts) || !sf__finite(lim->v_max) ||
        !sf__finite(lim->a_max) || !sf__finite(lim->ts))
        return SF_E_LIMITS;
    if (!sf__finite(lim->j_max) && sf__finite(lim->d_max)) return SF_E_LIMITS;
    /* subnormal bounds: the plan's values would have no precision left to keep them */
    if (!isnormal((double)lim->v_max) || !isnormal((double)lim->a_max) || !isnormal((double)lim->ts) ||
        (sf__finite(lim->j_max) && !isnormal((double)lim->j_max)) ||
        (sf__finite(lim->d_max) && !isnormal((double)lim->d_max)))
        return SF_E_LIMITS;
    if (!sf__finite(st->position) || !sf__finite(st->velocity) || !sf__finite(st->acceleration) ||
        !sf__finite(st->jerk) || (!stop && !sf__finite(target)))
        return SF_E_LIMITS;
    memset(P, 0, sizeof *P);
    P->L = !sf__finite(lim->j_max) ? 2 : !sf__finite(lim->d_max) ? 3 : 4;
    P->top = stop ? P->L - 1 : P->L;
    P->slevel_x = P->L - 1; /* (read only in SHAPED, whose maker sets it: shaped_template) */
    h = (double)lim->ts;
    bound[1] = (double)lim->v_max;
    bound[2] = (double)lim->a_max;
    bound[3] = (double)lim->j_max;
    bound[4] = (double)lim->d_max;
    P->unit = (double)lim->v_max * h;
    if (!isnormal(P->unit)) return SF_E_LIMITS;
    hp = 1.0 / (double)lim->v_max; /* h^(i-1) / v_max: h^i / unit */
    P->x0[0] = 0;
    {
        const double s[4] = {(double)st->position, (double)st->velocity, (double)st->acceleration,
                             (double)st->jerk};
        for (i = 1; i <= P->L; ++i) {
            if (i < P->L) P->x0[i] = s[i] * hp;
            P->B[i] = bound[i] * hp;
            if (!isnormal(P->B[i]) || !(P->B[i] < 1e300)) return SF_E_LIMITS;
            if (i < P->L && !isfinite(P->x0[i])) return SF_E_LIMITS;
            hp *= h;
        }
    }
    /* the way to go in v_max h: more than 2^53 of them take more samples than a plan holds */
    P->T = stop ? 0 : ((double)target - (double)st->position) / P->unit;
    if (!(fabs(P->T) <= 0x1p53)) return SF_E_ARG;
    P->rounding = 16 * DBL_EPSILON * (fabs((double)st->position) + (stop ? 0 : fabs((double)target))) / P->unit;
    for (i = 1; i < P->L; ++i) P->outside[i] = !within(P->x0[i], P->B[i], TOL);
    least_times(P);
    P->btol = TOL_BOUND;
    P->moving = st->velocity != 0 || (P->L >= 3 && st->acceleration != 0) || (P->L >= 4 && st->jerk != 0);
    return SF_OK;
}

/* The main search's relaxations: x_i beyond its bound at the start is brought back by node
 * L - i, whose phases come first (2^(L-i) - 1 of them). */
static void relax_nodes(pf *P)
{
    int i;
    for (i = 1; i < P->L; ++i) P->relax[i] = P->outside[i] ? (1 << (P->L - i)) - 1 : 0;
}

/* The phases' physical states, propagated in physical units from the exact start, into
 * plan's phase table (and its total_samples); 0 where one is not finite or a structural zero
 * is far from its sum. The end state into end and the largest distance from the start at a
 * phase's end into *excursion. */
static int physical(sf_plan *plan, const pf *P, const sf_plan_start *st, const phases *ph, const double *W,
                    const double *sc, int n, double *end, double *excursion)
{
    const int L = P->L;
    const double h = (double)plan->ts;
    double x[4];
    int64_t start = 0;
    int p, i;
    x[0] = (double)st->position;
    x[1] = (double)st->velocity;
    x[2] = L >= 3 ? (double)st->acceleration : 0;
    x[3] = L >= 4 ? (double)st->jerk : 0;
    for (p = 0; p < n; ++p) {
        const double u = phase_u(ph, p, W) * sc[L], tau = ph->len[p] * h;
        /* the start as it is until a sample has passed (1e-300 stays, not its 0 in samples) */
        if (start > 0 && !zeros_hold(P, x, ph, p, sc)) return 0;
        if (start > 0) settle(L, x, ph, p);
        if (!isfinite(u)) return 0;
        for (i = 0; i < L; ++i)
            if (!sf__finite((sf_real)x[i])) return 0;
        start += (int64_t)ph->len[p];
        plan->phase_samples[p] = (int64_t)ph->len[p];
        plan->phase_start[p] = start - plan->phase_samples[p];
        plan->p0[p] = (sf_real)x[0];
        plan->v0[p] = (sf_real)x[1];
        plan->a0[p] = (sf_real)(L == 2 ? u : x[2]);
        plan->j0[p] = (sf_real)(L == 3 ? u : L == 4 ? x[3] : 0);
        plan->s0[p] = (sf_real)(L == 4 ? u : 0);
        if (tau > 0) sf__advance(L, x, u, tau);
        *excursion = dmax(*excursion, fabs(x[0] - (double)st->position));
    }
    plan->total_samples = start;
    for (i = 0; i < 4; ++i) end[i] = i < L ? x[i] : 0;
    for (i = 0; i < L; ++i)
        if (!sf__finite((sf_real)x[i])) return 0;
    return 1;
}

/* The plan of the profile (phases ph, peaks W); 0 with the plan unchanged where its physical
 * values pass double's range, or its physical end misses rest at the target by more than
 * the plan's tolerance (of its excursion, of each bound or peak; and the position by 16
 * DBL_EPSILON (|start| + |target|), the search's rounding: P->rounding): bounds and a sample
 * time that meet only in samples, a move far below what a sample at v_max covers */
static int fill(sf_plan *dst, const pf *P, const sf_plan_start *st, sf_real target, const phases *ph,
                const double *W, const verdict *v, const sf_plan_limits *lim, int stop)
{
    const int L = P->L, n = ph->n > 0 ? ph->n : 1; /* at rest at the target already: one empty phase */
    const double bound[4] = {0, (double)lim->v_max, (double)lim->a_max, (double)lim->j_max};
    double sc[5], last_x[4], excursion = stop ? 0 : fabs((double)target - (double)st->position);
    sf_plan out, *const plan = &out; /* (copied to *dst once it holds) */
    int i;
    /* sc[i]: one x_i in physical units, v_max / h^(i-1) */
    sc[0] = P->unit;
    sc[1] = (double)lim->v_max;
    for (i = 2; i <= 4; ++i) sc[i] = sc[i - 1] / (double)lim->ts;
    memset(plan, 0, sizeof *plan);
    plan->ts = lim->ts;
    if (!physical(plan, P, st, ph, W, sc, n, last_x, &excursion)) return 0;
    for (i = 1; i < L; ++i)
        if (!(fabs(last_x[i]) <= TOL * dmax(bound[i], v->peak[i] * sc[i]))) return 0;
    if (!stop && !(fabs(last_x[0] - (double)target) <= TOL * excursion + P->rounding * P->unit))
        return 0;
    plan->order = L;
    plan->n_phases = n;
    plan->from_state = 1;
    plan->peak_velocity = (sf_real)dmax(v->peak[1] * sc[1], fabs((double)st->velocity));
    plan->peak_acceleration = (sf_real)(L >= 3 ? dmax(v->peak[2] * sc[2], fabs((double)st->acceleration)) : v->peak[2] * sc[2]);
    plan->peak_jerk = (sf_real)(L == 4 ? dmax(v->peak[3] * sc[3], fabs((double)st->jerk)) : L == 3 ? v->peak[3] * sc[3] : INF);
    plan->peak_snap = (sf_real)(L == 4 ? v->peak[4] * sc[4] : INF);
    plan->start_position = st->position;
    plan->start_velocity = st->velocity;
    plan->start_acceleration = L >= 3 ? st->acceleration : 0;
    plan->start_jerk = L >= 4 ? st->jerk : 0;
    for (i = 1; i < L; ++i)
        if (P->outside[i]) plan->outside |= 1u << (i - 1);
    {
        sf_plan_state end;
        const int last = plan->n_phases - 1;
        sf_plan_eval_phase(plan, last, plan->phase_start[last] + plan->phase_samples[last], &end);
        plan->final_position = end.position;
        plan->target = stop ? end.position : target;
    }
    plan->distance = plan->target - plan->start_position;
    *dst = out;
    return 1;
}

/* ---- the fallback: a profile that always exists from a state that can keep the bounds --
 * Bring the acceleration to 0 (node 2 on (a, j); at 3rd order a ramp of a), then change the
 * velocity to 0 with sf_plan_compute one order down (a rest-to-rest move of the velocity),
 * and, to a target, move there with sf_plan_compute. Slower than the search's profile where
 * that one is found, never refused where the bounds can be kept; the shorter is taken. */

/* The phases of the rest-to-rest plan r (of the given order) from sample k on, after ph's:
 * its input times conv (into samples), the structure's zeros at its cruise (above the
 * velocity) and, when k is its start, above its first derivative there */
static void append_plan(phases *ph, const sf_plan *r, int order, int64_t k, double conv)
{
    const int L = ph->L, first = L - order + 1, from = sf_plan_phase_of(r, k);
    int i;
    for (i = from < 0 ? 0 : from; i < r->n_phases; ++i) {
        const double u = order == 4 ? (double)r->s0[i] : order == 3 ? (double)r->j0[i] : (double)r->a0[i];
        const int64_t end = r->phase_start[i] + r->phase_samples[i];
        ph->rest[ph->n] = k == 0 && i == 0 ? first : i > from && i == r->n_phases / 2 && first + 1 < L ? first + 1 : 0;
        ph->len[ph->n] = (double)(i == from ? end - k : r->phase_samples[i]);
        ph->u0[ph->n] = u * conv;
        memset(ph->uw[ph->n], 0, sizeof ph->uw[ph->n]);
        ph->n += 1;
    }
}

/* the phases of a rest-to-rest plan of sf_plan_compute (in samples: ts = 1) for a move of
 * distance after ph's; sf_plan_compute's status (SF_E_ARG: more than SF_PLAN_MAX_SAMPLES) */
static sf_status append_rest(phases *ph, double distance, const double *bound, int order)
{
    sf_plan r;
    const sf_plan_limits lim = {(sf_real)distance, (sf_real)bound[0], (sf_real)bound[1],
                                (sf_real)(order >= 3 ? bound[2] : INF),
                                (sf_real)(order == 4 ? bound[3] : INF), 1.0};
    sf_status s;
    if (distance == 0) return SF_OK;
    s = sf_plan_compute(&r, &lim);
    if (s != SF_OK) return s;
    if (ph->n + r.n_phases > NPH) return SF_E_LIMITS; /* not reached: at most 3 + 7 + 15 */
    append_plan(ph, &r, order, 0, 1.0);
    return SF_OK;
}

/* Whether the phases ph (no peaks), held to the bounds as Q says (its relaxations), end at
 * rest (and at the target): the verdict into v */
static int holds_whole(const pf *P, pf *Q, const phases *ph, verdict *v, int stop, double btol)
{
    const int L = P->L;
    const double W[NW] = {0, 0, 0, 0, 0, 0};
    double x[4];
    int i;
    Q->top = 1;
    Q->free_end = 1; /* checked here */
    Q->btol = btol;
    Q->T = stop ? 0 : P->T;
    check(Q, ph, W, v);
    if (!v->ok) return 0;
    for (i = 0; i < L; ++i) x[i] = P->x0[i];
    run(L, x, ph, 0, ph->n, W, SETTLED);
    for (i = 1; i < L; ++i)
        if (!(fabs(x[i]) <= TOL * P->B[i])) v->ok = 0;
    if (!stop && !(fabs(x[0] - P->T) <= TOL * v->excursion + P->rounding))
        v->ok = 0;
    return v->ok;
}

/* The plan of distance D under limits l into run, and its last sample k whose way to go
 * per velocity is at least the start's (R, v): that ratio falls along a plan, so bisection */
static int running_sample(sf_plan *run, sf_plan_limits *l, double D, double R, double v, int64_t *k)
{
    sf_plan_state s;
    int64_t lo = 0, hi;
    l->distance = (sf_real)D;
    if (sf_plan_compute(run, l) != SF_OK) return 0;
    hi = run->total_samples;
    while (hi - lo > 1) {
        const int64_t mid = lo + (hi - lo) / 2;
        sf_plan_eval(run, mid, &s);
        if (fabs(D - (double)s.position) * fabs(v) >= fabs(R) * fabs((double)s.velocity)) lo = mid;
        else hi = mid;
    }
    *k = lo;
    return 1;
}

/* Plans of other lengths than the start's that came near it (running_rest_at): D[0] the first
 * distance whose sample came near the start's velocity and acceleration (to 1e-3 and 1e-2 of
 * their bounds) but is not it (0: none), D[1] the one whose scaled sample missed the start by
 * the least, `miss` that miss (of the bounds); samples[] their plans' samples */
typedef struct nearby {
    double D[2], samples[2], miss;
} nearby;

/* The running plan found (run, its distance *D, sample k the start): D scaled so that the
 * sample's way to go is the start's R to rounding (plans of one set of lengths are each other
 * scaled), where the plan of that distance has the same lengths. The match above holds the
 * way to TOL of D, and the rest then ends up to that far from the target: over a rest of a
 * twentieth of the move, 1.07 times the rest's own tolerance in one of 80,000 random restarts. */
static void refine_running(const sf_plan_start *st, sf_plan_limits *l, double R, double *D, sf_plan *run,
                           int64_t k)
{
    sf_plan_state s, t;
    sf_plan again;
    double Dn;
    int i, same = 1;
    const sf_real kept = l->distance;
    sf_plan_eval(run, k, &s);
    Dn = *D * (R / (*D - (double)s.position));
    if (!(isfinite(Dn) && Dn != *D && fabs(Dn - *D) <= 1e-9 * fabs(*D))) return;
    l->distance = (sf_real)Dn;
    same = sf_plan_compute(&again, l) == SF_OK && again.n_phases == run->n_phases;
    l->distance = kept;
    for (i = 0; i < run->n_phases && same; ++i) same = again.phase_samples[i] == run->phase_samples[i];
    if (!same) return;
    /* (its sample k still the start's to the match's tolerance, its way closer) */
    sf_plan_eval(&again, k, &t);
    if (!(fabs((double)t.velocity - (double)st->velocity) <= TOL * (double)l->v_max &&
          (run->order < 3 || fabs((double)t.acceleration - (double)st->acceleration) <= TOL * (double)l->a_max) &&
          (run->order < 4 || fabs((double)t.jerk - (double)st->jerk) <= TOL * (double)l->j_max)))
        return;
    if (!(fabs(R - (Dn - (double)t.position)) < fabs(R - (*D - (double)s.position)))) return;
    *D = Dn;
    *run = again;
}

/* Whether sample *k (or a neighbour) of the plan of distance *D (into run) is the start, to
 * the plan's tolerance; up to 4 plans (2 in a scan, near NULL), D corrected between them:
 *   - where a sample's derivatives are the start's but not its way to go, the plans of a
 *     range of D share that sample (the start is in the acceleration, before a cruise whose
 *     length D sets): D from the way to go;
 *   - else, where one of the three samples scaled to the start's way to go is the start (to
 *     1e-6 of each bound): D scaled so. The plans of one set of lengths are each other
 *     scaled, so any D among them gives the start's exactly (the bisection's sample may be
 *     a neighbour of the start's);
 *   - else (the plan has other lengths than the start's) D from the acceleration's ratio.
 * near (NULL in a scan: not wanted, and a D whose plan has other lengths ends the call) is
 * updated with the plans of other lengths seen. */
static int running_rest_at(int L, const sf_plan_start *st, sf_real target, sf_plan_limits *l,
                           const double *bound, double R, double *D, sf_plan *run, int64_t *k, nearby *near)
{
    const int tries = near != NULL ? 4 : 2;
    const double v = (double)st->velocity;
    sf_plan_state s;
    int it, i;
    for (it = 0; it < tries; ++it) {
        double moved = 0, scaled = 0, least = 1e-6;
        int by_way = 0; /* moved from the way to go (the derivatives are the start's) */
        if (!running_sample(run, l, *D, R, v, k)) return 0;
        for (i = -1; i <= 1; ++i) {
            const int64_t kk = *k + i;
            int same;
            double c;
            if (kk < 0 || kk >= run->total_samples) continue;
            sf_plan_eval(run, kk, &s);
            same = fabs((double)s.velocity - v) <= TOL * bound[0] &&
                   (L < 3 || fabs((double)s.acceleration - (double)st->acceleration) <= TOL * bound[1]) &&
                   (L < 4 || fabs((double)s.jerk - (double)st->jerk) <= TOL * bound[2]);
            if (same && fabs((double)target - *D + (double)s.position - (double)st->position) <=
                            TOL * fabs(*D) + 4 * DBL_EPSILON * (fabs((double)target) + fabs((double)st->position))) {
                *k = kk;
                refine_running(st, l, R, D, run, kk);
                return 1;
            }
            if (same && moved == 0) {
                moved = R + (double)s.position - *D;
                by_way = 1;
            } else if (i == 0 && moved == 0 && L >= 3 && (double)s.acceleration != 0)
                moved = *D * ((double)st->acceleration / (double)s.acceleration - 1);
            /* the plans of this one's lengths are it scaled: the scale c that gives this
             * sample the start's way to go; where the scaled sample is the start (to 1e-6 of
             * each bound), c D is the distance (the bisection's sample may be a neighbour) */
            c = R / (*D - (double)s.position);
            if (isfinite(c) && c > 0) {
                const double miss = dmax(fabs(c * (double)s.velocity - v) / bound[0],
                                         dmax(L < 3 ? 0 : fabs(c * (double)s.acceleration - (double)st->acceleration) / bound[1],
                                              L < 4 ? 0 : fabs(c * (double)s.jerk - (double)st->jerk) / bound[2]));
                if (miss < least) {
                    least = miss;
                    scaled = *D * (c - 1);
                }
                if (near != NULL && miss < near->miss) {
                    near->D[1] = *D;
                    near->miss = miss;
                    near->samples[1] = (double)run->total_samples;
                }
            }
            if (near != NULL && near->D[0] == 0 && !same && fabs((double)s.velocity - v) <= 1e-3 * bound[0] &&
                (L < 3 || fabs((double)s.acceleration - (double)st->acceleration) <= 1e-2 * bound[1])) {
                near->D[0] = *D;
                near->samples[0] = (double)run->total_samples;
            }
        }
        if (scaled != 0 && !by_way) moved = scaled;
        else if (near == NULL && !by_way) return 0; /* a scan's D: a plan of other lengths ends it */
        if (!(moved != 0) || !isfinite(moved)) return 0;
        *D += moved;
    }
    return 0;
}

/* The start against plan run of distance D (its sample k the last whose way to go per
 * velocity is at least the start's, R / v: running_sample): at the instant between k and
 * k + 1 where that ratio is the start's, the plan scaled to the start's velocity; its
 * acceleration less the start's, of a_max, and (order 4) its jerk's into *dj. The plans of
 * one set of lengths are each other scaled, so this is the set's: 0 for the start's own. */
static double scaled_miss(const sf_plan *run, double D, double R, const sf_plan_start *st, int64_t k,
                          const double *bound, double *dj)
{
    const int i = sf_plan_phase_of(run, k);
    const double h = (double)run->ts, v = (double)st->velocity;
    double lo = 0, hi = h, c, start;
    sf_plan_state x;
    int it;
    *dj = 0;
    if (i < 0 || i >= run->n_phases) return INF;
    start = (double)(k - run->phase_start[i]) * h;
    for (it = 0; it < 60; ++it) {
        const double m = 0.5 * (lo + hi);
        sf__plan_poly(run, i, (sf_real)(start + m), &x);
        if (fabs(D - (double)x.position) * fabs(v) >= fabs(R) * fabs((double)x.velocity)) lo = m;
        else hi = m;
    }
    sf__plan_poly(run, i, (sf_real)(start + 0.5 * (lo + hi)), &x);
    c = v / (double)x.velocity;
    if (!isfinite(c)) return INF;
    if (run->order == 4) *dj = (c * (double)x.jerk - (double)st->jerk) / bound[2];
    return (c * (double)x.acceleration - (double)st->acceleration) / bound[1];
}

/* One distance x of bracket_running's: its plan into run and sample into *k, its scaled miss
 * into *m; 1 where that plan (or running_rest_at's from there) has the start, *D its
 * distance; -1 where x has no plan */
static int probe_running(int L, const sf_plan_start *st, sf_real target, sf_plan_limits *l, const double *bound,
                         double R, double x, double *D, sf_plan *run, int64_t *k, double *m)
{
    double dj;
    *D = x;
    if (!running_sample(run, l, x, R, (double)st->velocity, k)) return -1;
    *m = scaled_miss(run, x, R, st, *k, bound, &dj);
    return fabs(*m) < 1e-6 && fabs(dj) < 1e-6 && running_rest_at(L, st, target, l, bound, R, D, run, k, NULL);
}

/* The start on a running plan of some distance in [lo, hi] (R the way to go: a start whose
 * acceleration is the velocity's way is in the first half of its plan, so D is R to 2 R; one
 * in the second half, D above 2 R): the scaled miss (scaled_miss) falls as D grows through
 * the start's set of lengths, where it is 0, so a bisection on its sign, in log D, each
 * distance tried as running_rest_at does (lo, hi and D signed as R). To the set's width
 * (about 1 / (8 N) of D, N the plan's samples), then the three distances between the last
 * two. At most 2 + 20 (hi raised, a second half) + 64 distances, 3 plans each where the miss
 * is 0 and 1 else, and the last three's 6: about log2(8 N) + 10 plans where the ends differ
 * at once. 1 with the start's plan in run, *D its distance, *k its sample. */
static int bracket_running(int L, const sf_plan_start *st, sf_real target, sf_plan_limits *l, const double *bound,
                           double R, double lo, double hi, double *D, sf_plan *run, int64_t *k)
{
    double mlo = 0, mhi = 0, m = 0;
    int it, i, r;
    /* the ends' signs: lo's, and hi's (beyond 2 R: hi doubled until they differ) */
    if ((r = probe_running(L, st, target, l, bound, R, lo, D, run, k, &mlo)) != 0 ||
        (r = probe_running(L, st, target, l, bound, R, hi, D, run, k, &mhi)) != 0)
        return r > 0;
    for (it = 0; it < 20 && mlo * mhi > 0 && fabs(hi) > 2 * fabs(lo); ++it) { /* (a second half: D unbounded) */
        lo = hi;
        mlo = mhi;
        hi *= 4;
        if ((r = probe_running(L, st, target, l, bound, R, hi, D, run, k, &mhi)) != 0) return r > 0;
    }
    if (!(mlo * mhi < 0)) return 0;
    for (it = 0; it < 64; ++it) {
        const double width = 1 / (8 * (double)(run->total_samples > 1 ? run->total_samples : 1));
        const double x = copysign(sqrt(fabs(lo)) * sqrt(fabs(hi)), R);
        if (hi / lo - 1 <= width) break;
        if ((r = probe_running(L, st, target, l, bound, R, x, D, run, k, &m)) != 0) return r > 0;
        if (m * mlo > 0) {
            lo = x;
            mlo = m;
        } else {
            hi = x;
            mhi = m;
        }
    }
    for (i = 1; i <= 3; ++i) { /* (a set narrower than the last step) */
        *D = lo + (hi - lo) * i / 4;
        if (running_rest_at(L, st, target, l, bound, R, D, run, k, NULL)) return 1;
    }
    return 0;
}

/* the start moves toward the target (as a sample of a running plan to it does) */
static int toward_target(const sf_plan_start *st, sf_real target)
{
    return ((double)target - (double)st->position) * (double)st->velocity > 0;
}

/* The rest of the running rest-to-rest plan the start is a sample of, when it is one: the
 * plan sf_plan_compute gives for the same limits and some distance D to the same target.
 * D is found from the start: for given lengths a rest-to-rest plan scales with its distance,
 * so the sample k whose way to go per velocity matches the start's (running_sample) gives
 * D = D0 v / v0(k); the secant method finds where that maps D to itself. In an acceleration
 * before a cruise that does not settle D (the plans of a range of D share the sample: only
 * their cruise differs), so where the derivatives match but the way to go does not, D is
 * taken from the way to go; where the derivatives do not match, from the scaled samples or
 * the acceleration's ratio (the secant ended among plans of other lengths); where that ends
 * near the start but not at it, the distances around it (running_rest_at). The rest
 * from k, as phases, when the plan's sample k is the start (to the plan's tolerance); the
 * caller checks it as a whole. So a controller that replans to the target it is already
 * going to gets the plan it is running, to the sample. */
static int rest_of_running(const pf *P, const sf_plan_start *st, sf_real target, const sf_plan_limits *lim,
                           phases *ph)
{
    const int L = P->L;
    const double R = (double)target - (double)st->position, v = (double)st->velocity;
    const double bound[4] = {(double)lim->v_max, (double)lim->a_max, (double)lim->j_max, 0};
    const double conv = pow((double)lim->ts, L) / P->unit; /* the input in samples */
    sf_plan_limits l = *lim;
    sf_plan run;
    sf_plan_state s;
    /* D / R: where the start may be (the iteration has other fixed points, where the velocity
     * and the way to go match but not the acceleration: a start from several) */
    static const double guess[14] = {2, 1.25, 4, 1.05, 16, 1.5, 3, 8, 1.1, 2.5, 6, 12, 32, 64};
    double D = 0;
    nearby near = {{0, 0}, {0, 0}, INF};
    int64_t k = 0;
    int g, it, found = 0;
    if (!toward_target(st, target) || P->outside[1] || P->outside[2] || P->outside[3]) return 0;
    for (g = -1; g < 14 && !found; ++g) {
        double Dp = 0, Fp = 0;
        const double a = (double)st->acceleration;
        int planned = 1;
        if (g < 0 && !(L >= 3 && a * v > 0)) continue;
        /* (g = -1: the way the first arc went, for a start in it; a tiny acceleration makes it
         * far too long, a plan refused: then on to the next guess) */
        D = g < 0 ? R + (L == 3 ? 2.0 / 3.0 : 0.75) * v * v / a : guess[g] * R;
        /* the fixed point of D -> D v / v0(k(D)), by the secant method (the plain iteration
         * creeps where the lengths change with D) */
        for (it = 0; it < 16 && planned; ++it) {
            double F, Dn;
            if (!running_sample(&run, &l, D, R, v, &k)) {
                if (g >= 0) return 0;
                planned = 0;
                break;
            }
            sf_plan_eval(&run, k, &s);
            if (!(fabs((double)s.velocity) > 0)) break;
            F = D * v / (double)s.velocity - D;
            if (F == 0) break;
            Dn = it == 0 || F == Fp ? D + F : D - F * (D - Dp) / (F - Fp);
            if (!(Dn * D > 0) || !isfinite(Dn)) break;
            Dp = D;
            Fp = F;
            D = Dn;
            if (fabs(D - Dp) <= 4 * DBL_EPSILON * fabs(D)) break;
        }
        if (planned) found = running_rest_at(L, st, target, &l, bound, R, &D, &run, &k, &near);
    }
    /* the bisection on the scaled miss, where the start's acceleration tells the half */
    if (!found && L >= 3 && (double)st->acceleration != 0) {
        const int first_half = (double)st->acceleration * v > 0;
        found = bracket_running(L, st, target, &l, bound, R, first_half ? R : 2 * R, first_half ? 2 * R : 8 * R, &D,
                                &run, &k);
    }
    /* the secant settled among plans of other lengths, whose sample comes near the start but
     * is not it: the distances around the first that came near, then around the least miss
     * where that is within 0.1 of the bounds. (The bisection above may end at sets of other
     * lengths than the start's: the sets of a short move alternate, a sample of cruise or
     * none, and their misses interleave. Of the 10 random 4th-order restarts of make bench's
     * tally that came out longer, 7 had a least miss of 0.013 to 0.063, and this took none
     * over 0.01 before.)
     * The plans of one set of lengths span about 2 / N of D (N their samples: 2.6 % at 77,
     * 0.22 % at 889 in the cases seen), and any D among them finds the start's: near the
     * centre 20 steps each way of 1 / N of its plan (at most 0.5 %), then 21 of an eighth
     * of that step between the centre and the third of those (a set may be narrower: 0.16 % of D at
     * N = 189, where a plateau's sample moves to the cruise, between two sets of 1 %), then
     * on out to 25 % in steps of 0.5 % (the start's lengths were 24-29 % from both centres in
     * one case). At most 364 steps of up to 2 plans. */
    for (g = 0; g < 2 && !found; ++g) {
        const double centre = near.D[g], fine = dmin(0.005, 1 / dmax(near.samples[g], 1));
        int m, side;
        if (centre == 0 || (g == 1 && (near.miss > 0.1 || fabs(near.D[1] - near.D[0]) <= 0.01 * fabs(near.D[0]))))
            continue;
        for (m = 1; m <= 91 && !found; ++m)
            for (side = -1; side <= 1 && !found; side += 2) {
                const double offset = m <= 20 ? m * fine : m <= 41 ? (m - 20 + (m - 21) / 7) * fine / 8
                                                                   : (m - 41) * 0.005;
                if (m > 41 && !(offset > 20 * fine)) continue; /* the fine steps had it */
                D = centre * (1 + side * offset);
                found = running_rest_at(L, st, target, &l, bound, R, &D, &run, &k, NULL);
            }
    }
    if (!found) return 0;
    /* its rest as phases */
    memset(ph, 0, sizeof *ph);
    ph->L = L;
    if (!(k > 0 && k < run.total_samples)) return 0;
    append_plan(ph, &run, L, k, conv);
    return 1;
}

/* The search of node Q->top to 0 (its budget, its relaxations) into ph, its peaks made the
 * phases' constants, and the state x at its end; 0 when it finds none */
static int to_zero(pf *Q, phases *ph, verdict *v, double *x)
{
    double g[NVAR], n[NVAR], W[NW] = {0, 0, 0, 0, 0, 0};
    int i;
    Q->T = 0;
    Q->merged = Q->arcs = 0;
    Q->lower = 0; /* (the call's bound is its own move's, not this one's) */
    memset(g, 0, sizeof g);
    guide(Q, Q->top, 0, g, W);
    round_up(Q, g, n);
    if (!search(Q, n, W, v)) return 0;
    (void)fit(Q, n, ph, W);
    bake(ph, W);
    for (i = 0; i < Q->L; ++i) x[i] = Q->x0[i];
    run(Q->L, x, ph, 0, ph->n, W, SETTLED);
    return 1;
}

/* The fallback's profile into ph and v; 0 when there is none, with *why SF_E_ARG when the
 * reason is its length (more than SF_PLAN_MAX_SAMPLES) */
static int fallback(pf *P, phases *ph, verdict *v, int stop, int mode, sf_status *why)
{
    const int L = P->L;
    pf Q = *P;
    double n0, x[4];
    const double W[NW] = {0, 0, 0, 0, 0, 0};
    int i, first, vel_end, stop_budget = mode ? 150 : 64;
    v->ok = 0;
    Q.budget = &stop_budget;
    Q.switches = 0; /* its phases and the moves' after them: at most 25 */
    if (mode == 1) { /* the search's stop (node L-1 to velocity 0), then the move */
        if (stop || L < 3) return 0;
        Q.top = L - 1;
        if (!to_zero(&Q, ph, v, x)) return 0;
        if ((*why = append_rest(ph, P->T - x[0], P->B + 1, L)) != SF_OK) return 0;
        Q = *P; /* the stop's relaxations are the search's (relax_nodes) */
        return holds_whole(P, &Q, ph, v, stop, TOL);
    }
    if (L == 2) { /* the velocity to 0 in one ramp, then the move */
        memset(ph, 0, sizeof *ph);
        ph->L = L;
        n0 = ceil(fabs(P->x0[1]) / P->B[2] * (1.0 - TOL));
        if (n0 > 0) {
            ph->len[0] = n0;
            ph->u0[0] = -P->x0[1] / n0;
            ph->n = 1;
        }
        x[0] = P->x0[0] + P->x0[1] * n0 / 2;
        vel_end = ph->n;
        if (!stop && (*why = append_rest(ph, P->T - x[0], P->B + 1, 2)) != SF_OK) return 0;
        Q.relax[1] = P->outside[1] ? vel_end : 0;
        return holds_whole(P, &Q, ph, v, stop, TOL);
    }
    /* the acceleration to 0 */
    Q.top = L - 2;
    for (i = 1; i < L; ++i) Q.relax[i] = 0;
    if (L == 4 && Q.outside[3]) Q.relax[3] = 1;
    if (Q.outside[2]) Q.relax[2] = (1 << (L - 2)) - 1;
    if (Q.outside[1]) Q.relax[1] = NPH; /* held at the end, below */
    if (!to_zero(&Q, ph, v, x)) return 0;
    /* the velocity to 0, one order down */
    first = ph->n;
    if ((*why = append_rest(ph, -x[1], P->B + 2, L - 1)) != SF_OK) return 0;
    vel_end = ph->n;
    if (!stop) {
        run(L, x, ph, first, ph->n, W, SETTLED);
        if ((*why = append_rest(ph, P->T - x[0], P->B + 1, L)) != SF_OK) return 0;
    }
    /* the whole, held to the bounds as the search's is: a derivative that starts beyond its
     * bound is free until the part that brings it back ends */
    Q = *P;
    Q.relax[1] = P->outside[1] ? vel_end : 0;
    Q.relax[2] = P->outside[2] ? first : 0;
    if (L == 4) Q.relax[3] = P->outside[3] ? 1 : 0;
    return holds_whole(P, &Q, ph, v, stop, TOL);
}

/* Both fallbacks (the search's stop then the move; the acceleration, the velocity stopped in
 * turn, then the move), the sooner into (ph, v), the first of two as soon; 0 where neither
 * exists (*why as fallback() leaves it). f: the caller's room for one (the frame stays the
 * caller's) */
static int sooner_fallback(pf *P, phases *ph, verdict *v, int stop, sf_status *why, phases *f)
{
    verdict w;
    int k, found = 0;
    for (k = 1; k >= 0; --k)
        if (fallback(P, f, &w, stop, k, why) && (!found || sooner(&w, v))) {
            copy_phases(ph, f);
            *v = w;
            found = 1;
        }
    return found;
}

/* ---- the plan -------------------------------------------------------------------------- */

/* The best profile found so far: its template, counts, peaks and verdict. */
typedef struct candidate {
    int found;
    pf P;
    double n[NVAR];
    double W[NW];
    verdict v;
} candidate;

/* c is MANY's rounding (the least time's profile on the grid) whose x_L steps by over 1.5 B_L
 * within 2 samples where it cruises (a level of x_1) for under 2 samples: the two velocity
 * changes meet with x_L stepping from -B_L to +B_L, which a servo loop with snap feedforward
 * sees (on the reference axis a retarget mid-cruise came to 1.55x the rest-to-rest move's
 * peak error; the searches' plan of as many samples, its cruise eased to 2 samples by
 * ease_the_steps, 1.38x). Such a plan is not taken before the searches. (Laying that cruise
 * 2 samples long in MANY itself, its samples from any one or two other holds, held in none of
 * 21 fits there.) */
static int steps_at_a_cruise(const candidate *c)
{
    int i;
    if (!c->found || c->P.arcs != MANY || c->P.L != 4 || !(c->v.jump > 1.5)) return 0;
    for (i = 0; i < c->P.nseg; ++i)
        if (c->P.seg[i] == 0 && (c->P.lvl[i] == 1 || c->P.lvl[i] == -1) && c->n[i] < 2) return 1;
    return 0;
}

/* the search from the counts n of template P, into best if shorter: at most SEED_BUDGET
 * fitted candidates, taken from the call's budget */
static void consider(candidate *best, const pf *P, const double *n)
{
    candidate c;
    int seed = *P->budget < SEED_BUDGET ? *P->budget : SEED_BUDGET;
    const int given = seed;
    if (best->found && at_lower(P, &best->v)) return; /* no start can be shorter */
    c.P = *P;
    c.P.budget = &seed;
    memcpy(c.n, n, sizeof c.n);
    memset(c.W, 0, sizeof c.W);
    c.found = search(&c.P, c.n, c.W, &c.v);
    *P->budget -= given - seed;
    c.P.budget = NULL; /* its searches are over (the budget may be a caller's local) */
    if (!c.found || (best->found && !sooner(&c.v, &best->v))) return;
    *best = c;
}

/* The nest's counts n with node l-1 empty and a cruise at level l: the same counts with that
 * node opened around the cruise (variant 0: node l-1's own plateau takes the cruise; 1, at
 * 4th order: node 2's) or just before it (variant 2: its shortest, a ramp out and back in
 * node 2), so that the peak the empty node fixed is free again. An exact end of the cruise
 * is rarely a whole sample away: a slight change of its level takes up the fraction. 0 where
 * there is no such corner. */
static int open_corner(const pf *P, const double *n, int l, int variant, double *out)
{
    const int first = off(l);
    int i;
    if (P->merged || l < 3 || l > P->top || !(n[first] > 0) || (l == 3 && variant == 1)) return 0;
    for (i = 0; i < first; ++i)
        if (n[i] != 0) return 0;
    memcpy(out, n, sizeof(double) * NVAR);
    out[0] = 1; /* a ramp out and back in node 2 */
    out[2] = 1;
    if (l == 4) out[4] = 1; /* node 3: node 2, a plateau, R2 of one sample */
    if (variant == 2) return 1;
    if (l == 3) out[1] = n[first];
    else out[variant ? 1 : 3] = n[first];
    out[first] = 0;
    return 1;
}

/* consider() with `reserve` candidates of its own, not the call's: for the starts that come
 * late, when the searches before may have taken them all */
static void consider_own(candidate *best, const pf *P, const double *n, int reserve)
{
    pf M = *P;
    M.budget = &reserve;
    consider(best, &M, n);
}

/* A newer start of the arcs template (plan_from: the level and plateau forms): its guide's
 * lengths t rounded up, searched with candidates of its own into `extra`, the newer starts'
 * best; not once the call's best is at the lower bound */
static void consider_extra(candidate *extra, const candidate *best, const pf *V, const double *t)
{
    double c[NVAR];
    if (best->found && at_lower(V, &best->v)) return;
    round_up(V, t, c);
    consider_own(extra, V, c, RESERVE_BUDGET);
}

/* The search from counts n with the nodes below node empty (a plateau of the start held as
 * it is), where the guide's counts g there are a few samples at most (they would only take
 * the plateau to its bound) */
static void consider_held(candidate *best, const pf *P, const double *g, const double *n, int node)
{
    double h[NVAR];
    int k;
    for (k = 0; k < off(node); ++k)
        if (!(g[k] <= 2.5)) return;
    memcpy(h, n, sizeof h);
    for (k = 0; k < off(node); ++k) h[k] = 0;
    consider_own(best, P, h, RESERVE_BUDGET);
}

/* The arcs template's search from its guide's lengths t (first sign A->sigma), where the
 * bang-bang profile keeps the other bounds within ARCS_SLACK (whole samples take its
 * amplitudes down a little; beyond that its search cannot hold); *peak: the guide's largest
 * |x_{L-1}| */
static void arcs_consider(candidate *best, const pf *A, const double *t, int own, double *peak)
{
    pf F = *A;
    phases ph;
    double W[NW] = {0, 0, 0, 0, 0, 0}, n[NVAR];
    verdict v;
    int i;
    memset(n, 0, sizeof n);
    for (i = 0; i < nvars(A); ++i) n[i] = t[i];
    F.free_end = 1;
    expand(&F, n, &ph);
    for (i = 0; i < A->top; ++i) W[arc_col(A, i)] = arc_sign(A, i) * A->B[A->L];
    memset(&v, 0, sizeof v);
    check(&F, &ph, W, &v);
    *peak = v.peak[A->L - 1];
    if (!(v.worst <= ARCS_SLACK)) return;
    round_up(A, n, n);
    if (own) consider_own(best, A, n, RESERVE_BUDGET);
    else consider(best, A, n);
    /* and at the bound (BANG): each arc's whole samples, a switch sample after each */
    F = *A;
    F.arcs = BANG;
    for (i = 0; i < nvars(A); ++i) n[i] = t[i] > 0 ? dmin(floor(t[i] + 1e-6), SF_PLAN_MAX_SAMPLES) : 0;
    consider_own(best, &F, n, RESERVE_BUDGET);
}

/* ---- the turn from a plateau at the bound --------------------------------------------- */

/* The whole lengths (q1, q2) of an R2-shaped transition (q1, q2, q1 samples) that moves the
 * acceleration by |D| within the jerk and snap bounds (its jerk peaks at |D| / (q1 + q2), its
 * snap at |D| / (q1 (q1 + q2))): those of the least length 2 q1 + q2 and up to `extra` samples
 * more, at most TURN_PAIRS, shortest first, into q; returns how many (0 where q1 would pass
 * 200: then there is no short turn). */
static int transitions(const pf *P, double D, int extra, double q[TURN_PAIRS][2])
{
    double len[200], q2s[200], least = INF;
    int q1, n = 0, more;
    for (q1 = 1; q1 <= 200; ++q1) {
        const double need = dmax(fabs(D) / P->B[3], fabs(D) / (P->B[4] * q1)) - q1;
        q2s[q1 - 1] = need > 0 ? ceil(need - 1e-9) : 0;
        len[q1 - 1] = 2 * q1 + q2s[q1 - 1];
        least = dmin(least, len[q1 - 1]);
    }
    if (!(len[199] > least)) return 0; /* still falling at 200: too long a turn */
    for (more = 0; more <= extra; ++more)
        for (q1 = 1; q1 <= 200 && n < TURN_PAIRS; ++q1)
            if (len[q1 - 1] == least + more) {
                q[n][0] = q1;
                q[n][1] = q2s[q1 - 1];
                n += 1;
            }
    return n;
}

/* The turn's end (velocity, position) for the merged counts n with the plateaus' levels in
 * W: AFFINE, so that both are polynomials of the lengths (the velocity linear in each
 * plateau's, the position quadratic) */
static void turn_end(const pf *P, const double *n, const double *W, double *v, double *x)
{
    phases ph;
    double e[4];
    expand(P, n, &ph);
    end_state(P, &ph, W, e, AFFINE);
    *v = e[1];
    *x = e[0];
}

/* The second plateau's hold c3' (n[6]) that ends the turn at velocity 0 for the first's
 * n[3] (the velocity is linear in it; NaN where it does not change it) */
static double turn_second(const pf *P, double *n, const double *W)
{
    double v0, v1, x;
    n[6] = 0;
    turn_end(P, n, W, &v0, &x);
    n[6] = 1;
    turn_end(P, n, W, &v1, &x);
    n[6] = v1 != v0 ? -v0 / (v1 - v0) : (double)NAN;
    return n[6];
}

/* The position's miss with that c3' (NaN where it is negative: a phase of negative length is
 * empty, and the position no longer a polynomial of the lengths) */
static double turn_position(const pf *P, double *n, const double *W)
{
    double v, x;
    if (!(turn_second(P, n, W) >= 0)) return (double)NAN;
    turn_end(P, n, W, &v, &x);
    return x - P->T;
}

/* The plateaus' real holds c3, c3' (n[3], n[6]) that end the turn at rest at the target.
 * c3' (from the velocity) is linear in c3 as well; from the least c3 >= 0 where c3' >= 0
 * (base), the position's miss is exactly quadratic in c3: from three holds, base + 0 1 2; its
 * least root >= base (the turn is shortest with the shortest holds). 0 where there is none,
 * or the holds pass SF_PLAN_MAX_SAMPLES. */
static int turn_holds(const pf *P, double *n, const double *W)
{
    double g[3], a, b, disc, root = INF, s0, s1, base;
    int k;
    n[3] = 0;
    s0 = turn_second(P, n, W);
    n[3] = 1;
    s1 = turn_second(P, n, W);
    if (!isfinite(s0) || !isfinite(s1)) return 0;
    base = s0 >= 0 ? 0 : s1 > s0 ? ceil(-s0 / (s1 - s0)) : INF;
    if (!(base <= SF_PLAN_MAX_SAMPLES)) return 0;
    for (k = 0; k < 3; ++k) {
        n[3] = base + k;
        g[k] = turn_position(P, n, W);
        if (!isfinite(g[k])) return 0;
    }
    a = (g[2] - 2 * g[1] + g[0]) / 2;
    b = g[1] - g[0] - a;
    disc = b * b - 4 * a * g[0];
    if (a == 0) {
        if (b != 0) root = -g[0] / b;
    } else if (disc >= 0) {
        const double q = -(b + (b >= 0 ? sqrt(disc) : -sqrt(disc))) / 2, r1 = q / a, r2 = q != 0 ? g[0] / q : INF;
        root = r1 >= -1e-9 && (r1 <= r2 || r2 < -1e-9) ? r1 : r2;
    }
    if (!(root >= -1e-9 && base + root <= SF_PLAN_MAX_SAMPLES)) return 0;
    n[3] = base + dmax(root, 0.0);
    (void)turn_position(P, n, W);
    return n[6] >= 0 && n[6] <= SF_PLAN_MAX_SAMPLES;
}

/* T (a copy of the call's problem) as the SHAPED template of segments seg[0..m) (+-1 an arc at
 * +-B_L, 0 a hold), the arc at index fixed (-1: none) with its switch sample fixed (+-2) */
static void shaped_template(pf *T, const int *seg, int m, int fixed)
{
    T->merged = 0;
    T->switches = 0;
    T->arcs = SHAPED;
    T->slevel = 0;
    T->slevel_x = T->L - 1;
    T->slevel2 = 0;
    memcpy(T->seg, seg, sizeof(int) * (size_t)m);
    T->nseg = m;
    if (fixed >= 0) T->seg[fixed] *= 2;
}

/* The turn with its transitions at the bounds exactly, as the LP's optima have them (where
 * the whole lengths of turn_from_plateau make it a sample or two longer: at the stopping
 * distance's edge that sample does not fit): the transitions' continuous time-optimal
 * lengths and the plateaus' holds that end at rest, then in SHAPED form, each arc's whole
 * samples at +-B_L and a switch sample after it, the holds between:
 *   c3 | -s arc, switch | jerk held | +s arc, switch | c3' | +s arc, switch | held | -s arc, switch
 * (s the start's sign), and its search with candidates of its own, from the plateaus' holds
 * rounded down and up */
static void turn_at_the_bounds(candidate *best, const pf *M, const double *W)
{
    const double sigma = M->x0[2] > 0 ? 1.0 : -1.0;
    static const int pattern[8] = {0, -1, 0, 1, 0, 1, 0, -1};
    double n[NVAR] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, c[NVAR];
    pf T = *M;
    int i, up, seg[8];
    guide_r(M, 2, W[4], n + 4);
    guide_r(M, 2, W[3] + W[4], n + 7);
    if (!turn_holds(M, n, W)) return;
    /* the continuous turn is the shortest of its shape: nothing to gain where the best is
     * that short already */
    if (best->found && !(ceil(n[3] + n[6] + 2 * (n[4] + n[7]) + n[5] + n[8] - 1e-6) < best->v.total)) return;
    for (i = 0; i < 8; ++i) seg[i] = (int)(pattern[i] * sigma);
    shaped_template(&T, seg, 8, -1);
    for (up = 0; up < 2; ++up) {
        /* the merged counts r c2 e c3 s1 s2 c3' m1 m2 as segments */
        const double holds[2] = {up ? ceil(n[3] - 1e-6) : floor(n[3] + 1e-6), up ? ceil(n[6] - 1e-6) : floor(n[6] + 1e-6)};
        c[0] = holds[0];
        c[1] = c[3] = floor(n[4] + 1e-6);
        c[2] = floor(n[5] + 1e-6);
        c[4] = holds[1];
        c[5] = c[7] = floor(n[7] + 1e-6);
        c[6] = floor(n[8] + 1e-6);
        c[8] = c[9] = 0;
        for (i = 0; i < 8; ++i) c[i] = dmin(dmax(c[i], 0.0), SF_PLAN_MAX_SAMPLES);
        consider_own(best, &T, c, RESERVE_BUDGET);
    }
}

/* From a plateau of the acceleration near its bound (jerk 0), the turn the LP's optima take
 * where no cruise fits: the plateau held (c3), one transition S2 to the opposite bound, that
 * held (c3'), and R2 back to 0 (the merged template with nodes 1 and 2 empty). Its search
 * from the rounded guide rarely holds: the fractional switch takes up less than a sample, so
 * the plateaus' whole lengths must meet both the velocity and the position almost exactly.
 * Here the transitions' whole lengths come first (the shortest few), the plateaus' real
 * holds that meet the end from them (turn_holds), then their roundings; the shortest that
 * holds is searched on (descent) with candidates of its own. */
static void turn_from_plateau(candidate *best, const pf *M)
{
    const double a0 = M->x0[2], A = M->B[2], level = a0 > 0 ? -A : A;
    double S[TURN_PAIRS][2], R[TURN_PAIRS][2], W[NW] = {0, 0, 0, 0, 0, 0}, found[NVAR], c[2];
    int ns, nr, i, j, a, b, fits = 3 * RESERVE_BUDGET, any = 0;
    double shortest;
    if (M->x0[3] != 0 || !(fabs(a0) >= 0.9 * A) || M->outside[2]) return;
    ns = transitions(M, level - a0, 4, S);
    nr = transitions(M, level, 2, R);
    W[3] = a0;
    W[4] = level - a0;
    shortest = best->found ? best->v.total : INF;
    for (i = 0; i < ns; ++i)
        for (j = 0; j < nr && fits > 0; ++j) {
            double n[NVAR] = {0, 0, 0, 0, 0, 0, 0, 0, 0, 0}, real;
            n[4] = S[i][0];
            n[5] = S[i][1];
            n[7] = R[j][0];
            n[8] = R[j][1];
            if (!turn_holds(M, n, W)) continue;
            real = dmax(n[3], 0) + dmax(n[6], 0) + 2 * (S[i][0] + R[j][0]) + S[i][1] + R[j][1];
            if (!(ceil(real - 1e-6) < shortest)) continue; /* it cannot be shorter */
            c[0] = n[3];
            c[1] = n[6];
            for (a = 0; a < 2; ++a)
                for (b = 0; b < 2 && fits > 0; ++b) {
                    phases ph;
                    double Wf[NW];
                    verdict v;
                    pf Q = *M;
                    int left = 1;
                    n[3] = dmax(0.0, a ? ceil(c[0]) : floor(c[0]));
                    n[6] = dmax(0.0, b ? ceil(c[1]) : floor(c[1]));
                    Q.budget = &left;
                    fits -= 1;
                    if (evaluate(&Q, n, &ph, Wf, &v) && v.total < shortest) {
                        shortest = v.total;
                        memcpy(found, n, sizeof found);
                        any = 1;
                    }
                }
        }
    if (any) consider_own(best, M, found, RESERVE_BUDGET);
    turn_at_the_bounds(best, M, W);
}

/* SHAPED counts from continuous segment lengths len[] (T->seg's order), laid on the grid
 * from the start: an arc's whole samples are those before its continuous end that the ones
 * before left, its switch sample the one its end falls in; a hold ends at its continuous
 * end rounded down, or up where bit h of `up` is set (h counting the holds). So the grid
 * stays within a sample or two of the continuous profile (a sample at each hold's end; an
 * arc under a sample still takes its switch sample), where rounding each length on its own
 * drifts by up to a sample per arc (short arcs). */
static void shaped_counts(const pf *T, const double *len, unsigned up, int early_ends, double *c)
{
    double t = 0, g = 0; /* the continuous and the grid's time at a segment's start */
    int i, h = 0;
    for (i = 0; i < T->nseg; ++i) {
        const double end = t + len[i];
        if (T->seg[i] != 0) {
            c[i] = dmax(floor(end - g + 1e-6), 0.0);
            g += c[i] + 1;
        } else {
            /* a MANY level before an arc under a sample: its switch sample and the arc's are
             * one transition of two samples, x_{L-1} taking a free value between (its bound
             * held) where the continuous arc's middle falls 0.5 to 1.5 samples into them; so
             * the hold ends where that puts them */
            const double early = early_ends && T->arcs == MANY && T->lvl[i] != 0 && i + 1 < T->nseg && len[i + 1] < 1
                                     ? 0.5 - len[i + 1] / 2 : 0.0;
            c[i] = dmax((up >> h++) & 1u ? ceil(end - early - g - 1e-6) : floor(end - early - g + 1e-6), 0.0);
            g += c[i] + (T->slevel == i + 1 || T->slevel2 == i + 1 || (T->arcs == MANY && T->lvl[i] != 0)); /* (a level's switch sample after it) */
        }
        c[i] = dmin(c[i], SF_PLAN_MAX_SAMPLES);
        t = end;
    }
}

/* the hold of T nearest to a in direction dir (+-1) of counts cur a sample or more long; -1
 * where there is none */
static int nearest(const pf *T, const double *cur, int a, int dir)
{
    int h;
    for (h = a + dir; h >= 0 && h < T->nseg; h += dir)
        if (T->seg[h] == 0 && cur[h] >= 1) return h;
    return -1;
}

/* MANY's rounding n (that does not hold) where a switch sample passes B_L: the arc it belongs
 * to (an arc's own, or the next arc's where it follows a hold: the hold's switch sample starts
 * that arc) a sample longer and the nearest hold of a sample or more after it, or before it,
 * a sample shorter, or, where those do not hold, none (a sample more). Each step tries every
 * such arc; where none holds, the next step goes on from the one that passed its bounds the
 * least, while that is less than before (at most REPAIR_FITS fits of candidates, and a fit of
 * the step's start each). The first that holds into n, v, W, ph (1), else 0 with n, v and W
 * unchanged (ph is its scratch).
 * The rounding lays an arc on the samples before its continuous end that the segments before
 * it left; where the grid runs behind, the arc's switch sample must carry more than a sample
 * (over 5015 random 4th-order retargets 389 of MANY's roundings passed only the snap's bound;
 * one step ended 102 more calls at the lower bound) */
static int many_repair(pf *T, double *n, verdict *v, double *W, phases *ph)
{
    verdict cv;
    double cur[NVAR], next[NVAR], c[NVAR], cW[NW], worst = v->worst;
    int i, p, d, h, a, q, na, arcs[NVAR], left = REPAIR_FITS, *was = T->budget, found = 0;
    memcpy(cur, n, sizeof cur);
    T->budget = &left;
    while (!found && left > 0 && fit(T, cur, ph, cW)) {
        double step_worst = INF;
        /* the arcs to lengthen, each once (ph is the scratch: the fit of cur, then the tries) */
        for (i = 0, p = 0, na = 0; i < T->nseg; ++i) {
            if (cur[i] > 0) p += 1;
            if (T->seg[i] == 0 && T->lvl[i] == 0) continue;
            p += 1; /* (past the switch sample: ph->u0[p - 1]) */
            if (!(fabs(ph->u0[p - 1]) > T->B[T->L] * (1 + TOL_BOUND))) continue;
            for (a = i; a < T->nseg && T->seg[a] == 0; ++a) { /* (a hold's: the arc after it) */
            }
            if (a < T->nseg && (na == 0 || arcs[na - 1] != a)) arcs[na++] = a;
        }
        for (q = 0; q < na && left > 0 && !found; ++q)
            for (d = 0, a = arcs[q]; d < 3 && left > 0 && !found; ++d) {
                /* the donor: the nearest hold after a, before it, or none (a sample more: a
                 * profile of arcs alone, at the lower bound, whose last switch sample passed
                 * d_max by 4 % holds with that arc a sample longer) */
                h = d < 2 ? nearest(T, cur, a, d ? -1 : 1) : -1;
                if (d < 2 && h < 0) continue;
                memcpy(c, cur, sizeof c);
                c[a] += 1;
                if (h >= 0) c[h] -= 1;
                found = evaluate(T, c, ph, cW, &cv);
                if (found) {
                    memcpy(n, c, sizeof c);
                    memcpy(W, cW, sizeof cW);
                    *v = cv;
                } else if (cv.worst < step_worst) {
                    step_worst = cv.worst;
                    memcpy(next, c, sizeof next);
                }
            }
        if (found || !(step_worst < worst)) break;
        worst = step_worst;
        memcpy(cur, next, sizeof cur);
    }
    T->budget = was;
    return found;
}

/* The SHAPED candidates from segments (T->seg, len: arcs at +-B_L and holds, continuous
 * lengths) laid on the grid with their first 4 holds rounded down or up (at most 16 fits of
 * T's budget; MANY's twice, 32): the shortest that holds into *from (returns 1), else the one
 * that passes its bounds the least (0; -1: none fitted), its verdict in *best_v, its fit's
 * peaks in from_W and, where it holds, its phases in from_ph (where not NULL). (MANY's that
 * do not hold are repaired by the caller: many_repair, whose frame is then not on
 * shaped_search's chain) */
static int shaped_best(pf *T, const double *len, double *from, verdict *best_v, double *from_W, phases *from_ph)
{
    phases ph;
    verdict v;
    double c[NVAR], last[NVAR], W[NW];
    int i, holds = 0, found = -1, early;
    unsigned up;
    for (i = 0; i < T->nseg; ++i) holds += T->seg[i] == 0;
    memset(c, 0, sizeof c);
    /* (MANY: with its levels' early ends, then, where none holds, without them: the first
     * four holds' roundings up do not reach a later hold's rounding down without the early
     * end, which held in 29 of the bench mix's calls) */
    for (early = T->arcs == MANY; early >= 0 && found < 1; --early)
        for (up = 0; up < (1u << (holds < 4 ? holds : 4)) && !(found == 1 && best_v->total <= T->lower); ++up) {
            shaped_counts(T, len, up, early, c);
            /* (a hold whose rounding down and up are the same count gives the last candidate
             * again: its verdict would be the same) */
            if (up > 0 && !memcmp(c, last, sizeof c)) continue;
            memcpy(last, c, sizeof c);
            if (evaluate(T, c, &ph, W, &v) ? found < 1 || v.total < best_v->total
                                           : v.worst < INF && (found < 0 || (found == 0 && v.worst < best_v->worst))) {
                memcpy(from, c, sizeof c);
                if (from_W != NULL) memcpy(from_W, W, sizeof W);
                if (from_ph != NULL && v.ok) copy_phases(from_ph, &ph); /* (only a holding one's is wanted) */
                *best_v = v;
                found = v.ok;
            }
        }
    return found;
}

/* A SHAPED template's continuous lengths under the bounds of G (lowered or not) into len, and
 * their samples into *total; 0 where there are none. T is the template (its fixed switch may
 * be set here), ctx the maker's. */
typedef int (*shaped_lengths)(const pf *G, pf *T, const void *ctx, double *len, double *total);

/* The search from template T's best candidate on the grid: its continuous lengths (`lengths`)
 * under the bounds as they are and lowered by 1, 2 and 4 samples' worth of the plan (room for
 * the grid), until one holds on the grid (shaped_best, 16 fits each); from the shortest that
 * holds, else the one that passes its bounds the least, with `budget` candidates of its own */
static void shaped_search(candidate *best, pf *T, const pf *P, shaped_lengths lengths, const void *ctx,
                          int budget)
{
    static const double lowered[4] = {0, 1, 2, 4};
    double len[NVAR], c[NVAR], from[NVAR], total = 0, least = INF, from_switch = T->fixed_switch;
    int q, i, found = -1, left, *was = T->budget;
    pf G = *P;
    T->budget = &left;
    for (q = 0; q < 4 && found < 1; ++q) {
        verdict v;
        double samples;
        int f;
        for (i = 2; i <= 4 && q > 0; ++i) G.B[i] = P->B[i] * (1 - lowered[q] / total);
        if (!lengths(&G, T, ctx, len, &samples)) {
            if (q == 0) break; /* (nothing to lower from) */
            continue;
        }
        if (q == 0) total = samples;
        if (!(total >= 8)) break;
        left = 16;
        f = shaped_best(T, len, c, &v, NULL, NULL);
        if (f == 1 || (f == 0 && v.worst < least)) {
            memcpy(from, c, sizeof c);
            least = v.worst;
            found = f;
            from_switch = T->fixed_switch; /* (lengths() sets it for its lengths) */
        }
    }
    T->budget = was; /* (the caller's again: left is gone after the return) */
    T->fixed_switch = from_switch; /* from's own, not the last level's */
    if (found >= 0) consider_own(best, T, from, budget);
}

/* cruise_at_the_bounds' lengths: the stop's (R3's guide) after the cruise that then ends at
 * the target */
static int cruise_lengths(const pf *G, pf *T, const void *ctx, double *len, double *total)
{
    static const int pattern[8] = {0, -1, 0, 1, 0, 1, 0, -1};
    const double v0 = G->x0[1];
    double q[3], stopping, cruise;
    int i;
    (void)T;
    (void)ctx;
    guide_r(G, 3, v0, q); /* nd, nj, na: the stop takes 4 nd + 2 nj + na, its way v0 times half that */
    stopping = 4 * q[0] + 2 * q[1] + q[2];
    cruise = G->T / v0 - stopping / 2;
    if (!(q[0] > 0) || !(cruise >= 0) || !(cruise + stopping <= SF_PLAN_MAX_SAMPLES)) return 0;
    for (i = 0; i < 8; ++i) len[i] = pattern[i] != 0 ? q[0] : i == 0 ? cruise : i == 4 ? q[2] : q[1];
    *total = cruise + stopping;
    return 1;
}

/* From a cruise (acceleration and jerk 0) towards a target at least a stopping distance
 * ahead: the cruise held, then the time-optimal stop at the bounds in SHAPED form, as the LP's
 * optima have it:
 *   c | -s arc, switch | jerk held | +s arc, switch | acceleration held | +s arc, switch |
 *   jerk held | -s arc, switch
 * (s the velocity's sign). The nest cannot take it: with the cruise's level fixed by the
 * start, its whole lengths leave no amplitude free for the position, and where the target
 * is a fraction of a cruise sample past the stopping distance its search ends by going past
 * the target and back (150 samples longer from Table I's cruise). The stop's continuous
 * lengths (R3's guide) after the cruise that then ends at the target, laid on the grid with
 * each hold rounded down or up (16 candidates); where none holds (the stop at the bounds
 * leaves the grid no room: the free switch samples cannot also keep the plateaus flat), the
 * same under the acceleration, jerk and snap bounds lowered by 1, 2 and 4 samples' worth of
 * the plan. The search goes on from the shortest that holds, else from the one that passes
 * its bounds the least, with candidates of its own. At most 64 + SEED_BUDGET fits. */
static void cruise_at_the_bounds(candidate *best, const pf *P)
{
    static const int pattern[8] = {0, -1, 0, 1, 0, 1, 0, -1};
    const double s = P->x0[1] > 0 ? 1.0 : -1.0;
    double len[NVAR], N;
    pf T = *P;
    int i, seg[8];
    if (P->L != 4 || P->top != 4 || P->x0[2] != 0 || P->x0[3] != 0 || !(P->x0[1] * P->T > 0) || P->outside[1])
        return;
    if (!cruise_lengths(P, &T, NULL, len, &N) || !(N >= 8)) return;
    if (best->found && !(ceil(N - 1e-6) < best->v.total)) return; /* nothing to gain */
    for (i = 0; i < 8; ++i) seg[i] = (int)(pattern[i] * s);
    shaped_template(&T, seg, 8, -1);
    shaped_search(best, &T, P, cruise_lengths, NULL, SEED_BUDGET);
}


/* SHAPED segments seg[0..m): how many are arcs, and the first arc's index (m: none) */
static int count_arcs(const int *seg, int m)
{
    int i, arcs = 0;
    for (i = 0; i < m; ++i) arcs += seg[i] != 0;
    return arcs;
}

static int first_arc(const int *seg, int m)
{
    int f = 0;
    while (f < m && seg[f] == 0) ++f;
    return f;
}

/* The misses of SHAPED segments (seg, len, continuous): the end state against the target
 * (L rows, scaled by sc), then for each hold after an arc the level it holds at its bound
 * (what[h] = k: x_k at level[h] and x_{k+1} .. x_{L-1} at 0, one row each; at 4th order 3
 * the jerk, 2 the acceleration, 1 the velocity, at 3rd 2 the acceleration, 1 the
 * velocity; 0 none), each row in its bound */
static int shaped_miss(const pf *P, const int *seg, int m, const double *len, const int *what,
                       const double *level, const double *sc, double *F)
{
    const int L = P->L;
    double x[4];
    int i, r = L, h = 0, q;
    for (i = 0; i < L; ++i) x[i] = P->x0[i];
    for (i = 0; i < m; ++i) {
        if (seg[i] == 0) {
            const int w = what[h];
            for (q = L - 1; w > 0 && q >= w; --q)
                F[r++] = (x[q] - (q == w ? level[h] : 0.0)) / P->B[q];
            h += 1;
        }
        if (len[i] > 0) sf__advance(L, x, seg[i] * P->B[L], len[i]);
    }
    for (i = 0; i < L; ++i) F[i] = (x[i] - (i == 0 ? P->T : 0.0)) / sc[i];
    return r;
}

/* The continuous lengths of SHAPED segments that end at rest at the target with each hold
 * after an arc at the bound it holds in len's guess (held_level: x_{L-1} where it is over
 * 90 % of its bound there, else the highest derivative below it that is, with the ones above
 * it near 0; else the hold is free), by Levenberg-Marquardt on the lengths (kept >= 0) from
 * len; 0 when it does not converge (len then as it was) */
typedef struct shaped_ctx {
    const pf *P;
    const int *seg, *what;
    int m;
    const double *level, *sc;
} shaped_ctx;

static int shaped_rows(const void *ctx, const double *t, double *F)
{
    const shaped_ctx *c = (const shaped_ctx *)ctx;
    return shaped_miss(c->P, c->seg, c->m, t, c->what, c->level, c->sc, F);
}

/* The level a hold from state x keeps at its bound: the highest x_k (k = L-1 .. 1) over 0.9
 * of its bound with the ones above it near 0 (under 0.01 of theirs: a hold of x_k at its
 * bound has x_{k+1} .. x_{L-1} at 0; without that test, a hold at 0.04 a_max after a cruise
 * near v_max took the velocity's rows, and the solve failed); 0 for none (a free level) */
static int held_level(const pf *P, const double *x)
{
    int k, q;
    for (k = P->L - 1; k >= 1; --k) {
        int rest = 1;
        for (q = k + 1; q < P->L; ++q) rest = rest && fabs(x[q]) < 0.01 * P->B[q];
        if (rest && fabs(x[k]) > 0.9 * P->B[k]) return k;
    }
    return 0;
}

static int shaped_solve_(const pf *P, const int *seg, int m, double *len)
{
    const int L = P->L;
    double t[NVAR], level[NVAR], sc[4], x[4], tau = 0;
    int what[NVAR], i, k, h = 0, any_arc = 0;
    const shaped_ctx ctx = {P, seg, what, m, level, sc};
    for (i = 0; i < L; ++i) x[i] = P->x0[i];
    for (i = 0; i < m; ++i) {
        t[i] = len[i];
        tau = dmax(tau, len[i]);
        if (seg[i] == 0) {
            what[h] = 0;
            if (any_arc) {
                k = held_level(P, x);
                if (k > 0) {
                    what[h] = k;
                    level[h] = sgn(x[k]) * P->B[k];
                }
            }
            h += 1;
        } else {
            any_arc = 1;
        }
        if (len[i] > 0) sf__advance(L, x, seg[i] * P->B[L], len[i]);
    }
    if (P->top != L || !end_scales(P, tau, sc)) return 0;
    /* to 1e-7 of the rows' scales: a guide for the grid, whose fit is exact (the iteration
     * often stalls at 1e-8 on rounding, and 5 in 4000 plans of the quality bench's kinds came
     * out shorter for it) */
    if (!lm_solve(m, t, tau, 1e-7, shaped_rows, &ctx)) return 0;
    memcpy(len, t, sizeof(double) * (size_t)m);
    return 1;
}

/* a hash of what shaped_solve's result depends on (mixed as memo_key mixes) */
static uint64_t solve_key(const pf *P, const int *seg, int m, const double *len)
{
    uint64_t h = 0x13198a2e03707344u, b;
    int i;
    for (i = 0; i < 2 * m + 2 * P->L + 3; ++i) {
        const double v = i < m ? len[i] : i < 2 * m ? (double)seg[i - m] : i < 2 * m + P->L ? P->x0[i - 2 * m]
                         : i < 2 * m + 2 * P->L ? P->B[i - 2 * m - P->L + 1] : i == 2 * m + 2 * P->L ? P->T
                         : i == 2 * m + 2 * P->L + 1 ? (double)(P->L + 8 * P->top) : (double)m;
        memcpy(&b, &v, sizeof b);
        h ^= b;
        h *= 0x9e3779b97f4a7c15u;
        h ^= h >> 29;
    }
    return h | 1;
}

/* shaped_solve_, remembered in the call's memo (its solve slots) */
static int shaped_solve(const pf *P, const int *seg, int m, double *len)
{
    memo *c = P->memo;
    uint64_t key;
    int i, ok;
    if (c == NULL) return shaped_solve_(P, seg, m, len);
    key = solve_key(P, seg, m, len);
    for (i = 0; i < SOLVES; ++i)
        if (c->solve_key[i] == key) {
            if (isnan(c->solved[i][0])) return 0;
            memcpy(len, c->solved[i], sizeof(double) * (size_t)m);
            return 1;
        }
    ok = shaped_solve_(P, seg, m, len);
    i = c->next_solve;
    c->next_solve = (i + 1) % SOLVES;
    c->solve_key[i] = key;
    if (ok) memcpy(c->solved[i], len, sizeof(double) * (size_t)m);
    else c->solved[i][0] = (double)NAN;
    return ok;
}

/* shaped_solve again where it failed (stop_lengths, any order), with a sliver of an arc of
 * the first arc's other sign before it. The case it is for: the first arc ends in a hold at
 * a level below x_{L-1} (x_{L-1} 0 and x_{L-2} at its bound: a ramp straight into a cruise at
 * v_max at 3rd order), whose two rows outnumber the arc's one length; the continuous optimum
 * reaches the level exactly with such a sliver first. The sliver (from 0.1 samples) is then
 * dropped: its net taken from the arc after it, its time given to the hold after that, so the
 * lengths stay those of seg (on the grid the first sample takes the sliver's place: the
 * LP's optima start that way). len: the guess in, the lengths out; 0 where it does not
 * solve, or the sliver is not under a sample or longer than the arc. */
static int ramp_solve(const pf *P, const int *seg, int m, double *len)
{
    int aseg[NVAR];
    const int f = first_arc(seg, m);
    double alen[NVAR];
    if (f + 1 >= m || seg[f + 1] != 0 || m + 1 > SHAPED_SEGS) return 0;
    memcpy(aseg, seg, sizeof(int) * (size_t)f);
    memcpy(alen, len, sizeof(double) * (size_t)f);
    aseg[f] = -seg[f];
    alen[f] = 0.1;
    memcpy(aseg + f + 1, seg + f, sizeof(int) * (size_t)(m - f));
    memcpy(alen + f + 1, len + f, sizeof(double) * (size_t)(m - f));
    alen[f + 1] += 0.1;
    alen[f + 2] = dmax(alen[f + 2] - 0.2, 0.0);
    if (!shaped_solve(P, aseg, m + 1, alen) || !(alen[f] < 1) || !(alen[f] <= alen[f + 1])) return 0;
    alen[f + 1] -= alen[f];
    alen[f + 2] += 2 * alen[f];
    memcpy(len, alen, sizeof(double) * (size_t)f);
    memcpy(len + f, alen + f + 1, sizeof(double) * (size_t)(m - f));
    return 1;
}

/* near_the_stop's shape: segments (continuous lengths: the guess), and the arc whose switch
 * sample is fixed (-1: none) */
typedef struct shape {
    const int *seg;
    const double *len;
    int m, first;
} shape;

/* near_the_stop's lengths: the shape solved (shaped_solve) under G's bounds; where its first
 * arc's switch is fixed, at the arc's fraction past its whole samples as shaped_counts lays
 * them (the holds before it rounded down) */
static int stop_lengths(const pf *G, pf *T, const void *ctx, double *len, double *total)
{
    const shape *sh = (const shape *)ctx;
    int i;
    memcpy(len, sh->len, sizeof(double) * (size_t)sh->m);
    if (!shaped_solve(G, sh->seg, sh->m, len) && !ramp_solve(G, sh->seg, sh->m, len)) return 0;
    for (i = 0, *total = 0; i < sh->m; ++i) *total += len[i] + (sh->seg[i] != 0); /* its samples */
    if (sh->first >= 0) {
        double t = 0, g = 0;
        for (i = 0; i < sh->first; ++i) {
            t += len[i];
            g += dmax(floor(t - g + 1e-6), 0.0);
        }
        t += len[sh->first];
        T->fixed_switch = dmin(dmax(t - g - floor(t - g + 1e-6), 0.0), 1.0);
    }
    return 1;
}

/* A profile's phases (their constants: x_L = u0) as SHAPED segments, into seg and len
 * (continuous lengths): each phase of x_L = u != 0 an arc at +-B_L of |u| / B_L of its samples,
 * the rest of them split between the holds before and after it (the half before a first arc
 * dropped: nothing comes before it); a phase of x_L = 0 part of the hold it falls in. Every arc
 * is followed by a hold (of 0 samples where the arc is at B_L). With `merge`, a phase of the
 * sign of the arc before, where only that arc's rest comes between, continues that arc (both
 * rests to the hold after it); with merge 2 also, a phase of x_L worth under a quarter of a
 * sample at B_L is part of a hold, not an arc. Returns how many segments, or -1 where they
 * are more than SHAPED_SEGS. */
static int to_segments(const pf *P, const phases *ph, int merge, int *seg, double *len)
{
    int p, nseg = 0, rest_only = 0; /* rest_only: the last hold is an arc's rest alone */
    for (p = 0; p < NVAR; ++p) len[p] = 0;
    for (p = 0; p < ph->n; ++p) {
        const double u = ph->u0[p], t = ph->len[p], at = fabs(u) / P->B[P->L] * t;
        const int sg = u > 0 ? 1 : u < 0 ? -1 : 0, arc = sg != 0 && at > (merge == 2 ? 0.25 : 1e-9);
        if (!(t > 0)) continue;
        if (merge && rest_only && arc && seg[nseg - 2] == sg) { /* (nseg >= 2: an arc and its hold) */
            len[nseg - 2] += at;
            len[nseg - 1] += t - at;
            continue;
        }
        if (nseg + 2 > SHAPED_SEGS) return -1;
        if (!arc) { /* a hold: the last segment is one already, but before a first arc */
            if (nseg == 0) {
                seg[0] = 0;
                nseg = 1;
            }
            len[nseg - 1] += t;
            rest_only = 0;
            continue;
        }
        if (nseg > 0) len[nseg - 1] += (t - at) / 2;
        seg[nseg] = sg;
        len[nseg++] = at;
        seg[nseg] = 0;
        len[nseg++] = (t - at) / 2;
        rest_only = 1;
    }
    while (nseg > 0 && seg[nseg - 1] == 0) nseg -= 1; /* a hold after the last arc is the rest */
    return nseg;
}

/* A target about a stopping distance ahead: the stop's own shape in SHAPED form. The stop
 * (the search of node L - 1 to rest, position free) as arcs at +-B_L and holds
 * (to_segments). The LP's optima for a target a little past the stop hold longer (the stop's
 * shape, its switches moved); for one a little short they overshoot the jerk at the end and
 * bring it back: arcs of one sign with a hold of under 2 samples between merged, and where
 * that leaves 3 arcs, one more of the last's opposite sign at the end. Each laid on the grid
 * (shaped_best) as it is, and solved (shaped_solve: the lengths that end at the target with
 * the holds at their bounds, the stop's own holds being a sample or two off for it); the
 * search goes on from the best of each, with candidates of its own. */
static void near_the_stop(candidate *best, const pf *P)
{
    pf Q = *P, T = *P;
    phases ph;
    verdict v;
    double x[4], len[NVAR], mlen[NVAR], from[NVAR];
    int p, k, nseg = 0, arcs, left = 100, seg[NVAR], mseg[NVAR];
    if (P->L != 4 || P->top != 4 || (best->found && at_lower(P, &best->v))) return;
    Q.top = P->L - 1;
    Q.budget = &left;
    Q.switches = 0;
    if (!to_zero(&Q, &ph, &v, x)) return;
    nseg = to_segments(P, &ph, 0, seg, len);
    if (nseg < 0) return;
    T.budget = &left;
    for (k = 0; k < 4; ++k) {
        int m = 0, found = -1, added = 0, first = -1;
        verdict bv;
        /* k = 0: the stop's arcs; 1, 2: merged across short holds, and one more, to a quarter of
         * the jerk's bound and to it (the last arc longer by as much); 3: the stop's 4 arcs, the
         * last on past 0 by as much as it came (to the jerk's bound at most), a hold there and a
         * fifth arc back (solved only, and the first arc's switch sample fixed at its
         * continuous fraction: the fit takes 4) */
        const double extra = (k == 1 ? 0.25 : 1.0) * P->B[3] / P->B[4];
        for (p = 0; p < nseg; ++p) {
            const int short_hold = (k == 1 || k == 2) && seg[p] == 0 && len[p] < 2 && p > 0 && p + 1 < nseg &&
                                   seg[p - 1] == seg[p + 1];
            if (short_hold) { /* dropped: the merged arc turns x_{L-1} at once */
                mlen[m - 1] += len[p + 1];
                ++p;
                continue;
            }
            mseg[m] = seg[p];
            mlen[m++] = len[p];
        }
        for (p = 0, arcs = 0; p < m; ++p) arcs += mseg[p] != 0;
        if ((k == 1 || k == 2) && arcs == 3 && m < SHAPED_SEGS) {
            mlen[m - 1] += extra;
            mseg[m] = -mseg[m - 1];
            mlen[m++] = extra;
            arcs = 4;
            added = 1;
        }
        if (k == 3) {
            double q;
            if (arcs != 4 || m + 2 > SHAPED_SEGS) continue;
            /* (the swing: as far past 0 as the last arc came from, at most to the bound) */
            q = dmin(P->B[3] / P->B[4], mlen[m - 1]);
            mlen[m - 1] += q;
            mseg[m] = 0;
            mlen[m++] = 1;
            mseg[m] = -mseg[m - 2];
            mlen[m++] = q;
            for (p = 0; p < m && first < 0; ++p)
                if (mseg[p] != 0) first = p;
        } else if (arcs != 4 || (k == 2 && !added) ||
                   (k >= 1 && m == nseg && !memcmp(mseg, seg, sizeof(int) * (size_t)m))) {
            continue;
        }
        shaped_template(&T, mseg, m, first);
        left = 16;
        if (k < 3) found = shaped_best(&T, mlen, from, &bv, NULL, NULL);
        if (found >= 0) consider_own(best, &T, from, NEAR_BUDGET);
        /* and solved: the lengths that end at the target with the holds at their bounds */
        {
            const shape sh = {mseg, mlen, m, first};
            shaped_search(best, &T, P, stop_lengths, &sh, NEAR_BUDGET);
        }
    }
}

/* Segments seg, len (m) without their holds at a free level: holds after an arc at whose
 * start neither x_{L-1} nor a derivative below it is at its bound (held_level, as
 * shaped_solve). A time-optimal profile has no such hold: x_L sits at +-B_L except where a
 * bound holds x_{L-1} or a lower derivative, and the LP's optima run the arcs on to their
 * peak instead (at 3rd order a triangle of acceleration). But a solve from a guess with
 * one keeps it, as it finds the lengths nearest the guess. Arcs of one sign that come to
 * meet are one; the dropped hold's time is left to the solve. Into oseg, olen; returns
 * their count, or -1 where none is dropped. */
static int without_free_holds(const pf *P, const int *seg, const double *len, int m, int *oseg, double *olen)
{
    const int L = P->L;
    double x[4];
    int i, n = 0, any_arc = 0, dropped = 0;
    for (i = 0; i < L; ++i) x[i] = P->x0[i];
    for (i = 0; i < m; ++i) {
        if (seg[i] == 0 && any_arc) {
            if (!held_level(P, x)) {
                dropped = 1;
                continue; /* (its time is the solve's to find again) */
            }
        }
        any_arc = any_arc || seg[i] != 0;
        if (len[i] > 0) sf__advance(L, x, seg[i] * P->B[L], len[i]);
        if (n > 0 && seg[i] != 0 && oseg[n - 1] == seg[i]) {
            olen[n - 1] += len[i];
            continue;
        }
        oseg[n] = seg[i];
        olen[n++] = len[i];
    }
    return dropped ? n : -1;
}

/* The first hold of SHAPED segments seg, len (m) after `after` arcs or more whose start is
 * at x_k's bound (held_level), its index, and the state at its start into x; m where none is.
 * A hold of no length only where x_k is at the bound itself (to 1e-6 of it: an arc that
 * touches it), not merely over 0.9 of it: the least time's profile has such empty holds
 * between any two arcs, and a level row there forced x_k to its bound where the profile
 * only passes near it (a 3rd-order retarget from 0.995 a_max, its first arc 0.03 samples
 * long: the fit took the jerk to 2.2 j_max, and the searches ended 11 samples over the
 * LP's 195) */
static int level_hold(const pf *P, const int *seg, const double *len, int m, int k, int after, double *x)
{
    int p, i, arcs = 0;
    for (i = 0; i < P->L; ++i) x[i] = P->x0[i];
    for (p = 0; p < m; ++p) {
        if (seg[p] == 0 && arcs >= after && held_level(P, x) == k &&
            (len[p] > 0 || fabs(x[k]) >= (1 - 1e-6) * P->B[k]))
            break;
        arcs += seg[p] != 0;
        if (len[p] > 0) sf__advance(P->L, x, seg[p] * P->B[P->L], len[p]);
    }
    return p;
}

/* The search from SHAPED segments seg, len (m) of top arcs, or top + 1 with the first's
 * switch sample fixed (at its continuous fraction: stop_lengths) so that the fit stays
 * square: solved (shaped_solve), laid on the grid and searched with SHAPE_BUDGET candidates
 * of its own (shaped_search). Where a hold after the first arc is at x_{L-1}'s bound in the
 * guess, first with that hold's level a row of the fit and a switch sample after the hold
 * its column (pf.slevel: on the grid the LP's optima hold the level exactly, where the
 * arcs' switch samples alone, all taken by the end conditions, leave it over the bound or
 * under it); without, where that finds nothing sooner. Before those, with top + 1 arcs and a
 * hold after two arcs or more at x_{L-2}'s bound in the guess (x_{L-1} near 0: at 4th order
 * the acceleration's plateau, at 3rd a cruise at v_max), that level and x_{L-1}'s 0 two rows
 * of the fit, whose columns are the switch sample after the hold and the switch samples of
 * all top + 1 arcs (pf.slevel_x): the grid then holds the plateau at the bound, as the LP's
 * optima do (over 1500 4th-order and 11,000 3rd-order retargets, 67 and 140 plans shorter,
 * none longer). With level_only, only that form, where the segments have such a hold. */
static void shape_search_one(candidate *best, const pf *P, const int *seg, const double *len, int m, int level_only)
{
    pf T = *P;
    const int arcs = count_arcs(seg, m), f = arcs == P->top + 1 ? first_arc(seg, m) : -1;
    int p;
    if (arcs < P->top || arcs > P->top + 1) return;
    if (arcs == P->top + 1 && P->L >= 3) { /* a hold at x_{L-2}'s bound: its level two rows */
        double x[4];
        /* (after two arcs at least: the level's two rows take the switch samples before the
         * hold, and one arc's alone leaves the system singular) */
        p = level_hold(P, seg, len, m, P->L - 2, 2, x);
        if (p < m) {
            const shape sh = {seg, len, m, -1};
            const double was = best->found ? best->v.total : INF;
            shaped_template(&T, seg, m, -1);
            T.slevel = p + 1;
            T.slevel_x = P->L - 2;
            T.slevel_sign = sgn(x[P->L - 2]);
            shaped_search(best, &T, P, stop_lengths, &sh, SHAPE_BUDGET);
            if ((best->found && best->v.total < was) || level_only) return;
            T = *P;
        }
    }
    shaped_template(&T, seg, m, f);
    {
        const shape sh = {seg, len, m, f};
        double x[4], solved[NVAR];
        const double *from = len; /* the lengths the level's hold is found in */
        /* with the first hold at x_{L-1}'s bound a row of the fit (its level: the grid's
         * switch samples all go to the end conditions otherwise, and the hold comes out over
         * the bound or under it); in the guess, else in the guess solved (a variant's guess,
         * an opposite arc of a sample first, left the hold under 0.9 a_max where the solve
         * takes it to the bound, and the grid then passed a_max by 2 %: 122 samples where the
         * LP takes 118, now 118) */
        p = level_hold(P, seg, len, m, P->L - 1, 1, x);
        if (p == m) {
            memcpy(solved, len, sizeof(double) * (size_t)m);
            if (shaped_solve(P, seg, m, solved)) {
                from = solved;
                p = level_hold(P, seg, solved, m, P->L - 1, 1, x);
            }
        }
        if (p < m) {
            const double was = best->found ? best->v.total : INF;
            const shape at = {seg, from, m, f};
            T.slevel = p + 1;
            T.slevel_sign = sgn(x[P->L - 1]);
            shaped_search(best, &T, P, stop_lengths, &at, SHAPE_BUDGET);
            if (best->found && best->v.total < was) return;
            T.slevel = 0; /* and without, where that found nothing sooner */
        }
        shaped_search(best, &T, P, stop_lengths, &sh, SHAPE_BUDGET);
    }
}

/* The least time's own profile (least_time.c: phases of jerk +-B_L or 0, in samples) as
 * SHAPED segments: each arc and the hold after it (0 long where none), arcs of one sign with
 * no hold between one, the hold after the last dropped (the rest). Their count; -1 where they
 * are more than max. */
static int least_segments(const double *jerk, const double *dur, int n, int max, int *seg, double *len)
{
    int p, m = 0;
    for (p = 0; p < n; ++p) {
        const int sg = jerk[p] > 0 ? 1 : jerk[p] < 0 ? -1 : 0;
        if (!(dur[p] > 1e-9)) continue;
        if (sg == 0) { /* a hold: the last segment is one already, but before a first arc */
            if (m == 0) {
                seg[0] = 0;
                len[0] = 0;
                m = 1;
            }
            len[m - 1] += dur[p];
            continue;
        }
        if (m >= 2 && seg[m - 2] == sg && len[m - 1] == 0) { /* on with the arc before */
            len[m - 2] += dur[p];
            continue;
        }
        if (m + 2 > max) return -1;
        seg[m] = sg;
        len[m++] = dur[p];
        seg[m] = 0;
        len[m++] = 0;
    }
    while (m > 0 && seg[m - 1] == 0) m -= 1;
    return m;
}

/* MANY's template from the least time's segments seg, len (m; continuous, in samples): each
 * hold's level where its start is at a bound (x_k within 1e-6 of +-B_k, x_{L-1}'s times jf
 * for a profile under a lowered bound, the derivatives above it within 1e-6 of 0: the least
 * time's plateaus are at the bounds to rounding), else free; no memo (its few fits) */
static void many_template(pf *T, const int *seg, const double *len, int m, double jf)
{
    double x[4];
    int i, k, q;
    shaped_template(T, seg, m, -1);
    T->arcs = MANY;
    T->memo = NULL;
    T->many_jerk = jf;
    for (i = 0; i < T->L; ++i) x[i] = T->x0[i];
    for (i = 0; i < m; ++i) {
        T->lvl[i] = 0;
        for (k = T->L - 1; k >= 1 && seg[i] == 0 && T->lvl[i] == 0; --k) {
            const double b = T->B[k] * (k == T->L - 1 ? jf : 1.0);
            int rest = fabs(fabs(x[k]) - b) <= 1e-6 * b;
            for (q = k + 1; q < T->L; ++q) rest = rest && fabs(x[q]) <= 1e-6 * T->B[q];
            if (rest) T->lvl[i] = (signed char)(x[k] > 0 ? k : -k);
        }
        if (len[i] > 0) sf__advance(T->L, x, seg[i] * T->B[T->L], len[i]);
    }
}

/* The least time's profile as the call's lower bound solved it: least_on_the_grid's first,
 * under the bounds as they are (solved 0: not solved there; n 0: none) */
typedef struct least_profile {
    int solved, n;
    double jerk[16], dur[16]; /* (the top derivative's: the snap's for a 4th-order move) */
} least_profile;

/* whether least_on_the_grid lays more roundings: in pass 0 until one holds, in pass 1 (MANY)
 * until one holds at the lower bound */
static int laying(int pass, int found, const pf *P, const verdict *v)
{
    return found < 1 || (pass == 1 && !at_lower(P, v));
}

/* The least time's profile on the grid (a move or a stop at 3rd order, a stop at 4th: the
 * same problem one derivative up, velocity to 0 under a_max, j_max, d_max; a move at 4th: the
 * snap-limited least time's), into best. Pass 0 as SHAPED (a 4th-order move of more arcs than
 * SHAPED holds as MANY); pass 1, where pass 0 found none at the lower bound and did not take
 * MANY, the same profiles as MANY, pass 0's holding rounding searched too where a MANY one
 * replaced it. Its lengths under the bounds as they are and with x_{L-1}'s lowered by 1, 2
 * and 4 samples' worth of the plan (room for the grid, as shaped_search's), as SHAPED
 * segments (least_segments)
 * with level rows: a cruise at x_{L-2}'s bound its two, and the first plateau at x_{L-1}'s
 * (then without it, where that does not hold: with that row alone 5 of 4000 random 3rd-order
 * calls and 11 of 4000 4th-order came out a sample longer); else the plateaus at x_{L-1}'s, up
 * to two. Their roundings (shaped_best) until one holds, and the search from it with a few
 * candidates of its own (from one that does not hold, a repair took 144,000 instructions a
 * call and ended at the bound in 45 of 2061 calls). The lengths are the continuous optimum's
 * already: no solve. 1 where a rounding holds at the lower bound: it is *best as it is, its
 * phases in *at_bound. */
static int least_on_the_grid(candidate *best, const pf *P, const least_profile *first, phases *at_bound)
{
    /* the bound lowered by 0, 1, 2 and 4 samples' worth of the plan; then, for a 4th-order
     * move (q 4, 5), the bounds as they are and the longest hold 1 and 2 samples longer (room
     * where the profile has a cruise, which takes up a lowered bound's time: over bench_plan's
     * 20,000-call mix 61 4th-order retargets came out shorter; for stops it took a quarter
     * more time for 1 plan) */
    static const double lowered[6] = {0, 1, 2, 4, 0, 0};
    double jerk[16], dur[16], len[NVAR], x[4], c[NVAR], from[NVAR], B[4], total = 0, least = INF;
    double Wc[NW], from_W[NW];
    verdict v, from_v;
    phases ph;
    int seg[NVAR], q, i, m, p, arcs, left, f, third, with3, found = -1, pass, tried_many = 0, had0 = 0;
    double from0[NVAR]; /* pass 0's holding rounding, where pass 1 starts (kept0 its template) */
    pf T, kept, kept0;
    const int move4 = P->L == 4 && P->top == 4; /* a 4th-order move: the snap-limited least time's */
    const int k = P->top == 2 || move4 ? 0 : P->L - 3; /* 0: a move or a stop at 3rd order, a move at
                                                          4th; 1: a stop at 4th, one derivative up */
    for (pass = 0; pass < 2; ++pass) {
        /* pass 1: the same profiles as MANY, where pass 0's SHAPED roundings found none at the
         * lower bound (SHAPED's level rows are three at most, MANY's every hold at a bound); not
         * where pass 0 took MANY already */
        if (pass == 1 && (tried_many || (found == 1 && at_lower(P, &from_v)))) break;
        if (pass == 1 && found == 1) {
            kept0 = kept;
            memcpy(from0, from, sizeof from);
            had0 = 1;
        }
        for (q = 0, total = 0; q < (move4 ? 6 : 4) && laying(pass, found, P, &from_v); ++q) {
            int cnt, many = pass;
            T = *P;
            B[1] = P->B[1 + k]; /* (the cruise at its bound and the arcs at B_L are the template's) */
            B[2] = P->B[2 + k] * (move4 ? 1 : 1 - lowered[q] / dmax(total, 1));
            B[3] = P->B[3 + k] * (move4 ? 1 - lowered[q] / dmax(total, 1) : 1); /* (x_{L-1}'s) */
            if ((q == 0 || q >= 4) && first->solved) {
                memcpy(jerk, first->jerk, sizeof jerk);
                memcpy(dur, first->dur, sizeof dur);
                cnt = first->n;
            } else if (move4) {
                double t4;
                cnt = sf__least_profile4_near(P->T, TOL * fabs(P->T) + P->rounding, P->x0[1], P->x0[2], P->x0[3], B[1],
                                              B[2], B[3], P->B[4], jerk, dur, &t4);
            } else
                cnt = P->top == 2 ? sf__least_stop_profile(P->x0[1], P->x0[2], B[1], B[2], B[3], jerk, dur)
                                  : sf__least_profile(k ? -P->x0[1] : P->T, P->x0[1 + k], P->x0[2 + k], B[1], B[2], B[3],
                                                      jerk, dur);
            m = least_segments(jerk, dur, cnt, SHAPED_SEGS, seg, len);
            /* a 4th-order move of more arcs than SHAPED holds: MANY */
            if (pass == 0 && move4 && (m < 0 || count_arcs(seg, m) > P->top + 1)) many = tried_many = 1;
            if (many) m = least_segments(jerk, dur, cnt, NVAR, seg, len);
            if (m <= 0) break;
            if (q == 0)
                for (i = 0; i < m; ++i) total += len[i];
            if (q >= 4) { /* the longest hold q - 3 samples longer */
                int h = -1;
                for (i = 0; i < m; ++i)
                    if (seg[i] == 0 && (h < 0 || len[i] > len[h])) h = i;
                if (h < 0) break;
                len[h] += q - 3;
            }
            arcs = count_arcs(seg, m);
            if ((!many && (arcs < P->top || arcs > P->top + 1)) || !(total >= 8)) break;
            if (many)
                many_template(&T, seg, len, m, B[move4 ? 3 : 2] / P->B[P->L - 1]); /* (x_{L-1}'s bound, lowered) */
            else {
                shaped_template(&T, seg, m, -1);
                if (arcs == P->top + 1) {
                    p = level_hold(P, seg, len, m, P->L - 2, 2, x);
                    if (p == m) break;
                    T.slevel_x = P->L - 2;
                } else
                    p = level_hold(P, seg, len, m, P->L - 1, 1, x);
                if (p < m) {
                    T.slevel = p + 1;
                    T.slevel_sign = sgn(x[T.slevel_x]);
                }
                if (p < m && arcs == P->top) { /* and a second plateau at x_{L-1}'s bound: its row too */
                    int before = 0, p2;
                    for (i = 0; i < p; ++i) before += seg[i] != 0;
                    p2 = level_hold(P, seg, len, m, P->L - 1, before + 1, x);
                    if (p2 < m) {
                        T.slevel2 = p2 + 1;
                        T.slevel2_sign = sgn(x[P->L - 1]);
                    }
                } else if (p < m && P->top <= 3) { /* with the cruise's, the first plateau's: a third row */
                    const int p2 = level_hold(P, seg, len, m, P->L - 1, 1, x);
                    if (p2 < m) {
                        T.slevel2 = p2 + 1;
                        T.slevel2_sign = sgn(x[P->L - 1]);
                    }
                }
            }
            with3 = T.slevel2 > 0 && arcs > P->top;
            for (third = with3; third >= 0 && laying(pass, found, P, &from_v); --third) {
                if (with3 && !third) T.slevel2 = 0; /* (the cruise's without it, where it does not hold) */
                left = T.arcs == MANY ? 32 : 16;
                T.budget = &left;
                f = shaped_best(&T, len, c, &v, Wc, &ph);
                if (f == 0 && T.arcs == MANY && many_repair(&T, c, &v, Wc, &ph)) f = 1;
                if ((f == 1 && (found < 1 || v.total < from_v.total)) || (f == 0 && found < 1 && v.worst < least)) {
                    memcpy(from, c, sizeof c);
                    memcpy(from_W, Wc, sizeof Wc);
                    if (f == 1) copy_phases(at_bound, &ph);
                    from_v = v;
                    least = v.worst;
                    found = f;
                    kept = T;
                }
            }
        }
    }
    if (found == 1 && at_lower(P, &from_v) && (!best->found || sooner(&from_v, &best->v))) {
        /* at the lower bound: the plan (the search from it would fit it again and stop) */
        best->found = 1;
        best->P = kept;
        best->P.budget = NULL;
        memcpy(best->n, from, sizeof from);
        memcpy(best->W, from_W, sizeof from_W);
        best->v = from_v;
        return 1;
    }
    if (found == 1) consider_own(best, &kept, from, LEAST_BUDGET);
    /* and pass 0's start where a shorter MANY rounding replaced it: the search from a shorter
     * start does not always end sooner (6 of 48,000 random 4th-order calls came out 1 or 2
     * samples longer from the MANY start alone) */
    if (had0 && kept.arcs != kept0.arcs) consider_own(best, &kept0, from0, LEAST_BUDGET);
    return 0;
}

/* An arc of seg, len (m) in which x_{L-1} passes 0 with x_{L-2} at its bound there (within
 * 2 %: the LP's optima touch it, at 3rd order the velocity at v_max as the acceleration
 * turns), split at that instant by a hold of 0 length: its rows in the solve (x_{L-1} 0,
 * x_{L-2} at the bound) hold the touch, which the solve does not see otherwise (its rows are
 * the end and the holds'; the grid then passes the bound by a few 1e-4). The first such arc
 * after `skip` of them. Into oseg, olen; their count, or -1 where no (further) arc touches. */
static int touch_split(const pf *P, const int *seg, const double *len, int m, int skip, int *oseg, double *olen)
{
    const int L = P->L;
    double x[4], y[4];
    int i, k, n = 0, split = 0;
    for (i = 0; i < L; ++i) x[i] = P->x0[i];
    for (i = 0; i < m; ++i) {
        const double u = seg[i] * P->B[L], at = u != 0 ? -x[L - 1] / u : -1;
        if (!split && seg[i] != 0 && at > 0 && at < len[i] && n + 3 <= SHAPED_SEGS) {
            for (k = 0; k < L; ++k) y[k] = x[k];
            sf__advance(L, y, u, at);
            if (fabs(y[L - 2]) > 0.98 * P->B[L - 2] && skip-- <= 0) {
                oseg[n] = seg[i];
                olen[n++] = at;
                oseg[n] = 0;
                olen[n++] = 0;
                oseg[n] = seg[i];
                olen[n++] = len[i] - at;
                split = 1;
                if (len[i] > 0) sf__advance(L, x, u, len[i]);
                continue;
            }
        }
        if (n + 1 > SHAPED_SEGS) return -1;
        oseg[n] = seg[i];
        olen[n++] = len[i];
        if (len[i] > 0) sf__advance(L, x, u, len[i]);
    }
    return split ? n : -1;
}

/* shape_search_one, and where an arc touches x_{L-2}'s bound, again with it split there
 * (touch_split) */
static void shape_search(candidate *best, const pf *P, const int *seg, const double *len, int m)
{
    double tlen[NVAR];
    int tseg[NVAR], n;
    shape_search_one(best, P, seg, len, m, 0);
    n = touch_split(P, seg, len, m, 0, tseg, tlen);
    if (n >= 0) shape_search_one(best, P, tseg, tlen, n, 0);
}

/* The arcs' bang-bang guide A, t (top arcs, no hold) where it passes x_{L-2}'s bound as
 * x_{L-1} passes 0 inside an arc: that arc split there by a hold (touch_split), searched at
 * the bounds; each such arc in turn (a start near the bound touches it in the first arc, and
 * the guide passes it in a later one). The LP's optima take that shape (at 4th order: the
 * acceleration held at its bound between the two halves), which the nest's search does not
 * reach where the start is already near the bound (it came out 10 to 40 % longer). The
 * hold's level as rows of the fit only (the other forms of shape_search_one found 1 plan of
 * 12,500 a sample shorter, for 12 % more instructions at 4th order). */
static void guide_at_the_bounds(candidate *best, const pf *P, const pf *A, const double *t)
{
    double len[NVAR];
    int arcs[NVAR], seg[NVAR], i, m, skip;
    if (A->top != P->L || (best->found && at_lower(P, &best->v))) return;
    for (i = 0; i < A->top; ++i) arcs[i] = arc_sign(A, i) > 0 ? 1 : -1;
    for (skip = 0; skip < A->top; ++skip) { /* each such arc in turn */
        m = touch_split(P, arcs, t, A->top, skip, seg, len);
        if (m < 0) break;
        shape_search_one(best, P, seg, len, m, 1);
    }
}

/* Variants of SHAPED segments seg, len (m; f the first arc) for shape_variants, into oseg,
 * olen; each returns their count, or -1 where it does not apply.
 * An arc of the first's opposite sign before them (a sample, and half a sample's hold). */
static int opposite_first(const int *seg, const double *len, int m, int f, int *oseg, double *olen)
{
    int p, n = 2;
    if (f >= m || m + 2 > SHAPED_SEGS) return -1;
    oseg[0] = -seg[f];
    olen[0] = 1;
    oseg[1] = 0;
    olen[1] = 0.5;
    for (p = 0; p < m; ++p) {
        if (p == 0 && seg[0] == 0) { olen[1] += len[0]; continue; }
        oseg[n] = seg[p];
        olen[n++] = len[p];
    }
    return n;
}

/* Arcs i and i + 2 (of opposite signs, a hold between) as one, their net, the time they
 * save given to the hold after them (or, at the end, before them): the first overshoots and
 * the second takes it back, where the LP's optima go straight (at 3rd order a ramp into a
 * cruise at the velocity bound, or a stop that ends on its way down). */
static int net_of_two(const int *seg, const double *len, int m, int i, int *oseg, double *olen)
{
    double net, saved;
    int p, n = 0;
    if (i < 0 || i + 2 >= m || seg[i] == 0 || seg[i + 1] != 0 || seg[i + 2] != -seg[i]) return -1;
    net = seg[i] * len[i] + seg[i + 2] * len[i + 2];
    if (!(fabs(net) > 0)) return -1;
    saved = len[i] + len[i + 1] + len[i + 2] - fabs(net);
    for (p = 0; p < m; ++p) {
        if (p == i) {
            oseg[n] = net > 0 ? 1 : -1;
            olen[n++] = fabs(net);
            if (i + 3 < m && seg[i + 3] == 0) {
                oseg[n] = 0;
                olen[n++] = saved + len[i + 3];
            } else if (n >= 2 && oseg[n - 2] == 0) {
                olen[n - 2] += saved;
            }
            p = i + 2 + (i + 3 < m && seg[i + 3] == 0);
            continue;
        }
        oseg[n] = seg[p];
        olen[n++] = len[p];
    }
    return n;
}

/* shape_the_best's searches from segments (seg, len: m of them, with `arcs` arcs): the shape
 * as it is (top or top + 1 arcs), and where `turned`: x_{L-1} moved the other way first (an
 * arc of the first's opposite sign before top - 1 arcs, or the first arc's sign turned in
 * top), or the first two arcs as their net (top + 1: the start's x_{L-1} swung past 0 and
 * back, where the optimum ramps straight to 0); and the last two arcs as their net (a stop
 * that overshoots and comes back, where the optimum ends on its way), with the opposite
 * arc before where that leaves top - 1. Each also without its holds at a free level
 * (without_free_holds). At most 6 searches (shape_search) with `turned`, 2 without. */
static void shape_variants(candidate *best, const pf *P, const int *seg, const double *len, int m, int arcs,
                           int turned)
{
    double vlen[NVAR], wlen[NVAR], ulen[NVAR];
    int k, f, vseg[NVAR], wseg[NVAR], useg[NVAR];
    f = first_arc(seg, m);
    for (k = 0; k < (turned ? 3 : 1); ++k) {
        const int *sg = seg;
        const double *ln = len;
        int n = m;
        if (k == 1) { /* x_{L-1} the other way first, or the first two arcs' net */
            if (arcs == P->top - 1) {
                n = opposite_first(seg, len, m, f, vseg, vlen);
            } else if (arcs == P->top) {
                memcpy(vseg, seg, sizeof(int) * (size_t)m);
                memcpy(vlen, len, sizeof(double) * (size_t)m);
                vseg[f] = -seg[f];
            } else {
                n = net_of_two(seg, len, m, f, vseg, vlen);
            }
            sg = vseg;
            ln = vlen;
        } else if (k == 2) { /* the last two arcs' net (then x_{L-1} the other way first) */
            int last = m - 1;
            while (last >= 0 && seg[last] == 0) --last;
            n = net_of_two(seg, len, m, last - 2, vseg, vlen);
            sg = vseg;
            ln = vlen;
            if (n >= 0 && arcs == P->top) {
                n = opposite_first(vseg, vlen, n, f, useg, ulen);
                sg = useg;
                ln = ulen;
            }
        }
        if (n < 0) continue;
        shape_search(best, P, sg, ln, n);
        n = without_free_holds(P, sg, ln, n, wseg, wlen);
        if (n >= 0) shape_search(best, P, wseg, wlen, n);
    }
}

/* The best plan's own shape at the bound, at 3rd and 4th order (top = L arcs). The nest's and
 * the merged template's peaks are amplitudes: an R shape whose x_{L-1} does not reach its
 * bound runs x_L at a fraction of B_L, which takes longer than arcs at B_L with fractional
 * switches (the LP's optima); the arcs templates' amplitudes may be below B_L too. The best's
 * phases as SHAPED segments (to_segments: arcs at +-B_L, holds; of a SHAPED best too, whose
 * own holds were laid for another solve), where they have top arcs or top + 1 (the first's
 * switch sample fixed), solved for the end at the target with the holds at their bounds
 * (shaped_solve), under the bounds as they are and lowered (shaped_search: 16 roundings
 * each), and searched from the best on the grid with SHAPE_BUDGET candidates of its own; and
 * its variants (shape_variants: x_{L-1} moved the other way first, as some LP optima start,
 * braking later or turning the start's x_{L-1} back before its way; the first two or the last
 * two arcs as their net; without the holds at a free level). Then the phases with the small
 * switch samples taken as holds, and unmerged, as they are. At 4th order, in 3000
 * phase-uniform states, the first variants made 8 plans shorter (4 at the LP's count), none
 * longer; the 3rd-order figures are in docs/online-planning.md. Not where the best is at the
 * lower bound. */
static void shape_phases(candidate *best, const pf *P, const phases *ph)
{
    static const int merges[2] = {2, 0};
    double len[NVAR];
    int q, m, m2, arcs, seg[NVAR], seg2[NVAR];
    m = to_segments(P, ph, 1, seg, len);
    arcs = count_arcs(seg, m);
    if (m >= 0 && arcs >= P->top - 1 && arcs <= P->top + 1) shape_variants(best, P, seg, len, m, arcs, 1);
    /* the phases as they are, then with the arcs under a quarter of a sample's worth taken as
     * holds (switch samples of small amplitude, which would otherwise count as arcs of their
     * own: five arcs that are four), then unmerged, each where it differs from the first. On
     * 3000 phase-uniform states the second made 3 plans shorter (by 1, 70 and 77 samples; 184
     * -> 183 the LP's count), none longer; taken in place of the first, 11 would be longer */
    for (q = 0; q < 2; ++q) {
        m2 = to_segments(P, ph, merges[q], seg2, len);
        if (m2 < 0 || (m2 == m && !memcmp(seg2, seg, sizeof(int) * (size_t)m2))) continue;
        arcs = count_arcs(seg2, m2);
        if (arcs >= P->top && arcs <= P->top + 1) shape_variants(best, P, seg2, len, m2, arcs, 0);
    }
}

static void shape_the_best(candidate *best, const pf *P)
{
    phases ph;
    double W[NW];
    if (!best->found || P->L < 3 || P->top != P->L || at_lower(P, &best->v)) return;
    if (!fit(&best->P, best->n, &ph, W)) return;
    bake(&ph, W);
    shape_phases(best, P, &ph);
}

/* Where the fallback (the search's stop, then a rest-to-rest move) is the best yet: the
 * stop's own shape, the move dropped, solved for the end at the target (the LP's optima
 * there are the stop with its lengths changed, not a second move) */
static void shape_the_fallback(candidate *best, const pf *P, const phases *fb, const verdict *fv)
{
    phases part;
    double x[4];
    int p, i, rest = 0;
    if (P->L < 3 || P->top != P->L || at_lower(P, fv) || (best->found && !sooner(fv, &best->v))) return;
    for (i = 0; i < P->L; ++i) x[i] = P->x0[i];
    for (p = 0; p < fb->n && !rest; ++p) {
        if (fb->len[p] > 0) sf__advance(P->L, x, fb->u0[p], fb->len[p]);
        for (i = 1, rest = 1; i < P->L; ++i) rest = rest && fabs(x[i]) <= 1e-9 * P->B[i];
    }
    if (!rest || p >= fb->n) return;
    part = *fb;
    part.n = p;
    shape_phases(best, P, &part);
}

/* ---- the snap's steps -------------------------------------------------------------- */

/* Where the best plan's x_L steps by more than 1.5 B_L within 2 samples, the same counts with
 * one length of 0 or 1 sample taken to 2. A servo loop with snap feedforward sees x_L's steps:
 * on the reference axis, where the nest's two velocity changes meet at the velocity peak with
 * a cruise of 0 or 1 sample (x_L from -B_L to +B_L), 1.56-1.60x the peak error of a move
 * whose steps are B_L, and with 2 samples of cruise 1.39x; an R shape whose middle length is
 * 0 (x_{L-1} a triangle, x_L from -W to +W at its apex) at the end of a stop-like plan, up to
 * 2.1x. The step is not located: each count variable under 2 samples in turn (a node's
 * cruise or a length of an R shape, a hold or an arc) is taken to 2, and the samples that
 * adds are given back by one other variable or two (by their weights); the fit's peaks take
 * up the rest. The first that holds and comes as soon (sooner: as many samples, x_L stepping
 * by over a quarter of B_L less) is kept. At most EASE_BUDGET fits, only for such plans of
 * the nest and merged templates. */
static void ease_the_steps(candidate *best, const pf *P)
{
    pf Q;
    phases ph;
    int budget = EASE_BUDGET, c, j, k, nv;
    if (!best->found || !(best->v.jump > 1.5) || best->P.arcs || P->L != 4) return;
    Q = best->P;
    Q.budget = &budget;
    nv = nvars(&Q);
    for (c = 0; c < nv && budget > 0; ++c) {
        int more;
        if (!(best->n[c] >= 0 && best->n[c] < 2)) continue;
        more = weight(&Q, c) * (int)(2 - best->n[c]); /* the samples a hold of 2 adds */
        for (j = 0; j < nv && budget > 0; ++j)
            for (k = j; k < nv && budget > 0; ++k) {
                double n[NVAR], W[NW];
                verdict v;
                /* one variable giving them all (d samples of weight wj), or two a sample each */
                const int wj = weight(&Q, j), wk = weight(&Q, k), d = more / wj;
                if (j == c || k == c || (k == j ? d * wj != more : wj + wk != more)) continue;
                memcpy(n, best->n, sizeof n);
                n[c] = 2;
                n[j] -= k == j ? d : 1;
                if (k != j) n[k] -= 1;
                if (!(n[j] >= 0) || !(n[k] >= 0)) continue;
                memset(W, 0, sizeof W);
                if (!evaluate(&Q, n, &ph, W, &v) || !sooner(&v, &best->v)) continue;
                best->P = Q;
                best->P.budget = NULL;
                memcpy(best->n, n, sizeof n);
                memcpy(best->W, W, sizeof W);
                best->v = v;
                return;
            }
    }
}

/* P's lower bound raised to a least time t in samples (least_time.c; t <= 0: none), less a
 * slack for the rounding */
static void raise_lower(pf *P, double t)
{
    if (t > 0) P->lower = dmax(P->lower, ceil(t * (1 - 1e-9) - 1e-6));
}

/* The plan of candidate c (its phases ph where known, else fitted again: the fit is
 * deterministic), where it has at most SF_PLAN_MAX_SAMPLES samples and its physical end holds
 * (fill); 0 with the plan unchanged otherwise */
static int fill_candidate(sf_plan *plan, const candidate *c, const phases *ph, const sf_plan_start *st,
                          sf_real target, const sf_plan_limits *lim, int stop)
{
    phases fitted;
    double W[NW];
    memcpy(W, c->W, sizeof W);
    if (ph == NULL) {
        (void)fit(&c->P, c->n, &fitted, W);
        ph = &fitted;
    }
    return c->v.total <= SF_PLAN_MAX_SAMPLES && fill(plan, &c->P, st, target, ph, W, &c->v, lim, stop);
}

static sf_status plan_from(sf_plan *plan, const sf_plan_start *st, sf_real target,
                           const sf_plan_limits *lim, int stop)
{
    pf P;
    double g[NVAR], n[NVAR], W[NW] = {0, 0, 0, 0, 0, 0}, Wg[NW], total = 0;
    double gs[NVAR], Ws[NW] = {0, 0, 0, 0, 0, 0}; /* the guide of a stop that lands on the target */
    phases ph, fb, kept;      /* kept: the sooner fallback (a start beyond a bound's, built first) */
    verdict vf, kept_v;
    int kept_ok = 0, any_outside = 0, took_fallback = 0;
    candidate best;
    candidate extra; /* the best of the starts from the holds' guides where the bang-bang one
                        does not converge, the level and the plateau forms: shaped on its own
                        (below), so that the best of the others is shaped as it was */
    candidate unshaped[2]; /* best and extra before their shapes at the bounds */
    least_profile lp;      /* the least time's profile, as the lower bound solved it */
    candidate fast;        /* the least time's profile on the grid (3rd order, a stop at 4th):
                              the plan where it reaches the lower bound, else taken at the end
                              where sooner */
    pf searched;           /* the call's problem after the searches */
    sf_status s, why = SF_OK;
    int l, variant, i, k, budget = SEARCH_BUDGET, arcs_ok[2] = {0, 0}, near_stop = 0;
    double arcs_t[2][5], arcs_tau = 0; /* the arcs' guides, sign -1 and +1, and their time scale */
    memo seen;
    pf base; /* the call's problem, before any template's flags */
    if (plan == NULL || st == NULL || lim == NULL) return SF_E_ARG;
    s = setup(&P, st, lim, stop, target);
    if (s != SF_OK) return s;
    relax_nodes(&P);
    /* A lower bound: the least time of the move in continuous time with its jerk free to jump
     * (least_time.c; a plan on the grid, its jerk constant over each sample or, at 4th order,
     * continuous, is one such move), less a slack for the rounding */
    lp.solved = 0;
    if (P.L >= 3 && !P.outside[1] && !P.outside[2] && !(P.L == 4 && P.outside[3])) {
        double t;
        if (stop)
            t = sf__least_stop_time(P.x0[1], P.x0[2], P.B[1], P.B[2], P.B[3]);
        else if (P.L == 3) { /* with its profile, the fast path's first (below) */
            lp.n = sf__least_profile_near(P.T, TOL * fabs(P.T) + P.rounding, P.x0[1], P.x0[2], P.B[1], P.B[2],
                                          P.B[3], lp.jerk, lp.dur, &t);
            lp.solved = 1;
        } else
            t = sf__least_time_near(P.T, TOL * fabs(P.T) + P.rounding, P.x0[1], P.x0[2], P.B[1], P.B[2], P.B[3]);
        raise_lower(&P, t);
    }
    /* and at 4th order, the least time to bring the velocity, acceleration and jerk to 0 (a
     * stop's, its position free, a move's too): the same problem one derivative up (velocity
     * to 0 under a_max, j_max, d_max, the velocity's bound dropped); a stop's with its profile */
    if (P.L == 4 && !P.outside[1] && !P.outside[2] && !P.outside[3]) {
        double t;
        if (stop) {
            lp.n = sf__least_profile_near(-P.x0[1], TOL * fabs(P.x0[1]), P.x0[2], P.x0[3], P.B[2], P.B[3], P.B[4],
                                          lp.jerk, lp.dur, &t);
            lp.solved = 1;
        } else
            t = sf__least_time_near(-P.x0[1], TOL * fabs(P.x0[1]), P.x0[2], P.x0[3], P.B[2], P.B[3], P.B[4]);
        raise_lower(&P, t);
        /* and a move's with the snap bounded (least_time.c: tighter where the snap's ramps
         * take time; within 2 samples of 95 % of random 4th-order retargets' plans), with its
         * profile */
        if (!stop) {
            lp.n = sf__least_profile4_near(P.T, TOL * fabs(P.T) + P.rounding, P.x0[1], P.x0[2], P.x0[3], P.B[1],
                                           P.B[2], P.B[3], P.B[4], lp.jerk, lp.dur, &t);
            lp.solved = 1;
            raise_lower(&P, t);
        }
    }
    best.found = 0;
    extra.found = 0;
    P.budget = &budget;
    memset(seen.key, 0, sizeof seen.key);
    memset(seen.solve_key, 0, sizeof seen.solve_key);
    seen.next_solve = 0;
    P.memo = &seen;
    P.switches = 1;
    /* A start beyond a bound is brought back as fast as the other bounds allow: each such
     * derivative must be back within by BACK_SLACK over the least time (least_back). That
     * drops the bounds' future, so it may be too soon to keep them after: where neither
     * fallback can keep such deadlines, they are no sooner than the fallback planned
     * without them brings the derivative back. That fallback is kept for the end. */
    for (i = 1; i < P.L; ++i)
        if (P.outside[i] && P.least[i] < INF) {
            any_outside = 1;
            P.back_by[i] = BACK_SLACK(P.least[i]);
        }
    for (l = 0; l < 2 && any_outside && !kept_ok; ++l) { /* with the deadlines, then without */
        if (l == 1) {
            for (i = 0; i < 4; ++i) P.back_by[i] = INF;
            memset(seen.key, 0, sizeof seen.key); /* its failures were under the deadlines */
            why = SF_OK;
        }
        kept_ok = sooner_fallback(&P, &kept, &kept_v, stop, &why, &fb);
        for (i = 1; i < P.L && l == 1 && kept_ok; ++i)
            if (P.outside[i] && P.least[i] < INF) P.back_by[i] = dmax(BACK_SLACK(P.least[i]), kept_v.back_at[i]);
    }
    base = P;
    /* 3rd order, a stop at 4th: the least time's own profile laid on the grid first;
     * where that reaches the lower bound, no other start can be shorter and the searches are
     * skipped. Before the running plan's rest (below): that rest is a plan from the start too,
     * so it is no shorter; from 3.7 % of random samples of random 3rd-order plans it is a
     * sample or more longer (the whole move's rounding to the grid, spent in part). So at 3rd
     * order the same target gives the fewest samples, as many as the running plan's rest or
     * fewer, not always its profile; and a call to another target skips the rest's search
     * for the start among running plans where this one ends it. */
    fast.found = 0;
    fast.v.total = INF; /* (not read while not found; gcc -O2 cannot tell once inlined) */
    fast.v.outside = fast.v.jump = 0;
    if (P.moving && P.lower > 0 && (P.L == 3 || (P.L == 4 && (stop || (lp.solved && lp.n > 0))))) {
        const int at_bound = least_on_the_grid(&fast, &P, &lp, &ph);
        /* the plan, where its physical end holds (a level held for 1e5 samples and more may
         * miss it: then the searches); a rounding at the bound with the phases of its fit,
         * whatever its snap's steps (P.smooth is 0 here), but not one that steps at a cruise */
        if (fast.found && at_lower(&P, &fast.v) && !steps_at_a_cruise(&fast)) {
            if (fill_candidate(plan, &fast, at_bound ? &ph : NULL, st, target, lim, stop)) return SF_OK;
            fast.found = 0;
        }
    }
    /* the rest of the running rest-to-rest plan the start is a sample of, where it is one (a
     * plan from the first sample of a running plan is the plan); where its physical end misses
     * the target, the searches */
    if (!stop && P.moving && rest_of_running(&P, st, target, lim, &fb)) {
        pf Q = P;
        if (holds_whole(&P, &Q, &fb, &vf, 0, TOL_BOUND)) {
            Q = P;
            Q.top = 1; /* (the rest's phases carry no peaks) */
            memset(W, 0, sizeof W);
            if (fill(plan, &Q, st, target, &fb, W, &vf, lim, stop)) return SF_OK;
        }
    }
    /* the least time's profile on the grid within CLOSE_ENOUGH samples of the lower bound:
     * the plan. The searches after it take 0.1-2 ms; over 20,000 random calls (bench_plan's
     * mix) 2010 ended here that searched before when it came in (2377 with the repairs after
     * it), 71 of them 1 or 2 samples longer than the searches made them (the rest the same).
     * Whatever its snap's steps, as at the bound (the searches smooth them: pf.smooth); 61 of
     * the 20,000 then step by over 1.5 d_max where the searches' plan of as many samples did
     * not; holding those to the searches took 13 % more time over the 4th-order retargets and
     * left the servo bench as it was (996 of 1000 within 1.5x). Not a MANY plan that steps at a
     * cruise (steps_at_a_cruise) */
    if (fast.found && fast.v.total <= P.lower + CLOSE_ENOUGH && !steps_at_a_cruise(&fast) &&
        (P.lower >= CLOSE_ENOUGH_FROM || stop || !toward_target(st, target)) &&
        fill_candidate(plan, &fast, NULL, st, target, lim, stop))
        return SF_OK;
    if (stop || P.moving) {
        /* A lower bound: with only the top derivative bounded (x_L within +-B_L; the other
         * bounds dropped) the time-optimal profile of the integrator chain is bang-bang with
         * at most top arcs, and any such profile that ends at the end conditions is that
         * optimum (its switching function, a polynomial of degree top - 1, has its roots at
         * the switches); a plan on the grid is one such profile, so it takes at least the
         * arcs' guide's total, rounded up, in samples. The guides are the arcs template's
         * starts too (below). */
        if (P.L >= 3 && !P.outside[1] && !P.outside[2] && !P.outside[3]) {
            pf A = P;
            double t0[5];
            A.arcs = 1;
            /* the time scale: the longest an arc of B_L takes to make one row's way alone (the
             * guide's rows are scaled by what such an arc changes them by) */
            for (i = 0; i < A.top; ++i) {
                const int q = A.top - i; /* x_{L-top+i} is the q-th integral of x_L */
                double f = 1;
                for (l = 1; l <= q; ++l) f *= l;
                arcs_tau = dmax(arcs_tau, pow(arcs_way(&A, i) * f / A.B[A.L], 1.0 / q));
            }
            for (k = 0; k < 2 && arcs_tau > 0; ++k) {
                double T = 0, shortest = INF;
                for (i = 0; i < A.top; ++i) t0[i] = arcs_tau;
                A.sigma = k ? 1.0 : -1.0;
                arcs_ok[k] = arcs_guide(&A, t0, arcs_t[k]);
                for (i = 0; i < A.top && arcs_ok[k]; ++i) {
                    T += arcs_t[k][i];
                    shortest = dmin(shortest, arcs_t[k][i]);
                }
                /* only from a guide whose arcs are all there: where one is (nearly) empty the
                 * iteration stalls at the lengths' bound 0 and its total may be off by 1e-5
                 * (from 5 samples before the end of Table I's plan: 5.00004 with arcs 1.6, 0,
                 * 3.4, 2e-5, where the plan's one arc of 5 is the optimum); and less a slack */
                if (arcs_ok[k] && shortest >= 0.01)
                    P.lower = dmax(P.lower, ceil(T * (1 - 1e-4) - 1e-3));
            }
        }
        /* the arcs template: bang-bang where no other bound is reached (its guides, from the
         * lower bound above); where the bang-bang profile passes x_{L-1}'s bound, with a hold
         * at it after each arc in turn */
        /* a target about a stopping distance ahead: the stop's way (in the guide gs, used
         * below for the stop that lands on the target) within half the target's */
        memset(gs, 0, sizeof gs);
        near_stop = !stop && P.top >= 2 && fabs(node_distance(&P, P.top, 0, gs, Ws) - P.T) <= 0.5 * fabs(P.T);
        for (k = 0; k < 2; ++k) {
            pf A = P;
            double peak = 0;
            int h;
            candidate *into; /* where the holds' starts go: the best, or the newer starts' */
            if (!(arcs_tau > 0) || (!arcs_ok[k] && !near_stop)) continue;
            A.arcs = 1; /* P has neither a merged template nor a hold */
            A.sigma = k ? 1.0 : -1.0;
            /* where the bang-bang guide did not converge, the holds' guides from the time
             * scale, for a target about a stopping distance ahead (theirs may; elsewhere they
             * found 1 of 3000 random shorter for half as much time again at the median), into
             * the newer starts' best (extra) */
            if (arcs_ok[k]) {
                arcs_consider(&best, &A, arcs_t[k], 0, &peak);
                guide_at_the_bounds(&best, &P, &A, arcs_t[k]);
            } else
                peak = INF;
            into = arcs_ok[k] ? &best : &extra;
            for (h = 1; h < A.top && peak > A.B[A.L - 1]; ++h) {
                pf H = A;
                double t0[6], th[6], held_peak = INF, ignored;
                H.hold = h;
                for (i = 0; i < A.top; ++i) t0[i] = arcs_ok[k] ? arcs_t[k][i] : arcs_tau;
                t0[A.top] = 0.1 * arcs_tau;
                if (arcs_guide(&H, t0, th)) arcs_consider(into, &H, th, 1, &held_peak);
                /* and, where that one still passes x_{L-1}'s bound (or has no guide), a second
                 * hold after a later arc: x_{L-1} at its bound both ways. To a target (away
                 * from the stopping distance too: there a 4th-order retarget whose searches
                 * found nothing took 448 samples where the LP takes 307); not for a stop,
                 * where it made 38 of 1500 4th-order stops 1 or 2 samples shorter for 32 %
                 * more instructions */
                for (H.hold2 = h + 1; H.hold2 < A.top && !stop && held_peak > A.B[A.L - 1] * (1 + 1e-6); ++H.hold2) {
                    t0[A.top + 1] = 0.1 * arcs_tau;
                    if (arcs_guide(&H, t0, th)) {
                        /* and x_{L-1} at its bound through both holds exactly, rows of the fit:
                         * the arcs' amplitudes then come under B_L where the guide's (at B_L)
                         * would pass another bound */
                        pf V = H;
                        arcs_consider(into, &H, th, 1, &ignored);
                        V.level = 1;
                        consider_extra(&extra, &best, &V, th);
                    }
                }
            }
            /* and, at 4th order to a target about a stopping distance ahead, the arcs with a
             * plateau of the acceleration at its bound, its level rows of the fit */
            if (near_stop && A.L == 4 && A.top == 4) {
                pf Q = A;
                double t0[6], tq[6];
                Q.plat = 2;
                for (i = 0; i < n_arcs(&Q); ++i) t0[i] = arcs_tau;
                t0[n_arcs(&Q)] = 0.1 * arcs_tau;
                if (arcs_guide(&Q, t0, tq)) consider_extra(&extra, &best, &Q, tq);
            }
        }
        memset(g, 0, sizeof g);
        guide(&P, P.top, P.T, g, W);
        memcpy(Wg, W, sizeof Wg);
        round_up(&P, g, n);
        consider(&best, &P, n);
        {
            /* the counts the guide leaves under a sample taken away at once: the corner where
             * those nodes are empty, which one sample less at a time does not reach (each
             * step alone leaves the system without a solution); and that corner opened */
            double z[NVAR];
            int any = 0;
            for (i = 0; i < NVAR; ++i) {
                z[i] = g[i] < 1 ? 0 : n[i];
                any = any || z[i] != n[i];
            }
            if (any) consider(&best, &P, z);
            for (l = 3; l <= P.top; ++l)
                for (variant = 0; variant < 3; ++variant) {
                    double o[NVAR];
                    if (open_corner(&P, z, l, variant, o)) consider(&best, &P, o);
                }
        }
        /* at 4th order, to a target, without a cruise: the merged template too */
        if (P.L == 4 && !stop && !P.outside[1]) {
            pf M = P;
            double gm[NVAR], nm[NVAR];
            M.merged = 1;
            M.smooth = 1;
            if (merged_guide(&M, g, Wg, gm)) {
                round_up(&M, gm, nm);
                consider(&best, &M, nm);
                /* and from the start's plateau where node 2's guide is under a sample: node 2
                 * empty (the acceleration held as it is, then moved to the other plateau), with
                 * candidates of its own (one repair step of its 9 lengths takes 90) */
                if (gm[0] < 1 && gm[1] < 1 && gm[2] < 1 && (nm[0] > 0 || nm[1] > 0 || nm[2] > 0)) {
                    nm[0] = nm[1] = nm[2] = 0;
                    consider_own(&best, &M, nm, SEED_BUDGET);
                }
            }
            turn_from_plateau(&best, &M);
        }
        if (!stop) cruise_at_the_bounds(&best, &P);
        /* a start at (or near) a plateau at its bound: the guide cruises there, and its node
         * that reaches the plateau is a sample or two; on the grid the cruise's level must
         * come down by about a sample's worth of the plan (or the position misses), and that
         * change needs a longer node than the guide's. The guide under that lowered bound
         * gives those counts. */
        for (l = 0; l < NVAR; ++l) total += weight(&P, l) * g[l]; /* the guide's samples */
        for (i = 1; i <= P.L - 1; ++i) {
            pf M = P;
            double gl[NVAR], nl[NVAR], Wl[NW] = {0, 0, 0, 0, 0, 0};
            const int node = P.L - i + 1; /* the node whose cruise holds x_i */
            if (node > P.top || !(g[off(node)] > 0) || P.outside[i] || !(total >= 2) ||
                !(fabs(P.x0[i]) >= 0.5 * P.B[i]))
                continue;
            if (i <= P.L - 2) {
                M.B[i] = fabs(P.x0[i]) * (1 - 1 / total);
                memset(gl, 0, sizeof gl);
                guide(&M, P.top, P.T, gl, Wl);
                round_up(&P, gl, nl);
                consider(&best, &P, nl);
            }
            /* and the plateau held as it is, where that leaves the fit one amplitude short
             * (the fractional switch takes it up): up to the acceleration's at 4th order */
            if (node <= 3) consider_held(&best, &P, g, n, node);
        }
        /* a stop that lands on the target: the top node's peak 0 (its node below takes the
         * start to rest, as a stop does), the fractional switch free for the position; and
         * its R at the least, one sample a level, its peak free. Where the stop's way (in
         * the guide gs) is within half the target's (near_stop). */
        if (near_stop) {
            double ns[NVAR];
            int least;
            for (least = 0; least <= 1; ++least) {
                gs[off(P.top)] = 0;
                gs[off(P.top) + 1] = least;
                round_up(&P, gs, ns);
                consider(&best, &P, ns);
                if (!least) near_the_stop(&best, &P);
                /* from a plateau held as it is (two amplitudes short: the repair's) */
                for (l = 2; l < P.top && !least; ++l)
                    if (gs[off(l)] > 0) consider_held(&best, &P, gs, ns, l);
            }
        }
    }
    /* The best's own shape at the bounds, then the rest; where the shaped plan's physical
     * end misses the target (a hold at a fitted level that the rounding leaves a little off 0
     * for 1e5 samples and more), all again from the best as the searches left it */
    unshaped[0] = best;
    unshaped[1] = extra;
    searched = P;
    /* the fallbacks, not where the best is at the lower bound (for a start beyond a bound,
     * built above) */
    if (!(best.found && at_lower(&P, &best.v)) && !any_outside)
        kept_ok = sooner_fallback(&base, &kept, &kept_v, stop, &why, &fb);
    for (k = 0; k < 2; ++k) {
        int shaped = 0;
        pf S; /* the shapes' problem: on past the bound for a smoother plan (pf.smooth) */
        P = searched;
        best = unshaped[0];
        extra = unshaped[1];
        S = P;
        S.smooth = 1;
        if (k == 0) {
            shape_the_best(&best, &S);
            if (extra.found) shape_the_best(&extra, &S);
        }
        if (extra.found && (!best.found || sooner(&extra.v, &best.v))) best = extra; /* the newer starts' best, where it comes sooner */
        if (k == 0 && kept_ok) shape_the_fallback(&best, &S, &kept, &kept_v);
        if (k == 0) { /* whether the plan taken is a shaped one */
            const candidate *was = unshaped[1].found && (!unshaped[0].found || sooner(&unshaped[1].v, &unshaped[0].v))
                                       ? &unshaped[1] : &unshaped[0];
            shaped = best.found && (!was->found || sooner(&best.v, &was->v));
        }
        ease_the_steps(&best, &P);
        /* the least time's profile where it comes sooner, and its physical end holds */
        if (k == 0 && fast.found && (!best.found || sooner(&fast.v, &best.v)) &&
            fill_candidate(plan, &fast, NULL, st, target, lim, stop))
            return SF_OK;
        if (best.found) {
            P = best.P;
            memcpy(W, best.W, sizeof W);
            (void)fit(&P, best.n, &ph, W); /* the best's phases: the fit is deterministic */
        }
        if (!(best.found && at_lower(&P, &best.v))) { /* the fallback, where it comes sooner */
            if (kept_ok && (!best.found || sooner(&kept_v, &best.v))) {
                took_fallback = 1;
                ph = kept;
                best.v = kept_v;
                memset(W, 0, sizeof W);
                best.found = 1;
                P = base;
                P.top = 1; /* the fallback's phases carry no peaks */
                shaped = 0;
            }
        }
        if (!best.found) return why == SF_E_ARG ? SF_E_ARG : SF_E_STATE;
        if (!(best.v.total <= SF_PLAN_MAX_SAMPLES)) return SF_E_ARG;
        if (fill(plan, &P, st, target, &ph, W, &best.v, lim, stop)) return SF_OK;
        if (!shaped) break;
    }
    /* the best's physical plan does not hold (fill: a structure's zero far from its sums, at
     * bounds many decades apart): the fallback's, where there is one and it was not that */
    if (!kept_ok && !any_outside) kept_ok = sooner_fallback(&base, &kept, &kept_v, stop, &why, &fb);
    if (kept_ok && !took_fallback) {
        P = base;
        P.top = 1;
        memset(W, 0, sizeof W);
        if (fill(plan, &P, st, target, &kept, W, &kept_v, lim, stop)) return SF_OK;
    }
    return SF_E_LIMITS;
}

sf_status sf_plan_from(sf_plan *plan, const sf_plan_start *start, sf_real target,
                       const sf_plan_limits *limits)
{
    return plan_from(plan, start, target, limits, 0);
}

sf_status sf_plan_stop(sf_plan *plan, const sf_plan_start *start, const sf_plan_limits *limits)
{
    return plan_from(plan, start, 0, limits, 1);
}
