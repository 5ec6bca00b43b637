#include "snapff/loop.h"
#include "internal.h"
#include "plant_kernel.h"
#include "rigid_kernel.h"

/* the loop's delay line holds SF_MAX_DELAY (status.h): a C99 compile-time check */
typedef char sf__loop_holds_max_delay[SF_LOOP_DELAY_LINE - 1 >= SF_MAX_DELAY ? 1 : -1];
#include "sos_kernel.h"

#define SF__MASK ((unsigned)SF_LOOP_DELAY_LINE - 1u)

#if (SF_LOOP_DELAY_LINE & (SF_LOOP_DELAY_LINE - 1)) != 0
#error "SF_LOOP_DELAY_LINE must be a power of two"
#endif

static int has_friction(const sf_friction *fr)
{
    return fr->coulomb != 0 || fr->viscous != 0 || fr->stribeck != 0;
}

static sf_status check_friction(const sf_friction *fr)
{
    if (!(fr->coulomb >= 0) || !sf__finite(fr->coulomb) || !(fr->viscous >= 0) || !sf__finite(fr->viscous) ||
        !(fr->stribeck >= 0) || !sf__finite(fr->stribeck))
        return SF_E_LIMITS;
    if (fr->stribeck > 0 && !(fr->stribeck_velocity > 0 && sf__finite(fr->stribeck_velocity))) return SF_E_LIMITS;
    return SF_OK;
}

static sf_status check_config(const sf_loop_config *cfg)
{
    sf_plant probe_plant;
    sf_sos probe_sos;
    sf_status st;
    if (cfg == NULL) return SF_E_ARG;
    if (cfg->delay > SF__MASK) return SF_E_ARG;
    if (!(cfg->quantization >= 0) || !sf__finite(cfg->quantization)) return SF_E_LIMITS;
    if (!(cfg->force_limit > 0)) return SF_E_LIMITS; /* also rejects NaN; +inf means none */
    st = check_friction(&cfg->friction);
    if (st != SF_OK) return st;
    st = sf_plant_init(&probe_plant, &cfg->plant);
    if (st != SF_OK) return st;
    if (has_friction(&cfg->friction)) {   /* friction needs the velocity: position/velocity states */
        size_t i;
        for (i = 0; i < cfg->plant.n_blocks; ++i)
            if (!(cfg->plant.block[i].c1 == 1 && cfg->plant.block[i].c2 == 0)) return SF_E_ARG;
    }
    return sf_sos_init(&probe_sos, &cfg->controller);
}

/* The batch's checks: every array and every lane's configuration, before anything runs. */
static sf_status check_batch(const sf_loop_config *cfg, size_t n_lanes, const sf_real *r,
                             const sf_real *f, const sf_loop_signals *out)
{
    size_t l;
    if (cfg == NULL || r == NULL || f == NULL || out == NULL) return SF_E_ARG;
    for (l = 0; l < n_lanes; ++l) {
        const sf_status st = check_config(&cfg[l]);
        if (st != SF_OK) return st;
    }
    return SF_OK;
}

/* Whether the plant's first block is a rigid body as sf_plant_rigid_block makes it (A =
 * [1 a12; 0 1], c = [1 0]), which the open-loop plant runs in double length. */
static int rigid_first(const sf_plant_config *p)
{
    const sf_plant_block *b = &p->block[0];
    return b->a11 == 1 && b->a21 == 0 && b->a22 == 1 && b->c1 == 1 && b->c2 == 0;
}

