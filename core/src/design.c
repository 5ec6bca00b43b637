/* The design library (design.h): feedback design, the loop's responses and margins, the
 * closed-loop poles (their eigenvalue iteration is eig.c's), eq. 10 and the metrics of a run. */
#include "snapff/design.h"

#include <math.h>
#include <string.h>

#include "eig.h"

#define SF_PI 3.141592653589793

/* ---- complex arithmetic ------------------------------------------------------------------ */

static sf_complex cx(double re, double im)
{
    sf_complex r;
    r.re = re;
    r.im = im;
    return r;
}
static sf_complex c_mul(sf_complex a, sf_complex b) { return cx(a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re); }
static sf_complex c_add(sf_complex a, sf_complex b) { return cx(a.re + b.re, a.im + b.im); }
static sf_complex c_scale(double s, sf_complex a) { return cx(s * a.re, s * a.im); }
static double c_abs(sf_complex a) { return hypot(a.re, a.im); }

/* a / b by Smith's method (no overflow of |b|^2). */
static sf_complex c_div(sf_complex a, sf_complex b)
{
    if (fabs(b.re) >= fabs(b.im)) {
        const double rat = b.im / b.re, scl = 1.0 / (b.re + b.im * rat);
        return cx((a.re + a.im * rat) * scl, (a.im - a.re * rat) * scl);
    } else {
        const double rat = b.re / b.im, scl = 1.0 / (b.im + b.re * rat);
        return cx((a.re * rat + a.im) * scl, (a.im * rat - a.re) * scl);
    }
}

/* ---- frequency responses ----------------------------------------------------------------- */

sf_complex sf_zm1(double f_hz, double ts)
{
    const double y = (2 * SF_PI * f_hz) * ts;
    const double s = sin(0.5 * y);
    return cx(-2 * s * s, sin(y));
}

sf_complex sf_plant_frf(const sf_plant_block *blocks, size_t n_blocks, double f_hz, double ts)
{
    return sf_plant_frf_zm1(blocks, n_blocks, sf_zm1(f_hz, ts));
}

sf_complex sf_plant_frf_zm1(const sf_plant_block *blocks, size_t n_blocks, sf_complex zm1)
{
    sf_complex h = cx(0, 0);
    size_t i;
    for (i = 0; i < n_blocks; ++i) {
        const sf_plant_block *b = &blocks[i];
        /* c (zI - A)^-1 b with zI - A = (z - 1) I + (I - A) */
        const sf_complex d11 = cx(zm1.re + (1.0 - b->a11), zm1.im);
        const sf_complex d22 = cx(zm1.re + (1.0 - b->a22), zm1.im);
        sf_complex det = c_mul(d11, d22), num;
        det.re -= b->a12 * b->a21;
        num = c_add(c_scale(b->c1, c_add(c_scale(b->b1, d22), cx(b->a12 * b->b2, 0))),
                    c_scale(b->c2, c_add(cx(b->a21 * b->b1, 0), c_scale(b->b2, d11))));
        h = c_add(h, c_div(num, det));
    }
    return h;
}

sf_complex sf_sos_frf(const sf_sos_section *sections, size_t n_sections, double f_hz, double ts)
{
    const double y = -(2 * SF_PI * f_hz) * ts;
    const sf_complex zi = cx(cos(y), sin(y));            /* z^-1 */
    sf_complex h = cx(1, 0);
    size_t i;
    for (i = 0; i < n_sections; ++i) {
        const sf_sos_section *s = &sections[i];
        const sf_complex zi2 = c_mul(zi, zi);
        const sf_complex num = c_add(c_add(cx(s->b0, 0), c_scale(s->b1, zi)), c_scale(s->b2, zi2));
        const sf_complex den = c_add(c_add(cx(1, 0), c_scale(s->a1, zi)), c_scale(s->a2, zi2));
        h = c_mul(h, c_div(num, den));
    }
    return h;
}

