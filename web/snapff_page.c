/*
 * The WebAssembly side of `snapff page`: one call computes what the page shows, from the
 * inputs the page wrote into page_in[], with the C core doing every per-sample loop (planner,
 * sampler, Fig. 8, closed loop) exactly as under Python.
 *
 * THIS FILE IS THE PAGE'S, NOT THE CORE'S. The core (core/) has no heap and no globals; this
 * shim holds the page's state in static buffers (inputs, outputs, signals of at most
 * PAGE_MAX_SAMPLES samples), because a WebAssembly module without a libc heap is the simplest
 * thing a page can load from file:. It is compiled only for the page (web/build.sh).
 *
 * Ported from Python here (small closed-form design formulas, no per-sample work), and held to
 * Python by tests/test_page.py:
 *   - pd_lowpass (src/snapff/feedback.py): the Tustin lead and low-pass sections and the gain
 *     that makes |C P| = 1 at the crossover (the same operations, in the same order);
 *   - the sensitivity peak of loop_margins (the same 40000-point grid, refined by golden
 *     section where Python uses a bounded Brent search: the same maximum to ~1e-12);
 *   - the phase and gain margins of loop_margins (its grid and crossing rules for strict sign
 *     changes, each crossing refined by bisection where Python uses brentq);
 *   - closed-loop stability and the largest pole |z|: Python takes the eigenvalues of the
 *     loop's state matrix; here the Schur-Cohn test of its characteristic polynomial, and for
 *     the largest |z| a bisection on the radius r of that test on q(r w) (no LAPACK in the page);
 *   - eq. 10, delta = -m sum k_i / w_i^2 (src/snapff/feedforward.py inverse_expansion);
 *   - settling_time (src/snapff/analysis.py) and the peaks of SimulationResult.summary.
 * The sensor noise is the core's generator (snapff/noise.h), the one snapff simulate draws:
 * with noise too the page and `snapff simulate` agree sample by sample.
 */
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "snapff/feedforward.h"
#include "snapff/loop.h"
#include "snapff/noise.h"
#include "snapff/plan.h"
#include "snapff/sampler.h"
#include "snapff/status.h"
#include "page_limits.h"

#define EXPORT(name) __attribute__((export_name(#name)))

/* Longest record the page simulates (rest + move + rest) [samples]. */
#define PAGE_MAX_SAMPLES 262144
#define PAGE_GRID 40000          /* frequency points of the sensitivity peak, as Python's */
#define PAGE_KINDS 3             /* none, acceleration, snap */

/* The inputs, one double each, in this order (page.js writes them by these indices). */
enum {
    IN_TS, IN_MASS, IN_N_MODES,
    IN_MODE_FREQ, IN_MODE_DAMP = IN_MODE_FREQ + PAGE_MAX_MODES, IN_MODE_GAIN = IN_MODE_DAMP + PAGE_MAX_MODES,
    IN_DISTANCE = IN_MODE_GAIN + PAGE_MAX_MODES, IN_V_MAX, IN_A_MAX, IN_J_MAX, IN_D_MAX,
    IN_PRE, IN_POST,
    IN_CROSSOVER, IN_LEAD_RATIO, IN_LOWPASS_HZ, IN_LOWPASS_DAMPING, IN_MAX_SENS_DB,
    IN_KIND, IN_SNAP_SOURCE, IN_FF_MASS, IN_FF_SNAP_GAIN,
    IN_MASS_SCALE, IN_FREQ_SCALE, IN_DAMPING_SCALE,
    IN_NOISE_STD, IN_SEED, IN_DELAY, IN_QUANTUM, IN_FORCE_LIMIT,
    IN_COUNT
};

/* The outputs. Per kind k (0 none, 1 acceleration, 2 snap) at OUT_KIND + k * KIND_STRIDE. */
enum {
    OUT_STAGE, OUT_CORE_STATUS, OUT_SAMPLES, OUT_MOVE_SAMPLES, OUT_ORDER, OUT_PRE,
    OUT_GAIN, OUT_SENS_DB, OUT_SENS_HZ, OUT_MODEL_STABLE, OUT_MACHINE_STABLE,
    OUT_DELTA_MODEL, OUT_DELTA_MACHINE, OUT_MACHINE_MASS, OUT_DESIGN_MS,
    OUT_SOS,                                     /* 2 sections x (b0 b1 b2 a1 a2) */
    OUT_KIND = OUT_SOS + 10,
    K_PEAK_MOTION = 0, K_PEAK_OPEN_LOOP, K_PEAK_FORCE, K_SETTLING, K_RMS, K_LAG, K_MOVE_START,
    KIND_STRIDE,
    /* loop_margins of the model's loop, and the largest closed-loop pole |z| of model and machine */
    OUT_CROSSOVER_HZ = OUT_KIND + PAGE_KINDS * KIND_STRIDE, OUT_PM_DEG, OUT_PM_HZ, OUT_GM_DB, OUT_GM_HZ,
    OUT_MODEL_RHO, OUT_MACHINE_RHO,
    OUT_COUNT
};

