/* Evaluation of a plan in a known phase, shared by plan.c and sampler.c (not public). */
#ifndef SNAPFF_PLAN_EVAL_H
#define SNAPFF_PLAN_EVAL_H

#include "snapff/plan.h"

/* The state t seconds into phase `phase` (0 .. n_phases - 1), from its polynomial as stored
 * (not the mirrored evaluation of a rest-to-rest plan's second half): between samples too. */
void sf__plan_poly(const sf_plan *plan, int phase, sf_real t, sf_plan_state *out);

/* The plan state at sample k from the polynomial of `phase` (-1: rest at 0; n_phases: rest at
 * the target). */
void sf_plan_eval_phase(const sf_plan *plan, int phase, int64_t k, sf_plan_state *out);

/* sf_plan_compute() with the full search only, without the fast path that finds the same
 * plan from a window around a guess: for the tests, which require the two to agree. */
sf_status sf__plan_compute_full(sf_plan *plan, const sf_plan_limits *limits);

#endif