sf_status sf_loop_init(sf_loop *loop, const sf_loop_config *cfg)
{
    sf_status st;
    if (loop == NULL) return SF_E_ARG;
    st = check_config(cfg);
    if (st != SF_OK) return st;
    (void)sf_plant_init(&loop->plant, &cfg->plant);
    (void)sf_sos_init(&loop->controller, &cfg->controller);
    loop->delay = cfg->delay;
    loop->quantization = cfg->quantization;
    loop->force_limit = cfg->force_limit;
    loop->friction = cfg->friction;
    loop->has_friction = has_friction(&cfg->friction);
    {   /* friction acts on the rigid body's velocity when the plant has one, else on the sum */
        size_t i;
        loop->friction_blocks = rigid_first(&cfg->plant) ? 1u : loop->plant.n_padded;
        loop->friction_b2 = 0;
        for (i = 0; i < loop->friction_blocks; ++i) loop->friction_b2 += loop->plant.b2[i];
    }
    {
        const sf_plant *p = &loop->plant;
        const int rigid = rigid_first(&cfg->plant);
        loop->rc[0] = rigid ? p->b1[0] : 0;
        loop->rc[1] = rigid ? p->a12[0] * p->b2[0] - p->b1[0] : 0;
        loop->rigid = rigid;
    }
    sf_loop_reset(loop);
    return SF_OK;
}

void sf_loop_reset(sf_loop *loop)
{
    unsigned i;
    sf_plant_reset(&loop->plant);
    for (i = 0; i < SF_PLANT_MAX_BLOCKS; ++i) loop->ox1[i] = loop->ox2[i] = 0;
    loop->oy = 0;
    for (i = 0; i < 4; ++i) loop->re[i] = 0;
    loop->ru[0] = loop->ru[1] = 0;
    loop->started = 0;
    sf_sos_reset(&loop->controller);
    for (i = 0; i < SF_LOOP_DELAY_LINE; ++i) loop->line[i] = 0;
    loop->head = 0;
}

static inline sf_real quantise(sf_real v, sf_real q)
{
    return q * sf__floor(v / q + (sf_real)0.5);
}

static inline sf_real saturate(sf_real u, sf_real lim)
{
    u = u > lim ? lim : u;
    u = u < -lim ? -lim : u;
    return u;
}

/* Everything one sample needs, as pointers, so that sf_loop_step (on the struct) and the
 * block kernel (on local copies the outputs cannot alias) run the same code. */
typedef struct sample_state {
    const sf_plant *plant;        /* coefficients */
    sf_real *x1, *x2, *y;         /* closed-loop plant state */
    sf_real *ox1, *ox2, *oy;      /* open-loop plant state */
    sf_real *re, *ru;             /* its rigid body's open-loop error (rigid_kernel.h) */
    const sf_real *rc;
    int rigid, *started;
    const sf_sos_config *ctrl;
    sf_real *z1, *z2;
    sf_real *line;
    unsigned *head;
    unsigned delay;
    sf_real quantization, force_limit;
    const sf_friction *friction;  /* NULL: none */
    sf_real friction_b2;          /* loop constants, as delay and force_limit */
    size_t friction_blocks;
} sample_state;

/* The friction force (sf_friction, loop.h): v the plant's velocity, w0 its velocity at the
 * next sample under no force, u the actuator's force, b = B. */
static inline sf_real friction_force(const sf_friction *fr, sf_real b, sf_real v, sf_real w0, sf_real u)
{
    const sf_real viscous = fr->viscous * v;
    const sf_real w = w0 + b * (u - viscous);       /* next velocity without the Coulomb part */
    const sf_real hold = fr->stribeck != 0 ? fr->stribeck : fr->coulomb;
    sf_real level = fr->coulomb, fc;
    if (b > 0 && (w < 0 ? -w : w) <= b * hold) {
        fc = w / b;                                   /* stiction: at rest at the next sample */
    } else {
        if (fr->stribeck != 0) {
            const sf_real x = v / fr->stribeck_velocity;
            level = level + (fr->stribeck - fr->coulomb) * sf__exp(-(x * x));
        }
        fc = w > 0 ? level : (w < 0 ? -level : 0);
    }
    return fc + viscous;
}

/* SF__FLUSH on every state (sos_kernel.h): so that a loop at rest comes back to exactly
 * zero. The schedule (every time the delay line's head wraps) is the loop's own sample
 * count, the same for steps, blocks and the batch's lanes. */
