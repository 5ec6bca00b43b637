/* Fuzz target: the Fig. 8 feedforward filter (sf_ff_init, sf_ff_step_jerk, sf_ff_process_jerk,
 * sf_ff_reset), every term (velocity, Coulomb with and without smoothing, jerk, offset).
 *
 * Input: a mode byte; the configuration (mode bit 0 set: every field from any double and any
 * raw snap source and delay, so that init must refuse most of them; else a tame one: bounded
 * gains, ts in [1e-6, 1] s, a valid source and delay); then up to 512 samples of acceleration
 * jerk and snap (tame: |acc| <= 1e6 m/s^2, |jerk| <= 1e9 m/s^3, |snap| <= 1e12 m/s^4; mode bit 1 set: any doubles), cut
 * into blocks of fuzzer-chosen lengths with a mask of the outputs wanted.
 *
 * Invariants:
 *   - init: SF_OK exactly when the configuration meets the contract of feedforward.h, and
 *     then the configuration is copied; any error leaves *ff byte for byte unchanged; null
 *     pointers give SF_E_ARG;
 *   - sf_ff_process_jerk over the blocks equals sf_ff_step_jerk sample by sample, bit for bit (outputs
 *     and the state after), and writes only the outputs asked for;
 *   - after sf_ff_reset the filter repeats, bit for bit, what a freshly initialised one does;
 *   - tame configuration and tame inputs: every output is finite. */
#include "snapff/feedforward.h"

#include "fuzz_util.h"

#define MAX_N 512

static int contract_status(const sf_ff_config *c)
{
    if (c->snap_source != SF_FF_DIFFERENCE && c->snap_source != SF_FF_EXACT) return SF_E_ARG;
    if (c->measurement_delay > SF_FF_DELAY_LINE - 2u) return SF_E_ARG;
    if (!(c->ts >= (sf_real)SF_FF_TS_MIN && c->ts <= (sf_real)SF_FF_TS_MAX)) return SF_E_LIMITS;
    if (!(c->mass >= 0) || !fz_finite(c->mass)) return SF_E_LIMITS;
    if (!(c->coulomb_velocity >= 0) || !fz_finite(c->coulomb_velocity)) return SF_E_LIMITS;
    if (c->coulomb_velocity > 0 && !fz_finite(1 / c->coulomb_velocity)) return SF_E_LIMITS;
    if (!fz_finite(c->snap_gain) || !fz_finite(c->viscous) || !fz_finite(c->coulomb) ||
        !fz_finite(c->jerk_gain) || !fz_finite(c->offset))
        return SF_E_NUMERIC;
    return SF_OK;
}

static void wild_config(fz *z, sf_ff_config *c)
{
    c->mass = fz_any(z);
    c->snap_gain = fz_any(z);
    c->ts = fz_any(z);
    c->snap_source = (sf_ff_snap_source)(fz_u8(z) & 1u ? fz_u8(z) % 2u : fz_u32(z) % 8u);
    c->measurement_delay = fz_u8(z) & 1u ? fz_u8(z) % SF_FF_DELAY_LINE : fz_u32(z);
    c->viscous = fz_any(z);
    c->coulomb = fz_any(z);
    c->jerk_gain = fz_any(z);
    c->offset = fz_any(z);
    c->coulomb_velocity = fz_any(z);
}

static void tame_config(fz *z, sf_ff_config *c)
{
    c->mass = fz_u8(z) == 0 ? 0.0 : fz_log(z, 1e-3, 1e6);
    c->snap_gain = fz_lin(z, -1.0, 1.0) * fz_log(z, 1e-12, 1e6);
    c->ts = fz_log(z, 1e-6, 1.0);
    c->snap_source = (sf_ff_snap_source)(fz_u8(z) % 2u);
    c->measurement_delay = fz_u8(z) % (SF_FF_DELAY_LINE - 1u);
    c->viscous = fz_u8(z) & 1u ? 0.0 : fz_lin(z, -1.0, 1.0) * fz_log(z, 1e-3, 1e6);
    c->coulomb = fz_u8(z) & 1u ? 0.0 : fz_lin(z, -1.0, 1.0) * fz_log(z, 1e-3, 1e6);
    c->jerk_gain = fz_u8(z) & 1u ? 0.0 : fz_lin(z, -1.0, 1.0) * fz_log(z, 1e-9, 1e3);
    c->offset = fz_u8(z) & 1u ? 0.0 : fz_lin(z, -1e6, 1e6);
    c->coulomb_velocity = fz_u8(z) & 1u ? 0.0 : fz_log(z, 1e-9, 1e3);
}

