#include "snapff/loop.h"
#include "internal.h"

#define SF__MASK ((unsigned)SF_LOOP_DELAY_LINE - 1u)

#if (SF_LOOP_DELAY_LINE & (SF_LOOP_DELAY_LINE - 1)) != 0
#error "SF_LOOP_DELAY_LINE must be a power of two"
#endif

static sf_status check_config(const sf_loop_config *cfg)
{
    sf_plant probe_plant;
    sf_sos probe_sos;
    sf_status st;
    if (cfg == NULL) return SF_E_ARG;
    if (cfg->delay > SF__MASK) return SF_E_ARG;
    if (!(cfg->quantum >= 0) || !sf__finite(cfg->quantum)) return SF_E_LIMITS;
    if (!(cfg->force_limit > 0)) return SF_E_LIMITS; /* also rejects NaN; +inf means none */
    st = sf_plant_init(&probe_plant, &cfg->plant);
    if (st != SF_OK) return st;
    return sf_sos_init(&probe_sos, &cfg->controller);
}

sf_status sf_loop_init(sf_loop *loop, const sf_loop_config *cfg)
{
    sf_status st;
    if (loop == NULL) return SF_E_ARG;
    st = check_config(cfg);
    if (st != SF_OK) return st;
    (void)sf_plant_init(&loop->plant, &cfg->plant);
    (void)sf_plant_init(&loop->open, &cfg->plant);
    (void)sf_sos_init(&loop->controller, &cfg->controller);
    loop->delay = cfg->delay;
    loop->quantum = cfg->quantum;
    loop->inv_quantum = cfg->quantum > 0 ? 1 / cfg->quantum : 0;
    loop->force_limit = cfg->force_limit;
    sf_loop_reset(loop);
    return SF_OK;
}

void sf_loop_reset(sf_loop *loop)
{
    unsigned i;
    sf_plant_reset(&loop->plant);
    sf_plant_reset(&loop->open);
    sf_sos_reset(&loop->controller);
    for (i = 0; i < SF_LOOP_DELAY_LINE; ++i) loop->line[i] = 0;
    loop->head = 0;
}

static inline sf_real quantise(sf_real v, sf_real q)
{
    return q * floor(v / q + (sf_real)0.5);
}

static inline sf_real saturate(sf_real u, sf_real lim)
{
    u = u > lim ? lim : u;
    u = u < -lim ? -lim : u;
    return u;
}

/* The body of one sample; `noisy` selects whether a noise sample is added. */
static inline void loop_sample(sf_loop *lp, sf_real r, sf_real f, int noisy, sf_real noise,
                               sf_loop_out *o)
{
    const sf_real y = lp->plant.y;
    sf_real meas = noisy ? y + noise : y;
    sf_real em, u;
    if (lp->quantum > 0) meas = quantise(meas, lp->quantum);
    lp->line[lp->head] = meas;
    em = r - lp->line[(lp->head - lp->delay) & SF__MASK];
    lp->head = (lp->head + 1u) & SF__MASK;
    u = saturate(sf_sos_step(&lp->controller, em) + f, lp->force_limit);
    o->error = r - y;
    o->measured_error = em;
    o->control = u;
    o->output = y;
    o->open_loop_output = lp->open.y;
    sf_plant_step(&lp->plant, u);
    sf_plant_step(&lp->open, f);
}

void sf_loop_step(sf_loop *loop, sf_real r, sf_real f, sf_real noise, sf_loop_out *out)
{
    loop_sample(loop, r, f, 1, noise, out);
}

void sf_loop_process(sf_loop *loop, const sf_real *r, const sf_real *f, const sf_real *noise,
                     size_t n, const sf_loop_signals *out)
{
    size_t k;
    sf_loop_out o;
    for (k = 0; k < n; ++k) {
        loop_sample(loop, r[k], f[k], noise != NULL, noise != NULL ? noise[k] : 0, &o);
        if (out->error) out->error[k] = o.error;
        if (out->measured_error) out->measured_error[k] = o.measured_error;
        if (out->control) out->control[k] = o.control;
        if (out->output) out->output[k] = o.output;
        if (out->open_loop_output) out->open_loop_output[k] = o.open_loop_output;
    }
}

/* ---- batch: SF_LOOP_LANES loops advanced together, structure of arrays ---------------
 * Every expression below repeats the order of operations of loop_sample, sf_sos_step and
 * sf_plant_step, so each lane is bit-identical to running that loop alone. Lanes beyond
 * the last real one repeat it and write nothing. */

#define W SF_LOOP_LANES