/* Where a run stopped (OUT_STAGE); page.js names the field for each. */
enum {
    STAGE_OK = 0, STAGE_INPUT, STAGE_PLAN, STAGE_TOO_LONG, STAGE_MODEL, STAGE_MACHINE,
    STAGE_DESIGN_NYQUIST, STAGE_UNSTABLE, STAGE_SENSITIVITY, STAGE_FEEDFORWARD, STAGE_LOOP
};

static double page_in[IN_COUNT];
static double page_out[OUT_COUNT];
static double sig_acc[PAGE_MAX_SAMPLES], sig_snap[PAGE_MAX_SAMPLES], sig_noise[PAGE_MAX_SAMPLES];
static double sig_ref[PAGE_MAX_SAMPLES], sig_ref_shown[PAGE_MAX_SAMPLES], sig_open_loop[PAGE_MAX_SAMPLES];
static double sig_force[PAGE_KINDS][PAGE_MAX_SAMPLES];     /* feedforward force [N] */
static double sig_error[PAGE_KINDS][PAGE_MAX_SAMPLES];     /* servo error [m] */
static double sig_control[PAGE_KINDS][PAGE_MAX_SAMPLES];   /* force u [N] */
static sf_plan page_plan;
static sf_loop page_loop;
static double grid_f[PAGE_GRID];

EXPORT(page_input) double *page_input(void) { return page_in; }
EXPORT(page_output) double *page_output(void) { return page_out; }
EXPORT(page_input_count) int page_input_count(void) { return IN_COUNT; }
EXPORT(page_output_count) int page_output_count(void) { return OUT_COUNT; }
EXPORT(page_max_samples) int page_max_samples(void) { return PAGE_MAX_SAMPLES; }
EXPORT(page_max_modes) int page_max_modes(void) { return PAGE_MAX_MODES; }
EXPORT(page_acceleration) double *page_acceleration(void) { return sig_acc; }
EXPORT(page_reference) double *page_reference(void) { return sig_ref_shown; }
EXPORT(page_force) double *page_force(int kind) { return sig_force[kind]; }
EXPORT(page_error) double *page_error(int kind) { return sig_error[kind]; }
EXPORT(page_control) double *page_control(int kind) { return sig_control[kind]; }

/* The core's own text for a status (status.c), for the page's messages. */
EXPORT(page_status_name) const char *page_status_name(int status) { return sf_status_name((sf_status)status); }
EXPORT(page_status_text) const char *page_status_text(int status)
{
    return sf_status_str((sf_status)status);
}

/* ---- complex arithmetic (Smith's division, as numpy) ------------------------------------- */

typedef struct cpx { double re, im; } cpx;

static cpx c_mul(cpx a, cpx b) { cpx r = {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re}; return r; }
static cpx c_add(cpx a, cpx b) { cpx r = {a.re + b.re, a.im + b.im}; return r; }
static cpx c_scale(double s, cpx a) { cpx r = {s * a.re, s * a.im}; return r; }
static cpx c_div(cpx a, cpx b)
{
    cpx r;
    if (fabs(b.re) >= fabs(b.im)) {
        double rat = b.im / b.re, scl = 1.0 / (b.re + b.im * rat);
        r.re = (a.re + a.im * rat) * scl;
        r.im = (a.im - a.re * rat) * scl;
    } else {
        double rat = b.re / b.im, scl = 1.0 / (b.im + b.re * rat);
        r.re = (a.re * rat + a.im) * scl;
        r.im = (a.im * rat - a.re) * scl;
    }
    return r;
}
static double c_abs(cpx a) { return hypot(a.re, a.im); }

/* ---- the plant and the controller ------------------------------------------------------ */

/* The discrete plant of a modal model, as ModalPlant.discretize: rigid body, then each mode
 * with gain k / m. */
static sf_status plant_blocks(sf_plant_config *cfg, double mass, int n_modes, const double *freq,
                              const double *damping, const double *gain, double ts)
{
    const double two_pi = 2 * 3.141592653589793;
    sf_status st = sf_plant_rigid_block(&cfg->block[0], mass, ts);
    int i;
    for (i = 0; i < n_modes && st == SF_OK; ++i)
        st = sf_plant_mode_block(&cfg->block[i + 1], two_pi * freq[i], damping[i], gain[i] / mass, ts);
    cfg->n_blocks = (size_t)n_modes + 1;
    return st;
}

