#include "snapff/noise.h"

#include <math.h>

static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

static uint64_t splitmix(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15u);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9u;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBu;
    return z ^ (z >> 31);
}

static uint64_t next(sf_noise *g)
{
    uint64_t *s = g->s;
    const uint64_t r = rotl(s[1] * 5, 7) * 9, t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return r;
}

/* uniform in (0, 1]: 53 random bits, never 0 (log below) */
static double uniform(sf_noise *g) { return (double)((next(g) >> 11) + 1) * (1.0 / 9007199254740992.0); }

void sf_noise_seed(sf_noise *g, uint64_t seed)
{
    int i;
    for (i = 0; i < 4; ++i) g->s[i] = splitmix(&seed);
}

void sf_noise_fill(sf_noise *g, double std, double *out, size_t n)
{
    size_t i;
    for (i = 0; i < n; i += 2) {
        const double r = sqrt(-2 * log(uniform(g))), t = 2 * 3.141592653589793 * uniform(g);
        out[i] = std * r * cos(t);
        if (i + 1 < n) out[i + 1] = std * r * sin(t);
    }
}
