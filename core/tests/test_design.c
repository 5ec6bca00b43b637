/* The design library (design.h): eigenvalues of matrices whose eigenvalues are known by
 * construction, the PD design's crossover, the margins' internal consistency, eq. 10 and
 * the metrics; every refusal leaves the outputs unchanged. The comparisons with numpy's
 * eigenvalues and python-control's margins are tests/test_design_core.py's. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "check.h"
#include "snapff/design.h"
#include "../src/eig.h"

#define NMAX 40

static uint64_t rng = 88172645463325252ull;
static double uniform(void)   /* in [-1, 1) */
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) * (2.0 / 9007199254740992.0) - 1.0;
}

/* a = Q T Q^T with Q a product of random Householder reflections and T quasi-triangular with
 * the eigenvalues (re[i] +- j im[i]) on its diagonal: the eigenvalues are known exactly. */
static void known_matrix(double *a, size_t n, const double *re, const double *im)
{
    double t[NMAX * NMAX], v[NMAX];
    size_t i, j, k, r;
    memset(t, 0, sizeof t);
    for (i = 0; i < n; ++i)
        for (j = i; j < n; ++j) t[i * n + j] = 0.3 * uniform();
    for (i = 0; i < n; ++i) {
        if (im[i] > 0 && i + 1 < n) {   /* [[re, b], [c, re]] with b c = -im^2 */
            t[i * n + i] = t[(i + 1) * n + i + 1] = re[i];
            t[i * n + i + 1] = 2 * im[i];
            t[(i + 1) * n + i] = -im[i] / 2;
            ++i;
        } else {
            t[i * n + i] = re[i];
        }
    }
    memcpy(a, t, n * n * sizeof(double));
    for (r = 0; r < 3; ++r) {           /* a <- H a H, H = I - 2 v v' / v'v */
        double vv = 0;
        for (i = 0; i < n; ++i) { v[i] = uniform(); vv += v[i] * v[i]; }
        for (j = 0; j < n; ++j) {
            double p = 0;
            for (k = 0; k < n; ++k) p += v[k] * a[k * n + j];
            for (k = 0; k < n; ++k) a[k * n + j] -= 2 * p / vv * v[k];
        }
        for (i = 0; i < n; ++i) {
            double p = 0;
            for (k = 0; k < n; ++k) p += a[i * n + k] * v[k];
            for (k = 0; k < n; ++k) a[i * n + k] -= 2 * p / vv * v[k];
        }
    }
}

/* Every wanted eigenvalue has a computed one within tol (and the counts agree). */
static double worst_match(size_t n, const double *wre, const double *wim, const double *re, const double *im)
{
    double worst = 0;
    int used[NMAX] = {0};
    size_t i, j;
    for (i = 0; i < n; ++i) {
        double best = INFINITY;
        size_t bj = 0;
        for (j = 0; j < n; ++j) {
            const double d = hypot(re[j] - wre[i], im[j] - wim[i]);
            if (!used[j] && d < best) { best = d; bj = j; }
        }
        used[bj] = 1;
        if (best > worst) worst = best;
    }
    return worst;
}

static void test_eigenvalues(void)
{
    int trial;
    for (trial = 0; trial < 200; ++trial) {
        const size_t n = 3 + (size_t)(trial % 30);
        double a[NMAX * NMAX], s[NMAX], wre[NMAX], wim[NMAX], re[NMAX], im[NMAX];
        size_t i;
        for (i = 0; i < n; ++i) {
            wre[i] = uniform();
            wim[i] = 0;
            if (i + 1 < n && uniform() > 0) {   /* a complex pair */
                wim[i] = fabs(uniform()) + 0.01;
                wre[i + 1] = wre[i];
                wim[i + 1] = -wim[i];
                ++i;
            }
        }
        known_matrix(a, n, wre, wim);
        CHECK(sf__eig_real(a, n, s, re, im) == 1, "trial %d: no convergence", trial);
        /* backward stable: error <= eps cond |A|; the worst of these 200 has a condition
         * number near 1e6 (numpy's dgeev: 7e-12, here 6e-11, both under that bound) */
        CHECK(worst_match(n, wre, wim, re, im) < 2e-10, "trial %d (n %zu): eigenvalue off by %g", trial, n,
              worst_match(n, wre, wim, re, im));
    }
    {   /* a cluster: three pairs 1e-4 apart near the unit circle, as lightly damped modes */
        const size_t n = 8;
        double a[NMAX * NMAX], s[NMAX], re[NMAX], im[NMAX];
        const double wre[8] = {0.999, 0.999, 0.9991, 0.9991, 0.9992, 0.9992, 0.5, -0.2};
        const double wim[8] = {0.03, -0.03, 0.0301, -0.0301, 0.0302, -0.0302, 0, 0};
        known_matrix(a, n, wre, wim);
        CHECK(sf__eig_real(a, n, s, re, im) == 1, "cluster: no convergence");
        CHECK(worst_match(n, wre, wim, re, im) < 2e-10, "cluster: off by %g", worst_match(n, wre, wim, re, im));
    }
    {   /* a shift matrix (a delay line): every eigenvalue 0, a Jordan block */
        const size_t n = 20;
        double a[NMAX * NMAX], s[NMAX], re[NMAX], im[NMAX];
        size_t i;
        memset(a, 0, sizeof a);
        for (i = 1; i < n; ++i) a[i * n + i - 1] = 1;
        CHECK(sf__eig_real(a, n, s, re, im) == 1, "shift: no convergence");
        for (i = 0; i < n; ++i) CHECK(re[i] == 0 && im[i] == 0, "shift: eigenvalue %g%+gj", re[i], im[i]);
    }
    {   /* not finite: refused */
        double a[4] = {1, 0, 0, (double)NAN}, s[2], re[2], im[2];
        CHECK(sf__eig_real(a, 2, s, re, im) == 0, "NaN matrix accepted");
    }
}