/* DiscretePlant.frf at f [Hz]. */
static cpx plant_frf(const sf_plant_config *p, double f, double ts)
{
    const double y = ((2 * 3.141592653589793) * f) * ts;
    const double a = sin(y / 2);
    const cpx zm1 = {-2 * a * a, sin(y)};          /* numpy's expm1(j y) */
    cpx h = {0, 0};
    size_t i;
    for (i = 0; i < p->n_blocks; ++i) {
        const sf_plant_block *b = &p->block[i];
        cpx d11 = {zm1.re + (1.0 - b->a11), zm1.im}, d22 = {zm1.re + (1.0 - b->a22), zm1.im};
        cpx det = c_mul(d11, d22), num;
        det.re -= b->a12 * b->a21;
        num = c_add(c_scale(b->c1, c_add(c_scale(b->b1, d22), (cpx){b->a12 * b->b2, 0})),
                    c_scale(b->c2, c_add((cpx){b->a21 * b->b1, 0}, c_scale(b->b2, d11))));
        h = c_add(h, c_div(num, det));
    }
    return h;
}

/* Controller.frf at f [Hz]: sections b0 b1 b2 a1 a2. */
static cpx sos_frf(const sf_sos_config *c, double f, double ts)
{
    const double y = ((-2 * 3.141592653589793) * f) * ts;
    const cpx zi = {cos(y), sin(y)};
    cpx h = {1, 0};
    size_t i;
    for (i = 0; i < c->n_sections; ++i) {
        const sf_sos_section *s = &c->section[i];
        cpx num = c_add(c_add((cpx){s->b0, 0}, c_scale(s->b1, zi)), c_mul(c_scale(s->b2, zi), zi));
        cpx den = c_add(c_add((cpx){1, 0}, c_scale(s->a1, zi)), c_mul(c_scale(s->a2, zi), zi));
        h = c_div(c_mul(h, num), den);
    }
    return h;
}

static cpx delay_frf(double f, double ts, unsigned delay)
{
    const double y = (((-2 * 3.141592653589793) * f) * ts) * (double)delay;
    return (cpx){cos(y), sin(y)};
}

/* The loop L = C P z^-d at f [Hz]. */
static cpx loop_frf(const sf_sos_config *c, const sf_plant_config *p, double f, double ts, unsigned d)
{
    return c_mul(c_mul(sos_frf(c, f, ts), plant_frf(p, f, ts)), delay_frf(f, ts, d));
}

static double sensitivity(const sf_sos_config *c, const sf_plant_config *p, double f, double ts, unsigned d)
{
    cpx l = loop_frf(c, p, f, ts, d);
    l.re += 1.0;
    return 1.0 / c_abs(l);
}

/* The root of |L| - 1 (what 0) or of Im L (what 1) between f_lo and f_hi [Hz], where it
 * changes sign: bisection in log f to the last bit (Python: brentq in log f to 1e-14). */
static double loop_root(const sf_sos_config *c, const sf_plant_config *p, double ts, unsigned d, int what,
                        double f_lo, double f_hi)
{
    double a = log(f_lo), b = log(f_hi);
    cpx la = loop_frf(c, p, f_lo, ts, d);
    const double ga = what ? la.im : c_abs(la) - 1.0;
    int i;
    for (i = 0; i < 200; ++i) {
        const double m = 0.5 * (a + b);
        cpx lm;
        double gm;
        if (!(m > a && m < b)) break;
        lm = loop_frf(c, p, exp(m), ts, d);
        gm = what ? lm.im : c_abs(lm) - 1.0;
        if ((gm < 0) == (ga < 0)) a = m; else b = m;
    }
    return exp(0.5 * (a + b));
}

/* feedback.py _tustin_first / _tustin_second, into a section (a0 = 1 dropped). */
static void tustin_first(sf_sos_section *s, double b1s, double b0s, double a1s, double a0s, double ts)
{
    const double k = 2.0 / ts;
    const double nb0 = b1s * k + b0s, nb1 = -b1s * k + b0s;
    const double na0 = a1s * k + a0s, na1 = -a1s * k + a0s;
    s->b0 = nb0 / na0; s->b1 = nb1 / na0; s->b2 = 0.0; s->a1 = na1 / na0; s->a2 = 0.0;
}

