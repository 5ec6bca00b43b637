/* C tests of the core: the exact ZOH blocks against scipy's expm (reference vectors),
 * closed forms, bit-identity of step / block / batch, and the "failed call leaves the
 * object unchanged" contract. Table-driven where it helps.
 *
 * Usage: test_core VECTORS_DIR   (the repository's vectors/, written by vectors/generate.py) */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "snapff/filter.h"
#include "snapff/loop.h"
#include "snapff/plant.h"
#include "snapff/status.h"

#include "check.h"
#include "vectors.h"

static const double TS = 0.25e-3; /* [s] */

static const double PI = 3.14159265358979323846;

static sf_plant_block rigid_body(double mass)
{
    sf_plant_block b;
    memset(&b, 0, sizeof b);
    CHECK(sf_plant_rigid_block(&b, mass, TS) == SF_OK, "rigid block, m = %g", mass);
    return b;
}

/* The mode at f_hz [Hz] with damping zeta and gain over mass g [1/kg], at TS. */
static sf_plant_block mode(double f_hz, double zeta, double g)
{
    sf_plant_block b;
    memset(&b, 0, sizeof b);
    CHECK(sf_plant_mode_block(&b, 2 * PI * f_hz, zeta, g, TS) == SF_OK, "mode block, %g Hz", f_hz);
    return b;
}

/* The reference axis: 10 kg, modes 600/1100/2500 Hz, gains +1 -1 +1, damping 0.02. */
static sf_plant_config axis_plant(void)
{
    sf_plant_config p;
    memset(&p, 0, sizeof p);
    p.n_blocks = 4;
    p.block[0] = rigid_body(10);
    p.block[1] = mode(600, 0.02, 1.0 / 10);
    p.block[2] = mode(1100, 0.02, -1.0 / 10);
    p.block[3] = mode(2500, 0.02, 1.0 / 10);
    return p;
}

/* Relative error of the ZOH entries against the vectors, each relative to
 * max(|reference|, ZOH_FLOOR * its natural size): 1 for a11 and a22, ts for a12,
 * omega^2 ts for a21, |g| ts^2 / 2 for b1, |g| ts for b2. Only a11 and a22 cross zero (at
 * a zero crossing, every double-precision evaluation, expm's included, is good to an ulp of
 * 1, not of the entry); a12, a21, b1, b2 are > 0.04 of their natural size over the grid. */
#define ZOH_FLOOR 1e-2
#define ZOH_TOLERANCE 1e-13

static void test_mode_block_against_expm(const char *dir)
{
    static vec_table t;
    static const char *const name[6] = {"a11", "a12", "a21", "a22", "b1", "b2"};
    double worst = 0, worst_strict = 0, worst_abs = 0;
    int i, k, wi = -1, wk = 0;
    if (vec_read(&t, dir, "mode_zoh.txt", 10) < 1) {
        CHECK(0, "mode_zoh.txt");
        return;
    }
    for (i = 0; i < t.rows; ++i) {
        const double *r = t.v[i];
        const double w = r[0], z = r[1], g = r[2], ts = r[3];
        const double size[6] = {1, ts, w * w * ts, 1, fabs(g) * ts * ts / 2, fabs(g) * ts};
        sf_plant_block b;
        double got[6];
        memset(&b, 0, sizeof b);
        CHECK(sf_plant_mode_block(&b, w, z, g, ts) == SF_OK, "row %d", i);
        got[0] = b.a11; got[1] = b.a12; got[2] = b.a21; got[3] = b.a22; got[4] = b.b1; got[5] = b.b2;
        CHECK(b.c1 == 1 && b.c2 == 0, "row %d: c = [1 0]", i);
        for (k = 0; k < 6; ++k) {
            const double ref = r[4 + k], d = fabs(got[k] - ref);
            const double e = d / fmax(fabs(ref), ZOH_FLOOR * size[k]);
            if (e > worst) { worst = e; wi = i; wk = k; }
            if (fabs(ref) >= ZOH_FLOOR * size[k]) worst_strict = fmax(worst_strict, d / fabs(ref));
            worst_abs = fmax(worst_abs, d / size[k]);
        }
    }
    CHECK(worst <= ZOH_TOLERANCE, "mode ZOH vs expm: %.3g relative (%s, row %d: omega %.17g "
          "damping %.17g ts %.17g)", worst, wi >= 0 ? name[wk] : "-", wi,
          wi >= 0 ? t.v[wi][0] : 0.0, wi >= 0 ? t.v[wi][1] : 0.0, wi >= 0 ? t.v[wi][3] : 0.0);
    printf("mode ZOH vs scipy expm, %d cases: worst %.2g relative to max(|entry|, %g natural "
           "size) (%s), %.2g relative where |entry| >= that, %.2g of the natural size\n",
           t.rows, worst, ZOH_FLOOR, wi >= 0 ? name[wk] : "-", worst_strict, worst_abs);
}