#if defined(__GNUC__)
#define SF__RARELY(c) __builtin_expect(!!(c), 0)
#define SF__NOINLINE __attribute__((noinline))
#else
#define SF__RARELY(c) (c)
#define SF__NOINLINE
#endif

SF__INLINE void flush_states(const sample_state *s, size_t np)
{
    size_t i;
    for (i = 0; i < np; ++i) {
        SF__FLUSH(s->x1[i]);
        SF__FLUSH(s->x2[i]);
        SF__FLUSH(s->ox1[i]);
        SF__FLUSH(s->ox2[i]);
    }
    SF__FLUSH(s->re[0]);
    SF__FLUSH(s->re[1]);
    SF__FLUSH(s->re[3]);
    for (i = 0; i < s->ctrl->n_sections; ++i) {
        SF__FLUSH(s->z1[i]);
        SF__FLUSH(s->z2[i]);
    }
}

SF__INLINE void sample(const sample_state *s, sf_real r, sf_real f, int noisy, sf_real noise,
                       size_t np, int open_loop, int direct, int friction, sf_loop_out *o)
{
    const sf_real y = *s->y;
    sf_real meas = noisy ? y + noise : y;
    sf_real v, u;
    size_t i;
    if (s->quantization > 0) meas = quantise(meas, s->quantization);
    s->line[*s->head] = meas;
    /* direct: no delay and no force limit, known to the compiler, so that the measurement
     * is not read back through the delay line and the force is not clipped at +-inf: the
     * same values, a shorter chain from one sample to the next */
    v = r - (direct ? meas : s->line[(*s->head - s->delay) & SF__MASK]);
    *s->head = (*s->head + 1u) & SF__MASK;
    o->measured_error = v;
    for (i = 0; i < s->ctrl->n_sections; ++i) { /* = sf_sos_step */
        const sf_sos_section *q = &s->ctrl->section[i];
        SF__SOS_SECTION(sf_real, v, s->z1[i], s->z2[i], q->b0, q->b1, q->b2, q->a1, q->a2);
    }
    u = direct ? v + f : saturate(v + f, s->force_limit);
    o->error = r - y;
    o->control = u;
    o->output = y;
    if (friction) {                        /* the plant feels u less the friction at its velocity */
        sf_real vel = 0, w0 = 0;
        for (i = 0; i < s->friction_blocks; ++i) {
            vel += s->x2[i];
            w0 += s->plant->a21[i] * s->x1[i] + s->plant->a22[i] * s->x2[i];
        }
        *s->y = sf__plant_advance(s->plant, s->x1, s->x2,
                                  u - friction_force(s->friction, s->friction_b2, vel, w0, u), np);
    } else {
        *s->y = sf__plant_advance(s->plant, s->x1, s->x2, u, np);
    }
    if (open_loop && s->rigid) { /* a loop constant */
        sf_real e_rigid;
        if (!*s->started) { /* the reference held at r before the start, the plant at rest */
            s->re[0] = s->re[1] = s->re[2] = r;
            *s->started = 1;
        }
        SF__RIGID_ERROR(sf_real, r, s->ru[0], s->ru[1], s->rc[0], s->rc[1], s->re[0], s->re[1],
                        s->re[2], s->re[3], e_rigid);
        o->open_loop_error = e_rigid - *s->oy;
        *s->oy = sf__plant_advance(s->plant, s->ox1, s->ox2, f, np) - s->rc[0] * f; /* the modes' */
        s->ox1[0] = 0;
        s->ox2[0] = 0;
        s->ru[1] = s->ru[0];
        s->ru[0] = f;
    } else if (open_loop) {
        o->open_loop_error = r - *s->oy;
        *s->oy = sf__plant_advance(s->plant, s->ox1, s->ox2, f, np);
    } else {
        o->open_loop_error = 0;
    }
}