static void tustin_second(sf_sos_section *s, const double b[3], const double a[3], double ts)
{
    const double k = 2.0 / ts;
    double nb[3], na[3];
    nb[0] = b[0] * k * k + b[1] * k + b[2]; nb[1] = 2 * b[2] - 2 * b[0] * k * k; nb[2] = b[0] * k * k - b[1] * k + b[2];
    na[0] = a[0] * k * k + a[1] * k + a[2]; na[1] = 2 * a[2] - 2 * a[0] * k * k; na[2] = a[0] * k * k - a[1] * k + a[2];
    s->b0 = nb[0] / na[0]; s->b1 = nb[1] / na[0]; s->b2 = nb[2] / na[0];
    s->a1 = na[1] / na[0]; s->a2 = na[2] / na[0];
}

/* ---- stability: Schur-Cohn on 1 + C P z^-d ---------------------------------------------- */

#define POLY_MAX (2 * SF_PLANT_MAX_BLOCKS + 2 * SF_SOS_MAX_SECTIONS + SF_LOOP_DELAY_LINE + 1)

/* c = a * b, polynomials in z^-1 (coefficient i of z^-i); returns the degree of c. */
static int poly_mul(double *c, const double *a, int na, const double *b, int nb)
{
    int i, j;
    double t[POLY_MAX];
    for (i = 0; i <= na + nb; ++i) t[i] = 0;
    for (i = 0; i <= na; ++i)
        for (j = 0; j <= nb; ++j) t[i + j] += a[i] * b[j];
    memcpy(c, t, (size_t)(na + nb + 1) * sizeof(double));
    return na + nb;
}

/* The characteristic polynomial q of the loop, in z^-1 (q[0] = 1); returns its degree. */
static int char_poly(const sf_sos_config *c, const sf_plant_config *p, unsigned delay, double *q)
{
    double den[POLY_MAX], num[POLY_MAX], part[POLY_MAX];
    int nden = 0, nnum = 0, n, i;
    size_t b, j;
    den[0] = 1;
    /* plant: sum of c adj(zI - A) b / det(zI - A) over the blocks, in z^-1 */
    for (b = 0; b < p->n_blocks; ++b) {
        const sf_plant_block *k = &p->block[b];
        const double d[3] = {1, -(k->a11 + k->a22), k->a11 * k->a22 - k->a12 * k->a21};
        const double e[3] = {0, k->c1 * k->b1 + k->c2 * k->b2,
                             k->c1 * (k->a12 * k->b2 - k->a22 * k->b1) + k->c2 * (k->a21 * k->b1 - k->a11 * k->b2)};
        int np = 2;
        /* part = e * prod_{j != b} d_j */
        memcpy(part, e, sizeof e);
        for (j = 0; j < p->n_blocks; ++j) {
            const sf_plant_block *o = &p->block[j];
            const double dj[3] = {1, -(o->a11 + o->a22), o->a11 * o->a22 - o->a12 * o->a21};
            if (j != b) np = poly_mul(part, part, np, dj, 2);
        }
        for (i = nnum + 1; i <= np; ++i) num[i] = 0;
        if (b == 0) { for (i = 0; i <= np; ++i) num[i] = part[i]; }
        else { for (i = 0; i <= np; ++i) num[i] += part[i]; }
        if (np > nnum) nnum = np;
        nden = poly_mul(den, den, nden, d, 2);
    }
    /* controller */
    for (j = 0; j < c->n_sections; ++j) {
        const sf_sos_section *s = &c->section[j];
        const double bn[3] = {s->b0, s->b1, s->b2}, an[3] = {1, s->a1, s->a2};
        nnum = poly_mul(num, num, nnum, bn, 2);
        nden = poly_mul(den, den, nden, an, 2);
    }
    /* q = den + z^-d num */
    n = nden > nnum + (int)delay ? nden : nnum + (int)delay;
    for (i = 0; i <= n; ++i) q[i] = (i <= nden ? den[i] : 0) + (i >= (int)delay && i - (int)delay <= nnum ? num[i - (int)delay] : 0);
    return n;
}

/* 1 when every root z of q (degree n, in z^-1) has |z| < r: Schur-Cohn (Levinson step-down)
 * on q(r w), whose coefficients are q_i r^-i: stable iff every reflection coefficient |k| < 1. */
static int roots_within(const double *q0, int n, double r)
{
    double q[POLY_MAX], tmp[POLY_MAX];
    int m, i;
    for (i = 0; i <= n; ++i) q[i] = q0[i] * pow(r, -i);
    for (m = n; m >= 1; --m) {
        double k = q[m] / q[0];
        if (!(fabs(k) < 1)) return 0;
        for (i = 0; i < m; ++i) tmp[i] = (q[i] - k * q[m - i]) / (1 - k * k);
        memcpy(q, tmp, (size_t)m * sizeof(double));
    }
    return 1;
}

