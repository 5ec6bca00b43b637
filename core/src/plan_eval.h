/* Evaluation of a plan in a known phase, shared by plan.c and sampler.c (not public). */
#ifndef SNAPFF_PLAN_EVAL_H
#define SNAPFF_PLAN_EVAL_H

#include "snapff/plan.h"

/* The plan state at sample k from the polynomial of `phase` (-1: rest at 0; n_phases: rest at
 * the target). */
void sf_plan_eval_phase(const sf_plan *plan, int phase, int64_t k, sf_plan_state *out);

#endif
