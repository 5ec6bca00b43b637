#include "snapff/plant.h"
#include "internal.h"
#include "plant_kernel.h"

static int block_finite(const sf_plant_block *b)
{
    return sf__finite(b->a11) && sf__finite(b->a12) && sf__finite(b->a21) &&
           sf__finite(b->a22) && sf__finite(b->b1) && sf__finite(b->b2) &&
           sf__finite(b->c1) && sf__finite(b->c2);
}

/* The coefficients the kernel derives from a block (plant.h): c A by columns, and c b. */
static sf_real ca1_of(const sf_plant_block *b) { return b->c1 * b->a11 + b->c2 * b->a21; }
static sf_real ca2_of(const sf_plant_block *b) { return b->c1 * b->a12 + b->c2 * b->a22; }
static sf_real cb_of(const sf_plant_block *b) { return b->c1 * b->b1 + b->c2 * b->b2; }

sf_status sf_plant_init(sf_plant *plant, const sf_plant_config *cfg)
{
    size_t i, np;
    sf_real cb = 0, sum = 0;
    if (plant == NULL || cfg == NULL) return SF_E_ARG;
    if (cfg->n_blocks < 1 || cfg->n_blocks > SF_PLANT_MAX_BLOCKS) return SF_E_ARG;
    /* Finite coefficients can still give an infinite c A or c b (1e300 * 1e300): those are
     * checked too, all before anything is written. Adding the padding's zeros below cannot
     * make a finite sum infinite, so the sum over the real blocks decides. */
    for (i = 0; i < cfg->n_blocks; ++i) {
        const sf_plant_block *b = &cfg->block[i];
        if (!block_finite(b) || !sf__finite(ca1_of(b)) || !sf__finite(ca2_of(b)))
            return SF_E_NUMERIC;
        sum = sum + cb_of(b);
    }
    if (!sf__finite(sum)) return SF_E_NUMERIC;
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
        plant->ca1[i] = ca1_of(&b);
        plant->ca2[i] = ca2_of(&b);
        cb = cb + cb_of(&b);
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

/* ---- exact ZOH blocks -----------------------------------------------------------------
 * Set-up code, not the sample loop. The rigid body in sf_real (as the Python side writes
 * it: ts * ts / (2 m), ts / m); a mode in double whatever sf_real is. */

sf_status sf_plant_rigid_block(sf_plant_block *block, sf_real mass, sf_real ts)
{
    sf_plant_block b;
    if (block == NULL) return SF_E_ARG;
    if (!(mass > 0) || !sf__finite(mass)) return SF_E_LIMITS;
    if (!(ts > 0) || !sf__finite(ts)) return SF_E_LIMITS;
    b.a11 = 1;
    b.a12 = ts;
    b.a21 = 0;
    b.a22 = 1;
    b.b1 = ts * ts / (2 * mass);
    b.b2 = ts / mass;
    b.c1 = 1;
    b.c2 = 0;
    if (!block_finite(&b)) return SF_E_NUMERIC; /* ts / mass overflows */
    *block = b;
    return SF_OK;
}

static double horner(const double *c, int n, double x)
{
    double r = c[n - 1];
    int k;
    for (k = n - 2; k >= 0; --k) r = c[k] + x * r;
    return r;
}

/* sin(z) / z for z >= 0 (the next term, z^4/120, is below an ulp for z < 1e-4) */
static double sinc(double z)
{
    return z < 1e-4 ? 1.0 - z * z / 6.0 : sin(z) / z;
}

/* (1 - e^-t (1 + t)) / t^2 for t >= 0: 1/2 at 0, positive, decreasing. Series below 1
 * (truncation < 2e-18 of the sum), the difference above (losing at most a factor 2.4, at
 * t = 1). */
static double p2(double t)
{
    /* P2[k] = (-1)^k (k+1) / (k+2)!, correctly rounded */
    static const double P2[20] = {
        0.5, -0.3333333333333333, 0.125, -0.03333333333333333, 0.006944444444444444,
        -0.0011904761904761906, 0.00017361111111111112, -2.2045855379188714e-05,
        2.48015873015873e-06, -2.505210838544172e-07, 2.296443268665491e-08,
        -1.9270852604185937e-09, 1.4911969277048643e-10, -1.0706029224547743e-11,
        7.169215998581078e-13, -4.498331606952833e-14, 2.6552651846596585e-15,
        -1.4797143443923793e-16, 7.809603484293113e-18, -3.9145882126782523e-19};
    return t < 1.0 ? horner(P2, 20, t) : (-expm1(-t) - t * exp(-t)) / (t * t);
}

/* (z - sin z) / z^3 for z >= 0: 1/6 at 0, positive. Series below 1.5 (truncation < 1e-19
 * of the sum), the difference above (losing less than a factor 3). */
static double q3(double z)
{
    /* Q3[k] = (-1)^k / (2k+3)!, correctly rounded */
    static const double Q3[12] = {
        0.16666666666666666, -0.008333333333333333, 0.0001984126984126984,
        -2.7557319223985893e-06, 2.505210838544172e-08, -1.6059043836821613e-10,
        7.647163731819816e-13, -2.8114572543455206e-15, 8.22063524662433e-18,
        -1.9572941063391263e-20, 3.868170170630684e-23, -6.446950284384474e-26};
    return z < 1.5 ? horner(Q3, 12, z * z) : (z - sin(z)) / (z * z * z);
}

/*
 * With x = omega ts, tau = damping x = sigma ts, theta = sqrt(1 - damping^2) x = omega_d ts,
 * e = exp(-tau) and S = sin(theta)/theta:
 *   a11 = e (cos theta + tau S),  a22 = e (cos theta - tau S),  a12 = ts e S,
 *   a21 = -omega^2 ts e S,  b2 = g ts e S,  b1 = g (1 - a11) / omega^2.
 * The naive 1 - a11 cancels as x -> 0; instead, exactly,
 *   1 - a11 = (1 - e (1 + tau)) + e tau (1 - S) + e (1 - cos theta),
 * three terms >= 0, each accurate (series or half-angle form), so no cancellation; over
 * x^2 (theta = eta x, eta^2 = 1 - damping^2):
 *   (1 - a11) / x^2 = damping^2 p2(tau) + e (damping eta^2 x q3(theta)
 *                     + eta^2 sinc(theta/2)^2 / 2),
 * and b1 = g ts^2 (1 - a11) / x^2 without dividing by omega^2. Every other entry is a
 * product of accurate factors; a11 and a22 lose relative accuracy only where they cross
 * zero (cos theta = -+tau S), to a few ulp of 1. S stays accurate as damping -> 1
 * (theta -> 0).
 */
sf_status sf_plant_mode_block(sf_plant_block *block, sf_real omega, sf_real damping,
                              sf_real gain_per_mass, sf_real ts)
{
    double w, z, g, t, x, eta2, tau, th, e, S, c, half, F, eS;
    sf_plant_block b;
    if (block == NULL) return SF_E_ARG;
    if (!(omega > 0) || !sf__finite(omega)) return SF_E_LIMITS;
    if (!(damping >= 0) || !(damping < 1)) return SF_E_LIMITS; /* also NaN */
    if (!(ts > 0) || !sf__finite(ts)) return SF_E_LIMITS;
    if (!sf__finite(gain_per_mass)) return SF_E_NUMERIC;
    w = (double)omega;
    z = (double)damping;
    g = (double)gain_per_mass;
    t = (double)ts;
    x = w * t;
    eta2 = (1.0 - z) * (1.0 + z); /* 1 - z exact for z >= 1/2 */
    tau = z * x;
    th = sqrt(eta2) * x;
    e = exp(-tau);
    S = sinc(th);
    c = cos(th);
    half = sinc(th / 2);
    F = z * z * p2(tau) + e * (z * eta2 * x * q3(th) + eta2 / 2 * (half * half));
    eS = e * S;
    b.a11 = (sf_real)(e * (c + tau * S));
    b.a12 = (sf_real)(t * eS);
    b.a21 = (sf_real)(-(w * x) * eS);
    b.a22 = (sf_real)(e * (c - tau * S));
    b.b1 = (sf_real)(g * (t * t) * F);
    b.b2 = (sf_real)(g * t * eS);
    b.c1 = 1;
    b.c2 = 0;
    if (!block_finite(&b)) return SF_E_NUMERIC; /* omega ts or omega^2 ts overflows */
    *block = b;
    return SF_OK;
}
