// Thin nanobind layer over the C core: arrays in, arrays out, no logic of its own.
// Shapes and contiguity are checked here (they are the binding's own business); values are
// checked once per layer: by the core (its _init / _compute return a status) and by the
// Python package, which checks before it calls in, or, on the planner's hot path, explains
// a status the core returned.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

extern "C" {
#include "snapff/feedforward.h"
#include "snapff/filter.h"
#include "snapff/loop.h"
#include "snapff/plan.h"
#include "snapff/plant.h"
#include "snapff/sampler.h"
#include "snapff/status.h"
#include "page_limits.h"
}

namespace nb = nanobind;

using In1 = nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using In2 = nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using In3 = nb::ndarray<const double, nb::ndim<3>, nb::c_contig, nb::device::cpu>;
using Out1 = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using Out2 = nb::ndarray<double, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

namespace {

// snapff.CoreError, handed over by the package at import.
PyObject *core_error = PyExc_RuntimeError;

// The one mapping of core status codes to exceptions: the Python layer checks values
// first, so a refusal by the core is a bug, raised as snapff.CoreError.
void check(sf_status st, const char *what) {
    if (st != SF_OK) {
        PyErr_SetString(core_error, (std::string(what) + ": " + sf_status_str(st)).c_str());
        throw nb::python_error();
    }
}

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
              double quantum, double force_limit, std::optional<Out2> error,
              std::optional<Out2> measured_error, std::optional<Out2> control,
              std::optional<Out2> output, std::optional<Out2> open_loop_error) {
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
        cfg[l].quantum = quantum;
        cfg[l].force_limit = force_limit;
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

// ---- planner -------------------------------------------------------------------------
// PlanBase is a plain CPython type, not a nanobind class, holding the core's plan inline:
// a Profile (its Python subclass) is then created and freed as a plain object, without
// nanobind's instance registry. It and snapff.plan (plan_function below) are the planner's
// hot path from Python; every check of the values is the core's or the package's.

struct PlanObject {
    PyObject_HEAD
    sf_plan p;
};

PyTypeObject *plan_type = nullptr;  // PlanBase, created at import

const sf_plan &plan_in(PyObject *self) { return reinterpret_cast<PlanObject *>(self)->p; }

// The plan inside a PlanBase instance.
sf_plan &plan_of(nb::handle h) {
    if (!PyObject_TypeCheck(h.ptr(), plan_type)) throw nb::type_error("expected a Profile (a PlanBase)");
    return reinterpret_cast<PlanObject *>(h.ptr())->p;
}

// cls as a subclass of PlanBase.
PyTypeObject *plan_subclass(nb::handle cls) {
    if (!PyType_Check(cls.ptr()) || !PyType_IsSubtype(reinterpret_cast<PyTypeObject *>(cls.ptr()), plan_type))
        throw nb::type_error("expected a subclass of PlanBase");
    return reinterpret_cast<PyTypeObject *>(cls.ptr());
}

// No checks here: the core checks every limit and returns its status (0 = planned), which
// the Python layer turns into a message naming the field.
int compute(sf_plan &plan, double distance, double v_max, double a_max, double j_max, double d_max,
            double ts) {
    const sf_plan_limits lim{distance, v_max, a_max, j_max, d_max, ts};
    return static_cast<int>(sf_plan_compute(&plan, &lim));
}

PyObject *real_or_none(double v) {
    if (std::isfinite(v)) return PyFloat_FromDouble(v);
    Py_RETURN_NONE;
}

PyObject *get_order(PyObject *s, void *) { return PyLong_FromLong(plan_in(s).order); }
PyObject *get_ts(PyObject *s, void *) { return PyFloat_FromDouble(plan_in(s).ts); }
PyObject *get_distance(PyObject *s, void *) { return PyFloat_FromDouble(plan_in(s).distance); }
PyObject *get_total_samples(PyObject *s, void *) { return PyLong_FromLongLong(plan_in(s).total_samples); }
PyObject *get_phase_samples(PyObject *s, void *) {
    const sf_plan &p = plan_in(s);
    PyObject *t = PyTuple_New(p.n_phases);
    for (int i = 0; t && i < p.n_phases; ++i) {
        PyObject *n = PyLong_FromLongLong(p.phase_samples[i]);
        if (!n) {
            Py_DECREF(t);
            return nullptr;
        }
        PyTuple_SET_ITEM(t, i, n);
    }
    return t;
}
PyObject *get_peak_velocity(PyObject *s, void *) { return PyFloat_FromDouble(plan_in(s).peak_velocity); }
PyObject *get_peak_acceleration(PyObject *s, void *) { return PyFloat_FromDouble(plan_in(s).peak_acceleration); }
PyObject *get_peak_jerk(PyObject *s, void *) { return real_or_none(plan_in(s).peak_jerk); }
PyObject *get_peak_snap(PyObject *s, void *) { return real_or_none(plan_in(s).peak_snap); }
PyObject *get_final_position(PyObject *s, void *) { return PyFloat_FromDouble(plan_in(s).final_position); }

PyGetSetDef plan_getset[] = {
    {"order", get_order, nullptr, "4, 3 or 2.", nullptr},
    {"ts", get_ts, nullptr, "Sample time [s].", nullptr},
    {"distance", get_distance, nullptr, "Signed move [m].", nullptr},
    {"total_samples", get_total_samples, nullptr, "Samples from the start of the move to standstill.", nullptr},
    {"phase_samples", get_phase_samples, nullptr, "Length of each of the 15, 7 or 3 phases [samples].", nullptr},
    {"peak_velocity", get_peak_velocity, nullptr, "Peak velocity [m/s].", nullptr},
    {"peak_acceleration", get_peak_acceleration, nullptr, "Peak acceleration [m/s^2].", nullptr},
    {"peak_jerk", get_peak_jerk, nullptr, "Peak jerk [m/s^3]; None in 2nd order.", nullptr},
    {"peak_snap", get_peak_snap, nullptr, "Peak snap [m/s^4]; None below 4th order.", nullptr},
    {"final_position", get_final_position, nullptr, "Closed-form position at the end of the last phase [m].",
     nullptr},
    {nullptr, nullptr, nullptr, nullptr, nullptr},
};

PyType_Slot plan_slots[] = {
    {Py_tp_doc, (void *)"The core's plan, inline: the base of snapff.Profile (see there)."},
    {Py_tp_getset, plan_getset},
    {Py_tp_new, (void *)PyType_GenericNew},  // a zeroed plan; Profile.__init__ plans it
    {0, nullptr},
};

PyType_Spec plan_spec = {"snapff._core.PlanBase", sizeof(PlanObject), 0, Py_TPFLAGS_DEFAULT | Py_TPFLAGS_BASETYPE,
                         plan_slots};

// A new, zeroed instance of cls (a PlanBase subclass).
nb::object plan_alloc(PyTypeObject *cls) {
    PyObject *obj = cls->tp_alloc(cls, 0);
    if (!obj) throw nb::python_error();
    return nb::steal(obj);
}

// snapff.plan and Profile.compute are builtins with a fast path: a call
//   plan(distance, v_max, a_max[, j_max[, d_max]], ts=ts)
//   profile.compute(distance, v_max, a_max[, j_max[, d_max]], ts=ts)
// with Python floats or ints (None for an omitted bound) plans here in one call. Every other
// call (any other keyword, other number types), and every move the core refuses, goes as it
// came to `checked`, the package's Python version with the same signature, which converts,
// checks and names the field in its message.
//
// Each is made at import (plan_function, compute_method). A FastPath holds the function's
// definition, which CPython reads for as long as the function exists, so it is never freed;
// making one again (importlib.reload of snapff.setpoint) makes a new FastPath, and the
// functions of every generation call the newest `checked`.
struct FastPath {
    PyObject *checked = nullptr;  // a strong reference
    std::string doc;
    PyMethodDef def{};
};
FastPath *plan_path = nullptr, *compute_path = nullptr;
PyTypeObject *plan_class = nullptr;  // what snapff.plan returns: snapff.Profile (a strong reference)

// The limits of a call in the fast path's form, or false: Python floats and ints (not bools,
// an int too large for a double neither), and the float subclasses defined in C (numpy.float64),
// whose value is the float's own; a subclass defined in Python (a heap type) may override
// __float__, which the checked path's float() would call, so it takes that path.
bool fast_limits(PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames, sf_plan_limits &lim) {
    double v[6] = {0, 0, 0, INFINITY, INFINITY, 0};  // in sf_plan_limits' order
    if (!(nargs >= 3 && nargs <= 5 && kwnames && PyTuple_GET_SIZE(kwnames) == 1 &&
          PyUnicode_CompareWithASCIIString(PyTuple_GET_ITEM(kwnames, 0), "ts") == 0))
        return false;
    for (Py_ssize_t i = 0; i <= nargs; ++i) {  // args[nargs] is ts
        PyObject *const a = args[i];
        double &to = v[i == nargs ? 5 : i];
        if (PyFloat_CheckExact(a) || (PyFloat_Check(a) && !PyType_HasFeature(Py_TYPE(a), Py_TPFLAGS_HEAPTYPE))) {
            to = PyFloat_AS_DOUBLE(a);
        } else if (PyLong_CheckExact(a)) {  // as float(a) rounds it; an overflow takes the slow path
            to = PyLong_AsDouble(a);
            if (to == -1.0 && PyErr_Occurred()) {
                PyErr_Clear();
                return false;
            }
        } else if (!(a == Py_None && i >= 3 && i < nargs)) {
            return false;
        }
    }
    lim = sf_plan_limits{v[0], v[1], v[2], v[3], v[4], v[5]};
    return true;
}

PyObject *plan_fast(PyObject * /* the _core module */, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames) {
    sf_plan_limits lim;
    if (fast_limits(args, nargs, kwnames, lim)) {
        PyObject *const obj = plan_class->tp_alloc(plan_class, 0);
        if (!obj || sf_plan_compute(&reinterpret_cast<PlanObject *>(obj)->p, &lim) == SF_OK) return obj;
        Py_DECREF(obj);
    }
    return PyObject_Vectorcall(plan_path->checked, args, static_cast<size_t>(nargs), kwnames);
}

PyObject *compute_fast(PyObject *self, PyObject *const *args, Py_ssize_t nargs, PyObject *kwnames) {
    sf_plan_limits lim;
    if (fast_limits(args, nargs, kwnames, lim) &&
        sf_plan_compute(&reinterpret_cast<PlanObject *>(self)->p, &lim) == SF_OK)
        Py_RETURN_NONE;
    // checked(self, *args, **kwargs): self before the arguments (on the stack for the usual
    // few, else on the heap; no C++ exception may leave a function CPython calls)
    const Py_ssize_t n = 1 + nargs + (kwnames ? PyTuple_GET_SIZE(kwnames) : 0);
    PyObject *few[16];
    PyObject **all = n <= 16 ? few : static_cast<PyObject **>(PyMem_Malloc(static_cast<size_t>(n) * sizeof(PyObject *)));
    if (!all) return PyErr_NoMemory();
    all[0] = self;
    std::copy(args, args + (n - 1), all + 1);
    PyObject *const result = PyObject_Vectorcall(compute_path->checked, all, static_cast<size_t>(1 + nargs), kwnames);
    if (all != few) PyMem_Free(all);
    return result;
}

using FastCall = PyObject *(*)(PyObject *, PyObject *const *, Py_ssize_t, PyObject *);  // METH_FASTCALL | METH_KEYWORDS

// A new FastPath for checked, the newest of its name: its docstring (none under python -OO)
// under the signature line that makes inspect.signature and help() show the parameters.
PyMethodDef *fast_path(FastPath *&newest, nb::handle checked, const char *name, const char *signature, FastCall fn) {
    nb::object doc = checked.attr("__doc__");
    auto *f = new FastPath;
    f->doc = std::string(name) + signature + "\n--\n\n";
    if (PyUnicode_Check(doc.ptr())) f->doc += nb::str(doc).c_str();
    f->def = {name, reinterpret_cast<PyCFunction>(reinterpret_cast<void (*)(void)>(fn)), METH_FASTCALL | METH_KEYWORDS,
              f->doc.c_str()};
    f->checked = checked.inc_ref().ptr();
    if (newest) Py_CLEAR(newest->checked);  // its definition stays: a function made from it may live on
    newest = f;
    return &f->def;
}

void add_planner(nb::module_ &m) {
    plan_type = reinterpret_cast<PyTypeObject *>(PyType_FromSpec(&plan_spec));
    if (!plan_type) throw nb::python_error();
    m.attr("PlanBase") = nb::handle(reinterpret_cast<PyObject *>(plan_type));  // the module holds it

    m.def(
        "plan_function",
        [m](nb::handle cls, nb::handle checked) -> nb::object {
            PyTypeObject *const tp = plan_subclass(cls);
            nb::object module = checked.attr("__module__");
            PyMethodDef *def =
                fast_path(plan_path, checked, "plan", "(distance, v_max, a_max, j_max=None, d_max=None, *, ts)", plan_fast);
            Py_INCREF(tp);
            Py_XDECREF(reinterpret_cast<PyObject *>(plan_class));
            plan_class = tp;
            PyObject *fn = PyCFunction_NewEx(def, m.ptr(), module.ptr());
            if (!fn) throw nb::python_error();
            return nb::steal(fn);
        },
        nb::arg("cls"), nb::arg("checked"),
        "snapff.plan: a builtin that plans Python floats and ints into a new cls (a PlanBase subclass) in one\n"
        "call and passes every other call, and every refusal, to checked (same signature, same\n"
        "docstring).");
    m.def(
        "compute_method",
        [](nb::handle cls, nb::handle checked) -> nb::object {
            PyTypeObject *const tp = plan_subclass(cls);
            PyMethodDef *def = fast_path(compute_path, checked, "compute",
                                         "($self, distance, v_max, a_max, j_max=None, d_max=None, *, ts)", compute_fast);
            PyObject *fn = PyDescr_NewMethod(tp, def);  // a method of cls, as a def in its class body
            if (!fn) throw nb::python_error();
            return nb::steal(fn);
        },
        nb::arg("cls"), nb::arg("checked"),
        "Profile.compute: a method of cls (a PlanBase subclass) that plans Python floats and ints in\n"
        "place in one call and passes every other call, and every refusal, to checked(self, ...)\n"
        "(same signature, same docstring).");
    m.def(
        "plan_new",
        [](nb::handle cls, double distance, double v_max, double a_max, double j_max, double d_max,
           double ts) -> nb::object {
            nb::object obj = plan_alloc(plan_subclass(cls));
            const int st = compute(plan_of(obj), distance, v_max, a_max, j_max, d_max, ts);
            return st ? nb::cast(st) : obj;
        },
        nb::arg("cls"), nb::arg("distance").noconvert(), nb::arg("v_max").noconvert(), nb::arg("a_max").noconvert(),
        nb::arg("j_max").noconvert(), nb::arg("d_max").noconvert(), nb::arg("ts").noconvert(),
        "A new instance of cls (a PlanBase subclass) holding a new plan, or the core's status (an\n"
        "int) when it refuses the limits. Floats only (no conversion): the package converts anything\n"
        "else after checking it.");
    m.def(
        "plan_compute",
        [](nb::handle plan, double distance, double v_max, double a_max, double j_max, double d_max, double ts) {
            return compute(plan_of(plan), distance, v_max, a_max, j_max, d_max, ts);
        },
        nb::arg("plan"), nb::arg("distance").noconvert(), nb::arg("v_max").noconvert(), nb::arg("a_max").noconvert(),
        nb::arg("j_max").noconvert(), nb::arg("d_max").noconvert(), nb::arg("ts").noconvert(),
        "Plan in place; returns the core's status (0: planned). Floats only.");
    m.def(
        "plan_state",
        [](nb::handle plan) { return nb::bytes(reinterpret_cast<const char *>(&plan_of(plan)), sizeof(sf_plan)); },
        nb::arg("plan"), "The plan's bytes, for pickling (this build's layout).");
    m.def(
        "plan_restore",
        [](nb::handle cls, nb::bytes state) -> nb::object {
            if (state.size() != sizeof(sf_plan)) throw nb::value_error("not a plan of this build of snapff");
            nb::object obj = plan_alloc(plan_subclass(cls));
            std::memcpy(&plan_of(obj), state.c_str(), sizeof(sf_plan));
            return obj;
        },
        nb::arg("cls"), nb::arg("state"), "A new instance of cls holding the plan of plan_state's bytes.");
    m.def(
        "plan_scaled",
        [](nb::handle cls, nb::handle src, double distance) -> nb::object {
            // a new instance of cls with src's phases moving `distance`, or the status
            const sf_plan &from = plan_of(src);
            nb::object obj = plan_alloc(plan_subclass(cls));
            const int st = static_cast<int>(sf_plan_scale(&plan_of(obj), &from, distance));
            return st ? nb::cast(st) : obj;
        },
        nb::arg("cls"), nb::arg("src"), nb::arg("distance"),
        "A new instance of cls with src's phases moving `distance` instead, or the core's status.");
    m.def(
        "plan_sample_into",
        [](nb::handle plan, int64_t start, Out1 pos, Out1 vel, Out1 acc, Out1 jerk, Out1 snap) {
            const size_t n = pos.shape(0);
            if (vel.shape(0) != n || acc.shape(0) != n || jerk.shape(0) != n || snap.shape(0) != n)
                throw nb::value_error("arrays differ in length");
            sf_sampler sm;
            check(sf_sampler_init(&sm, &plan_of(plan), start), "sampler");
            nb::gil_scoped_release nogil;
            sf_sampler_process(&sm, pos.data(), vel.data(), acc.data(), jerk.data(), snap.data(), n);
        },
        nb::arg("plan"), nb::arg("start"), nb::arg("position"), nb::arg("velocity"), nb::arg("acceleration"),
        nb::arg("jerk"), nb::arg("snap"));
}

struct FF {
    sf_ff ff;
};

// The section cascade and the closed loop as objects, for callers (and the property tests)
// that run them sample by sample.
struct SOS {
    sf_sos s;
};

struct Loop {
    sf_loop l;
};

double *opt_out(std::optional<Out1> &a, size_t n) {
    if (!a) return nullptr;
    if (a->shape(0) != n) throw nb::value_error("an output differs in length from r");
    return a->data();
}

}  // namespace