/* 1 when every closed-loop pole lies inside the unit circle. */
static int loop_stable(const sf_sos_config *c, const sf_plant_config *p, unsigned delay)
{
    double q[POLY_MAX];
    const int n = char_poly(c, p, delay, q);
    return roots_within(q, n, 1.0);
}

/* The largest |closed-loop pole| (Margins.spectral_radius): the least r that holds every
 * root, by bisection, on the side of 1 that loop_stable() gives (so the two agree), up to the
 * Cauchy bound 1 + max |q_i / q_0|. Accurate to about 1e-10 for poles apart from each other;
 * a cluster of lightly damped poles is ill-conditioned in the polynomial form, as for any
 * root finder on it (three modes 0.2 Hz apart at zeta 0.002: 1e-4), where Python's
 * eigenvalues of the state matrix are not. */
static double loop_spectral_radius(const sf_sos_config *c, const sf_plant_config *p, unsigned delay)
{
    double q[POLY_MAX], lo = 0, hi = 0;
    const int n = char_poly(c, p, delay, q);
    int i;
    for (i = 1; i <= n; ++i) hi = fabs(q[i] / q[0]) > hi ? fabs(q[i] / q[0]) : hi;
    hi += 1.0;
    if (roots_within(q, n, 1.0)) hi = 1.0; else lo = 1.0;
    for (i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
        const double m = 0.5 * (lo + hi);
        if (roots_within(q, n, m)) hi = m; else lo = m;
    }
    return hi;
}

/* ---- noise: the core's generator (snapff/noise.h), as snapff simulate draws it ----------- */

static void make_noise(double *out, size_t n, double std, uint64_t seed)
{
    sf_noise g;
    sf_noise_seed(&g, seed);
    sf_noise_fill(&g, std, out, n);
}

/* ---- metrics (SimulationResult.summary, settling_time) ----------------------------------- */

static double peak(const double *x, size_t from, size_t to)
{
    double m = 0;
    size_t i;
    for (i = from; i < to; ++i) if (fabs(x[i]) > m || x[i] != x[i]) m = fabs(x[i]);
    return m;
}

/* settling_time(e, ts, start, n): -1 when it does not settle (Python's None). */
static double settling(const double *e, size_t start, size_t n, double ts, double band)
{
    size_t k = n;
    if (!(start < n)) return -1;
    while (k > start && !(fabs(e[k - 1]) > band)) --k;
    if (k == start) return 0.0;
    if (k == n) return -1;
    return (double)(k - start) * ts;
}

/* ---- the design, kept while its inputs do not change -------------------------------------- */

static double design_key[IN_COUNT];
static int design_valid;
static sf_sos_config design_sos;
static double design_gain, design_sens_db, design_sens_hz;
static double design_crossover_hz, design_pm_deg, design_pm_hz, design_gm_db, design_gm_hz, design_rho;
static int design_stable, design_stage;

static int same_design_inputs(void)
{
    static const int keys[] = {IN_TS, IN_MASS, IN_N_MODES, IN_CROSSOVER, IN_LEAD_RATIO, IN_LOWPASS_HZ,
                               IN_LOWPASS_DAMPING, IN_DELAY};
    size_t i;
    int j;
    if (!design_valid) return 0;
    for (i = 0; i < sizeof keys / sizeof keys[0]; ++i)
        if (memcmp(&design_key[keys[i]], &page_in[keys[i]], sizeof(double)) != 0) return 0;
    for (j = 0; j < 3 * PAGE_MAX_MODES; ++j)
        if (memcmp(&design_key[IN_MODE_FREQ + j], &page_in[IN_MODE_FREQ + j], sizeof(double)) != 0) return 0;
    return 1;
}

