// What the binding's files share: nanobind, the core's headers, the array types and the one
// mapping of core status codes to exceptions.
#ifndef SNAPFF_BINDING_COMMON_H
#define SNAPFF_BINDING_COMMON_H

#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

extern "C" {
#include "snapff/feedforward.h"
#include "snapff/filter.h"
#include "snapff/loop.h"
#include "snapff/noise.h"
#include "snapff/plan.h"
#include "snapff/plant.h"
#include "snapff/sampler.h"
#include "snapff/status.h"
}

namespace nb = nanobind;

namespace snapff_binding {

using In1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using In2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using In3 = nb::ndarray<const double, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using Out1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Out2 = nb::ndarray<double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

// The one mapping of core status codes to exceptions (core.cpp): the Python layer checks
// values first, so a refusal by the core is a bug, raised as snapff.CoreError.
void check(sf_status st, const char *what);

void add_planner(nb::module_ &m);      // planner.cpp: the planner's fast path
void register_table(nb::module_ &m);   // table.cpp: the CSV readers' fast path
void add_design(nb::module_ &m);       // design.cpp: the design library (design.h)

}  // namespace snapff_binding

#endif