static sample_state state_of(sf_loop *lp)
{
    sample_state s;
    s.plant = &lp->plant;
    s.x1 = lp->plant.x1;
    s.x2 = lp->plant.x2;
    s.y = &lp->plant.y;
    s.ox1 = lp->ox1;
    s.ox2 = lp->ox2;
    s.oy = &lp->oy;
    s.re = lp->re;
    s.ru = lp->ru;
    s.rc = lp->rc;
    s.rigid = lp->rigid;
    s.started = &lp->started;
    s.ctrl = &lp->controller.cfg;
    s.z1 = lp->controller.z1;
    s.z2 = lp->controller.z2;
    s.line = lp->line;
    s.head = &lp->head;
    s.delay = lp->delay;
    s.quantization = lp->quantization;
    s.force_limit = lp->force_limit;
    s.friction = lp->has_friction ? &lp->friction : NULL;
    s.friction_b2 = lp->friction_b2;
    s.friction_blocks = lp->friction_blocks;
    return s;
}

void sf_loop_step(sf_loop *loop, sf_real r, sf_real f, sf_real noise, sf_loop_out *out)
{
    const sample_state s = state_of(loop);
    sample(&s, r, f, 1, noise, loop->plant.n_padded, 1, 0, loop->has_friction, out);
    if (loop->head == 0) flush_states(&s, loop->plant.n_padded); /* once every SF_LOOP_DELAY_LINE samples */
}

/* The block kernel for np padded blocks: runs on a local copy of the loop (which the
 * output arrays cannot alias), specialised on np and on whether the open-loop plant runs
 * (only when its output is wanted; its state is then left behind, so a later call that
 * wants it again sees P f of its own samples only -- Python always starts from rest). */
SF__INLINE void process_np(sf_loop *loop, const sf_real *r, const sf_real *f, const sf_real *noise,
                           const sf_loop_signals *out, size_t n, size_t np, int open_loop, int direct,
                           int friction)
{
    sf_loop lp = *loop;
    const sample_state s = state_of(&lp);
    sf_real *const oe = out->error, *const om = out->measured_error, *const ou = out->control;
    sf_real *const oy = out->output, *const oo = out->open_loop_error;
    size_t k = 0;
    while (k < n) {
        /* up to the sample after which the head wraps, then the flush sf_loop_step does there */
        const size_t to_wrap = SF_LOOP_DELAY_LINE - lp.head, stop = n - k < to_wrap ? n : k + to_wrap;
        for (; k < stop; ++k) {
            sf_loop_out o;
            sample(&s, r[k], f[k], noise != NULL, noise != NULL ? noise[k] : 0, np, open_loop, direct, friction, &o);
            if (oe) oe[k] = o.error;
            if (om) om[k] = o.measured_error;
            if (ou) ou[k] = o.control;
            if (oy) oy[k] = o.output;
            if (open_loop) oo[k] = o.open_loop_error;
        }
        if (lp.head == 0) flush_states(&s, np);
    }
    *loop = lp;
}

void sf_loop_process(sf_loop *loop, const sf_real *r, const sf_real *f, const sf_real *noise,
                     const sf_loop_signals *out, size_t n)
{
    const int ol = out->open_loop_error != NULL;
    const int direct = loop->delay == 0 && !sf__finite(loop->force_limit); /* +inf: no limit */
    if (loop->has_friction) {              /* a machine with friction: the general path */
        process_np(loop, r, f, noise, out, n, loop->plant.n_padded, ol, 0, 1);
        return;
    }
    switch (loop->plant.n_padded * 4u + (size_t)ol * 2u + (size_t)direct) {
    case 17: process_np(loop, r, f, noise, out, n, 4, 0, 1, 0); break;
    case 19: process_np(loop, r, f, noise, out, n, 4, 1, 1, 0); break;
    case 33: process_np(loop, r, f, noise, out, n, 8, 0, 1, 0); break;
    case 35: process_np(loop, r, f, noise, out, n, 8, 1, 1, 0); break;
    case 16: process_np(loop, r, f, noise, out, n, 4, 0, 0, 0); break;
    case 18: process_np(loop, r, f, noise, out, n, 4, 1, 0, 0); break;
    default: process_np(loop, r, f, noise, out, n, loop->plant.n_padded, ol, 0, 0); break;
    }
}

