// Thin nanobind layer over the C core: arrays in, arrays out, no logic of its own.
// Shapes and contiguity are checked here (they are the binding's own business); values are
// checked once per layer: by the core (its _init / _compute return a status) and by the
// Python package, which checks before it calls in, or, on the planner's hot path, explains
// a status the core returned. The planner's fast path is planner.cpp's; the CSV readers'
// table.cpp's.
#include <nanobind/stl/array.h>
#include <nanobind/stl/optional.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "common.h"
extern "C" {
#include "page_limits.h"
}

using namespace snapff_binding;

namespace snapff_binding {

// snapff.CoreError, handed over by the package at import.
static PyObject *core_error = PyExc_RuntimeError;

void check(sf_status st, const char *what) {
    if (st != SF_OK) {
        PyErr_SetString(core_error,
                        (std::string(what) + ": " + sf_status_str(st) + " (" + sf_status_name(st) + ")").c_str());
        throw nb::python_error();
    }
}

}  // namespace snapff_binding

namespace {

void fill_plant(sf_plant_config &cfg, const double *rows, size_t nb) {
    if (nb < 1 || nb > SF_PLANT_MAX_BLOCKS)
        throw nb::value_error(("plant has " + std::to_string(nb) + " blocks; the core holds 1.." +
                               std::to_string(SF_PLANT_MAX_BLOCKS)).c_str());
    cfg.n_blocks = nb;
    for (size_t i = 0; i < nb; ++i) {
        const double *q = rows + 8 * i;
        cfg.block[i] = sf_plant_block{q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7]};
    }
}

void fill_sos(sf_sos_config &cfg, const double *rows, size_t ns) {
    if (ns < 1 || ns > SF_SOS_MAX_SECTIONS)
        throw nb::value_error(("controller has " + std::to_string(ns) +
                               " sections; the core holds 1.." +
                               std::to_string(SF_SOS_MAX_SECTIONS)).c_str());
    cfg.n_sections = ns;
    for (size_t i = 0; i < ns; ++i) {
        const double *q = rows + 5 * i;
        cfg.section[i] = sf_sos_section{q[0], q[1], q[2], q[3], q[4]};
    }
}

double *out_ptr(std::optional<Out2> &a, size_t lanes, size_t n, const char *name) {
    if (!a) return nullptr;
    if (a->shape(0) != lanes || a->shape(1) != n)
        throw nb::value_error((std::string(name) + " has the wrong shape").c_str());
    return a->data();
}

// Closed loop: blocks (L, nb, 8), sos (L, ns, 5), r/f/noise (L, N); outputs (L, N) or None.
void loop_run(In3 blocks, In3 sos, In2 r, In2 f, std::optional<In2> noise, unsigned delay,
              double quantization, double force_limit, std::optional<Out2> error,
              std::optional<Out2> measured_error, std::optional<Out2> control,
              std::optional<Out2> output, std::optional<Out2> open_loop_error,
              std::array<double, 4> friction) {
    const size_t lanes = r.shape(0), n = r.shape(1);
    if (blocks.shape(0) != lanes || sos.shape(0) != lanes || blocks.shape(2) != 8 ||
        sos.shape(2) != 5)
        throw nb::value_error("blocks must be (lanes, nb, 8) and sos (lanes, ns, 5)");
    if (f.shape(0) != lanes || f.shape(1) != n) throw nb::value_error("f has the wrong shape");
    if (noise && (noise->shape(0) != lanes || noise->shape(1) != n))
        throw nb::value_error("noise has the wrong shape");
    std::vector<sf_loop_config> cfg(lanes);
    for (size_t l = 0; l < lanes; ++l) {
        fill_plant(cfg[l].plant, blocks.data() + l * blocks.shape(1) * 8, blocks.shape(1));
        fill_sos(cfg[l].controller, sos.data() + l * sos.shape(1) * 5, sos.shape(1));
        cfg[l].delay = delay;
        cfg[l].quantization = quantization;
        cfg[l].force_limit = force_limit;
        cfg[l].friction = sf_friction{friction[0], friction[1], friction[2], friction[3]};
    }
    sf_loop_signals sig{out_ptr(error, lanes, n, "error"),
                        out_ptr(measured_error, lanes, n, "measured_error"),
                        out_ptr(control, lanes, n, "control"), out_ptr(output, lanes, n, "output"),
                        out_ptr(open_loop_error, lanes, n, "open_loop_error")};
    const double *pn = noise ? noise->data() : nullptr;
    if (lanes == 1) {
        sf_loop lp;
        check(sf_loop_init(&lp, &cfg[0]), "loop");
        nb::gil_scoped_release nogil;
        sf_loop_process(&lp, r.data(), f.data(), pn, &sig, n);
    } else {
        sf_status st;
        {
            nb::gil_scoped_release nogil;
            st = sf_loop_batch(cfg.data(), lanes, r.data(), f.data(), pn, &sig, n);
        }
        check(st, "loop batch");
    }
}

