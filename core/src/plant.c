#include "snapff/plant.h"
#include "internal.h"
#include "plant_kernel.h"

sf_status sf_plant_init(sf_plant *plant, const sf_plant_config *cfg)
{
    size_t i, np;
    sf_real cb = 0;
    if (plant == NULL || cfg == NULL) return SF_E_ARG;
    if (cfg->n_blocks < 1 || cfg->n_blocks > SF_PLANT_MAX_BLOCKS) return SF_E_ARG;
    for (i = 0; i < cfg->n_blocks; ++i) {
        const sf_plant_block *b = &cfg->block[i];
        if (!sf__finite(b->a11) || !sf__finite(b->a12) || !sf__finite(b->a21) ||
            !sf__finite(b->a22) || !sf__finite(b->b1) || !sf__finite(b->b2) ||
            !sf__finite(b->c1) || !sf__finite(b->c2))
            return SF_E_NUMERIC;
    }
    np = (cfg->n_blocks + 3u) & ~(size_t)3u;
    plant->n_blocks = cfg->n_blocks;
    plant->n_padded = np;
    for (i = 0; i < SF_PLANT_MAX_BLOCKS; ++i) {
        sf_plant_block b = {0, 0, 0, 0, 0, 0, 0, 0}; /* padding: a zero block adds exactly nothing */
        if (i < cfg->n_blocks) b = cfg->block[i];
        plant->a11[i] = b.a11;
        plant->a12[i] = b.a12;
        plant->a21[i] = b.a21;
        plant->a22[i] = b.a22;
        plant->b1[i] = b.b1;
        plant->b2[i] = b.b2;
        plant->ca1[i] = b.c1 * b.a11 + b.c2 * b.a21;
        plant->ca2[i] = b.c1 * b.a12 + b.c2 * b.a22;
        cb = cb + (b.c1 * b.b1 + b.c2 * b.b2);
    }
    plant->cb = cb;
    sf_plant_reset(plant);
    return SF_OK;
}

void sf_plant_reset(sf_plant *plant)
{
    size_t i;
    for (i = 0; i < SF_PLANT_MAX_BLOCKS; ++i) {
        plant->x1[i] = 0;
        plant->x2[i] = 0;
    }
    plant->y = 0;
}

sf_real sf_plant_output(const sf_plant *plant)
{
    return plant->y;
}

void sf_plant_step(sf_plant *plant, sf_real u)
{
    plant->y = sf__plant_advance(plant, plant->x1, plant->x2, u, plant->n_padded);
}

void sf_plant_process(sf_plant *plant, const sf_real *u, sf_real *y, size_t n)
{
    size_t k;
    for (k = 0; k < n; ++k) {
        y[k] = plant->y;
        sf_plant_step(plant, u[k]);
    }
}