/* One lane of a batch through sf_loop_process (its configuration checked already). */
static void run_lane(const sf_loop_config *cfg, size_t l, const sf_real *r, const sf_real *f,
                     const sf_real *noise, const sf_loop_signals *out, size_t n)
{
    sf_loop lp;
    sf_loop_signals s;
    const size_t o = l * n;
    s.error = out->error ? out->error + o : NULL;
    s.measured_error = out->measured_error ? out->measured_error + o : NULL;
    s.control = out->control ? out->control + o : NULL;
    s.output = out->output ? out->output + o : NULL;
    s.open_loop_error = out->open_loop_error ? out->open_loop_error + o : NULL;
    (void)sf_loop_init(&lp, cfg);
    sf_loop_process(&lp, r + o, f + o, noise != NULL ? noise + o : NULL, &s, n);
}

/* ---- batch ---------------------------------------------------------------------------
 * With GNU vector extensions, SF_LOOP_LANES loops advance together, one vector element per
 * loop; every expression repeats the order of operations of sample() and
 * sf__plant_advance, so each lane is bit-identical to that loop run alone. The lanes of one
 * group have the same padded block count and section count: a lane made to run a zero
 * block or a pass-through section it does not have alone would differ (0 * inf is NaN,
 * -0 + 0 is +0). Lanes beyond the last of a group repeat it and write nothing. Without
 * vector extensions, the lanes run one by one. */

#ifdef SF__VECTOR

#define W SF_LOOP_LANES
typedef sf_real vw __attribute__((vector_size(W * sizeof(sf_real))));

typedef struct lanes {
    size_t np, ns;
    vw a11[SF_PLANT_MAX_BLOCKS], a12[SF_PLANT_MAX_BLOCKS], a21[SF_PLANT_MAX_BLOCKS];
    vw a22[SF_PLANT_MAX_BLOCKS], b1[SF_PLANT_MAX_BLOCKS], b2[SF_PLANT_MAX_BLOCKS];
    vw ca1[SF_PLANT_MAX_BLOCKS], ca2[SF_PLANT_MAX_BLOCKS], cb;
    vw x1[SF_PLANT_MAX_BLOCKS], x2[SF_PLANT_MAX_BLOCKS], y;
    vw o1[SF_PLANT_MAX_BLOCKS], o2[SF_PLANT_MAX_BLOCKS], yo;
    vw re1, re2, rr1, rd1, ru1, ru2, rb1, rc2;   /* the rigid body's open-loop error */
    int rigid;
    vw sb0[SF_SOS_MAX_SECTIONS], sb1[SF_SOS_MAX_SECTIONS], sb2[SF_SOS_MAX_SECTIONS];
    vw sa1[SF_SOS_MAX_SECTIONS], sa2[SF_SOS_MAX_SECTIONS];
    vw z1[SF_SOS_MAX_SECTIONS], z2[SF_SOS_MAX_SECTIONS];
    sf_real line[SF_LOOP_DELAY_LINE][W];   /* measurement history, one row per sample */
    unsigned delay[W];
    vw quantization, lim;
} lanes;

/* Load lane l from an initialised loop of the group's counts (its blocks up to L->np are
 * sf_plant_init's zero padding, the same that sf_loop_process runs). */