sf_complex sf_loop_frf(const sf_loop_model *loop, double f_hz)
{
    const double y = -((2 * SF_PI * f_hz) * loop->ts) * (double)loop->delay;
    const sf_complex c = sf_sos_frf(loop->sections, loop->n_sections, f_hz, loop->ts);
    const sf_complex p = sf_plant_frf(loop->blocks, loop->n_blocks, f_hz, loop->ts);
    return c_mul(c_mul(c, p), cx(cos(y), sin(y)));
}

/* ---- the feedback design ----------------------------------------------------------------- */

/* (b1 s + b0) / (a1 s + a0) by Tustin, s = (2/ts)(z - 1)/(z + 1), as a section. */
static sf_sos_section tustin_first(double b1, double b0, double a1, double a0, double ts)
{
    const double k = 2.0 / ts;
    const double nb0 = b1 * k + b0, nb1 = -b1 * k + b0;
    const double na0 = a1 * k + a0, na1 = -a1 * k + a0;
    sf_sos_section s;
    s.b0 = nb0 / na0;
    s.b1 = nb1 / na0;
    s.b2 = 0.0;
    s.a1 = na1 / na0;
    s.a2 = 0.0;
    return s;
}

/* (b[0] s^2 + b[1] s + b[2]) / (a[0] s^2 + a[1] s + a[2]) by Tustin, as a section. */
static sf_sos_section tustin_second(const double b[3], const double a[3], double ts)
{
    const double k = 2.0 / ts, kk = k * k;
    const double nb0 = b[0] * kk + b[1] * k + b[2], nb1 = 2 * b[2] - 2 * b[0] * kk, nb2 = b[0] * kk - b[1] * k + b[2];
    const double na0 = a[0] * kk + a[1] * k + a[2], na1 = 2 * a[2] - 2 * a[0] * kk, na2 = a[0] * kk - a[1] * k + a[2];
    sf_sos_section s;
    s.b0 = nb0 / na0;
    s.b1 = nb1 / na0;
    s.b2 = nb2 / na0;
    s.a1 = na1 / na0;
    s.a2 = na2 / na0;
    return s;
}

static int finite_sections(const sf_sos_section *s, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i)
        if (!(isfinite(s[i].b0) && isfinite(s[i].b1) && isfinite(s[i].b2) && isfinite(s[i].a1) && isfinite(s[i].a2)))
            return 0;
    return 1;
}

static int finite_blocks(const sf_plant_block *b, size_t n)
{
    size_t i;
    for (i = 0; i < n; ++i)
        if (!(isfinite(b[i].a11) && isfinite(b[i].a12) && isfinite(b[i].a21) && isfinite(b[i].a22) &&
              isfinite(b[i].b1) && isfinite(b[i].b2) && isfinite(b[i].c1) && isfinite(b[i].c2)))
            return 0;
    return 1;
}

