#include "snapff/feedforward.h"
#include "internal.h"

#define SF__FF_MASK ((unsigned)SF_FF_DELAY_LINE - 1u)

#if (SF_FF_DELAY_LINE & (SF_FF_DELAY_LINE - 1)) != 0
#error "SF_FF_DELAY_LINE must be a power of two"
#endif

sf_status sf_ff_init(sf_ff *ff, const sf_ff_config *cfg)
{
    if (ff == NULL || cfg == NULL) return SF_E_ARG;
    if (cfg->snap_source != SF_FF_DIFFERENCE && cfg->snap_source != SF_FF_EXACT) return SF_E_ARG;
    if (cfg->measurement_delay > SF_FF_DELAY_LINE - 2u) return SF_E_ARG;
    if (!(cfg->ts > 0) || !sf__finite(cfg->ts)) return SF_E_LIMITS;
    if (!(cfg->mass >= 0) || !sf__finite(cfg->mass)) return SF_E_LIMITS; /* also NaN */
    if (!(cfg->viscous >= 0) || !sf__finite(cfg->viscous)) return SF_E_LIMITS;
    if (!(cfg->coulomb >= 0) || !sf__finite(cfg->coulomb)) return SF_E_LIMITS;
    if (!sf__finite(cfg->snap_gain)) return SF_E_NUMERIC;
    ff->cfg = *cfg;
    ff->lag = (cfg->snap_source == SF_FF_DIFFERENCE ? 1u : 0u);
    ff->inv_ts2 = 1 / (cfg->ts * cfg->ts);
    sf_ff_reset(ff);
    return SF_OK;
}

void sf_ff_reset(sf_ff *ff)
{
    unsigned i;
    ff->a1 = ff->a2 = 0;
    ff->p = ff->v = 0;
    for (i = 0; i < SF_FF_DELAY_LINE; ++i) ff->line_p[i] = ff->line_v[i] = 0;
    ff->head = 0;
}

void sf_ff_step(sf_ff *ff, sf_real acc, sf_real snap, sf_ff_out *out)
{
    const sf_ff_config *c = &ff->cfg;
    sf_real a_used, s, v_used, f;
    const sf_real ts = c->ts;
    /* block I: the reference at this sample, then integrate a[k] held over the sample */
    ff->line_p[ff->head] = ff->p;
    ff->line_v[ff->head] = ff->v;
    ff->p = ff->p + ts * ff->v + (ts * ts / 2) * acc;
    ff->v = ff->v + ts * acc;
    if (c->snap_source == SF_FF_DIFFERENCE) {
        s = ((acc - ff->a1) - (ff->a1 - ff->a2)) * ff->inv_ts2;
        a_used = ff->a1; /* delayed one sample to match the differences */
    } else {
        s = snap;
        a_used = acc;
    }
    v_used = ff->line_v[(ff->head - ff->lag) & SF__FF_MASK];
    f = c->mass * a_used + c->snap_gain * s;
    if (c->viscous != 0) f = f + c->viscous * v_used;
    if (c->coulomb != 0 && v_used != 0) f = f + (v_used > 0 ? c->coulomb : -c->coulomb);
    out->force = f;
    out->velocity = v_used;
    out->position = ff->line_p[(ff->head - ff->lag - c->measurement_delay) & SF__FF_MASK];
    ff->a2 = ff->a1;
    ff->a1 = acc;
    ff->head = (ff->head + 1u) & SF__FF_MASK;
}

void sf_ff_process(sf_ff *ff, const sf_real *acc, const sf_real *snap, sf_real *force,
                   sf_real *position, sf_real *velocity, size_t n)
{
    size_t k;
    sf_ff_out o;
    for (k = 0; k < n; ++k) {
        sf_ff_step(ff, acc[k], snap != NULL ? snap[k] : 0, &o);
        if (force) force[k] = o.force;
        if (position) position[k] = o.position;
        if (velocity) velocity[k] = o.velocity;
    }
}
