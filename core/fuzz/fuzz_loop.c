/* Fuzz target: the closed loop (sf_loop_init, sf_loop_step, sf_loop_process, sf_loop_reset,
 * sf_loop_batch), and through it the plant (sf_plant_*) and the cascade.
 *
 * Input: a mode byte; the loop's configuration: wild (any counts, any doubles for every
 * coefficient, quantization and force limit, any delay) or tame (1..32 blocks with |A| row sums
 * <= 1.01 and bounded b, c; stable controller sections; delay 0..63; quantization 0 or
 * 1e-12..1e-3 m; a finite force limit, or none); up to 256 samples of r, f and noise (tame:
 * bounded; or any doubles); the cut into blocks with the outputs wanted; 1..5 batch lanes,
 * each the first configuration, a variant of it (delay, quantization, force limit, block count) or
 * another configuration, and in wild mode possibly an invalid one.
 *
 * Invariants:
 *   - init: an error code exactly when the contract of loop.h is broken (one of the codes
 *     that apply), SF_OK otherwise -- a plant whose derived c A or c b overflows (finite
 *     coefficients, 1e300 * 1e300) is SF_E_NUMERIC; on error *loop byte for byte unchanged;
 *     null pointers give SF_E_ARG;
 *   - sf_loop_process over the blocks equals sf_loop_step sample by sample, bit for bit
 *     (every output asked for, and the state after), and writes only what was asked for;
 *     the open-loop error only while every block asked for it (a block without it leaves the
 *     open-loop plant behind, as loop.h says);
 *   - after sf_loop_reset the loop repeats a fresh one, bit for bit;
 *   - sf_loop_batch: each lane bit for bit sf_loop_process of that lane alone from rest,
 *     whatever the other lanes' block and section counts and whatever becomes infinite (a NaN
 *     may come out as another NaN: vector and scalar code may differ in a NaN's sign); an
 *     invalid lane: its error code and not one output written;
 *   - tame configuration with a force limit, tame inputs: every output finite. */
#include "snapff/loop.h"

#include "fuzz_util.h"

#define MAX_N 256
#define MAX_LANES 5

enum { F_ARG = 1, F_LIMITS = 2, F_NUMERIC = 4 };

static int bit_of(sf_status st)
{
    return st == SF_E_ARG ? F_ARG : st == SF_E_LIMITS ? F_LIMITS : st == SF_E_NUMERIC ? F_NUMERIC : 0;
}

static int block_finite(const sf_plant_block *b)
{
    return fz_finite(b->a11) && fz_finite(b->a12) && fz_finite(b->a21) && fz_finite(b->a22) &&
           fz_finite(b->b1) && fz_finite(b->b2) && fz_finite(b->c1) && fz_finite(b->c2);
}

/* The coefficients plant.h derives from finite blocks: each block's c A, and c b summed over
 * the blocks in order; all finite? */
static int derived_finite(const sf_plant_config *p)
{
    double cb = 0;
    size_t i;
    for (i = 0; i < p->n_blocks; ++i) {
        const sf_plant_block *b = &p->block[i];
        if (!fz_finite(b->c1 * b->a11 + b->c2 * b->a21) || !fz_finite(b->c1 * b->a12 + b->c2 * b->a22))
            return 0;
        cb = cb + (b->c1 * b->b1 + b->c2 * b->b2);
    }
    return fz_finite(cb);
}