sf_status sf_design_pd(const sf_pd_params *params, const sf_plant_block *blocks, size_t n_blocks,
                       unsigned delay, double ts, sf_sos_section sections[SF_PD_MAX_SECTIONS],
                       size_t *n_sections, double *gain)
{
    double nyq, wc, wl, wz, wp, k;
    double low_num[3], low_den[3];
    sf_sos_section s[SF_PD_MAX_SECTIONS];
    size_t ns, i;
    sf_loop_model lm;
    if (!params || !blocks || !sections || n_blocks < 1 || delay > SF_MAX_DELAY) return SF_E_ARG;
    if (!(isfinite(ts) && ts > 0)) return SF_E_LIMITS;
    nyq = 0.5 / ts;
    if (!(params->crossover_hz > 0 && params->crossover_hz < nyq) ||
        !(params->lowpass_hz > 0 && params->lowpass_hz < nyq) ||
        !(isfinite(params->lead_ratio) && params->lead_ratio > 1) ||
        !(isfinite(params->lowpass_damping) && params->lowpass_damping > 0) ||
        !(params->integrator_hz == 0 || (params->integrator_hz > 0 && params->integrator_hz < params->crossover_hz)))
        return SF_E_LIMITS;
    if (!finite_blocks(blocks, n_blocks)) return SF_E_NUMERIC;
    wc = 2 * SF_PI * params->crossover_hz;
    wl = 2 * SF_PI * params->lowpass_hz;
    wz = wc / params->lead_ratio;
    wp = wc * params->lead_ratio;
    ns = 0;
    s[ns++] = tustin_first(1 / wz, 1.0, 1 / wp, 1.0, ts);
    if (params->integrator_hz > 0)                      /* (s + wi) / s: a pole at z = 1 */
        s[ns++] = tustin_first(1.0, 2 * SF_PI * params->integrator_hz, 1.0, 0.0, ts);
    low_num[0] = 0.0; low_num[1] = 0.0; low_num[2] = wl * wl;
    low_den[0] = 1.0; low_den[1] = 2 * params->lowpass_damping * wl; low_den[2] = wl * wl;
    s[ns++] = tustin_second(low_num, low_den, ts);
    lm.blocks = blocks;
    lm.n_blocks = n_blocks;
    lm.sections = s;
    lm.n_sections = ns;
    lm.delay = delay;
    lm.ts = ts;
    k = 1.0 / c_abs(sf_loop_frf(&lm, params->crossover_hz));
    if (!(isfinite(k) && k > 0)) return SF_E_NUMERIC;
    s[0].b0 *= k;
    s[0].b1 *= k;
    s[0].b2 *= k;
    if (!finite_sections(s, ns)) return SF_E_NUMERIC;
    for (i = 0; i < ns; ++i) sections[i] = s[i];
    if (n_sections) *n_sections = ns;
    if (gain) *gain = k;
    return SF_OK;
}

/* ---- the closed loop's state matrix ---------------------------------------------------- */

static sf_status check_loop(const sf_loop_model *loop)
{
    if (!loop || !loop->blocks || !loop->sections || loop->n_blocks < 1 || loop->n_sections < 1 ||
        loop->delay > SF_MAX_DELAY)
        return SF_E_ARG;
    if (!(isfinite(loop->ts) && loop->ts > 0)) return SF_E_LIMITS;
    if (!finite_blocks(loop->blocks, loop->n_blocks) || !finite_sections(loop->sections, loop->n_sections))
        return SF_E_NUMERIC;
    return SF_OK;
}

size_t sf_design_order(const sf_loop_model *loop)
{
    const size_t big = (size_t)-1 / 8;
    if (!loop || loop->n_blocks > big || loop->n_sections > big) return 0;
    return 2 * loop->n_blocks + 2 * loop->n_sections + loop->delay;
}

size_t sf_design_work_len(const sf_loop_model *loop)
{
    const size_t n = sf_design_order(loop);
    if (n == 0 || n > ((size_t)-1 / sizeof(double)) / (n + 3)) return 0;
    return n * (n + 3);
}

/* The state matrix of the loop with r = 0, row-major n x n into a: states [plant (2 per
 * block) | controller (2 per section) | delay line w_1 .. w_d], the controller seeing
 * e = -y_measured, y_measured = y (d = 0) or w_d (w_1+ = y, w_i+ = w_{i-1}). The sections in
 * transposed direct form II as loop.c runs them: x+ = [[-a1, 1], [-a2, 0]] x
 * + [b1 - a1 b0, b2 - a2 b0] v, out = x_1 + b0 v, v the previous section's output. rowbuf:
 * n doubles. */
