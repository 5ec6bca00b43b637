/**
 * @file noise.h
 * @brief The seeded sensor noise of the simulations: one generator for snapff simulate and
 *        the page, so that both draw the same samples from the same seed.
 *
 * xoshiro256** (Blackman and Vigna), seeded through splitmix64, and the Box-Muller
 * transform: pairs of standard normal samples from pairs of uniform ones in (0, 1]. Not part
 * of the per-sample set of a controller (it uses log, cos and sin of the C library, whose
 * last bit may differ between libraries: the samples then agree to a few ulp).
 */
#ifndef SNAPFF_NOISE_H
#define SNAPFF_NOISE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/** The generator's state. Caller-owned. */
typedef struct sf_noise {
    uint64_t s[4];
} sf_noise;

/** Seed the generator: any 64-bit seed gives a valid state. O(1). */
void sf_noise_seed(sf_noise *g, uint64_t seed);

/** n samples of white Gaussian noise of standard deviation std into out (the generator
 *  advances by ceil(n / 2) pairs; an odd n drops the last sine sample). O(n). */
void sf_noise_fill(sf_noise *g, double std, double *out, size_t n);

#ifdef __cplusplus
}
#endif
#endif