/* The faults of a configuration under loop.h's contract (several may apply). */
static int faults(const sf_loop_config *c)
{
    int f = 0;
    size_t i;
    if (c->plant.n_blocks < 1 || c->plant.n_blocks > SF_PLANT_MAX_BLOCKS) f |= F_ARG;
    else {
        for (i = 0; i < c->plant.n_blocks; ++i)
            if (!block_finite(&c->plant.block[i])) f |= F_NUMERIC;
        if (f == 0 && !derived_finite(&c->plant)) f |= F_NUMERIC;
    }
    if (c->controller.n_sections < 1 || c->controller.n_sections > SF_SOS_MAX_SECTIONS) f |= F_ARG;
    else
        for (i = 0; i < c->controller.n_sections; ++i) {
            const sf_sos_section *s = &c->controller.section[i];
            if (!fz_finite(s->b0) || !fz_finite(s->b1) || !fz_finite(s->b2) || !fz_finite(s->a1) ||
                !fz_finite(s->a2))
                f |= F_NUMERIC;
        }
    if (c->delay > SF_LOOP_DELAY_LINE - 1u) f |= F_ARG;
    if (!(c->quantization >= 0) || !fz_finite(c->quantization)) f |= F_LIMITS;
    if (!(c->force_limit > 0)) f |= F_LIMITS;
    {   /* friction: each term finite >= 0, a Stribeck level with its velocity, on c = [1 0] blocks */
        const sf_friction *fr = &c->friction;
        const int any = fr->coulomb != 0 || fr->viscous != 0 || fr->stribeck != 0;
        if (!(fr->coulomb >= 0) || !fz_finite(fr->coulomb) || !(fr->viscous >= 0) || !fz_finite(fr->viscous) ||
            !(fr->stribeck >= 0) || !fz_finite(fr->stribeck) ||
            (fr->stribeck > 0 && !(fr->stribeck_velocity > 0 && fz_finite(fr->stribeck_velocity))))
            f |= F_LIMITS;
        else if (any && c->plant.n_blocks >= 1 && c->plant.n_blocks <= SF_PLANT_MAX_BLOCKS)
            for (i = 0; i < c->plant.n_blocks; ++i)
                if (!(c->plant.block[i].c1 == 1 && c->plant.block[i].c2 == 0)) f |= F_ARG;
    }
    return f;
}

static int status_fits(sf_status st, int f)
{
    return f == 0 ? st == SF_OK : (bit_of(st) & f) != 0;
}

static void wild_config(fz *z, sf_loop_config *c)
{
    size_t i;
    c->plant.n_blocks = fz_u8(z) & 1u ? (size_t)fz_u64(z) : fz_u8(z) % (SF_PLANT_MAX_BLOCKS + 2u);
    for (i = 0; i < SF_PLANT_MAX_BLOCKS && i < 12; ++i) {
        sf_plant_block *b = &c->plant.block[i];
        b->a11 = fz_any(z); b->a12 = fz_any(z); b->a21 = fz_any(z); b->a22 = fz_any(z);
        b->b1 = fz_any(z); b->b2 = fz_any(z); b->c1 = fz_any(z); b->c2 = fz_any(z);
    }
    c->controller.n_sections = fz_u8(z) & 1u ? (size_t)fz_u64(z) : fz_u8(z) % (SF_SOS_MAX_SECTIONS + 2u);
    for (i = 0; i < SF_SOS_MAX_SECTIONS; ++i) {
        sf_sos_section *s = &c->controller.section[i];
        s->b0 = fz_any(z); s->b1 = fz_any(z); s->b2 = fz_any(z); s->a1 = fz_any(z); s->a2 = fz_any(z);
    }
    c->delay = fz_u8(z) & 1u ? fz_u32(z) : fz_u8(z) % (SF_LOOP_DELAY_LINE + 1u);
    c->quantization = fz_any(z);
    c->force_limit = fz_any(z);
}

/* a row of A with |x| + |y| <= 1.01 */
static void tame_row(fz *z, double *x, double *y)
{
    const double s = 1.01 * fz_unit(z), w = fz_lin(z, -1.0, 1.0);
    *x = s * w;
    *y = s * (1 - fabs(w)) * ((fz_u8(z) & 1u) ? -1.0 : 1.0);
}

