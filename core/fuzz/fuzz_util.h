/* What every fuzz target shares: reading values from the fuzzer's bytes, the invariant
 * check (abort with a message: libFuzzer saves the input as a crash artifact), the CPU-time
 * bound of one call, and the switch to the wide input ranges.
 *
 * Values are read front to back; once the bytes run out every read gives 0, so every input
 * is valid and short inputs are the simple cases. */
#ifndef SNAPFF_FUZZ_UTIL_H
#define SNAPFF_FUZZ_UTIL_H

#include <float.h>
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "snapff/status.h"

typedef struct fz {
    const uint8_t *p;
    size_t n;
} fz;

static inline uint64_t fz_bits(fz *z, int bytes)
{
    uint64_t v = 0;
    int i;
    for (i = 0; i < bytes; ++i) {
        uint64_t b = 0;
        if (z->n > 0) {
            b = *z->p++;
            --z->n;
        }
        v |= b << (8 * i);
    }
    return v;
}

static inline unsigned fz_u8(fz *z) { return (unsigned)fz_bits(z, 1); }
static inline unsigned fz_u16(fz *z) { return (unsigned)fz_bits(z, 2); }
static inline uint32_t fz_u32(fz *z) { return (uint32_t)fz_bits(z, 4); }
static inline uint64_t fz_u64(fz *z) { return fz_bits(z, 8); }

/* 16 bits as a fraction in [0, 1] */
static inline double fz_unit(fz *z) { return (double)fz_u16(z) / 65535.0; }

/* log-uniform in [lo, hi] (lo > 0), 16 bits of resolution */
static inline double fz_log(fz *z, double lo, double hi)
{
    return exp(log(lo) + fz_unit(z) * (log(hi) - log(lo)));
}

/* uniform in [lo, hi] */
static inline double fz_lin(fz *z, double lo, double hi) { return lo + fz_unit(z) * (hi - lo); }

/* 8 bytes reinterpreted as a double: every bit pattern, NaNs and subnormals included */
static inline double fz_raw(fz *z)
{
    const uint64_t b = fz_u64(z);
    double d;
    memcpy(&d, &b, sizeof d);
    return d;
}

/* Any double, weighted towards what breaks code: a selector byte picks a special value,
 * a log-uniform magnitude of either sign over the whole range, or the raw bits. */
static inline double fz_any(fz *z)
{
    const unsigned sel = fz_u8(z);
    switch (sel % 16u) {
    case 0: return 0.0;
    case 1: return -0.0;
    case 2: return (double)INFINITY;
    case 3: return -(double)INFINITY;
    case 4: return (double)NAN;
    case 5: return DBL_MAX;
    case 6: return DBL_MIN;
    case 7: return 4.9406564584124654e-324; /* smallest subnormal */
    case 8: return 1.0;
    case 9: return -1.0;
    case 10: case 11: return fz_raw(z);
    default: {
        const double m = fz_log(z, 1e-300, 1e300);
        return (sel & 0x80u) ? -m : m;
    }
    }
}

/* Abort on a broken invariant, saying which and where; a target may define FZ_CONTEXT() (before
 * including this file) to print the input it was given as well. */
#ifndef FZ_CONTEXT
#define FZ_CONTEXT() ((void)0)
#endif
#define FZ_CHECK(cond, ...)                                                              \
    do {                                                                                 \
        if (!(cond)) {                                                                   \
            fprintf(stderr, "\nsnapff fuzz: invariant failed at %s:%d: %s\n  ", __FILE__, \
                    __LINE__, #cond);                                                    \
            fprintf(stderr, __VA_ARGS__);                                                \
            fprintf(stderr, "\n");                                                       \
            FZ_CONTEXT();                                                                \
            abort();                                                                     \
        }                                                                                \
    } while (0)

/* One call may take at most this much CPU time [s] (sanitizers included): a call that
 * takes longer counts as a hang. CPU time, not wall time, so that other jobs on the machine
 * do not trip it. */
#define FZ_CPU_LIMIT 0.050

static inline double fz_cpu(void) { return (double)clock() / (double)CLOCKS_PER_SEC; }

/* FZ_CPU_LIMIT, or SNAPFF_FUZZ_CPU_LIMIT [s] when set (a finding's replay holds a slow
 * input to a tighter bound) */
static inline double fz_cpu_limit(void)
{
    const char *v = getenv("SNAPFF_FUZZ_CPU_LIMIT");
    return v != NULL && atof(v) > 0 ? atof(v) : FZ_CPU_LIMIT;
}

/* SNAPFF_FUZZ_WIDE=1 lifts the input restrictions that stand in for open findings (see
 * core/fuzz/findings/README.md): the replay of a finding's reproducer runs with it. */
static inline int fz_wide(void)
{
    const char *w = getenv("SNAPFF_FUZZ_WIDE");
    return w != NULL && w[0] == '1';
}

/* Bytes equal (bit identity, NaN payloads and signed zeros included) */
#define FZ_SAME(a, b) (memcmp(&(a), &(b), sizeof(a)) == 0)

/* The same real: bit for bit, or both NaN (IEEE 754 leaves which NaN an operation returns to
 * the hardware, and vector and scalar code may return NaNs of different sign or payload) */
static inline int fz_same_real(double a, double b)
{
    return memcmp(&a, &b, sizeof a) == 0 || (isnan(a) && isnan(b));
}

/* Two objects of reals (and counts) the same: word by word, bit for bit or both NaN as
 * doubles (a count of a real object is a small integer, never a NaN pattern). For the state
 * of the double build's objects, whose size is a multiple of 8. */
static inline int fz_same_state(const void *a, const void *b, size_t size)
{
    const unsigned char *p = (const unsigned char *)a, *q = (const unsigned char *)b;
    size_t i;
    for (i = 0; i + sizeof(double) <= size; i += sizeof(double)) {
        double x, y;
        memcpy(&x, p + i, sizeof x);
        memcpy(&y, q + i, sizeof y);
        if (!fz_same_real(x, y)) return 0;
    }
    return memcmp(p + i, q + i, size - i) == 0;
}
#define FZ_SAME_STATE(a, b) fz_same_state(&(a), &(b), sizeof(a))

static inline int fz_finite(double v) { return isfinite(v) ? 1 : 0; }

#endif
