#include "snapff/feedforward.h"
#include "internal.h"

/* the filter's delay line holds SF_MAX_DELAY (status.h): a C99 compile-time check */
typedef char sf__ff_holds_max_delay[SF_FF_DELAY_LINE - 2 >= SF_MAX_DELAY ? 1 : -1];

#define SF__FF_MASK ((unsigned)SF_FF_DELAY_LINE - 1u)

#if (SF_FF_DELAY_LINE & (SF_FF_DELAY_LINE - 1)) != 0
#error "SF_FF_DELAY_LINE must be a power of two"
#endif

/* Powers of two in the core's precision (exact in float too). Block I's quantum is
 * q = 2^-70 m/s^2: V counts q ts [m/s], P counts q ts^2 / 2 [m]. */
#define SF__TWO7 ((sf_real)128.0)
#define SF__TWO31 ((sf_real)2147483648.0)
#define SF__TWO32 ((sf_real)4294967296.0)
#define SF__TWO63 ((sf_real)9223372036854775808.0)
#define SF__TWO64 ((sf_real)18446744073709551616.0)
#define SF__TWO70 ((sf_real)1180591620717411303424.0)
#define SF__TWO71 ((sf_real)2361183241434822606848.0)

/* The checks of sf_ff_init's contract, in its order. */
static sf_status sf__ff_check(const sf_ff_config *cfg)
{
    if (cfg->snap_source != SF_FF_DIFFERENCE && cfg->snap_source != SF_FF_EXACT) return SF_E_ARG;
    if (cfg->measurement_delay > SF_FF_DELAY_LINE - 2u) return SF_E_ARG;
    /* also NaN; the range keeps every constant below finite and normal */
    if (!(cfg->ts >= (sf_real)SF_FF_TS_MIN && cfg->ts <= (sf_real)SF_FF_TS_MAX)) return SF_E_LIMITS;
    if (!(cfg->mass >= 0) || !sf__finite(cfg->mass)) return SF_E_LIMITS; /* also NaN */
    if (!(cfg->coulomb_velocity >= 0) || !sf__finite(cfg->coulomb_velocity)) return SF_E_LIMITS;
    if (cfg->coulomb_velocity > 0 && !sf__finite(1 / cfg->coulomb_velocity)) return SF_E_LIMITS;
    if (!sf__finite(cfg->snap_gain) || !sf__finite(cfg->viscous) || !sf__finite(cfg->coulomb) ||
        !sf__finite(cfg->jerk_gain) || !sf__finite(cfg->offset))
        return SF_E_NUMERIC;
    return SF_OK;
}

sf_status sf_ff_set_gains(sf_ff *ff, const sf_ff_config *cfg)
{
    sf_status st;
    if (ff == NULL || cfg == NULL) return SF_E_ARG;
    st = sf__ff_check(cfg);
    if (st != SF_OK) return st;
    if (cfg->ts != ff->cfg.ts || cfg->snap_source != ff->cfg.snap_source ||
        cfg->measurement_delay != ff->cfg.measurement_delay)
        return SF_E_ARG;
    ff->cfg = *cfg;
    ff->inv_cv = cfg->coulomb_velocity > 0 ? 1 / cfg->coulomb_velocity : 0;
    return SF_OK;
}

sf_status sf_ff_init(sf_ff *ff, const sf_ff_config *cfg)
{
    sf_real ts2, inv_ts2, p_unit, v_unit;
    sf_status st;
    int i;
    if (ff == NULL || cfg == NULL) return SF_E_ARG;
    st = sf__ff_check(cfg);
    if (st != SF_OK) return st;
    ts2 = cfg->ts * cfg->ts;
    inv_ts2 = 1 / ts2;
    p_unit = ts2 / SF__TWO71;
    v_unit = cfg->ts / SF__TWO70;
    /* derived from ts: refused (not silently inf or 0) should the range ever allow it */
    if (!isnormal(ts2) || !isnormal(inv_ts2) || !isnormal(p_unit) || !isnormal(v_unit) ||
        !isnormal(p_unit * SF__TWO64 * SF__TWO64))
        return SF_E_LIMITS;
    ff->cfg = *cfg;
    ff->lag = (cfg->snap_source == SF_FF_DIFFERENCE ? 1u : 0u);
    ff->inv_ts2 = inv_ts2;
    ff->inv_2ts = 1 / (2 * cfg->ts);
    ff->inv_cv = cfg->coulomb_velocity > 0 ? 1 / cfg->coulomb_velocity : 0;
    for (i = 0; i < 5; ++i) {
        ff->p_unit[i] = p_unit;
        p_unit *= SF__TWO32;
    }
    ff->v_unit[0] = v_unit;
    ff->v_unit[1] = v_unit * SF__TWO32;
    ff->v_unit[2] = v_unit * SF__TWO64;
    sf_ff_reset(ff);
    return SF_OK;
}