/* The reference axis (10 kg, modes at 600 Hz and 1100 Hz, 2 % damping, gains +1 and -1),
 * 4 kHz, PD at 80 Hz. */
static size_t reference_plant(sf_plant_block *b, double ts)
{
    const double two_pi = 2 * 3.141592653589793;
    CHECK(sf_plant_rigid_block(&b[0], 10.0, ts) == SF_OK, "rigid block");
    CHECK(sf_plant_mode_block(&b[1], two_pi * 600, 0.02, 1.0 / 10, ts) == SF_OK, "mode block");
    CHECK(sf_plant_mode_block(&b[2], two_pi * 1100, 0.02, -1.0 / 10, ts) == SF_OK, "mode block");
    return 3;
}

static void test_design(void)
{
    const double ts = 0.25e-3;
    sf_plant_block b[3];
    const size_t nb = reference_plant(b, ts);
    sf_pd_params p = {80.0, 3.0, 400.0, 0.5, 0.0};
    sf_sos_section s[SF_PD_MAX_SECTIONS], keep[SF_PD_MAX_SECTIONS];
    size_t ns = 0;
    sf_loop_model lm;
    sf_margins m, m0;
    double gain = -1, work[400], re[20], im[20];
    unsigned d;
    CHECK(sf_design_pd(&p, b, nb, 0, ts, s, &ns, &gain) == SF_OK && ns == 2, "design");
    lm.blocks = b; lm.n_blocks = nb; lm.sections = s; lm.n_sections = 2; lm.delay = 0; lm.ts = ts;
    CHECK(fabs(hypot(sf_loop_frf(&lm, 80.0).re, sf_loop_frf(&lm, 80.0).im) - 1) < 1e-14, "|L(fc)| != 1");
    CHECK(sf_design_work_len(&lm) == 10 * 13, "work length %zu", sf_design_work_len(&lm));
    CHECK(sf_design_margins(&lm, work, sizeof work / sizeof work[0], &m) == SF_OK, "margins");
    CHECK(fabs(m.crossover_hz - 80.0) < 1e-9, "crossover %.15g", m.crossover_hz);
    CHECK(m.stable == 1 && m.spectral_radius < 1 && m.spectral_radius > 0.9, "rho %g", m.spectral_radius);
    CHECK(m.phase_margin_deg > 30 && m.phase_margin_deg < 60, "pm %g", m.phase_margin_deg);
    CHECK(m.sensitivity_peak_db > 0 && fabs(m.modulus_margin - pow(10, -m.sensitivity_peak_db / 20)) < 1e-15,
          "sensitivity %g dB, modulus %g", m.sensitivity_peak_db, m.modulus_margin);
    {   /* the peak is a maximum of |S|: no nearby frequency is higher */
        const double f = m.sensitivity_peak_hz, smax = pow(10, m.sensitivity_peak_db / 20);
        int k;
        for (k = -50; k <= 50; ++k) {
            const sf_complex l = sf_loop_frf(&lm, f * (1 + 1e-4 * k));
            CHECK(1 / hypot(l.re + 1, l.im) <= smax * (1 + 1e-14), "peak not a maximum at %d", k);
        }
    }
    /* a delay costs phase: the margin falls with each sample, the design stays at |L(fc)| = 1 */
    m0 = m;
    for (d = 1; d <= 3; ++d) {
        sf_sos_section sd[SF_PD_MAX_SECTIONS];
        CHECK(sf_design_pd(&p, b, nb, d, ts, sd, NULL, NULL) == SF_OK, "design delay %u", d);
        lm.sections = sd; lm.delay = d;
        CHECK(sf_design_work_len(&lm) == (10 + d) * (13 + d), "work length");
        CHECK(sf_design_margins(&lm, work, sizeof work / sizeof work[0], &m) == SF_OK, "margins delay %u", d);
        CHECK(m.phase_margin_deg < m0.phase_margin_deg, "delay %u: pm %g not below %g", d, m.phase_margin_deg,
              m0.phase_margin_deg);
        CHECK(fabs(m.crossover_hz - 80.0) < 1e-9, "delay %u: crossover %.15g", d, m.crossover_hz);
        CHECK(sf_design_poles(&lm, work, sizeof work / sizeof work[0], re, im) == SF_OK, "poles");
        m0 = m;
    }
    /* refusals leave the outputs alone */
    memcpy(keep, s, sizeof s);
    gain = 7;
    p.crossover_hz = 2000.0;   /* Nyquist */
    CHECK(sf_design_pd(&p, b, nb, 0, ts, s, &ns, &gain) == SF_E_LIMITS, "crossover at Nyquist");
    p.crossover_hz = 80.0; p.lead_ratio = 1.0;
    CHECK(sf_design_pd(&p, b, nb, 0, ts, s, &ns, &gain) == SF_E_LIMITS, "lead ratio 1");
    p.lead_ratio = 3.0; p.lowpass_damping = (double)NAN;
    CHECK(sf_design_pd(&p, b, nb, 0, ts, s, &ns, &gain) == SF_E_LIMITS, "damping NaN");
    p.lowpass_damping = 0.5;
    CHECK(sf_design_pd(&p, b, nb, SF_MAX_DELAY + 1, ts, s, &ns, &gain) == SF_E_ARG, "delay too long");
    CHECK(sf_design_pd(&p, b, 0, 0, ts, s, &ns, &gain) == SF_E_ARG, "no blocks");
    p.integrator_hz = 80.0;   /* at the crossover: refused */
    CHECK(sf_design_pd(&p, b, nb, 0, ts, s, &ns, &gain) == SF_E_LIMITS, "integrator at the crossover");
    CHECK(memcmp(keep, s, sizeof s) == 0 && gain == 7, "outputs changed on a refusal");
    {   /* the PID: three sections, |L(fc)| = 1, the integrator's pole at z = 1 */
        sf_sos_section si[SF_PD_MAX_SECTIONS];
        sf_loop_model li;
        size_t nsi = 0;
        p.integrator_hz = 10.0;
        CHECK(sf_design_pd(&p, b, nb, 0, ts, si, &nsi, NULL) == SF_OK && nsi == 3, "PID design");
        CHECK(si[1].a1 == -1.0 && si[1].a2 == 0.0 && si[1].b2 == 0.0, "integrator section");
        li.blocks = b; li.n_blocks = nb; li.sections = si; li.n_sections = 3; li.delay = 0; li.ts = ts;
        CHECK(fabs(hypot(sf_loop_frf(&li, 80.0).re, sf_loop_frf(&li, 80.0).im) - 1) < 1e-14, "PID |L(fc)|");
        p.integrator_hz = 0.0;
    }
    lm.sections = s; lm.n_sections = 2; lm.delay = 0;
    m0 = m;
    CHECK(sf_design_margins(&lm, work, 10 * 13 - 1, &m) == SF_E_ARG, "short workspace");
    lm.ts = -1;
    CHECK(sf_design_margins(&lm, work, 400, &m) == SF_E_LIMITS, "ts < 0");
    lm.ts = ts; lm.delay = SF_MAX_DELAY + 1;
    CHECK(sf_design_margins(&lm, work, 400, &m) == SF_E_ARG, "delay");
    CHECK(memcmp(&m, &m0, sizeof m) == 0, "margins changed on a refusal");
}

