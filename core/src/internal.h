/* Helpers shared by the core's .c files; not part of the public API. */
#ifndef SNAPFF_INTERNAL_H
#define SNAPFF_INTERNAL_H

#include <math.h>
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

#endif