static void test_rigid_block_against_expm(const char *dir)
{
    static vec_table t;
    double worst = 0;
    int i, k;
    if (vec_read(&t, dir, "rigid_zoh.txt", 8) < 1) {
        CHECK(0, "rigid_zoh.txt");
        return;
    }
    for (i = 0; i < t.rows; ++i) {
        const double *r = t.v[i];
        sf_plant_block b;
        double got[6];
        CHECK(sf_plant_rigid_block(&b, r[0], r[1]) == SF_OK, "row %d", i);
        got[0] = b.a11; got[1] = b.a12; got[2] = b.a21; got[3] = b.a22; got[4] = b.b1; got[5] = b.b2;
        CHECK(b.c1 == 1 && b.c2 == 0, "row %d: c = [1 0]", i);
        CHECK(got[0] == 1 && got[1] == r[1] && got[2] == 0 && got[3] == 1, "row %d: A = [1 ts; 0 1]", i);
        for (k = 0; k < 6; ++k)
            if (r[2 + k] != 0) worst = fmax(worst, fabs(got[k] - r[2 + k]) / fabs(r[2 + k]));
    }
    CHECK(worst <= 4.5e-16, "rigid ZOH vs expm: %.3g relative", worst);
}

static void test_zoh_block_errors(void)
{
    sf_plant_block b, before;
    const double w = 2 * PI * 600;
    memset(&b, 0x5a, sizeof b); /* not a block: any write would show */
    before = b;
    CHECK(sf_plant_rigid_block(NULL, 10, TS) == SF_E_ARG, "rigid: null");
    CHECK(sf_plant_rigid_block(&b, 0, TS) == SF_E_LIMITS, "rigid: mass 0");
    CHECK(sf_plant_rigid_block(&b, -1, TS) == SF_E_LIMITS, "rigid: mass < 0");
    CHECK(sf_plant_rigid_block(&b, (double)NAN, TS) == SF_E_LIMITS, "rigid: mass NaN");
    CHECK(sf_plant_rigid_block(&b, (double)INFINITY, TS) == SF_E_LIMITS, "rigid: mass inf");
    CHECK(sf_plant_rigid_block(&b, 10, 0) == SF_E_LIMITS, "rigid: ts 0");
    CHECK(sf_plant_rigid_block(&b, 10, (double)NAN) == SF_E_LIMITS, "rigid: ts NaN");
    CHECK(sf_plant_rigid_block(&b, 10, (double)INFINITY) == SF_E_LIMITS, "rigid: ts inf");
    CHECK(sf_plant_rigid_block(&b, 1e-300, 1e10) == SF_E_NUMERIC, "rigid: ts / mass overflows");
    CHECK(sf_plant_mode_block(NULL, w, 0.02, 0.1, TS) == SF_E_ARG, "mode: null");
    CHECK(sf_plant_mode_block(&b, 0, 0.02, 0.1, TS) == SF_E_LIMITS, "mode: omega 0");
    CHECK(sf_plant_mode_block(&b, -w, 0.02, 0.1, TS) == SF_E_LIMITS, "mode: omega < 0");
    CHECK(sf_plant_mode_block(&b, (double)NAN, 0.02, 0.1, TS) == SF_E_LIMITS, "mode: omega NaN");
    CHECK(sf_plant_mode_block(&b, (double)INFINITY, 0.02, 0.1, TS) == SF_E_LIMITS, "mode: omega inf");
    CHECK(sf_plant_mode_block(&b, w, -0.01, 0.1, TS) == SF_E_LIMITS, "mode: damping < 0");
    CHECK(sf_plant_mode_block(&b, w, 1.0, 0.1, TS) == SF_E_LIMITS, "mode: damping 1");
    CHECK(sf_plant_mode_block(&b, w, (double)NAN, 0.1, TS) == SF_E_LIMITS, "mode: damping NaN");
    CHECK(sf_plant_mode_block(&b, w, 0.02, 0.1, 0) == SF_E_LIMITS, "mode: ts 0");
    CHECK(sf_plant_mode_block(&b, w, 0.02, 0.1, (double)INFINITY) == SF_E_LIMITS, "mode: ts inf");
    CHECK(sf_plant_mode_block(&b, w, 0.02, (double)NAN, TS) == SF_E_NUMERIC, "mode: gain NaN");
    CHECK(sf_plant_mode_block(&b, w, 0.02, (double)-INFINITY, TS) == SF_E_NUMERIC, "mode: gain inf");
    CHECK(sf_plant_mode_block(&b, 1e200, 0.02, 0.1, 1e200) == SF_E_NUMERIC, "mode: omega ts overflows");
    CHECK(memcmp(&b, &before, sizeof b) == 0, "block unchanged after failed calls");
    /* the limits of the range: no 0/0 at tiny omega ts, none as damping -> 1 */
    CHECK(sf_plant_mode_block(&b, 1e-200, 0.5, 0.1, 1e-150) == SF_OK && b.a11 == 1 && b.a22 == 1 &&
          fabs(b.b1 - 0.1 * 1e-300 / 2) <= 2.2e-16 * 0.1 * 1e-300 / 2 &&
          fabs(b.a12 - 1e-150) <= 2.2e-16 * 1e-150, "mode: omega ts = 1e-350 (b1 %.17g)", b.b1);
    CHECK(sf_plant_mode_block(&b, w, 1 - 1e-16, 0.1, TS) == SF_OK && b.a12 > 0 && b.b1 > 0,
          "mode: damping 1 - 1e-16");
}