/* pd_lowpass on the model: sections, gain, sensitivity peak and stability. */
static int design(const sf_plant_config *model, double ts, unsigned delay)
{
    const double pi = 3.141592653589793;
    const double fc = page_in[IN_CROSSOVER], r = page_in[IN_LEAD_RATIO];
    const double fl = page_in[IN_LOWPASS_HZ], zl = page_in[IN_LOWPASS_DAMPING];
    const double nyq = 0.5 / ts;
    double wc, wl, wz, wp, k, lo, hi, s_best, f_best, a, b;
    double low_num[3], low_den[3];
    sf_sos_config c;
    cpx l0;
    int i, best;
    if (!(fc < nyq) || !(fl < nyq)) return STAGE_DESIGN_NYQUIST;
    wc = 2 * pi * fc; wl = 2 * pi * fl;
    wz = wc / r; wp = wc * r;
    c.n_sections = 2;
    tustin_first(&c.section[0], 1 / wz, 1.0, 1 / wp, 1.0, ts);
    low_num[0] = 0.0; low_num[1] = 0.0; low_num[2] = wl * wl;
    low_den[0] = 1.0; low_den[1] = 2 * zl * wl; low_den[2] = wl * wl;
    tustin_second(&c.section[1], low_num, low_den, ts);
    l0 = c_mul(c_mul(sos_frf(&c, fc, ts), plant_frf(model, fc, ts)), delay_frf(fc, ts, delay));
    k = 1.0 / c_abs(l0);
    c.section[0].b0 *= k; c.section[0].b1 *= k; c.section[0].b2 *= k;
    design_sos = c;
    design_gain = k;
    /* sensitivity peak: the grid of loop_margins, then the best point refined; and on the
     * same grid, where |L| - 1 changes sign (phase margins) and Im L changes sign with
     * Re L < 0 at the left point (gain margins), each refined: loop_margins' rules, but for
     * strict sign changes only (a grid point exactly on |L| = 1 or Im L = 0, which Python
     * counts, is not) */
    lo = log(nyq * 1e-5); hi = log(nyq * (1 - 1e-9));
    best = 0; s_best = -1;
    design_crossover_hz = (double)NAN;
    design_pm_deg = (double)INFINITY; design_pm_hz = (double)NAN;
    design_gm_db = (double)INFINITY; design_gm_hz = (double)NAN;
    {
        cpx prev = {0, 0};
        for (i = 0; i < PAGE_GRID; ++i) {
            double s;
            cpx l;
            grid_f[i] = exp(lo + (hi - lo) * i / (PAGE_GRID - 1));
            l = loop_frf(&c, model, grid_f[i], ts, delay);
            s = 1.0 / c_abs(c_add(l, (cpx){1.0, 0.0}));
            if (s > s_best) { s_best = s; best = i; }
            if (i > 0 && (c_abs(prev) > 1.0) != (c_abs(l) > 1.0) && c_abs(prev) != 1.0 && c_abs(l) != 1.0) {
                const double fx = loop_root(&c, model, ts, delay, 0, grid_f[i - 1], grid_f[i]);
                const cpx lx = loop_frf(&c, model, fx, ts, delay);
                const double pm = atan2(-lx.im, -lx.re) * (180.0 / pi); /* angle(-L) [deg] */
                if (design_crossover_hz != design_crossover_hz) design_crossover_hz = fx;
                if (pm < design_pm_deg) { design_pm_deg = pm; design_pm_hz = fx; }
            }
            if (i > 0 && (prev.im > 0) != (l.im > 0) && prev.im != 0 && l.im != 0 && prev.re < 0) {
                const double fx = loop_root(&c, model, ts, delay, 1, grid_f[i - 1], grid_f[i]);
                const cpx lx = loop_frf(&c, model, fx, ts, delay);
                if (lx.re < 0 && c_abs(lx) < 1) {
                    const double gm = -20 * log10(c_abs(lx));
                    if (gm < design_gm_db) { design_gm_db = gm; design_gm_hz = fx; }
                }
            }
            prev = l;
        }
    }
    f_best = grid_f[best];
    a = grid_f[best > 0 ? best - 1 : 0];
    b = grid_f[best < PAGE_GRID - 1 ? best + 1 : PAGE_GRID - 1];
    {
        const double g = 0.6180339887498949;
        double x1 = b - g * (b - a), x2 = a + g * (b - a);
        double s1 = sensitivity(&c, model, x1, ts, delay), s2 = sensitivity(&c, model, x2, ts, delay);
        for (i = 0; i < 80 && b - a > 1e-13 * b; ++i) {
            if (s1 > s2) { b = x2; x2 = x1; s2 = s1; x1 = b - g * (b - a); s1 = sensitivity(&c, model, x1, ts, delay); }
            else { a = x1; x1 = x2; s1 = s2; x2 = a + g * (b - a); s2 = sensitivity(&c, model, x2, ts, delay); }
        }
        if (s1 > s_best) { s_best = s1; f_best = x1; }
        if (s2 > s_best) { s_best = s2; f_best = x2; }
    }
    design_sens_db = 20 * log10(s_best);
    design_sens_hz = f_best;
    design_stable = loop_stable(&c, model, delay);
    design_rho = loop_spectral_radius(&c, model, delay);
    return design_stable ? STAGE_OK : STAGE_UNSTABLE;
}

/* ---- the run -------------------------------------------------------------------------- */

static int fail(int stage, int status)
{
    page_out[OUT_STAGE] = stage;
    page_out[OUT_CORE_STATUS] = status;
    return stage;
}

/* Everything the page shows, from page_in[]. Returns the stage that failed (0: all done);
 * on failure the signals of the last good run are kept only in part, so the page keeps its
 * own copy of what it drew. */