void register_table(nb::module_ &m);  // bindings/table.cpp: the CSV readers' fast path

NB_MODULE(_core, m) {
    m.doc() = "snapff C core (per-sample loops); use the snapff package, not this module.";
    register_table(m);
    m.attr("PLANT_MAX_BLOCKS") = SF_PLANT_MAX_BLOCKS;
    m.attr("SOS_MAX_SECTIONS") = SF_SOS_MAX_SECTIONS;
    m.attr("LOOP_MAX_DELAY") = SF_LOOP_DELAY_LINE - 1;
    m.attr("MAX_DELAY") = SF_MAX_DELAY;  // the measurement delay every part holds (status.h)
    m.attr("PAGE_MAX_MODES") = PAGE_MAX_MODES;  // web/page_limits.h
    m.def("loop_run", &loop_run, nb::arg("blocks"), nb::arg("sos"), nb::arg("r"), nb::arg("f"),
          nb::arg("noise").none(), nb::arg("delay"), nb::arg("quantum"), nb::arg("force_limit"),
          nb::arg("error").none(), nb::arg("measured_error").none(), nb::arg("control").none(),
          nb::arg("output").none(), nb::arg("open_loop_error").none());
    m.def("plant_process", &plant_process, nb::arg("blocks"), nb::arg("u"), nb::arg("y"));
    m.def("sos_process", &sos_process, nb::arg("sos"), nb::arg("x"), nb::arg("y"));
    m.def("modal_blocks", &modal_blocks, nb::arg("mass"), nb::arg("modes"), nb::arg("ts"),
          nb::arg("out"));
    m.def("set_core_error", [](nb::handle core) {
        core_error = core.ptr();
        Py_INCREF(core_error);  // kept for the life of the process
    });

    nb::class_<FF>(m, "FF", "The Fig. 8 feedforward filter (C core). Use snapff.SnapFeedforward.")
        .def("__init__",
             [](FF *self, double mass, double snap_gain, double ts, int snap_source, unsigned delay,
                double viscous, double coulomb) {
                 new (self) FF();
                 sf_ff_config c{mass, snap_gain, ts, static_cast<sf_ff_snap_source>(snap_source), delay,
                                viscous, coulomb};
                 check(sf_ff_init(&self->ff, &c), "feedforward");
             },
             nb::arg("mass"), nb::arg("snap_gain"), nb::arg("ts"), nb::arg("snap_source"),
             nb::arg("measurement_delay"), nb::arg("viscous"), nb::arg("coulomb"))
        .def_prop_ro("lag", [](const FF &s) { return s.ff.lag; })
        .def("reset", [](FF &s) { sf_ff_reset(&s.ff); })
        .def("state", [](const FF &s) { return nb::bytes(reinterpret_cast<const char *>(&s.ff), sizeof(sf_ff)); },
             "The filter's bytes (configuration and state), for pickling (this build's layout).")
        .def("set_state",
             [](FF &s, nb::bytes state) {
                 if (state.size() != sizeof(sf_ff)) throw nb::value_error("not a filter of this build of snapff");
                 std::memcpy(&s.ff, state.c_str(), sizeof(sf_ff));
             },
             nb::arg("state"))
        .def("step",
             [](FF &s, double acc, double snap) {
                 sf_ff_out o;
                 sf_ff_step(&s.ff, acc, snap, &o);
                 return nb::make_tuple(o.force, o.position, o.velocity);
             },
             nb::arg("acc"), nb::arg("snap") = 0.0)
        .def("process",
             [](FF &s, In1 acc, std::optional<In1> snap, Out1 force, Out1 position, Out1 velocity) {
                 const size_t n = acc.shape(0);
                 if ((snap && snap->shape(0) != n) || force.shape(0) != n || position.shape(0) != n ||
                     velocity.shape(0) != n)
                     throw nb::value_error("arrays differ in length");
                 const double *ps = snap ? snap->data() : nullptr;
                 nb::gil_scoped_release nogil;
                 sf_ff_process(&s.ff, acc.data(), ps, force.data(), position.data(), velocity.data(), n);
             },
             nb::arg("acc"), nb::arg("snap").none(), nb::arg("force"), nb::arg("position"),
             nb::arg("velocity"));
    m.attr("FF_MAX_DELAY") = SF_FF_DELAY_LINE - 2;
    m.attr("FF_TS_MIN") = SF_FF_TS_MIN;
    m.attr("FF_TS_MAX") = SF_FF_TS_MAX;
    m.attr("FF_ACC_MAX") = SF_FF_ACC_MAX;

    nb::class_<SOS>(m, "SOS", "A cascade of second-order sections (C core), rows b0 b1 b2 a1 a2.")
        .def("__init__",
             [](SOS *self, nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu> sos) {
                 if (sos.shape(1) != 5) throw nb::value_error("sos must be (ns, 5)");
                 new (self) SOS();
                 sf_sos_config cfg;
                 fill_sos(cfg, sos.data(), sos.shape(0));
                 check(sf_sos_init(&self->s, &cfg), "sos");
             },
             nb::arg("sos"))
        .def("reset", [](SOS &s) { sf_sos_reset(&s.s); })
        .def("step", [](SOS &s, double x) { return sf_sos_step(&s.s, x); }, nb::arg("x"))
        .def("process",
             [](SOS &s, In1 x, Out1 y) {
                 if (y.shape(0) != x.shape(0)) throw nb::value_error("y must have the length of x");
                 nb::gil_scoped_release nogil;
                 sf_sos_process(&s.s, x.data(), y.data(), x.shape(0));
             },
             nb::arg("x"), nb::arg("y"));

    nb::class_<Loop>(m, "Loop", "One closed loop (C core): blocks (nb, 8), sos (ns, 5).")
        .def("__init__",
             [](Loop *self, nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu> blocks,
                nb::ndarray<const double, nb::ndim<2>, nb::c_contig, nb::device::cpu> sos, unsigned delay,
                double quantum, double force_limit) {
                 if (blocks.shape(1) != 8 || sos.shape(1) != 5)
                     throw nb::value_error("blocks must be (nb, 8) and sos (ns, 5)");
                 new (self) Loop();
                 sf_loop_config cfg;
                 fill_plant(cfg.plant, blocks.data(), blocks.shape(0));
                 fill_sos(cfg.controller, sos.data(), sos.shape(0));
                 cfg.delay = delay;
                 cfg.quantum = quantum;
                 cfg.force_limit = force_limit;
                 check(sf_loop_init(&self->l, &cfg), "loop");
             },
             nb::arg("blocks"), nb::arg("sos"), nb::arg("delay"), nb::arg("quantum"), nb::arg("force_limit"))
        .def("reset", [](Loop &s) { sf_loop_reset(&s.l); })
        .def("step",
             [](Loop &s, double r, double f, double noise) {
                 sf_loop_out o;
                 sf_loop_step(&s.l, r, f, noise, &o);
                 return nb::make_tuple(o.error, o.measured_error, o.control, o.output, o.open_loop_error);
             },
             nb::arg("r"), nb::arg("f"), nb::arg("noise") = 0.0)
        .def("process",
             [](Loop &s, In1 r, In1 f, std::optional<In1> noise, std::optional<Out1> error,
                std::optional<Out1> measured_error, std::optional<Out1> control, std::optional<Out1> output,
                std::optional<Out1> open_loop_error) {
                 const size_t n = r.shape(0);
                 if (f.shape(0) != n || (noise && noise->shape(0) != n))
                     throw nb::value_error("r, f and noise differ in length");
                 const sf_loop_signals sig{opt_out(error, n), opt_out(measured_error, n), opt_out(control, n),
                                           opt_out(output, n), opt_out(open_loop_error, n)};
                 const double *pn = noise ? noise->data() : nullptr;
                 nb::gil_scoped_release nogil;
                 sf_loop_process(&s.l, r.data(), f.data(), pn, &sig, n);
             },
             nb::arg("r"), nb::arg("f"), nb::arg("noise").none(), nb::arg("error").none(),
             nb::arg("measured_error").none(), nb::arg("control").none(), nb::arg("output").none(),
             nb::arg("open_loop_error").none());

    add_planner(m);
}