/* A PD-like controller: gain * (lead) as one section, plus a first-order low-pass. */
static sf_sos_config pd_controller(double gain)
{
    sf_sos_config c;
    memset(&c, 0, sizeof c);
    c.n_sections = 2;
    c.section[0].b0 = gain * 7.0; c.section[0].b1 = -gain * 6.6; c.section[0].a1 = -0.6;
    c.section[1].b0 = 0.2; c.section[1].b1 = 0.2; c.section[1].a1 = -0.6;
    return c;
}

static void test_status(void)
{
    const sf_status all[] = {SF_OK, SF_FINISHED, SF_E_ARG, SF_E_LIMITS, SF_E_NUMERIC};
    size_t i;
    for (i = 0; i < sizeof all / sizeof all[0]; ++i)
        CHECK(sf_status_str(all[i]) != NULL && strlen(sf_status_str(all[i])) > 0, "status %d", (int)all[i]);
    CHECK(strcmp(sf_status_str((sf_status)42), "unknown status") == 0, "unknown code text");
}

static void test_sos_first_order(void)
{
    /* y[k] = 0.5 x[k] + 0.5 y[k-1]: impulse response 0.5^(k+1). */
    sf_sos_config c;
    sf_sos s;
    int k;
    memset(&c, 0, sizeof c);
    c.n_sections = 1;
    c.section[0].b0 = 0.5; c.section[0].a1 = -0.5;
    CHECK(sf_sos_init(&s, &c) == SF_OK, "init");
    for (k = 0; k < 20; ++k) {
        double y = sf_sos_step(&s, k == 0 ? 1.0 : 0.0);
        CHECK(y == ldexp(1.0, -(k + 1)), "impulse sample %d: %g", k, y);
    }
}

static void test_sos_errors_leave_state(void)
{
    sf_sos_config good, bad;
    sf_sos s, before;
    memset(&good, 0, sizeof good);
    good.n_sections = 1; good.section[0].b0 = 1;
    CHECK(sf_sos_init(&s, &good) == SF_OK, "init");
    (void)sf_sos_step(&s, 3.0);
    before = s;
    bad = good; bad.section[0].a2 = (double)NAN;
    CHECK(sf_sos_init(&s, &bad) == SF_E_NUMERIC, "NaN coefficient");
    bad = good; bad.n_sections = 0;
    CHECK(sf_sos_init(&s, &bad) == SF_E_ARG, "zero sections");
    bad.n_sections = SF_SOS_MAX_SECTIONS + 1;
    CHECK(sf_sos_init(&s, &bad) == SF_E_ARG, "too many sections");
    CHECK(sf_sos_init(NULL, &good) == SF_E_ARG, "null object");
    CHECK(memcmp(&s, &before, sizeof s) == 0, "object unchanged after failed init");
}