EXPORT(page_run) int page_run(void)
{
    const double ts = page_in[IN_TS], model_mass = page_in[IN_MASS];
    const int n_modes = (int)page_in[IN_N_MODES];
    const double *freq = &page_in[IN_MODE_FREQ], *damp = &page_in[IN_MODE_DAMP], *gain = &page_in[IN_MODE_GAIN];
    const double pi = 3.141592653589793;
    double mfreq[PAGE_MAX_MODES], mdamp[PAGE_MAX_MODES], sum;
    sf_plant_config model, machine;
    sf_loop_config lc;
    sf_plan_limits lim;
    sf_sampler smp;
    sf_status st;
    const unsigned delay = (unsigned)page_in[IN_DELAY];
    const int64_t pre = (int64_t)page_in[IN_PRE], post = (int64_t)page_in[IN_POST];
    const int kind_sel = (int)page_in[IN_KIND];
    size_t n;
    int i;

    memset(page_out, 0, sizeof page_out);
    if (n_modes < 0 || n_modes > PAGE_MAX_MODES || kind_sel < 0 || kind_sel >= PAGE_KINDS ||
        delay > SF_MAX_DELAY || pre < 1 || post < 0)
        return fail(STAGE_INPUT, SF_E_ARG);
    /* the move */
    lim.distance = page_in[IN_DISTANCE]; lim.v_max = page_in[IN_V_MAX]; lim.a_max = page_in[IN_A_MAX];
    lim.j_max = page_in[IN_J_MAX]; lim.d_max = page_in[IN_D_MAX]; lim.ts = ts;
    st = sf_plan_compute(&page_plan, &lim);
    if (st != SF_OK) return fail(STAGE_PLAN, st);
    page_out[OUT_MOVE_SAMPLES] = (double)page_plan.total_samples;
    page_out[OUT_ORDER] = page_plan.order;
    if ((double)pre + (double)page_plan.total_samples + 1 + (double)post > PAGE_MAX_SAMPLES)
        return fail(STAGE_TOO_LONG, SF_E_ARG);
    n = (size_t)(pre + page_plan.total_samples + 1 + post);
    page_out[OUT_SAMPLES] = (double)n;
    page_out[OUT_PRE] = (double)pre;
    /* the model, and eq. 10 on it: delta = -m m G(0), G(0) = sum k / (m w^2) */
    st = plant_blocks(&model, model_mass, n_modes, freq, damp, gain, ts);
    if (st != SF_OK) return fail(STAGE_MODEL, st);
    sum = 0;
    for (i = 0; i < n_modes; ++i) sum += gain[i] / ((2 * pi * freq[i]) * (2 * pi * freq[i]));
    page_out[OUT_DELTA_MODEL] = -model_mass * model_mass * (sum / model_mass);
    /* the machine: ModalPlant.scaled */
    {
        const double mm = model_mass * page_in[IN_MASS_SCALE];
        for (i = 0; i < n_modes; ++i) {
            mfreq[i] = freq[i] * page_in[IN_FREQ_SCALE];
            mdamp[i] = damp[i] * page_in[IN_DAMPING_SCALE];
        }
        st = plant_blocks(&machine, mm, n_modes, mfreq, mdamp, gain, ts);
        if (st != SF_OK) return fail(STAGE_MACHINE, st);
        sum = 0;
        for (i = 0; i < n_modes; ++i) sum += gain[i] / ((2 * pi * mfreq[i]) * (2 * pi * mfreq[i]));
        page_out[OUT_DELTA_MACHINE] = -mm * mm * (sum / mm);
        page_out[OUT_MACHINE_MASS] = mm;
    }
    /* the feedback, designed on the model (kept while its inputs are the same) */
    if (!same_design_inputs()) {
        design_stage = design(&model, ts, delay);
        memcpy(design_key, page_in, sizeof page_in);
        design_valid = 1;
    }
    page_out[OUT_GAIN] = design_gain;
    page_out[OUT_SENS_DB] = design_sens_db;
    page_out[OUT_SENS_HZ] = design_sens_hz;
    page_out[OUT_MODEL_STABLE] = design_stable;
    page_out[OUT_CROSSOVER_HZ] = design_crossover_hz;
    page_out[OUT_PM_DEG] = design_pm_deg;
    page_out[OUT_PM_HZ] = design_pm_hz;
    page_out[OUT_GM_DB] = design_gm_db;
    page_out[OUT_GM_HZ] = design_gm_hz;
    page_out[OUT_MODEL_RHO] = design_rho;
    for (i = 0; i < 2; ++i) {
        page_out[OUT_SOS + 5 * i + 0] = design_sos.section[i].b0;
        page_out[OUT_SOS + 5 * i + 1] = design_sos.section[i].b1;
        page_out[OUT_SOS + 5 * i + 2] = design_sos.section[i].b2;
        page_out[OUT_SOS + 5 * i + 3] = design_sos.section[i].a1;
        page_out[OUT_SOS + 5 * i + 4] = design_sos.section[i].a2;
    }
    if (design_stage != STAGE_OK) return fail(design_stage, SF_OK);
    if (page_in[IN_MAX_SENS_DB] == page_in[IN_MAX_SENS_DB] && design_sens_db > page_in[IN_MAX_SENS_DB])
        return fail(STAGE_SENSITIVITY, SF_OK);
    page_out[OUT_MACHINE_STABLE] = loop_stable(&design_sos, &machine, delay);
    page_out[OUT_MACHINE_RHO] = loop_spectral_radius(&design_sos, &machine, delay);
    /* the setpoint, from rest pre samples before the move */
    sf_sampler_init(&smp, &page_plan, -pre);
    sf_sampler_process(&smp, NULL, NULL, sig_acc, NULL, sig_snap, n);
    if (page_in[IN_NOISE_STD] > 0) make_noise(sig_noise, n, page_in[IN_NOISE_STD], (uint64_t)page_in[IN_SEED]);
    /* the loop on the machine */
    lc.plant = machine;
    lc.controller = design_sos;
    lc.delay = delay;
    lc.quantization = page_in[IN_QUANTUM];
    lc.force_limit = page_in[IN_FORCE_LIMIT];
    st = sf_loop_init(&page_loop, &lc);
    if (st != SF_OK) return fail(STAGE_LOOP, st);
    for (i = 0; i < PAGE_KINDS; ++i) {
        /* feedforward_signals for none (f = 0), acceleration (m a) and snap (m a + delta s) */
        sf_ff ff;
        sf_ff_config fc;
        sf_loop_signals out;
        double *k_out = &page_out[OUT_KIND + i * KIND_STRIDE];
        size_t start, stop;
        const int src = i == 2 ? (int)page_in[IN_SNAP_SOURCE] : SF_FF_EXACT;
        fc.mass = i == 0 ? 0.0 : page_in[IN_FF_MASS];
        fc.snap_gain = i == 2 ? page_in[IN_FF_SNAP_GAIN] : 0.0;
        fc.ts = ts;
        fc.snap_source = (sf_ff_snap_source)src;
        fc.measurement_delay = delay;
        fc.viscous = 0;
        fc.coulomb = 0;
        st = sf_ff_init(&ff, &fc);
        if (st != SF_OK) return fail(STAGE_FEEDFORWARD, st);
        sf_ff_process(&ff, sig_acc, src == SF_FF_EXACT ? sig_snap : NULL, sig_force[i], sig_ref, NULL, n);
        if (i == kind_sel) memcpy(sig_ref_shown, sig_ref, n * sizeof(double));
        out.error = sig_error[i];
        out.measured_error = NULL;
        out.control = sig_control[i];
        out.output = NULL;
        out.open_loop_error = sig_open_loop;
        sf_loop_reset(&page_loop);
        sf_loop_process(&page_loop, sig_ref, sig_force[i], page_in[IN_NOISE_STD] > 0 ? sig_noise : NULL, &out, n);
        if (delay > 0) {
            /* the loop's reference is delayed by the measurement delay to match the measurement;
             * the plant's tracking error is r[k + delay] - y[k] (Python: SimulationResult.aligned_errors) */
            size_t j;
            for (j = 0; j < n; ++j) {
                const double ahead = sig_ref[j + delay < n ? j + delay : n - 1] - sig_ref[j];
                sig_error[i][j] += ahead;
                sig_open_loop[j] += ahead;
            }
        }
        start = (size_t)pre + ff.lag;
        stop = start + (size_t)page_plan.total_samples;
        k_out[K_PEAK_OPEN_LOOP] = peak(sig_open_loop, start, stop);
        k_out[K_PEAK_MOTION] = peak(sig_error[i], start, stop);
        k_out[K_PEAK_FORCE] = peak(sig_control[i], 0, n);
        k_out[K_SETTLING] = settling(sig_error[i], stop, n, ts, 10e-9);
        {
            double s2 = 0;
            size_t j;
            for (j = 0; j < n; ++j) s2 += sig_error[i][j] * sig_error[i][j];
            k_out[K_RMS] = sqrt(s2 / (double)n);
        }
        k_out[K_LAG] = ff.lag;
        k_out[K_MOVE_START] = (double)start;
    }
    return fail(STAGE_OK, SF_OK);
}