static void lanes_load(lanes *L, size_t l, const sf_loop *lp)
{
    size_t i;
    const sf_plant *p = &lp->plant;
    for (i = 0; i < L->np; ++i) {
        L->a11[i][l] = p->a11[i];
        L->a12[i][l] = p->a12[i];
        L->a21[i][l] = p->a21[i];
        L->a22[i][l] = p->a22[i];
        L->b1[i][l] = p->b1[i];
        L->b2[i][l] = p->b2[i];
        L->ca1[i][l] = p->ca1[i];
        L->ca2[i][l] = p->ca2[i];
        L->x1[i][l] = L->x2[i][l] = L->o1[i][l] = L->o2[i][l] = 0;
    }
    L->cb[l] = p->cb;
    L->y[l] = L->yo[l] = 0;
    L->re1[l] = L->re2[l] = L->rr1[l] = L->rd1[l] = L->ru1[l] = L->ru2[l] = 0;
    L->rb1[l] = lp->rc[0];
    L->rc2[l] = lp->rc[1];

    for (i = 0; i < L->ns; ++i) {
        const sf_sos_section *s = &lp->controller.cfg.section[i];
        L->sb0[i][l] = s->b0;
        L->sb1[i][l] = s->b1;
        L->sb2[i][l] = s->b2;
        L->sa1[i][l] = s->a1;
        L->sa2[i][l] = s->a2;
        L->z1[i][l] = L->z2[i][l] = 0;
    }
    for (i = 0; i < SF_LOOP_DELAY_LINE; ++i) L->line[i][l] = 0;
    L->delay[l] = lp->delay;
    L->quantization[l] = lp->quantization;
    L->lim[l] = lp->force_limit;
}

/* sf__plant_advance, one vector element per lane: block g + j adds to partial sum j, each
 * sum from +0 as there (not cb * 0: -0 for a negative cb, which turns a sum of -0 terms
 * into -0 where the scalar kernel gives +0). */
SF__INLINE vw lanes_plant(const lanes *restrict L, vw *restrict x1, vw *restrict x2, vw u)
{
    vw acc0 = {0}, acc1 = acc0, acc2 = acc0, acc3 = acc0;
    size_t g;
#define SF__LANE_BLOCK(ACC, I)                                                        \
    do {                                                                              \
        const vw v1 = x1[I], v2 = x2[I];                                              \
        ACC = ACC + (L->ca1[I] * v1 + L->ca2[I] * v2);                                \
        x1[I] = (L->a11[I] * v1 + L->a12[I] * v2) + L->b1[I] * u;                     \
        x2[I] = (L->a21[I] * v1 + L->a22[I] * v2) + L->b2[I] * u;                     \
    } while (0)
    for (g = 0; g < L->np; g += 4) {
        SF__LANE_BLOCK(acc0, g);
        SF__LANE_BLOCK(acc1, g + 1);
        SF__LANE_BLOCK(acc2, g + 2);
        SF__LANE_BLOCK(acc3, g + 3);
    }
#undef SF__LANE_BLOCK
    return ((acc0 + acc1) + (acc2 + acc3)) + L->cb * u;
}

/* flush_states for every lane */
static SF__NOINLINE void lanes_flush(lanes *L)
{
    size_t i, l;
    for (i = 0; i < L->np; ++i)
        for (l = 0; l < W; ++l) {
            SF__FLUSH(L->x1[i][l]);
            SF__FLUSH(L->x2[i][l]);
            SF__FLUSH(L->o1[i][l]);
            SF__FLUSH(L->o2[i][l]);
        }
    for (i = 0; i < L->ns; ++i)
        for (l = 0; l < W; ++l) {
            SF__FLUSH(L->z1[i][l]);
            SF__FLUSH(L->z2[i][l]);
        }
    for (l = 0; l < W; ++l) {
        SF__FLUSH(L->re1[l]);
        SF__FLUSH(L->re2[l]);
        SF__FLUSH(L->rd1[l]);
    }
}

/* Samples per tile: inputs are transposed into lane-major buffers and outputs back out
 * per tile, so the per-sample work is all vector operations. */
#define SF__TILE 32