static void test_plant_rigid_body_closed_form(void)
{
    /* Constant force F from rest: x[k] = F Ts^2 k^2 / (2 m). */
    sf_plant_config c;
    sf_plant p;
    int k;
    const double m = 10, F = 3;
    memset(&c, 0, sizeof c);
    c.n_blocks = 1;
    c.block[0] = rigid_body(m);
    CHECK(sf_plant_init(&p, &c) == SF_OK, "init");
    for (k = 0; k <= 4000; ++k) {
        const double expect = F * TS * TS * (double)k * (double)k / (2 * m);
        const double y = sf_plant_output(&p);
        /* rounding of the recursion grows linearly: allow 2 eps per sample */
        CHECK(fabs(y - expect) <= 2.0 * (k + 1) * 2.2e-16 * fabs(expect), "k=%d y=%.17g expect %.17g", k, y, expect);
        sf_plant_step(&p, F);
    }
}

static void test_plant_mode_static_gain(void)
{
    /* A mode driven by a constant force settles at g F / w^2 (the DC gain of the ZOH equals
     * the continuous one). */
    sf_plant_config c;
    sf_plant p;
    int k;
    const double w = 2 * PI * 600, g = 0.1, F = 2;
    memset(&c, 0, sizeof c);
    c.n_blocks = 1;
    c.block[0] = mode(600, 0.02, g);
    CHECK(sf_plant_init(&p, &c) == SF_OK, "init");
    for (k = 0; k < 200000; ++k) sf_plant_step(&p, F);
    CHECK(fabs(sf_plant_output(&p) - g * F / (w * w)) < 1e-12 * g * F / (w * w), "static gain %.17g", sf_plant_output(&p));
}

static void test_plant_errors_leave_state(void)
{
    sf_plant_config good = axis_plant(), bad;
    sf_plant p, before;
    CHECK(sf_plant_init(&p, &good) == SF_OK, "init");
    sf_plant_step(&p, 1.0);
    before = p;
    bad = good; bad.block[2].b1 = (double)INFINITY;
    CHECK(sf_plant_init(&p, &bad) == SF_E_NUMERIC, "inf coefficient");
    bad = good; bad.n_blocks = SF_PLANT_MAX_BLOCKS + 1;
    CHECK(sf_plant_init(&p, &bad) == SF_E_ARG, "too many blocks");
    CHECK(memcmp(&p, &before, sizeof p) == 0, "object unchanged after failed init");
}

/* Finite block coefficients whose derived c A or c b (plant.h) overflows: refused by the
 * plant, the loop and the batch with SF_E_NUMERIC, nothing changed or written
 * (finding loop/derived-coefficient-overflow). */