static void test_snap_gain_and_metrics(void)
{
    const double f[2] = {600, 1100}, k[2] = {1, -1}, two_pi = 2 * 3.141592653589793;
    const double want = -10 * (1 / pow(two_pi * 600, 2) - 1 / pow(two_pi * 1100, 2));
    double delta = 0, e[8] = {5, -3, 2, 0.5, -0.4, 0.2, 0.1, 0}, big[3] = {1e300, -1e300, 0};
    CHECK(sf_design_snap_gain(10, 2, f, k, &delta) == SF_OK && fabs(delta - want) < 1e-15 * fabs(want),
          "delta %.17g want %.17g", delta, want);
    CHECK(sf_design_snap_gain(0, 2, f, k, &delta) == SF_E_LIMITS, "mass 0");
    CHECK(sf_design_snap_gain(10, 0, NULL, NULL, &delta) == SF_OK && delta == 0, "rigid body");
    CHECK(sf_peak_abs(e, 8) == 5, "peak");
    CHECK(sf_settling_index(e, 0, 8, 1.0) == 3, "settling %lld", (long long)sf_settling_index(e, 0, 8, 1.0));
    CHECK(sf_settling_index(e, 0, 8, 10.0) == 0, "settled from the start");
    CHECK(sf_settling_index(e, 0, 7, 0.05) == -1, "not settled");
    CHECK(sf_settling_index(e, 4, 4, 1.0) == -1, "empty window");
    CHECK(fabs(sf_rms(big, 3) - 1e300 * sqrt(2.0 / 3)) < 1e285, "rms without overflow %g", sf_rms(big, 3));
    {
        double r[4] = {0, 1, 3, 6}, err[4] = {0, 0, 0, 0};
        sf_advance_errors(r, 4, 2, err);
        CHECK(err[0] == 3 && err[1] == 5 && err[2] == 3 && err[3] == 0, "advance");
    }
}

int main(void)
{
    test_eigenvalues();
    test_design();
    test_snap_gain_and_metrics();
    return check_summary();
}
