/* Instruction counts on QEMU's mps2-an386 under -icount shift=10 (core/embedded/build.sh).
 *
 * With -icount, QEMU advances its virtual clock by exactly 2^shift ns for every guest
 * instruction it executes, and a timer read (an MMIO load) happens at an exact instruction
 * boundary. The board's CMSDK APB timer 0 (0x40000000, 32 bits) counts down at its 25 MHz
 * clock: at shift = 10 that is 1024 / 40 = 25.6 ticks per instruction, so the instructions
 * between two reads are the ticks / 25.6, rounded, exactly (a tick is 0.04 instruction; the
 * rounding's residue is checked). Each count is taken between two reads around one call, less
 * the count of two reads with nothing between them (each converted to instructions on its own,
 * so that each rounding is exact): the call's own instructions, its
 * argument moves and the branch. Off the target (SF_M4F undefined) nothing is counted. */
#ifndef M4F_COUNT_H
#define M4F_COUNT_H

#include <stdint.h>
#include <stdlib.h>

#ifdef SF_M4F
#define M4F_TIMER ((volatile uint32_t *)0x40000000u)    /* CTRL, VALUE, RELOAD */
static inline uint32_t m4f_ticks(void) { return M4F_TIMER[1]; }
static inline void m4f_timer_start(void)
{
    M4F_TIMER[2] = 0xFFFFFFFFu;
    M4F_TIMER[1] = 0xFFFFFFFFu;
    M4F_TIMER[0] = 1u;   /* enable */
}
#define M4F_MEASURE(ticks, call)                  \
    do {                                          \
        const uint32_t m4f_t0_ = m4f_ticks();     \
        call;                                     \
        (ticks) = m4f_t0_ - m4f_ticks();          \
    } while (0)
#else
static inline void m4f_timer_start(void) {}
#define M4F_MEASURE(ticks, call) \
    do {                         \
        call;                    \
        (ticks) = 0;             \
    } while (0)
#endif

/* ticks -> instructions (25.6 ticks each); *exact cleared when a count is not within one tick
 * of a whole number of instructions (which would mean another clock than the one assumed). */
static inline long m4f_instructions(uint32_t ticks, int *exact)
{
    const long n = (long)(((uint64_t)ticks * 10u + 128u) / 256u);
    const long err = (long)ticks * 10 - n * 256;
    if (err > 10 || err < -10) *exact = 0;
    return n;
}

static inline int m4f_cmp_long(const void *a, const void *b)
{
    const long x = *(const long *)a, y = *(const long *)b;
    return (x > y) - (x < y);
}

/* min, median, max of n counts (sorted in place) */
static inline void m4f_stats(long *v, size_t n, long out[3])
{
    qsort(v, n, sizeof v[0], m4f_cmp_long);
    out[0] = v[0];
    out[1] = v[n / 2];
    out[2] = v[n - 1];
}
#endif