static void test_derived_coefficient_overflow(void)
{
    enum { N = 8 };
    const sf_plant_config good = axis_plant();
    sf_plant_config bad[4];
    sf_loop_config lc;
    sf_plant p, p_before;
    sf_loop lp, lp_before;
    sf_loop_out o;
    double r[N], f[N], e[N];
    sf_loop_signals sig;
    size_t i, k;
    memset(&sig, 0, sizeof sig);
    for (i = 0; i < 4; ++i) bad[i] = good;
    bad[0].block[2].b1 = bad[0].block[2].b2 = -1e300; /* c1 b1 = -1e310 */
    bad[0].block[2].c1 = 1e10;
    bad[1].block[1].c2 = 1e200;                       /* (c A)_2 = c2 a22: about 1e200^2 */
    bad[1].block[1].a22 = 1e200;
    bad[2].block[3].c1 = 1e200;                       /* (c A)_1 = c1 a11 */
    bad[2].block[3].a11 = -1e200;
    bad[3].block[0].b1 = 1.5e308;                     /* each c b finite, their sum not */
    bad[3].block[3].b1 = 1.5e308;
    CHECK(sf_plant_init(&p, &good) == SF_OK, "init");
    sf_plant_step(&p, 1.0);
    p_before = p;
    memset(&lc, 0, sizeof lc);
    lc.plant = good;
    lc.controller = pd_controller(2e5);
    lc.force_limit = (double)INFINITY;
    CHECK(sf_loop_init(&lp, &lc) == SF_OK, "init");
    sf_loop_step(&lp, 1e-3, 0, 0, &o);
    lp_before = lp;
    for (k = 0; k < N; ++k) {
        r[k] = 1e-3;
        f[k] = 1.0;
        e[k] = (double)NAN;
    }
    sig.error = e;
    for (i = 0; i < 4; ++i) {
        CHECK(sf_plant_init(&p, &bad[i]) == SF_E_NUMERIC, "plant %u: derived overflow", (unsigned)i);
        lc.plant = bad[i];
        CHECK(sf_loop_init(&lp, &lc) == SF_E_NUMERIC, "loop %u: derived overflow", (unsigned)i);
        CHECK(sf_loop_batch(&lc, 1, r, f, NULL, &sig, N) == SF_E_NUMERIC, "batch %u", (unsigned)i);
    }
    CHECK(memcmp(&p, &p_before, sizeof p) == 0, "plant unchanged after refused init");
    CHECK(memcmp(&lp, &lp_before, sizeof lp) == 0, "loop unchanged after refused init");
    for (k = 0; k < N; ++k) CHECK(isnan(e[k]), "refused batch wrote sample %u", (unsigned)k);
    /* the largest finite derived coefficient is still accepted */
    bad[0] = good;
    bad[0].block[0].b1 = DBL_MAX;
    CHECK(sf_plant_init(&p, &bad[0]) == SF_OK && p.cb == DBL_MAX, "c b = DBL_MAX accepted");
}

/* Rigid-body plant, acceleration feedforward m a, reference by the same ZOH double
 * integrator: the servo error stays at rounding level. */
static void test_loop_rigid_body_feedforward(void)
{
    enum { N = 3000 };
    static double r[N], f[N], e[N];
    sf_loop_config cfg;
    sf_loop lp;
    sf_loop_signals sig;
    double p = 0, v = 0, peak = 0;
    const double m = 10;
    int k;
    memset(&cfg, 0, sizeof cfg);
    memset(&sig, 0, sizeof sig);
    cfg.plant.n_blocks = 1;
    cfg.plant.block[0] = rigid_body(m);
    cfg.controller = pd_controller(2e5);
    cfg.force_limit = (double)INFINITY;
    for (k = 0; k < N; ++k) {
        /* jerk-free bang-bang with rest before and after: +10, -10 m/s^2 */
        const double a = (k >= 100 && k < 1100) ? 10.0 : (k >= 1100 && k < 2100) ? -10.0 : 0.0;
        r[k] = p;
        f[k] = m * a;
        p = p + TS * v + TS * TS / 2 * a;
        v = v + TS * a;
    }
    CHECK(sf_loop_init(&lp, &cfg) == SF_OK, "init");
    sig.error = e;
    sf_loop_process(&lp, r, f, NULL, &sig, N);
    for (k = 0; k < N; ++k) peak = fabs(e[k]) > peak ? fabs(e[k]) : peak;
    CHECK(peak < 1e-12, "peak rigid-body servo error %.3g m", peak);
    CHECK(r[N - 1] > 0.09, "profile moved (%.4g m)", r[N - 1]);
}

static double sig_at(const double *a, size_t i) { return a[i]; }

static void make_inputs(double *r, double *f, double *noise, size_t lanes, size_t n)
{
    size_t l, k;
    unsigned s = 12345u;
    for (l = 0; l < lanes; ++l)
        for (k = 0; k < n; ++k) {
            const double t = (double)k * TS;
            r[l * n + k] = 1e-3 * (double)(l + 1) * sin(2 * PI * 7.0 * t);
            f[l * n + k] = 0.5 * cos(2 * PI * 13.0 * t) * (double)(l % 3);
            s = s * 1103515245u + 12345u;
            noise[l * n + k] = 1e-7 * ((double)(s >> 8) / 16777216.0 - 0.5);
        }
}

