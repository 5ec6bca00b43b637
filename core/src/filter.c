#include "snapff/filter.h"
#include "internal.h"
#include "sos_kernel.h"

sf_status sf_sos_init(sf_sos *sos, const sf_sos_config *cfg)
{
    size_t i;
    if (sos == NULL || cfg == NULL) return SF_E_ARG;
    if (cfg->n_sections < 1 || cfg->n_sections > SF_SOS_MAX_SECTIONS) return SF_E_ARG;
    for (i = 0; i < cfg->n_sections; ++i) {
        const sf_sos_section *s = &cfg->section[i];
        if (!sf__finite(s->b0) || !sf__finite(s->b1) || !sf__finite(s->b2) ||
            !sf__finite(s->a1) || !sf__finite(s->a2))
            return SF_E_NUMERIC;
    }
    sos->cfg = *cfg;
    sf_sos_reset(sos);
    return SF_OK;
}

void sf_sos_reset(sf_sos *sos)
{
    size_t i;
    for (i = 0; i < SF_SOS_MAX_SECTIONS; ++i) {
        sos->z1[i] = 0;
        sos->z2[i] = 0;
    }
}

sf_real sf_sos_step(sf_sos *sos, sf_real x)
{
    size_t i;
    sf_real v = x;
    for (i = 0; i < sos->cfg.n_sections; ++i) {
        const sf_sos_section *s = &sos->cfg.section[i];
        SF__SOS_SECTION(sf_real, v, sos->z1[i], sos->z2[i], s->b0, s->b1, s->b2, s->a1, s->a2);
    }
    return v;
}

void sf_sos_process(sf_sos *sos, const sf_real *x, sf_real *y, size_t n)
{
    size_t k;
    for (k = 0; k < n; ++k) y[k] = sf_sos_step(sos, x[k]);
}