void sf_ff_reset(sf_ff *ff)
{
    unsigned i;
    ff->a1 = ff->a2 = 0;
    ff->v[0] = ff->v[1] = 0;
    ff->p[0] = ff->p[1] = ff->p[2] = 0;
    ff->poison = 0;
    for (i = 0; i < SF_FF_DELAY_LINE; ++i) ff->line_p[i] = ff->line_v[i] = 0;
    ff->head = 0;
}

/* Block I's integers: V (128 bits) and P (192 bits), two's complement in 64-bit words, least
 * significant first; plain C99 (uint64_t and carries). */

/* hi 2^64 + lo, times unit[0], as sf_real; hi < 2^63, unit[i] = unit[0] 2^(32 i). Each
 * conversion is exact in double (the halves of lo have 32 bits; hi is converted once, the
 * relative rounding of a double), and the terms are positive: a few ulp in all. (The low
 * half of lo is a uint32; its high half too: a 32-bit conversion, the same value.) */
static sf_real sf__ff_pair(uint64_t hi, uint64_t lo, const sf_real *unit)
{
    return sf__from_u64(hi) * unit[2] +
           ((sf_real)(uint32_t)(lo >> 32) * unit[1] + (sf_real)(uint32_t)lo * unit[0]);
}

/* Block I's velocity [m/s] = V q ts, from magnitude and sign (so that no two words cancel);
 * within the range the magnitude's top word is below 2^63. */
static sf_real sf__ff_velocity(const sf_ff *ff)
{
    const uint64_t neg = ff->v[1] >> 63, mask = (uint64_t)0 - neg;
    const uint64_t m0 = (ff->v[0] ^ mask) + neg;
    const uint64_t m1 = (ff->v[1] ^ mask) + (m0 < neg);
    const sf_real r = sf__ff_pair(m1, m0, ff->v_unit);
    return neg ? -r : r;
}

/* Block I's position [m] = P q ts^2 / 2, likewise, from the two words that hold its top bits:
 * the low two below 2^127 (|p| < 2^56 ts^2: 7.2e4 m at ts = 1e-6), else the high two (the
 * lowest word is then below 2^-63 of the value). */
static sf_real sf__ff_position(const sf_ff *ff)
{
    const uint64_t neg = ff->p[2] >> 63, mask = (uint64_t)0 - neg;
    const uint64_t m0 = (ff->p[0] ^ mask) + neg;
    const uint64_t c0 = m0 < neg;
    const uint64_t m1 = (ff->p[1] ^ mask) + c0;
    const uint64_t m2 = (ff->p[2] ^ mask) + (m1 < c0);
    const sf_real r = (m2 | (m1 >> 63)) == 0 ? sf__ff_pair(m1, m0, ff->p_unit)
                                             : sf__ff_pair(m2, m1, ff->p_unit + 2);
    return neg ? -r : r;
}

/* Block I over one sample, in integers: A = a / q (truncated towards zero, so A(-a) = -A(a)),
 * then P += V[k] + V[k+1] and V += A, modulo 2^192 and 2^128 (exact within the range). */