// Open loop: y = P u from rest; blocks (nb, 8).
void plant_process(nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu> blocks,
                   In1 u, Out1 y) {
    if (blocks.shape(1) != 8) throw nb::value_error("blocks must be (nb, 8)");
    if (y.shape(0) != u.shape(0)) throw nb::value_error("y must have the length of u");
    sf_plant_config cfg;
    fill_plant(cfg, blocks.data(), blocks.shape(0));
    sf_plant p;
    check(sf_plant_init(&p, &cfg), "plant");
    nb::gil_scoped_release nogil;
    sf_plant_process(&p, u.data(), y.data(), u.shape(0));
}

// Exact ZOH blocks: out[0] the rigid body, out[1 + i] mode i of modes (n, 3) = rows of
// omega [rad/s], damping, gain k (gain_per_mass = k / mass); out (n + 1, 8), rows
// a11 a12 a21 a22 b1 b2 c1 c2. Returns the sf_status (SF_E_ARG for wrong shapes), never
// raises; out is written only if every block succeeds.
int modal_blocks(double mass, In2 modes, double ts, Out2 out) {
    const size_t n = modes.shape(0);
    if (modes.shape(1) != 3 || out.shape(0) != n + 1 || out.shape(1) != 8) return SF_E_ARG;
    std::vector<sf_plant_block> b(n + 1);
    sf_status st = sf_plant_rigid_block(&b[0], mass, ts);
    for (size_t i = 0; i < n && st == SF_OK; ++i) {
        const double *q = modes.data() + 3 * i;
        st = sf_plant_mode_block(&b[i + 1], q[0], q[1], q[2] / mass, ts);
    }
    static_assert(sizeof(sf_plant_block) == 8 * sizeof(double), "a block is one row of 8");
    if (st == SF_OK) std::memcpy(out.data(), b.data(), (n + 1) * sizeof(sf_plant_block));
    return st;
}

// Filter x through a cascade of sections from rest; sos (ns, 5).
void sos_process(nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu> sos, In1 x,
                 Out1 y) {
    if (sos.shape(1) != 5) throw nb::value_error("sos must be (ns, 5)");
    if (y.shape(0) != x.shape(0)) throw nb::value_error("y must have the length of x");
    sf_sos_config cfg;
    fill_sos(cfg, sos.data(), sos.shape(0));
    sf_sos s;
    check(sf_sos_init(&s, &cfg), "sos");
    nb::gil_scoped_release nogil;
    sf_sos_process(&s, x.data(), y.data(), x.shape(0));
}

// A filter's state is one axis's, sample after sample. process() releases the GIL, so a call
// from another thread meanwhile (step, reset, process: they hold the GIL while they check)
// would run on the same state; it is refused with FilterBusy instead. busy is read and
// written with the GIL held only.
struct FF {
    sf_ff ff;
    bool busy = false;
};

struct FilterBusy : std::exception {
    const char *what() const noexcept override { return "the filter is running in another thread"; }
};

void not_busy(const FF &s) {
    if (s.busy) throw FilterBusy();
}

}  // namespace