static void test_loop_step_process_batch_identical(void)
{
    enum { LANES = 11, N = 2000 };
    static double r[LANES * N], f[LANES * N], nz[LANES * N];
    static double eb[LANES * N], mb[LANES * N], ub[LANES * N], yb[LANES * N], ob[LANES * N];
    static double ep[N], mp[N], up[N], yp[N], op[N];
    sf_loop_config cfg[LANES];
    sf_loop_signals sb = {eb, mb, ub, yb, ob}, sp = {ep, mp, up, yp, op};
    size_t l, k;
    int mismatches = 0;
    make_inputs(r, f, nz, LANES, N);
    for (l = 0; l < LANES; ++l) {
        memset(&cfg[l], 0, sizeof cfg[l]);
        cfg[l].plant = axis_plant();
        if (l % 4 == 1) cfg[l].plant.n_blocks = 2;      /* variants of different size */
        cfg[l].controller = pd_controller(1.5e5 + 1e4 * (double)l);
        if (l % 3 == 2) cfg[l].controller.n_sections = 1;
        cfg[l].delay = (unsigned)(l % 3);
        cfg[l].quantization = (l % 2) ? 1e-8 : 0;
        cfg[l].force_limit = (l == 5) ? 40.0 : (double)INFINITY;
    }
    CHECK(sf_loop_batch(cfg, LANES, r, f, nz, &sb, N) == SF_OK, "batch");
    for (l = 0; l < LANES; ++l) {
        sf_loop a, b;
        sf_loop_out o;
        CHECK(sf_loop_init(&a, &cfg[l]) == SF_OK, "init lane %u", (unsigned)l);
        b = a;
        sf_loop_process(&a, r + l * N, f + l * N, nz + l * N, &sp, N);
        for (k = 0; k < N; ++k) {
            sf_loop_step(&b, r[l * N + k], f[l * N + k], nz[l * N + k], &o);
            if (o.error != ep[k] || o.control != up[k] || o.measured_error != mp[k] ||
                o.output != yp[k] || o.open_loop_error != op[k])
                ++mismatches;
            if (sig_at(eb, l * N + k) != ep[k] || ub[l * N + k] != up[k] || mb[l * N + k] != mp[k] ||
                yb[l * N + k] != yp[k] || ob[l * N + k] != op[k])
                ++mismatches;
            if (l == 5) CHECK(fabs(up[k]) <= 40.0, "force limit exceeded: %g", up[k]);
        }
    }
    CHECK(mismatches == 0, "%d samples differ between step, process and batch", mismatches);
}

/* bit for bit, or both NaN (vector and scalar code may return different NaNs) */
static int same_real(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (isnan(a) && isnan(b));
}

/* A batch of lanes of different block and section counts, with infinite inputs: each lane
 * equals that lane run alone, bit for bit (finding loop/batch-padding-nonfinite: a lane used
 * to run the zero blocks and pass-through sections of its group's larger lanes, where
 * 0 * inf is NaN). Lanes with a force limit get an infinite reference once (their controller
 * stays at -inf, their force at the limit: finite outputs again); the others an infinite
 * force from sample 3 on and no padding blocks of their own (infinite outputs, no NaN). */