static void sf__ff_integrate(sf_ff *ff, sf_real acc)
{
    const uint64_t neg = acc < 0 ? 1u : 0u, mask = (uint64_t)0 - neg;
    sf_real m = acc < 0 ? -acc : acc;
    uint64_t h, l, a0, a1, v0, v1, w0, w1, w2, c;
    if (!(m < (sf_real)SF_FF_ACC_MAX)) { /* NaN, infinite or too large: poisoned until reset */
        ff->poison = (sf_real)NAN;
        m = 0;
    }
    /* |A| = m 2^70 = h 2^63 + l with h = floor(m 2^7) < 2^62 and l = (m 2^7 - h) 2^63 < 2^63
     * (m 2^7 is exact, and so is its fraction) */
    m = m * SF__TWO7;
    if (SF__NARROW && m < SF__TWO31) {
        /* the same h and l in 32-bit conversions (internal.h): x = the fraction 2^31 is exact,
         * and so is x - floor(x) (x >= 1: Sterbenz), so l = floor(x) 2^32 + floor((x -
         * floor(x)) 2^32) */
        const uint32_t h32 = (uint32_t)m;
        const sf_real x = (m - (sf_real)h32) * SF__TWO31;
        const uint32_t hi = (uint32_t)x;
        h = h32;
        l = ((uint64_t)hi << 32) | (uint32_t)((x - (sf_real)hi) * SF__TWO32);
    } else {
        h = (uint64_t)(int64_t)m;
        l = (uint64_t)(int64_t)((m - (sf_real)(int64_t)h) * SF__TWO63);
    }
    /* A in two's complement */
    a0 = (((h << 63) | l) ^ mask) + neg;
    a1 = ((h >> 1) ^ mask) + (a0 < neg);
    /* V[k+1] = V[k] + A */
    v0 = ff->v[0] + a0;
    v1 = ff->v[1] + a1 + (v0 < a0);
    /* W = V[k] + V[k+1] in 192 bits: the top word is the two sign extensions plus the carry */
    w0 = ff->v[0] + v0;
    c = w0 < v0;
    w1 = ff->v[1] + v1;
    w2 = ((uint64_t)0 - (ff->v[1] >> 63)) + ((uint64_t)0 - (v1 >> 63)) + (w1 < v1);
    w1 += c;
    w2 += w1 < c;
    /* P += W */
    ff->p[0] += w0;
    c = ff->p[0] < w0;
    ff->p[1] += w1;
    w2 += ff->p[1] < w1;
    ff->p[1] += c;
    w2 += ff->p[1] < c;
    ff->p[2] += w2;
    ff->v[0] = v0;
    ff->v[1] = v1;
}

/* sgn(v), or its saturation at the smoothing velocity */
static sf_real sf__ff_sign(const sf_ff *ff, sf_real v)
{
    sf_real x;
    if (ff->inv_cv == 0) return v > 0 ? (sf_real)1 : (v < 0 ? (sf_real)-1 : (sf_real)0);
    x = v * ff->inv_cv;
    return x > 1 ? (sf_real)1 : (x < -1 ? (sf_real)-1 : x);
}

void sf_ff_step_jerk(sf_ff *ff, sf_real acc, sf_real jerk, sf_real snap, sf_ff_out *out)
{
    const sf_ff_config *c = &ff->cfg;
    sf_real a_used, s, j, v_used, f;
    /* block I: the reference at this sample, then integrate a[k] held over the sample */
    ff->line_p[ff->head] = sf__ff_position(ff) + ff->poison;
    ff->line_v[ff->head] = sf__ff_velocity(ff) + ff->poison;
    sf__ff_integrate(ff, acc);
    if (c->snap_source == SF_FF_DIFFERENCE) {
        s = ((acc - ff->a1) - (ff->a1 - ff->a2)) * ff->inv_ts2;
        j = (acc - ff->a2) * ff->inv_2ts;
        a_used = ff->a1; /* delayed one sample to match the differences */
    } else {
        s = snap;
        j = jerk;
        a_used = acc;
    }
    v_used = ff->line_v[(ff->head - ff->lag) & SF__FF_MASK];
    f = c->mass * a_used + c->snap_gain * s;
    if (c->viscous != 0) f = f + c->viscous * v_used;
    if (c->coulomb != 0 && v_used != 0) f = f + c->coulomb * sf__ff_sign(ff, v_used);
    if (c->jerk_gain != 0) f = f + c->jerk_gain * j;
    if (c->offset != 0) f = f + c->offset;
    out->force = f;
    out->velocity = v_used;
    out->position = ff->line_p[(ff->head - ff->lag - c->measurement_delay) & SF__FF_MASK];
    ff->a2 = ff->a1;
    ff->a1 = acc;
    ff->head = (ff->head + 1u) & SF__FF_MASK;
}

void sf_ff_step(sf_ff *ff, sf_real acc, sf_real snap, sf_ff_out *out)
{
    sf_ff_step_jerk(ff, acc, (sf_real)NAN, snap, out);
}

void sf_ff_process_jerk(sf_ff *ff, const sf_real *acc, const sf_real *jerk, const sf_real *snap,
                        sf_real *force, sf_real *position, sf_real *velocity, size_t n)
{
    size_t k;
    sf_ff_out o;
    for (k = 0; k < n; ++k) {
        sf_ff_step_jerk(ff, acc[k], jerk != NULL ? jerk[k] : (sf_real)NAN, snap != NULL ? snap[k] : 0, &o);
        if (force) force[k] = o.force;
        if (position) position[k] = o.position;
        if (velocity) velocity[k] = o.velocity;
    }
}

void sf_ff_process(sf_ff *ff, const sf_real *acc, const sf_real *snap, sf_real *force,
                   sf_real *position, sf_real *velocity, size_t n)
{
    sf_ff_process_jerk(ff, acc, NULL, snap, force, position, velocity, n);
}
