/* Fuzz target: the section cascade (sf_sos_init, sf_sos_step, sf_sos_process, sf_sos_reset).
 *
 * Input: a mode byte; the section count (any size_t in wild mode, else 1..SF_SOS_MAX_SECTIONS)
 * and coefficients: wild (any doubles), or stable (poles r e^{+-i theta} with r < 0.999 and
 * numerators within +-1e3); then up to 512 input samples (stable: within +-1e6; or any
 * doubles), cut into blocks, some filtered in place.
 *
 * Invariants:
 *   - init: SF_OK exactly when the contract of filter.h holds; on error *sos is byte for byte
 *     unchanged; null pointers give SF_E_ARG;
 *   - sf_sos_process (out of place and in place, x == y) equals sf_sos_step sample by sample,
 *     bit for bit, and leaves the same state;
 *   - after sf_sos_reset the cascade repeats what a fresh one does, bit for bit;
 *   - stable sections and bounded inputs: every output is finite. */
#include "snapff/filter.h"

#include "fuzz_util.h"

#define MAX_N 512

static int contract_status(const sf_sos_config *c)
{
    size_t i;
    if (c->n_sections < 1 || c->n_sections > SF_SOS_MAX_SECTIONS) return SF_E_ARG;
    for (i = 0; i < c->n_sections; ++i) {
        const sf_sos_section *s = &c->section[i];
        if (!fz_finite(s->b0) || !fz_finite(s->b1) || !fz_finite(s->b2) || !fz_finite(s->a1) ||
            !fz_finite(s->a2))
            return SF_E_NUMERIC;
    }
    return SF_OK;
}

/* A stable section: poles r e^{+-i theta} (or two real poles), numerator within +-1e3. */
static void stable_section(fz *z, sf_sos_section *s)
{
    if (fz_u8(z) & 1u) {
        const double r = 0.999 * fz_unit(z), th = 3.14159265358979 * fz_unit(z);
        s->a1 = -2 * r * cos(th);
        s->a2 = r * r;
    } else {
        const double p1 = fz_lin(z, -0.999, 0.999), p2 = fz_lin(z, -0.999, 0.999);
        s->a1 = -(p1 + p2);
        s->a2 = p1 * p2;
    }
    s->b0 = fz_lin(z, -1e3, 1e3);
    s->b1 = fz_lin(z, -1e3, 1e3);
    s->b2 = fz_lin(z, -1e3, 1e3);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static sf_real x[MAX_N], y_step[MAX_N], y_blk[MAX_N + 1];
    fz z = {data, size};
    const unsigned mode = fz_u8(&z);
    const int wild = (mode & 1u) != 0, wild_in = (mode & 2u) != 0;
    sf_sos_config cfg;
    sf_sos a, b, before;
    sf_status st;
    size_t i, n, k, done;

    memset(&cfg, 0, sizeof cfg);
    cfg.n_sections = wild ? (fz_u8(&z) & 1u ? (size_t)fz_u64(&z) : fz_u8(&z) % (SF_SOS_MAX_SECTIONS + 2u))
                          : 1u + fz_u8(&z) % SF_SOS_MAX_SECTIONS;
    for (i = 0; i < SF_SOS_MAX_SECTIONS; ++i) {
        sf_sos_section *s = &cfg.section[i];
        if (wild) {
            s->b0 = fz_any(&z);
            s->b1 = fz_any(&z);
            s->b2 = fz_any(&z);
            s->a1 = fz_any(&z);
            s->a2 = fz_any(&z);
        } else {
            stable_section(&z, s);
        }
    }
    memset(&before, 0xA5, sizeof before);
    memcpy(&a, &before, sizeof a);
    st = sf_sos_init(&a, &cfg);
    FZ_CHECK(st == contract_status(&cfg), "init gave %d, the contract %d (%zu sections)", (int)st,
             contract_status(&cfg), cfg.n_sections);
    FZ_CHECK(sf_sos_init(NULL, &cfg) == SF_E_ARG, "null cascade");
    if (st != SF_OK) {
        FZ_CHECK(FZ_SAME(a, before), "init error %d changed the cascade", (int)st);
        return 0;
    }
    FZ_CHECK(sf_sos_init(&b, NULL) == SF_E_ARG, "null configuration");
    FZ_CHECK(a.cfg.n_sections == cfg.n_sections &&
                 memcmp(a.cfg.section, cfg.section, cfg.n_sections * sizeof cfg.section[0]) == 0,
             "coefficients not copied");
    memcpy(&b, &a, sizeof b);

    n = fz_u16(&z) % (MAX_N + 1u);
    for (k = 0; k < n; ++k) x[k] = wild_in ? fz_any(&z) : fz_lin(&z, -1e6, 1e6);

    for (k = 0; k < n; ++k) {
        y_step[k] = sf_sos_step(&a, x[k]);
        if (!wild && !wild_in)
            FZ_CHECK(fz_finite(y_step[k]), "sample %zu: output %g of a stable cascade", k, y_step[k]);
    }
    for (done = 0; done < n;) {
        const unsigned m = fz_u8(&z);
        size_t len = 1u + fz_u8(&z) % 64u, j;
        if (len > n - done) len = n - done;
        if (m & 1u) { /* in place */
            for (j = 0; j < len; ++j) y_blk[j] = x[done + j];
            sf_sos_process(&b, y_blk, y_blk, len);
        } else {
            for (j = 0; j <= len; ++j) y_blk[j] = (sf_real)NAN;
            sf_sos_process(&b, x + done, y_blk, len);
            FZ_CHECK(isnan(y_blk[len]), "block wrote past its end");
        }
        for (j = 0; j < len; ++j)
            FZ_CHECK(fz_same_real(y_blk[j], y_step[done + j]), "sample %zu: block != step", done + j);
        done += len;
    }
    FZ_CHECK(FZ_SAME_STATE(a, b), "state after the blocks != state after the steps");

    sf_sos_reset(&b);
    FZ_CHECK(sf_sos_init(&a, &cfg) == SF_OK && FZ_SAME(a, b), "reset != fresh init");
    for (k = 0; k < n && k < 64; ++k) {
        const sf_real y = sf_sos_step(&b, x[k]);
        FZ_CHECK(fz_same_real(y, y_step[k]), "sample %zu after reset differs", k);
    }
    return 0;
}