static void tame_config(fz *z, sf_loop_config *c)
{
    static const size_t counts[8] = {1, 3, 4, 5, 8, 9, 16, 32};
    size_t i;
    c->plant.n_blocks = counts[fz_u8(z) % 8u];
    for (i = 0; i < c->plant.n_blocks; ++i) {
        sf_plant_block *b = &c->plant.block[i];
        tame_row(z, &b->a11, &b->a12);
        tame_row(z, &b->a21, &b->a22);
        b->b1 = fz_lin(z, -1.0, 1.0) * fz_log(z, 1e-12, 1e3);
        b->b2 = fz_lin(z, -1.0, 1.0) * fz_log(z, 1e-12, 1e3);
        b->c1 = fz_lin(z, -10.0, 10.0);
        b->c2 = fz_u8(z) & 1u ? 0.0 : fz_lin(z, -10.0, 10.0);
    }
    c->controller.n_sections = 1u + fz_u8(z) % SF_SOS_MAX_SECTIONS;
    for (i = 0; i < c->controller.n_sections; ++i) {
        sf_sos_section *s = &c->controller.section[i];
        const double r = 0.999 * fz_unit(z), th = 3.14159265358979 * fz_unit(z);
        s->a1 = -2 * r * cos(th);
        s->a2 = r * r;
        s->b0 = fz_lin(z, -1e3, 1e3);
        s->b1 = fz_lin(z, -1e3, 1e3);
        s->b2 = fz_lin(z, -1e3, 1e3);
    }
    c->delay = fz_u8(z) % SF_LOOP_DELAY_LINE;
    c->quantization = fz_u8(z) & 1u ? 0.0 : fz_log(z, 1e-12, 1e-3);
    c->force_limit = fz_u8(z) % 4u == 0 ? (double)INFINITY : fz_log(z, 1e-3, 1e6);
    memset(&c->friction, 0, sizeof c->friction);
    if (fz_u8(z) % 4u == 0) {   /* a machine with friction: position/velocity blocks */
        for (i = 0; i < c->plant.n_blocks; ++i) {
            c->plant.block[i].c1 = 1.0;
            c->plant.block[i].c2 = 0.0;
        }
        c->friction.coulomb = fz_u8(z) & 1u ? 0.0 : fz_log(z, 1e-6, 1e3);
        c->friction.viscous = fz_u8(z) & 1u ? 0.0 : fz_log(z, 1e-6, 1e4);
        if (fz_u8(z) & 1u) {
            c->friction.stribeck = fz_log(z, 1e-6, 1e3);
            c->friction.stribeck_velocity = fz_log(z, 1e-9, 1e2);
        }
    }
}

static double tame_signal(fz *z, double top)
{
    const unsigned sel = fz_u8(z) % 4u;
    if (sel == 0) return 0.0;
    if (sel == 1) return fz_lin(z, -top, top);
    return fz_lin(z, -1.0, 1.0) * fz_log(z, 1e-12, top);
}

/* the five outputs of one sample, in the order of sf_loop_signals */
static void outs(const sf_loop_out *o, sf_real v[5])
{
    v[0] = o->error;
    v[1] = o->measured_error;
    v[2] = o->control;
    v[3] = o->output;
    v[4] = o->open_loop_error;
}

static sf_real *sig_at(const sf_loop_signals *s, int q)
{
    return q == 0 ? s->error : q == 1 ? s->measured_error : q == 2 ? s->control
         : q == 3 ? s->output : s->open_loop_error;
}

/* The loop without its open-loop plant (ox1, ox2, oy), for comparisons after a block that
 * left the open-loop plant behind. */