typedef struct lanes {
    size_t nb, ns;
    sf_real a11[SF_PLANT_MAX_BLOCKS][W], a12[SF_PLANT_MAX_BLOCKS][W];
    sf_real a21[SF_PLANT_MAX_BLOCKS][W], a22[SF_PLANT_MAX_BLOCKS][W];
    sf_real b1[SF_PLANT_MAX_BLOCKS][W], b2[SF_PLANT_MAX_BLOCKS][W];
    sf_real ca1[SF_PLANT_MAX_BLOCKS][W], ca2[SF_PLANT_MAX_BLOCKS][W], cb[W];
    sf_real x1[SF_PLANT_MAX_BLOCKS][W], x2[SF_PLANT_MAX_BLOCKS][W], y[W];
    sf_real o1[SF_PLANT_MAX_BLOCKS][W], o2[SF_PLANT_MAX_BLOCKS][W], yo[W];
    sf_real sb0[SF_SOS_MAX_SECTIONS][W], sb1[SF_SOS_MAX_SECTIONS][W], sb2[SF_SOS_MAX_SECTIONS][W];
    sf_real sa1[SF_SOS_MAX_SECTIONS][W], sa2[SF_SOS_MAX_SECTIONS][W];
    sf_real z1[SF_SOS_MAX_SECTIONS][W], z2[SF_SOS_MAX_SECTIONS][W];
    sf_real line[SF_LOOP_DELAY_LINE][W];
    unsigned delay[W];
    sf_real quantum[W], lim[W];
} lanes;

/* Load lane l from an initialised loop, padding to nb blocks / ns sections: a zero block
 * adds nothing (exactly, it adds +0), a pass-through section (b0 = 1) changes nothing. */
static void lanes_load(lanes *L, size_t l, const sf_loop *lp)
{
    size_t i;
    for (i = 0; i < L->nb; ++i) {
        const int real = i < lp->plant.cfg.n_blocks;
        const sf_block *b = &lp->plant.cfg.block[i];
        L->a11[i][l] = real ? b->a11 : 0;
        L->a12[i][l] = real ? b->a12 : 0;
        L->a21[i][l] = real ? b->a21 : 0;
        L->a22[i][l] = real ? b->a22 : 0;
        L->b1[i][l] = real ? b->b1 : 0;
        L->b2[i][l] = real ? b->b2 : 0;
        L->ca1[i][l] = real ? lp->plant.ca1[i] : 0;
        L->ca2[i][l] = real ? lp->plant.ca2[i] : 0;
        L->x1[i][l] = L->x2[i][l] = L->o1[i][l] = L->o2[i][l] = 0;
    }
    L->cb[l] = lp->plant.cb;
    L->y[l] = L->yo[l] = 0;
    for (i = 0; i < L->ns; ++i) {
        const int real = i < lp->controller.cfg.n_sections;
        const sf_biquad *s = &lp->controller.cfg.section[i];
        L->sb0[i][l] = real ? s->b0 : 1;
        L->sb1[i][l] = real ? s->b1 : 0;
        L->sb2[i][l] = real ? s->b2 : 0;
        L->sa1[i][l] = real ? s->a1 : 0;
        L->sa2[i][l] = real ? s->a2 : 0;
        L->z1[i][l] = L->z2[i][l] = 0;
    }
    for (i = 0; i < SF_LOOP_DELAY_LINE; ++i) L->line[i][l] = 0;
    L->delay[l] = lp->delay;
    L->quantum[l] = lp->quantum;
    L->lim[l] = lp->force_limit;
}

/* One plant update for all lanes; `x1`, `x2`, `y` are the state, `u` the held input. */
#define SF__PLANT_LANES_STEP(L, x1, x2, y, u)                                                 \
    do {                                                                                     \
        sf_real s_[W];                                                                       \
        size_t i_, l_;                                                                       \
        for (l_ = 0; l_ < W; ++l_) s_[l_] = 0;                                               \
        for (i_ = 0; i_ < (L)->nb; ++i_)                                                     \
            for (l_ = 0; l_ < W; ++l_)                                                       \
                s_[l_] = s_[l_] + ((L)->ca1[i_][l_] * (L)->x1[i_][l_] +                      \
                                   (L)->ca2[i_][l_] * (L)->x2[i_][l_]);                      \
        for (i_ = 0; i_ < (L)->nb; ++i_)                                                     \
            for (l_ = 0; l_ < W; ++l_) {                                                     \
                const sf_real v1_ = (L)->x1[i_][l_], v2_ = (L)->x2[i_][l_];                  \
                (L)->x1[i_][l_] = ((L)->a11[i_][l_] * v1_ + (L)->a12[i_][l_] * v2_) +        \
                                  (L)->b1[i_][l_] * (u)[l_];                                 \
                (L)->x2[i_][l_] = ((L)->a21[i_][l_] * v1_ + (L)->a22[i_][l_] * v2_) +        \
                                  (L)->b2[i_][l_] * (u)[l_];                                 \
            }                                                                                \
        for (l_ = 0; l_ < W; ++l_) (L)->y[l_] = s_[l_] + (L)->cb[l_] * (u)[l_];              \
    } while (0)