static void lanes_run(lanes *restrict L, const size_t *off, size_t active,
                      const sf_real *restrict r, const sf_real *restrict f,
                      const sf_real *restrict noise, const sf_loop_signals *out, size_t n)
{
    vw rb[SF__TILE], fb[SF__TILE], nb[SF__TILE];
    vw eb[SF__TILE], mb[SF__TILE], ub[SF__TILE], yb[SF__TILE], ob[SF__TILE];
    sf_real *const dst[5] = {out->error, out->measured_error, out->control, out->output,
                             out->open_loop_error};
    vw *const src[5] = {eb, mb, ub, yb, ob};
    size_t k0, t, i, l, q;
    unsigned head = 0;
    int any_quant = 0, same_delay = 1, any_limit = 0;
    const int open_loop = out->open_loop_error != NULL;
    for (l = 0; l < W; ++l) {
        any_quant |= L->quantization[l] > 0;
        same_delay &= L->delay[l] == L->delay[0];
        any_limit |= sf__finite(L->lim[l]); /* +inf: no limit, nothing to clip */
    }
    for (k0 = 0; k0 < n; k0 += SF__TILE) {
        const size_t nt = n - k0 < SF__TILE ? n - k0 : SF__TILE;
        for (l = 0; l < W; ++l) {
            const sf_real *rl = r + off[l] + k0, *fl = f + off[l] + k0;
            sf_real *rd = (sf_real *)rb + l, *fd = (sf_real *)fb + l, *nd = (sf_real *)nb + l;
            for (t = 0; t < nt; ++t) {
                rd[t * W] = rl[t];
                fd[t * W] = fl[t];
            }
            if (noise != NULL)
                for (t = 0; t < nt; ++t) nd[t * W] = noise[off[l] + k0 + t];
        }
        for (t = 0; t < nt; ++t) {
            vw meas = L->y, v, u;
            if (noise != NULL) meas = meas + nb[t];
            if (any_quant)
                for (l = 0; l < W; ++l)
                    if (L->quantization[l] > 0) meas[l] = quantise(meas[l], L->quantization[l]);
            memcpy(L->line[head], &meas, sizeof meas);
            if (same_delay && L->delay[0] == 0) {
                v = meas; /* what the line gives back, without the round trip */
            } else if (same_delay) {
                memcpy(&v, L->line[(head - L->delay[0]) & SF__MASK], sizeof v);
            } else {
                for (l = 0; l < W; ++l) v[l] = L->line[(head - L->delay[l]) & SF__MASK][l];
            }
            head = (head + 1u) & SF__MASK;
            v = rb[t] - v;
            mb[t] = v;
            for (i = 0; i < L->ns; ++i)
                SF__SOS_SECTION(vw, v, L->z1[i], L->z2[i], L->sb0[i], L->sb1[i], L->sb2[i],
                                L->sa1[i], L->sa2[i]);
            u = v + fb[t];
            if (any_limit)
                for (l = 0; l < W; ++l) u[l] = saturate(u[l], L->lim[l]);
            ub[t] = u;
            eb[t] = rb[t] - L->y;
            yb[t] = L->y;
            L->y = lanes_plant(L, L->x1, L->x2, u);
            if (open_loop && L->rigid) { /* every lane of the group has one (group_rigid) */
                const vw zero = {0};
                vw e_rigid;
                if (k0 == 0 && t == 0) L->re1 = L->re2 = L->rr1 = rb[0]; /* as sample() */
                SF__RIGID_ERROR(vw, rb[t], L->ru1, L->ru2, L->rb1, L->rc2, L->re1, L->re2, L->rr1,
                                L->rd1, e_rigid);
                ob[t] = e_rigid - L->yo;
                L->yo = lanes_plant(L, L->o1, L->o2, fb[t]) - L->rb1 * fb[t];
                L->o1[0] = zero;
                L->o2[0] = zero;
                L->ru2 = L->ru1;
                L->ru1 = fb[t];
            } else if (open_loop) {
                ob[t] = rb[t] - L->yo;
                L->yo = lanes_plant(L, L->o1, L->o2, fb[t]);
            }
            if (SF__RARELY(head == 0)) lanes_flush(L); /* as flush_states, on the same samples */
        }
        for (q = 0; q < 5; ++q) {
            if (dst[q] == NULL) continue;
            for (l = 0; l < active; ++l) {
                sf_real *restrict d = dst[q] + off[l] + k0;
                const sf_real *restrict from = (const sf_real *)src[q] + l;
                for (t = 0; t < nt; ++t) d[t] = from[t * W];
            }
        }
    }
}