static void closed_loop_matrix(const sf_loop_model *loop, double *a, double *meas, double *cin)
{
    const size_t nb = loop->n_blocks, ns = loop->n_sections, d = loop->delay;
    const size_t npl = 2 * nb, nc = 2 * ns, n = npl + nc + d;
    size_t i, j;
    double din = 1.0;
    memset(a, 0, n * n * sizeof(double));
    /* the measurement the controller sees, as a row over the states */
    memset(meas, 0, n * sizeof(double));
    if (d == 0) {
        for (i = 0; i < nb; ++i) {
            meas[2 * i] = loop->blocks[i].c1;
            meas[2 * i + 1] = loop->blocks[i].c2;
        }
    } else {
        for (i = 0; i < nb; ++i) {   /* w_1+ = y */
            a[(npl + nc) * n + 2 * i] = loop->blocks[i].c1;
            a[(npl + nc) * n + 2 * i + 1] = loop->blocks[i].c2;
        }
        for (i = 1; i < d; ++i) a[(npl + nc + i) * n + npl + nc + i - 1] = 1.0;
        meas[n - 1] = 1.0;
    }
    /* the plant's own dynamics */
    for (i = 0; i < nb; ++i) {
        const sf_plant_block *b = &loop->blocks[i];
        a[(2 * i) * n + 2 * i] = b->a11;
        a[(2 * i) * n + 2 * i + 1] = b->a12;
        a[(2 * i + 1) * n + 2 * i] = b->a21;
        a[(2 * i + 1) * n + 2 * i + 1] = b->a22;
    }
    /* the cascade: the input of section s is cin . x + din e, e = -meas . x; cin starts at 0 */
    memset(cin, 0, n * sizeof(double));
    for (j = 0; j < ns; ++j) {
        const sf_sos_section *s = &loop->sections[j];
        const size_t r = npl + 2 * j;
        const double g1 = s->b1 - s->a1 * s->b0, g2 = s->b2 - s->a2 * s->b0;
        for (i = 0; i < n; ++i) {
            const double v = cin[i] - din * meas[i];   /* the section's input, as a row */
            a[r * n + i] += g1 * v;
            a[(r + 1) * n + i] += g2 * v;
        }
        a[r * n + r] += -s->a1;
        a[r * n + r + 1] += 1.0;
        a[(r + 1) * n + r] += -s->a2;
        /* the section's output: x_1 + b0 v */
        for (i = 0; i < n; ++i) cin[i] *= s->b0;
        cin[r] += 1.0;
        din *= s->b0;
    }
    /* u = cin . x + din e into every block: x_i+ += b_i u */
    for (i = 0; i < nb; ++i) {
        const sf_plant_block *b = &loop->blocks[i];
        for (j = 0; j < n; ++j) {
            const double u = cin[j] - din * meas[j];
            a[(2 * i) * n + j] += b->b1 * u;
            a[(2 * i + 1) * n + j] += b->b2 * u;
        }
    }
}

/* The poles of a checked loop of order n, with n (n + 1) doubles of work. */
static sf_status poles(const sf_loop_model *loop, size_t n, double *work, double *re, double *im)
{
    /* the matrix in work[0 .. n^2), two rows of scratch: meas in re, cin in im (overwritten
     * by the poles), the eigenvalue iteration's n doubles after the matrix */
    closed_loop_matrix(loop, work, re, im);
    return sf__eig_real(work, n, work + n * n, re, im) ? SF_OK : SF_E_NUMERIC;
}

sf_status sf_design_poles(const sf_loop_model *loop, double *work, size_t work_len, double *re, double *im)
{
    sf_status st = check_loop(loop);
    size_t need;
    if (st != SF_OK) return st;
    if (!work || !re || !im) return SF_E_ARG;
    need = sf_design_work_len(loop);
    if (need == 0 || work_len < need) return SF_E_ARG;
    return poles(loop, sf_design_order(loop), work, re, im);
}

/* The largest |pole| of a checked loop of order n, with n (n + 3) doubles of work. */
static sf_status radius(const sf_loop_model *loop, size_t n, double *work, double *rho)
{
    double *re = work + n * (n + 1), *im = re + n, r = 0;
    size_t i;
    const sf_status st = poles(loop, n, work, re, im);
    if (st != SF_OK) return st;
    for (i = 0; i < n; ++i) {
        const double a = hypot(re[i], im[i]);
        if (a > r) r = a;
    }
    *rho = r;
    return SF_OK;
}

sf_status sf_design_spectral_radius(const sf_loop_model *loop, double *work, size_t work_len, double *rho)
{
    sf_status st = check_loop(loop);
    size_t need;
    if (st != SF_OK) return st;
    if (!work || !rho) return SF_E_ARG;
    need = sf_design_work_len(loop);
    if (need == 0 || work_len < need) return SF_E_ARG;
    return radius(loop, sf_design_order(loop), work, rho);
}