static int same_but_open_loop(const sf_loop *a, const sf_loop *b)
{
    return FZ_SAME_STATE(a->plant, b->plant) && FZ_SAME_STATE(a->controller, b->controller) &&
           FZ_SAME_STATE(a->line, b->line) && a->head == b->head && a->delay == b->delay &&
           FZ_SAME(a->quantization, b->quantization) && FZ_SAME(a->force_limit, b->force_limit);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static sf_loop_config cfg[MAX_LANES];
    static sf_loop a, b, before;
    static sf_real r[MAX_LANES * MAX_N], f[MAX_LANES * MAX_N], noise[MAX_LANES * MAX_N];
    static sf_real step_out[5][MAX_N], blk[5][MAX_N + 1];
    static sf_real bat[5][MAX_LANES * MAX_N + 1], one[5][MAX_LANES * MAX_N];
    fz z = {data, size};
    const unsigned mode = fz_u8(&z);
    const int wild = (mode & 1u) != 0, wild_in = (mode & 2u) != 0;
    const int noisy = (mode & 4u) != 0;
    sf_status st;
    size_t n, k, done, lanes, l;
    int fl, q, ol_ok = 1;

    memset(cfg, 0, sizeof cfg);
    if (wild) wild_config(&z, &cfg[0]);
    else tame_config(&z, &cfg[0]);
    fl = faults(&cfg[0]);

    memset(&before, 0xA5, sizeof before);
    memcpy(&a, &before, sizeof a);
    st = sf_loop_init(&a, &cfg[0]);
    FZ_CHECK(status_fits(st, fl), "init gave %d, faults %d (blocks %zu sections %zu delay %u "
             "quantization %g limit %g)", (int)st, fl, cfg[0].plant.n_blocks, cfg[0].controller.n_sections,
             cfg[0].delay, cfg[0].quantization, cfg[0].force_limit);
    FZ_CHECK(sf_loop_init(NULL, &cfg[0]) == SF_E_ARG, "null loop");
    if (st != SF_OK) {
        FZ_CHECK(FZ_SAME(a, before), "init error %d changed the loop", (int)st);
        return 0;
    }
    FZ_CHECK(sf_loop_init(&b, NULL) == SF_E_ARG, "null configuration");
    memcpy(&b, &a, sizeof b);

    n = fz_u16(&z) % (MAX_N + 1u);
    for (k = 0; k < MAX_LANES * MAX_N; ++k) r[k] = f[k] = noise[k] = -0.0;
    for (k = 0; k < n; ++k) {
        r[k] = wild_in ? fz_any(&z) : tame_signal(&z, 1e3);
        f[k] = wild_in ? fz_any(&z) : tame_signal(&z, 1e6);
        /* no noise: the step adds -0.0, the one value that leaves every y as it is (+0.0
         * would turn a measurement of -0.0 into +0.0, which the blocks given NULL do not) */
        noise[k] = noisy ? (wild_in ? fz_any(&z) : tame_signal(&z, 1e-3)) : -0.0;
    }

    /* a: step by step */
    for (k = 0; k < n; ++k) {
        sf_loop_out o;
        sf_real v[5];
        sf_loop_step(&a, r[k], f[k], noise[k], &o);
        outs(&o, v);
        for (q = 0; q < 5; ++q) step_out[q][k] = v[q];
        /* bounded force, bounded rows: finite outputs; not with friction, which feeds back the
         * second states (a velocity only for a physical plant, not for these random rows) */
        if (!wild && !wild_in && fz_finite(cfg[0].force_limit) && cfg[0].friction.coulomb == 0 &&
            cfg[0].friction.viscous == 0 && cfg[0].friction.stribeck == 0)
            FZ_CHECK(fz_finite(v[0]) && fz_finite(v[1]) && fz_finite(v[2]) && fz_finite(v[3]) &&
                         fz_finite(v[4]), "sample %zu: output not finite (e %g em %g u %g y %g eo %g)",
                     k, v[0], v[1], v[2], v[3], v[4]);
    }
    /* b: blocks, each with its mask of outputs; noise as an array (noisy) or NULL */
    for (done = 0; done < n;) {
        const unsigned m = fz_u8(&z);
        size_t len = 1u + fz_u8(&z) % 64u, j;
        sf_loop_signals s;
        if (len > n - done) len = n - done;
        for (q = 0; q < 5; ++q)
            for (j = 0; j <= len; ++j) blk[q][j] = (sf_real)NAN;
        s.error = m & 1u ? blk[0] : NULL;
        s.measured_error = m & 2u ? blk[1] : NULL;
        s.control = m & 4u ? blk[2] : NULL;
        s.output = m & 8u ? blk[3] : NULL;
        s.open_loop_error = m & 16u ? blk[4] : NULL;
        sf_loop_process(&b, r + done, f + done, noisy ? noise + done : NULL, &s, len);
        if (!(m & 16u)) ol_ok = 0;
        for (q = 0; q < 5; ++q) {
            const sf_real *d = sig_at(&s, q);
            for (j = 0; j < len; ++j) {
                if (d == NULL) FZ_CHECK(isnan(blk[q][j]), "output %d written though left out", q);
                else if (q < 4 || ol_ok)
                    FZ_CHECK(fz_same_real(blk[q][j], step_out[q][done + j]),
                             "sample %zu: output %d block %.17g != step %.17g", done + j, q,
                             blk[q][j], step_out[q][done + j]);
            }
            FZ_CHECK(isnan(blk[q][len]), "block wrote past its end");
        }
        done += len;
    }
    FZ_CHECK(ol_ok ? FZ_SAME_STATE(a, b) : same_but_open_loop(&a, &b), "state after blocks != after steps");

    /* reset: a fresh loop */
    sf_loop_reset(&b);
    FZ_CHECK(sf_loop_init(&a, &cfg[0]) == SF_OK && FZ_SAME(a, b), "reset != fresh init");

    /* batch: lanes of variants of the first configuration */
    lanes = 1u + fz_u8(&z) % MAX_LANES;
    fl = 0;
    for (l = 1; l < lanes; ++l) {
        const unsigned v = fz_u8(&z) % 8u;
        cfg[l] = cfg[0];
        if (v == 1) cfg[l].delay = fz_u8(&z) % SF_LOOP_DELAY_LINE;
        else if (v == 2) cfg[l].quantization = fz_u8(&z) & 1u ? 0.0 : fz_log(&z, 1e-12, 1e-3);
        else if (v == 3) cfg[l].force_limit = fz_u8(&z) & 1u ? (double)INFINITY : fz_log(&z, 1e-3, 1e6);
        else if (v == 4 && cfg[l].plant.n_blocks > 1) cfg[l].plant.n_blocks -= 1u + fz_u8(&z) % (cfg[l].plant.n_blocks - 1u);
        else if (v == 5 && cfg[l].controller.n_sections > 1) cfg[l].controller.n_sections -= 1u;
        else if (v == 6) tame_config(&z, &cfg[l]);
        else if (v == 7 && wild) wild_config(&z, &cfg[l]);
        fl |= faults(&cfg[l]);
    }
    for (l = 1; l < lanes; ++l)
        for (k = 0; k < n; ++k) {
            r[l * n + k] = r[(k * 7u + l) % n];
            f[l * n + k] = f[(k * 5u + l) % n] * (sf_real)(1 + (int)l);
            noise[l * n + k] = noise[(k * 3u + l) % n];
        }
    {
        sf_loop_signals s;
        const unsigned m = fz_u8(&z) | 1u; /* error at least */
        for (q = 0; q < 5; ++q)
            for (k = 0; k <= lanes * n; ++k) bat[q][k] = (sf_real)NAN;
        s.error = bat[0];
        s.measured_error = m & 2u ? bat[1] : NULL;
        s.control = m & 4u ? bat[2] : NULL;
        s.output = m & 8u ? bat[3] : NULL;
        s.open_loop_error = m & 16u ? bat[4] : NULL;
        st = sf_loop_batch(cfg, lanes, r, f, noisy ? noise : NULL, &s, n);
        FZ_CHECK(status_fits(st, fl), "batch gave %d, faults %d", (int)st, fl);
        if (st != SF_OK) {
            for (q = 0; q < 5; ++q)
                for (k = 0; k <= lanes * n; ++k)
                    FZ_CHECK(isnan(bat[q][k]), "batch error %d wrote output %d", (int)st, q);
            return 0;
        }
        for (q = 0; q < 5; ++q) FZ_CHECK(isnan(bat[q][lanes * n]), "batch wrote past its end");
        /* each lane alone */
        for (l = 0; l < lanes; ++l) {
            sf_loop_signals s1;
            s1.error = one[0] + l * n;
            s1.measured_error = s.measured_error ? one[1] + l * n : NULL;
            s1.control = s.control ? one[2] + l * n : NULL;
            s1.output = s.output ? one[3] + l * n : NULL;
            s1.open_loop_error = s.open_loop_error ? one[4] + l * n : NULL;
            FZ_CHECK(sf_loop_init(&a, &cfg[l]) == SF_OK, "lane %zu: init", l);
            sf_loop_process(&a, r + l * n, f + l * n, noisy ? noise + l * n : NULL, &s1, n);
        }
        for (l = 0; l < lanes; ++l) {
            for (q = 0; q < 5; ++q) {
                if (sig_at(&s, q) == NULL) {
                    for (k = 0; k < lanes * n; ++k) FZ_CHECK(isnan(bat[q][k]), "batch output %d left out was written", q);
                    continue;
                }
                for (k = 0; k < n; ++k)
                    FZ_CHECK(fz_same_real(bat[q][l * n + k], one[q][l * n + k]),
                             "lane %zu of %zu, sample %zu: batch output %d %.17g != alone %.17g", l,
                             lanes, k, q, bat[q][l * n + k], one[q][l * n + k]);
            }
        }
    }
    return 0;
}