static void test_loop_batch_mixed_counts_nonfinite(void)
{
    enum { LANES = 12, N = 40 };
    static const size_t blocks[LANES] = {4, 5, 8, 1, 12, 3, 4, 9, 8, 5, 4, 1};
    static const size_t sections[LANES] = {1, 2, 2, 1, 3, 1, 2, 2, 1, 3, 1, 2};
    static double r[LANES * N], f[LANES * N];
    static double b[5][LANES * N], a[5][LANES * N];
    sf_loop_config cfg[LANES];
    sf_loop_signals sb = {b[0], b[1], b[2], b[3], b[4]};
    size_t l, k, i, q;
    int mismatches = 0, nan_alone = 0, finite_alone = 0;
    for (l = 0; l < LANES; ++l) {
        const int limited = blocks[l] % 4u != 0;
        memset(&cfg[l], 0, sizeof cfg[l]);
        cfg[l].plant.n_blocks = blocks[l];
        for (i = 0; i < blocks[l]; ++i) {
            /* a rigid body with a21 > 0: every entry > 0 but c2, so that infinite states stay
             * infinities of one sign (a21 = 0 would give 0 * inf = NaN) */
            cfg[l].plant.block[i] = rigid_body(1.0 + (double)(i + l));
            cfg[l].plant.block[i].a21 = 1e-6;
        }
        /* a < 0 and b of one sign: an infinite input gives infinities of one sign, no NaN;
         * the first section (b < 0) turns -inf into +inf, the force's sign */
        cfg[l].controller.n_sections = sections[l];
        for (i = 0; i < sections[l]; ++i) {
            sf_sos_section *s = &cfg[l].controller.section[i];
            const double sign = i == 0 ? -1.0 : 1.0;
            s->b0 = sign * 1e3 * (double)(l + 1); s->b1 = sign * 0.5; s->b2 = sign * 0.25;
            s->a1 = -0.3; s->a2 = -0.1;
        }
        cfg[l].delay = (unsigned)(l % 2);
        cfg[l].force_limit = limited ? 40.0 : (double)INFINITY;
        for (k = 0; k < N; ++k) {
            r[l * N + k] = limited && k == 5 ? (double)INFINITY : 1e-3 * (double)k;
            f[l * N + k] = !limited && k >= 3 ? (double)INFINITY : 0.5;
        }
    }
    for (q = 0; q < 5; ++q)
        for (k = 0; k < LANES * N; ++k) b[q][k] = a[q][k] = 42.0;
    CHECK(sf_loop_batch(cfg, LANES, r, f, NULL, &sb, N) == SF_OK, "batch");
    for (l = 0; l < LANES; ++l) {
        sf_loop lp;
        sf_loop_signals sa = {a[0] + l * N, a[1] + l * N, a[2] + l * N, a[3] + l * N, a[4] + l * N};
        CHECK(sf_loop_init(&lp, &cfg[l]) == SF_OK, "init lane %u", (unsigned)l);
        sf_loop_process(&lp, r + l * N, f + l * N, NULL, &sa, N);
        for (q = 0; q < 5; ++q)
            for (k = 0; k < N; ++k) {
                const double vb = b[q][l * N + k], va = a[q][l * N + k];
                if (!same_real(vb, va) && mismatches++ < 5)
                    printf("  lane %u sample %u output %u: batch %g, alone %g\n", (unsigned)l,
                           (unsigned)k, (unsigned)q, vb, va);
                nan_alone += isnan(va) != 0;
            }
        finite_alone += isfinite(a[2][l * N + N - 1]) != 0;
    }
    CHECK(mismatches == 0, "%d outputs differ between the batch and the lanes alone", mismatches);
    CHECK(nan_alone == 0 && finite_alone == 6, "the lanes alone: %d NaN, %d end finite (6)",
          nan_alone, finite_alone);
}

/* Equal counts, a plant whose c A and c b are negative: a sum of -0 terms is +0 in the scalar
 * kernel (its sums start at +0), and so in the batch (whose sums once started at c b * 0 =
 * -0). */
static void test_loop_batch_zero_sign(void)
{
    enum { LANES = 3, N = 6 };
    static double r[LANES * N], f[LANES * N], yb[LANES * N], eb[LANES * N], ya[N], ea[N];
    sf_loop_config cfg[LANES];
    sf_loop_signals sb, sa;
    size_t l, i, k;
    int mismatches = 0;
    memset(&sb, 0, sizeof sb);
    memset(&sa, 0, sizeof sa);
    sb.output = yb; sb.error = eb;
    sa.output = ya; sa.error = ea;
    for (l = 0; l < LANES; ++l) {
        memset(&cfg[l], 0, sizeof cfg[l]);
        cfg[l].plant.n_blocks = 4;
        for (i = 0; i < 4; ++i) {
            sf_plant_block *p = &cfg[l].plant.block[i];
            p->a11 = 1; p->a12 = TS; p->a22 = 1; p->b1 = 1e-6; p->b2 = 1e-3; p->c1 = -1;
        }
        cfg[l].controller.n_sections = 1; /* b0 = 0: the force is +0 throughout */
        cfg[l].force_limit = (double)INFINITY;
        for (k = 0; k < N; ++k) r[l * N + k] = l == 1 ? 0.0 : -0.0;
    }
    CHECK(sf_loop_batch(cfg, LANES, r, f, NULL, &sb, N) == SF_OK, "batch");
    for (l = 0; l < LANES; ++l) {
        sf_loop lp;
        CHECK(sf_loop_init(&lp, &cfg[l]) == SF_OK, "init lane %u", (unsigned)l);
        sf_loop_process(&lp, r + l * N, f + l * N, NULL, &sa, N);
        for (k = 0; k < N; ++k)
            mismatches += !same_real(yb[l * N + k], ya[k]) || !same_real(eb[l * N + k], ea[k]);
    }
    CHECK(mismatches == 0, "%d samples differ in the sign of a zero", mismatches);
}