/* ---- margins ----------------------------------------------------------------------------- */

static double grid_point(double lo, double hi, int i)
{
    if (i <= 0) return exp(lo);
    if (i >= SF_MARGIN_GRID - 1) return exp(hi);
    return exp(lo + (hi - lo) * ((double)i / (double)(SF_MARGIN_GRID - 1)));
}

/* The function whose sign change marks a crossing: |L| - 1 (what 0) or Im L (what 1). */
static double crossing_value(const sf_loop_model *loop, int what, double f)
{
    const sf_complex l = sf_loop_frf(loop, f);
    return what ? l.im : c_abs(l) - 1.0;
}

/* The crossing between f_lo and f_hi, where the value is < 0 on exactly one side, by
 * bisection in log f until the midpoint is an end (to the last bit of log f). */
static double refine_crossing(const sf_loop_model *loop, int what, double f_lo, double f_hi)
{
    double a = log(f_lo), b = log(f_hi);
    const int neg_a = crossing_value(loop, what, f_lo) < 0;
    int i;
    for (i = 0; i < 200; ++i) {
        const double m = 0.5 * (a + b);
        if (!(m > a && m < b)) break;
        if ((crossing_value(loop, what, exp(m)) < 0) == neg_a) a = m; else b = m;
    }
    return exp(0.5 * (a + b));
}

static double sensitivity(const sf_loop_model *loop, double f)
{
    const sf_complex l = sf_loop_frf(loop, f);
    return 1.0 / c_abs(cx(l.re + 1.0, l.im));
}

sf_status sf_design_margins(const sf_loop_model *loop, double *work, size_t work_len, sf_margins *out)
{
    const double nyq = loop ? 0.5 / loop->ts : 0;
    sf_margins m;
    sf_complex prev = {0, 0};
    double lo, hi, s_best = -1, f_best = 0, a, b, rho = 0;
    sf_status st = check_loop(loop);
    size_t n;
    int k, best = 0;
    if (st != SF_OK) return st;
    if (!work || !out) return SF_E_ARG;
    n = sf_design_order(loop);
    if (sf_design_work_len(loop) == 0 || work_len < sf_design_work_len(loop)) return SF_E_ARG;
    /* the poles first (the only step that can fail) */
    st = radius(loop, n, work, &rho);
    if (st != SF_OK) return st;
    m.spectral_radius = rho;
    m.stable = rho < 1.0;
    /* the grid: sensitivity peak, |L| = 1 crossings (phase margins), Im L sign changes with
     * Re L < 0 (gain margins, kept where |L| < 1 and Re L < 0 at the refined point) */
    lo = log(nyq * 1e-5);
    hi = log(nyq * (1 - 1e-9));
    m.crossover_hz = (double)NAN;
    m.phase_margin_deg = (double)INFINITY;
    m.phase_margin_hz = (double)NAN;
    m.gain_margin_db = (double)INFINITY;
    m.gain_margin_hz = (double)NAN;
    for (k = 0; k < SF_MARGIN_GRID; ++k) {
        const double f = grid_point(lo, hi, k);
        const sf_complex l = sf_loop_frf(loop, f);
        const double s = 1.0 / c_abs(cx(l.re + 1.0, l.im));
        if (s > s_best) {
            s_best = s;
            best = k;
        }
        if (k > 0 && (c_abs(prev) - 1.0 < 0) != (c_abs(l) - 1.0 < 0)) {
            const double fx = refine_crossing(loop, 0, grid_point(lo, hi, k - 1), f);
            const sf_complex lx = sf_loop_frf(loop, fx);
            const double pm = atan2(-lx.im, -lx.re) * (180.0 / SF_PI);   /* angle(-L) [deg] */
            if (m.crossover_hz != m.crossover_hz) m.crossover_hz = fx;
            if (pm < m.phase_margin_deg) {
                m.phase_margin_deg = pm;
                m.phase_margin_hz = fx;
            }
        }
        if (k > 0 && (prev.im < 0) != (l.im < 0) && prev.re < 0) {
            const double fx = refine_crossing(loop, 1, grid_point(lo, hi, k - 1), f);
            const sf_complex lx = sf_loop_frf(loop, fx);
            if (lx.re < 0 && c_abs(lx) < 1) {
                const double gm = -20 * log10(c_abs(lx));
                if (gm < m.gain_margin_db) {
                    m.gain_margin_db = gm;
                    m.gain_margin_hz = fx;
                }
            }
        }
        prev = l;
    }
    /* the peak between the grid's neighbours of the best point, by golden section */
    f_best = grid_point(lo, hi, best);
    a = grid_point(lo, hi, best - 1);
    b = grid_point(lo, hi, best + 1);
    {
        const double g = 0.6180339887498949;
        double x1 = b - g * (b - a), x2 = a + g * (b - a);
        double s1 = sensitivity(loop, x1), s2 = sensitivity(loop, x2);
        for (k = 0; k < 100 && b - a > 1e-13 * b; ++k) {
            if (s1 > s2) {
                b = x2; x2 = x1; s2 = s1; x1 = b - g * (b - a); s1 = sensitivity(loop, x1);
            } else {
                a = x1; x1 = x2; s1 = s2; x2 = a + g * (b - a); s2 = sensitivity(loop, x2);
            }
        }
        if (s1 > s_best) { s_best = s1; f_best = x1; }
        if (s2 > s_best) { s_best = s2; f_best = x2; }
    }
    m.sensitivity_peak_db = 20 * log10(s_best);
    m.sensitivity_peak_hz = f_best;
    m.modulus_margin = 1.0 / s_best;
    *out = m;
    return SF_OK;
}