NB_MODULE(_core, m) {
    m.doc() = "snapff C core (per-sample loops); use the snapff package, not this module.";
    register_table(m);
    m.attr("PLANT_MAX_BLOCKS") = SF_PLANT_MAX_BLOCKS;
    m.attr("SOS_MAX_SECTIONS") = SF_SOS_MAX_SECTIONS;
    m.attr("LOOP_MAX_DELAY") = SF_LOOP_DELAY_LINE - 1;
    m.attr("MAX_DELAY") = SF_MAX_DELAY;
    m.attr("E_ARG") = static_cast<int>(SF_E_ARG);  // the status codes (status.h)
    m.attr("E_LIMITS") = static_cast<int>(SF_E_LIMITS);
    m.attr("E_NUMERIC") = static_cast<int>(SF_E_NUMERIC);  // the measurement delay every part holds (status.h)
    m.attr("E_STATE") = static_cast<int>(SF_E_STATE);
    m.attr("PAGE_MAX_MODES") = PAGE_MAX_MODES;  // web/page_limits.h
    m.def("loop_run", &loop_run, nb::arg("blocks"), nb::arg("sos"), nb::arg("r"), nb::arg("f"),
          nb::arg("noise").none(), nb::arg("delay"), nb::arg("quantization"), nb::arg("force_limit"),
          nb::arg("error").none(), nb::arg("measured_error").none(), nb::arg("control").none(),
          nb::arg("output").none(), nb::arg("open_loop_error").none(),
          nb::arg("friction") = std::array<double, 4>{0, 0, 0, 0});
    m.def(
        "noise_fill",
        [](uint64_t seed, double std, Out1 out) {
            sf_noise g;
            sf_noise_seed(&g, seed);
            nb::gil_scoped_release nogil;
            sf_noise_fill(&g, std, out.data(), out.shape(0));
        },
        nb::arg("seed"), nb::arg("std"), nb::arg("out"),
        "White Gaussian noise of standard deviation std from seed into out (snapff/noise.h).");
    m.def("plant_process", &plant_process, nb::arg("blocks"), nb::arg("u"), nb::arg("y"));
    m.def("sos_process", &sos_process, nb::arg("sos"), nb::arg("x"), nb::arg("y"));
    m.def("modal_blocks", &modal_blocks, nb::arg("mass"), nb::arg("modes"), nb::arg("ts"),
          nb::arg("out"));
    m.def("set_core_error", [](nb::handle core) {
        core_error = core.ptr();
        Py_INCREF(core_error);  // kept for the life of the process
    });

    nb::exception<FilterBusy>(m, "FilterBusy", PyExc_RuntimeError);
    nb::class_<FF>(m, "FF", "The Fig. 8 feedforward filter (C core). Use snapff.SnapFeedforward.")
        .def("__init__",
             [](FF *self, double mass, double snap_gain, double ts, int snap_source, unsigned delay,
                double viscous, double coulomb, double jerk_gain, double offset, double coulomb_velocity) {
                 new (self) FF();
                 sf_ff_config c{mass, snap_gain, ts, static_cast<sf_ff_snap_source>(snap_source), delay,
                                viscous, coulomb, jerk_gain, offset, coulomb_velocity};
                 check(sf_ff_init(&self->ff, &c), "feedforward");
             },
             nb::arg("mass"), nb::arg("snap_gain"), nb::arg("ts"), nb::arg("snap_source"),
             nb::arg("measurement_delay"), nb::arg("viscous"), nb::arg("coulomb"), nb::arg("jerk_gain"),
             nb::arg("offset"), nb::arg("coulomb_velocity"))
        .def_prop_ro("lag", [](const FF &s) { return s.ff.lag; })
        .def("reset", [](FF &s) { not_busy(s); sf_ff_reset(&s.ff); })
        .def("state",
             [](const FF &s) {
                 not_busy(s);
                 return nb::bytes(reinterpret_cast<const char *>(&s.ff), sizeof(sf_ff));
             },
             "The filter's bytes (configuration and state), for pickling (this build's layout).")
        .def("set_state",
             [](FF &s, nb::bytes state) {
                 not_busy(s);
                 if (state.size() != sizeof(sf_ff)) throw nb::value_error("not a filter of this build of snapff");
                 std::memcpy(&s.ff, state.c_str(), sizeof(sf_ff));
             },
             nb::arg("state"))
        .def("step",
             [](FF &s, double acc, double snap, double jerk) {
                 not_busy(s);
                 sf_ff_out o;
                 sf_ff_step_jerk(&s.ff, acc, jerk, snap, &o);
                 return nb::make_tuple(o.force, o.position, o.velocity);
             },
             nb::arg("acc"), nb::arg("snap") = 0.0, nb::arg("jerk") = 0.0)
        .def("process",
             [](FF &s, In1 acc, std::optional<In1> snap, Out1 force, Out1 position, Out1 velocity,
                std::optional<In1> jerk) {
                 const size_t n = acc.shape(0);
                 if ((snap && snap->shape(0) != n) || (jerk && jerk->shape(0) != n) || force.shape(0) != n ||
                     position.shape(0) != n || velocity.shape(0) != n)
                     throw nb::value_error("arrays differ in length");
                 const double *ps = snap ? snap->data() : nullptr;
                 const double *pj = jerk ? jerk->data() : nullptr;
                 not_busy(s);
                 s.busy = true;  // with the GIL: no other call can be between its check and here
                 {
                     nb::gil_scoped_release nogil;
                     sf_ff_process_jerk(&s.ff, acc.data(), pj, ps, force.data(), position.data(), velocity.data(),
                                        n);
                 }
                 s.busy = false;
             },
             nb::arg("acc"), nb::arg("snap").none(), nb::arg("force"), nb::arg("position"),
             nb::arg("velocity"), nb::arg("jerk").none() = nb::none());
    m.attr("FF_MAX_DELAY") = SF_FF_DELAY_LINE - 2;
    m.attr("FF_TS_MIN") = SF_FF_TS_MIN;
    m.attr("FF_TS_MAX") = SF_FF_TS_MAX;
    m.attr("FF_ACC_MAX") = SF_FF_ACC_MAX;

    add_planner(m);
    add_design(m);
}