static void test_loop_errors_leave_state(void)
{
    sf_loop_config good, bad;
    sf_loop lp, before;
    sf_loop_out o;
    memset(&good, 0, sizeof good);
    good.plant = axis_plant();
    good.controller = pd_controller(2e5);
    good.force_limit = (double)INFINITY;
    CHECK(sf_loop_init(&lp, &good) == SF_OK, "init");
    sf_loop_step(&lp, 1e-3, 0, 0, &o);
    before = lp;
    bad = good; bad.delay = SF_LOOP_DELAY_LINE;
    CHECK(sf_loop_init(&lp, &bad) == SF_E_ARG, "delay too long");
    bad = good; bad.quantization = -1e-9;
    CHECK(sf_loop_init(&lp, &bad) == SF_E_LIMITS, "negative quantization");
    bad = good; bad.quantization = (double)INFINITY;
    CHECK(sf_loop_init(&lp, &bad) == SF_E_LIMITS, "infinite quantization");
    bad = good; bad.quantization = (double)NAN;
    CHECK(sf_loop_init(&lp, &bad) == SF_E_LIMITS, "NaN quantization");
    bad = good; bad.force_limit = 0;
    CHECK(sf_loop_init(&lp, &bad) == SF_E_LIMITS, "zero force limit");
    bad = good; bad.force_limit = (double)NAN;
    CHECK(sf_loop_init(&lp, &bad) == SF_E_LIMITS, "NaN force limit");
    bad = good; bad.controller.section[1].b1 = (double)NAN;
    CHECK(sf_loop_init(&lp, &bad) == SF_E_NUMERIC, "NaN controller coefficient");
    bad = good; bad.plant.n_blocks = 0;
    CHECK(sf_loop_init(&lp, &bad) == SF_E_ARG, "no plant block");
    CHECK(memcmp(&lp, &before, sizeof lp) == 0, "object unchanged after failed init");
    CHECK(sf_loop_batch(&bad, 1, NULL, NULL, NULL, NULL, 0) == SF_E_ARG, "batch null arrays");
}

static void test_loop_delay_and_quantisation(void)
{
    /* With the controller a pure gain of 1 and a constant reference, the measured error
     * shows the delay (d samples of r - 0) and the quantiser rounds to whole quanta. */
    sf_loop_config cfg;
    sf_loop lp;
    sf_loop_out o;
    int k;
    memset(&cfg, 0, sizeof cfg);
    cfg.plant.n_blocks = 1;
    cfg.plant.block[0] = rigid_body(10);
    cfg.controller.n_sections = 1;
    cfg.controller.section[0].b0 = 1;
    cfg.delay = 3;
    cfg.quantization = 1e-6;
    cfg.force_limit = (double)INFINITY;
    CHECK(sf_loop_init(&lp, &cfg) == SF_OK, "init");
    for (k = 0; k < 6; ++k) {
        sf_loop_step(&lp, 0, 0, 0.7e-6, &o); /* noise 0.7 um rounds to 1 um, seen 3 samples late */
        CHECK(o.measured_error == (k < 3 ? 0.0 : -1e-6), "k=%d measured error %g", k, o.measured_error);
    }
}

int main(int argc, char **argv)
{
    if (argc < 2) {
        printf("usage: %s VECTORS_DIR\n", argv[0]);
        return 2;
    }
    test_status();
    test_mode_block_against_expm(argv[1]);
    test_rigid_block_against_expm(argv[1]);
    test_zoh_block_errors();
    test_sos_first_order();
    test_sos_errors_leave_state();
    test_plant_rigid_body_closed_form();
    test_plant_mode_static_gain();
    test_plant_errors_leave_state();
    test_derived_coefficient_overflow();
    test_loop_rigid_body_feedforward();
    test_loop_step_process_batch_identical();
    test_loop_batch_mixed_counts_nonfinite();
    test_loop_batch_zero_sign();
    test_loop_errors_leave_state();
    test_loop_delay_and_quantisation();
    return check_summary();
}