/* ---- eq. 10 ------------------------------------------------------------------------------ */

sf_status sf_design_snap_gain(double mass, size_t n_modes, const double *freq_hz, const double *gain,
                              double *delta)
{
    double sum = 0, d;
    size_t i;
    if (!delta || (n_modes > 0 && (!freq_hz || !gain))) return SF_E_ARG;
    if (!(isfinite(mass) && mass > 0)) return SF_E_LIMITS;
    for (i = 0; i < n_modes; ++i) {
        const double w = 2 * SF_PI * freq_hz[i];
        if (!(isfinite(freq_hz[i]) && freq_hz[i] > 0) || !isfinite(gain[i])) return SF_E_LIMITS;
        sum += gain[i] / (mass * (w * w));      /* the mode's static compliance k / (m w^2) */
    }
    d = -mass * mass * sum;
    if (!isfinite(d)) return SF_E_NUMERIC;
    *delta = d;
    return SF_OK;
}

/* ---- metrics ----------------------------------------------------------------------------- */

double sf_peak_abs(const double *x, size_t n)
{
    double m = 0;
    size_t i;
    for (i = 0; i < n; ++i) {
        const double v = fabs(x[i]);
        if (v > m || v != v) m = v;
        if (m != m) return m;
    }
    return m;
}

double sf_rms(const double *x, size_t n)
{
    double s = 0, peak;
    size_t i;
    if (n == 0) return (double)NAN;
    for (i = 0; i < n; ++i) s += x[i] * x[i];
    if (isfinite(s)) return sqrt(s / (double)n);
    peak = sf_peak_abs(x, n);
    if (!isfinite(peak)) return peak;
    s = 0;
    for (i = 0; i < n; ++i) s += (x[i] / peak) * (x[i] / peak);
    return sqrt(s / (double)n) * peak;
}

int64_t sf_settling_index(const double *e, size_t start, size_t stop, double band)
{
    size_t k = stop;
    if (!(start < stop)) return -1;
    while (k > start && !(fabs(e[k - 1]) > band)) --k;   /* k: one past the last sample outside */
    if (k == stop) return -1;
    return (int64_t)k;
}

void sf_advance_errors(const double *r, size_t n, size_t advance, double *e)
{
    size_t k;
    for (k = 0; k < n; ++k) e[k] += r[k + advance < n ? k + advance : n - 1] - r[k];
}