static double tame_signal(fz *z, double top)
{
    const unsigned sel = fz_u8(z) % 4u;
    if (sel == 0) return 0.0;
    if (sel == 1) return fz_lin(z, -top, top);
    return fz_lin(z, -1.0, 1.0) * fz_log(z, 1e-12, top);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static sf_real acc[MAX_N], jerk[MAX_N], snap[MAX_N];
    static sf_real f_step[MAX_N], p_step[MAX_N], v_step[MAX_N];
    static sf_real f_blk[MAX_N + 1], p_blk[MAX_N + 1], v_blk[MAX_N + 1];
    fz z = {data, size};
    const unsigned mode = fz_u8(&z);
    const int wild_cfg = (mode & 1u) != 0, wild_in = (mode & 2u) != 0;
    sf_ff_config cfg;
    sf_ff a, b, before;
    sf_status st;
    size_t n, k, done;
    int tame;

    memset(&cfg, 0, sizeof cfg);
    if (wild_cfg) wild_config(&z, &cfg);
    else tame_config(&z, &cfg);

    memset(&before, 0xA5, sizeof before);
    memcpy(&a, &before, sizeof a);
    st = sf_ff_init(&a, &cfg);
    FZ_CHECK(st == contract_status(&cfg), "init gave %d, the contract %d (ts %g mass %g gain %g "
             "src %d delay %u visc %g coul %g)", (int)st, contract_status(&cfg), cfg.ts, cfg.mass,
             cfg.snap_gain, (int)cfg.snap_source, cfg.measurement_delay, cfg.viscous, cfg.coulomb);
    FZ_CHECK(sf_ff_init(NULL, &cfg) == SF_E_ARG, "null filter");
    if (st != SF_OK) {
        FZ_CHECK(FZ_SAME(a, before), "init error %d changed the filter", (int)st);
        return 0;
    }
    FZ_CHECK(sf_ff_init(&a, NULL) == SF_E_ARG, "null configuration");
    FZ_CHECK(a.cfg.mass == cfg.mass && a.cfg.snap_gain == cfg.snap_gain && a.cfg.ts == cfg.ts &&
                 a.cfg.snap_source == cfg.snap_source &&
                 a.cfg.measurement_delay == cfg.measurement_delay &&
                 a.cfg.viscous == cfg.viscous && a.cfg.coulomb == cfg.coulomb &&
                 a.cfg.jerk_gain == cfg.jerk_gain && a.cfg.offset == cfg.offset &&
                 a.cfg.coulomb_velocity == cfg.coulomb_velocity,
             "configuration not copied");
    memcpy(&b, &a, sizeof b);

    n = fz_u16(&z) % (MAX_N + 1u);
    for (k = 0; k < n; ++k) {
        acc[k] = wild_in ? fz_any(&z) : tame_signal(&z, 1e6);
        jerk[k] = wild_in ? fz_any(&z) : tame_signal(&z, 1e9);
        snap[k] = wild_in ? fz_any(&z) : tame_signal(&z, 1e12);
    }
    tame = !wild_cfg && !wild_in;

    /* a: step by step */
    for (k = 0; k < n; ++k) {
        sf_ff_out o;
        sf_ff_step_jerk(&a, acc[k], jerk[k], snap[k], &o);
        f_step[k] = o.force;
        p_step[k] = o.position;
        v_step[k] = o.velocity;
        if (tame)
            FZ_CHECK(fz_finite(o.force) && fz_finite(o.position) && fz_finite(o.velocity),
                     "sample %zu: force %g position %g velocity %g (ts %g mass %g gain %g)", k,
                     o.force, o.position, o.velocity, cfg.ts, cfg.mass, cfg.snap_gain);
    }
    /* b: in blocks, some outputs left out, snap NULL allowed where it is ignored or zero, jerk
     * NULL where it is ignored (the difference source) */
    for (done = 0; done < n;) {
        const unsigned m = fz_u8(&z);
        size_t len = 1u + fz_u8(&z) % 64u, j;
        int zero_snap = 1;
        if (len > n - done) len = n - done;
        for (j = 0; j < len; ++j) zero_snap &= snap[done + j] == 0 && !signbit(snap[done + j]);
        for (j = 0; j <= len; ++j) f_blk[j] = p_blk[j] = v_blk[j] = (sf_real)NAN;
        sf_ff_process_jerk(&b, acc + done, (m & 16u) && cfg.snap_source == SF_FF_DIFFERENCE ? NULL : jerk + done,
                      (m & 8u) && (zero_snap || cfg.snap_source == SF_FF_DIFFERENCE)
                                          ? NULL : snap + done,
                      m & 1u ? f_blk : NULL, m & 2u ? p_blk : NULL, m & 4u ? v_blk : NULL, len);
        for (j = 0; j < len; ++j) {
            if (m & 1u) FZ_CHECK(fz_same_real(f_blk[j], f_step[done + j]), "sample %zu: force block != step", done + j);
            else FZ_CHECK(isnan(f_blk[j]), "force written though left out");
            if (m & 2u) FZ_CHECK(fz_same_real(p_blk[j], p_step[done + j]), "sample %zu: position block != step", done + j);
            else FZ_CHECK(isnan(p_blk[j]), "position written though left out");
            if (m & 4u) FZ_CHECK(fz_same_real(v_blk[j], v_step[done + j]), "sample %zu: velocity block != step", done + j);
            else FZ_CHECK(isnan(v_blk[j]), "velocity written though left out");
        }
        FZ_CHECK(isnan(f_blk[len]) && isnan(p_blk[len]) && isnan(v_blk[len]), "block wrote past its end");
        done += len;
    }
    FZ_CHECK(FZ_SAME_STATE(a, b), "state after the blocks != state after the steps");

    /* reset: the same as a fresh filter */
    sf_ff_reset(&b);
    FZ_CHECK(sf_ff_init(&a, &cfg) == SF_OK, "init again");
    FZ_CHECK(FZ_SAME(a, b), "reset != fresh init");
    for (k = 0; k < n && k < 64; ++k) {
        sf_ff_out o;
        sf_ff_step_jerk(&b, acc[k], jerk[k], snap[k], &o);
        FZ_CHECK(fz_same_real(o.force, f_step[k]) && fz_same_real(o.position, p_step[k]) &&
                     fz_same_real(o.velocity, v_step[k]), "sample %zu after reset differs", k);
    }
    return 0;
}
