// The planner from Python: snapff.Profile's base type and snapff.plan's fast path, in raw
// CPython API beside nanobind. Why it is not a plain nanobind wrapper: a planner call from
// Python costs 0.2-0.3 us this way (make bench: bench/bench_plan.py), about half of what it
// cost through a nanobind class and a Python frame. The rest of the binding (core.cpp) is
// plain nanobind wrappers.
#include <cmath>
#include <cstring>
#include <string>

#include "common.h"

namespace snapff_binding {

namespace {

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

PyObject *get_from_state(PyObject *s, void *) { return PyBool_FromLong(plan_in(s).from_state); }
PyObject *get_outside(PyObject *s, void *) { return PyLong_FromUnsignedLong(plan_in(s).outside); }
PyObject *get_target(PyObject *s, void *) { return PyFloat_FromDouble(plan_in(s).target); }
PyObject *get_start(PyObject *s, void *) {
    const sf_plan &p = plan_in(s);
    return Py_BuildValue("(dddd)", p.start_position, p.start_velocity, p.start_acceleration, p.start_jerk);
}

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
    {"from_state", get_from_state, nullptr, "True for a plan from a state (snapff.plan_from, snapff.stop).", nullptr},
    {"_outside", get_outside, nullptr, "The core's SF_PLAN_OUTSIDE_* bits.", nullptr},
    {"target", get_target, nullptr, "Where the move comes to rest [m] (absolute).", nullptr},
    {"start", get_start, nullptr, "The start state (position, velocity, acceleration, jerk); rest at 0 for plan().",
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

}  // namespace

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
        "plan_from_new",
        [](nb::handle cls, double p, double v, double a, double j, double target, double v_max, double a_max,
           double j_max, double d_max, double ts, bool stop) -> nb::object {
            nb::object obj = plan_alloc(plan_subclass(cls));
            const sf_plan_limits lim{1.0, v_max, a_max, j_max, d_max, ts};
            const sf_plan_start st{p, v, a, j};
            sf_status s;
            {
                nb::gil_scoped_release nogil;
                s = stop ? sf_plan_stop(&plan_of(obj), &st, &lim) : sf_plan_from(&plan_of(obj), &st, target, &lim);
            }
            return s ? nb::cast(static_cast<int>(s)) : obj;
        },
        nb::arg("cls"), nb::arg("p"), nb::arg("v"), nb::arg("a"), nb::arg("j"), nb::arg("target"), nb::arg("v_max"),
        nb::arg("a_max"), nb::arg("j_max"), nb::arg("d_max"), nb::arg("ts"), nb::arg("stop"),
        "A new instance of cls holding sf_plan_from's (or, stop, sf_plan_stop's) plan, or the core's status.");
    m.def(
        "plan_least_time",
        [](double p, double v, double a, double target, double v_max, double a_max, double j_max,
           bool stop) -> nb::object {
            const sf_plan_limits lim{1.0, v_max, a_max, j_max, INFINITY, 1.0};
            const sf_plan_start st{p, v, a, 0.0};
            sf_real t = 0;
            const sf_status s = sf_plan_least_time(&st, target, &lim, stop ? 1 : 0, &t);
            return s ? nb::cast(static_cast<int>(s)) : nb::cast(static_cast<double>(t));
        },
        nb::arg("p"), nb::arg("v"), nb::arg("a"), nb::arg("target"), nb::arg("v_max"), nb::arg("a_max"),
        nb::arg("j_max"), nb::arg("stop"),
        "sf_plan_least_time: the continuous least time [s] (a float), or the core's status (an int).");
    m.def(
        "plan_eval",
        [](nb::handle plan, int64_t k) {
            sf_plan_state o;
            sf_plan_eval(&plan_of(plan), k, &o);
            return nb::make_tuple(o.position, o.velocity, o.acceleration, o.jerk, o.snap);
        },
        nb::arg("plan"), nb::arg("k"), "sf_plan_eval: (position, velocity, acceleration, jerk, snap) at sample k.");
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

}  // namespace snapff_binding