static void lanes_run(lanes *restrict L, const size_t *off, size_t active,
                      const sf_real *restrict r, const sf_real *restrict f,
                      const sf_real *restrict noise, size_t n, const sf_loop_signals *out)
{
    size_t k, i, l;
    unsigned head = 0;
    int any_quant = 0;
    sf_real *restrict oe = out->error, *restrict om = out->measured_error;
    sf_real *restrict ou = out->control, *restrict oy = out->output;
    sf_real *restrict oo = out->open_loop_output;
    for (l = 0; l < W; ++l) any_quant |= L->quantum[l] > 0;
    for (k = 0; k < n; ++k) {
        sf_real rr[W], ff[W], meas[W], em[W], v[W], u[W];
        for (l = 0; l < W; ++l) {
            rr[l] = r[off[l] + k];
            ff[l] = f[off[l] + k];
        }
        if (noise != NULL)
            for (l = 0; l < W; ++l) meas[l] = L->y[l] + noise[off[l] + k];
        else
            for (l = 0; l < W; ++l) meas[l] = L->y[l];
        if (any_quant)
            for (l = 0; l < W; ++l)
                if (L->quantum[l] > 0) meas[l] = quantise(meas[l], L->quantum[l]);
        for (l = 0; l < W; ++l) L->line[head][l] = meas[l];
        for (l = 0; l < W; ++l) em[l] = rr[l] - L->line[(head - L->delay[l]) & SF__MASK][l];
        head = (head + 1u) & SF__MASK;
        for (l = 0; l < W; ++l) v[l] = em[l];
        for (i = 0; i < L->ns; ++i)
            for (l = 0; l < W; ++l) {
                const sf_real o = L->sb0[i][l] * v[l] + L->z1[i][l];
                L->z1[i][l] = (L->sb1[i][l] * v[l] - L->sa1[i][l] * o) + L->z2[i][l];
                L->z2[i][l] = L->sb2[i][l] * v[l] - L->sa2[i][l] * o;
                v[l] = o;
            }
        for (l = 0; l < W; ++l) u[l] = saturate(v[l] + ff[l], L->lim[l]);
        for (l = 0; l < active; ++l) {
            const size_t j = off[l] + k;
            if (oe) oe[j] = rr[l] - L->y[l];
            if (om) om[j] = em[l];
            if (ou) ou[j] = u[l];
            if (oy) oy[j] = L->y[l];
            if (oo) oo[j] = L->yo[l];
        }
        SF__PLANT_LANES_STEP(L, x1, x2, y, u);
        SF__PLANT_LANES_STEP(L, o1, o2, yo, ff);
    }
}

sf_status sf_loop_batch(const sf_loop_config *cfg, size_t n_lanes, const sf_real *r,
                        const sf_real *f, const sf_real *noise, size_t n,
                        const sf_loop_signals *out)
{
    size_t g, l;
    sf_loop lp;
    lanes L;
    if (cfg == NULL || r == NULL || f == NULL || out == NULL) return SF_E_ARG;
    for (l = 0; l < n_lanes; ++l) {
        sf_status st = check_config(&cfg[l]);
        if (st != SF_OK) return st;
    }
    for (g = 0; g < n_lanes; g += W) {
        const size_t active = n_lanes - g < W ? n_lanes - g : W;
        size_t off[W];
        L.nb = 0;
        L.ns = 0;
        for (l = 0; l < active; ++l) {
            if (cfg[g + l].plant.n_blocks > L.nb) L.nb = cfg[g + l].plant.n_blocks;
            if (cfg[g + l].controller.n_sections > L.ns) L.ns = cfg[g + l].controller.n_sections;
        }
        for (l = 0; l < W; ++l) {
            const size_t lane = g + (l < active ? l : active - 1);
            (void)sf_loop_init(&lp, &cfg[lane]);
            lanes_load(&L, l, &lp);
            off[l] = lane * n;
        }
        lanes_run(&L, off, active, r, f, noise, n, out);
    }
    return SF_OK;
}
