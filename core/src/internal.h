/* Helpers shared by the core's .c files; not part of the public API. */
#ifndef SNAPFF_INTERNAL_H
#define SNAPFF_INTERNAL_H

#include <math.h>
#include <stdint.h>
#include "snapff/status.h"

static inline int sf__finite(sf_real v)
{
    return isfinite(v) ? 1 : 0;
}

/* floor and exp in the core's precision */
#ifdef SF_SINGLE_PRECISION
#define sf__floor floorf
#define sf__exp expf
#else
#define sf__floor floor
#define sf__exp exp
#endif

/* 32-bit targets convert between 64-bit integers and floating point in a library call
 * (libgcc's __aeabi_l2f and __aeabi_f2lz: some 40 instructions each on a Cortex-M4F) where a
 * 32-bit conversion is one instruction. There (and in the single-precision build, which is
 * for them; SF_NARROW_CONVERSIONS forces it, for the tests) the core converts through 32-bit
 * integers wherever a value fits: the same values, bit for bit (each path rounds the same
 * integer to nearest, or truncates the same real), fewer instructions. 64-bit hosts keep the
 * direct conversions, which are native there and shorter. */
#if defined(SF_NARROW_CONVERSIONS) || defined(SF_SINGLE_PRECISION) || UINTPTR_MAX <= 0xFFFFFFFFu
#define SF__NARROW 1
#else
#define SF__NARROW 0
#endif

/* An int64 as sf_real. */
static inline sf_real sf__from_i64(int64_t x)
{
    if (SF__NARROW && x >= -2147483647 - 1 && x <= 2147483647) return (sf_real)(int32_t)x;
    return (sf_real)x;
}

/* A uint64 below 2^63 as sf_real. */
static inline sf_real sf__from_u64(uint64_t x)
{
    if (SF__NARROW && x <= 0xFFFFFFFFu) return (sf_real)(uint32_t)x;
    return (sf_real)(int64_t)x;
}

#endif