/* A lane's group: its padded block count over 4, less 1, and its section count less 1 (a
 * checked configuration: 0 .. SF_PLANT_MAX_BLOCKS / 4 - 1 and 0 .. SF_SOS_MAX_SECTIONS - 1). */
static size_t group_np(const sf_loop_config *c) { return (c->plant.n_blocks - 1u) / 4u; }
static size_t group_ns(const sf_loop_config *c) { return c->controller.n_sections - 1u; }
/* ... and whether its first block is a rigid body */
static int group_rigid(const sf_loop_config *c) { return rigid_first(&c->plant); }

sf_status sf_loop_batch(const sf_loop_config *cfg, size_t n_lanes, const sf_real *r,
                        const sf_real *f, const sf_real *noise, const sf_loop_signals *out,
                        size_t n)
{
    /* the groups already run; with equal counts (the common case) there is one, and its
     * vectors are the lanes in order, W at a time */
    unsigned char done[SF_PLANT_MAX_BLOCKS / 4][SF_SOS_MAX_SECTIONS][2];
    size_t first, next, l, j;
    sf_loop lp;
    lanes L;
    const sf_status st = check_batch(cfg, n_lanes, r, f, out);
    if (st != SF_OK) return st;
    memset(done, 0, sizeof done);
    for (l = 0; l < n_lanes; ++l)           /* lanes with friction: one by one */
        if (has_friction(&cfg[l].friction)) run_lane(&cfg[l], l, r, f, noise, out, n);
    for (first = 0; first < n_lanes; ++first) {
        const size_t gp = group_np(&cfg[first]), gs = group_ns(&cfg[first]);
        const int gr = group_rigid(&cfg[first]);
        if (has_friction(&cfg[first].friction) || done[gp][gs][gr]) continue;
        done[gp][gs][gr] = 1;
        L.np = 4u * (gp + 1u);
        L.ns = gs + 1u;
        L.rigid = gr;
        /* the group's lanes from its first one on (none before it), W to a vector */
        for (next = first; next < n_lanes;) {
            size_t lane[W], off[W], active = 0;
            for (; next < n_lanes && active < W; ++next)
                if (group_np(&cfg[next]) == gp && group_ns(&cfg[next]) == gs && group_rigid(&cfg[next]) == gr &&
                    !has_friction(&cfg[next].friction))
                    lane[active++] = next;
            if (active == 0) break;
            for (j = 0; j < W; ++j) {
                l = lane[j < active ? j : active - 1];
                (void)sf_loop_init(&lp, &cfg[l]);
                lanes_load(&L, j, &lp);
                off[j] = l * n;
            }
            lanes_run(&L, off, active, r, f, noise, out, n);
        }
    }
    return SF_OK;
}

#else /* no vector extensions: one lane after the other */

sf_status sf_loop_batch(const sf_loop_config *cfg, size_t n_lanes, const sf_real *r,
                        const sf_real *f, const sf_real *noise, const sf_loop_signals *out,
                        size_t n)
{
    size_t l;
    const sf_status st = check_batch(cfg, n_lanes, r, f, out);
    if (st != SF_OK) return st;
    for (l = 0; l < n_lanes; ++l) run_lane(&cfg[l], l, r, f, noise, out, n);
    return SF_OK;
}

#endif
