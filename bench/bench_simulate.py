"""Closed-loop simulation speed on the reference axis, against the peers in the same run.

snapff.simulate (one loop, C core, called from Python) at N = 1e4 .. 1e7 with all signals,
with the servo error only, and into a caller's array; scipy lfilter on the closed loop's
minimal transfer functions (the fastest peer, but see its error), python-control
forced_response and scipy dlsim on the same discrete loop (state space). Then the fixed cost
of one call, simulate_batch on one core, and the accuracy of each against long-double
arithmetic. Medians of repeats; ratios against lfilter measured in the same run.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
import warnings

import control
import numpy as np
import scipy.signal

import snapff
from snapff.simulate import SIGNALS

warnings.simplefilter("ignore")  # python-control's notes on its numerics

TS = 0.25e-3


def axis():
    return snapff.ModalPlant(10.0, [snapff.Mode(600, 0.02, 1.0), snapff.Mode(1100, 0.02, -1.0),
                                    snapff.Mode(2500, 0.02, 1.0)])


def signals(n):
    """Back-and-forth Table I moves, tiled to n samples: r by block I, f = m a."""
    move = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS).sample(pre=50, post=200).acceleration
    a = np.resize(np.concatenate([move, -move]), n)
    return snapff.zoh_position(a, TS), 10.0 * a


def peer_loops(plant, ctrl):
    """The same discrete loop for the peers: minimal S = 1/(1 + C P) (from r) and S P (from f),
    12 states each; one two-input state space e = S r - S P f, and both as transfer functions."""
    p = plant.discretize(TS).to_control()
    c = control.ss(ctrl.to_control())
    s = control.feedback(control.ss([], [], [], [[1.0]], dt=TS), c * p)
    sp = control.feedback(p, c)
    cl = control.append(s, -sp)
    cl = control.ss(cl.A, cl.B, cl.C.sum(axis=0, keepdims=True), cl.D.sum(axis=0, keepdims=True), TS)
    tf_s = scipy.signal.ss2tf(s.A, s.B, s.C, s.D)
    tf_sp = scipy.signal.ss2tf(sp.A, sp.B, sp.C, sp.D)
    return cl, (tf_s[0][0], tf_s[1]), (tf_sp[0][0], tf_sp[1])


def timed(fn, repeats):
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts), out


def cpu_name():
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def fixed_cost(plant, ctrl, cl):
    """One call on 10 samples: what a call costs beyond its samples (medians of many calls)."""
    r = np.zeros(10)
    dplant = plant.discretize(TS)
    rows = []
    for label, fn in (("snapff simulate, ModalPlant [python]", lambda: snapff.simulate(plant, ctrl, r, r)),
                      ("snapff simulate, DiscretePlant [python]", lambda: snapff.simulate(dplant, ctrl, r, r)),
                      ("python-control forced_response", lambda: control.forced_response(
                          cl, np.arange(10) * TS, np.vstack([r, r])))):
        per = []
        for _ in range(7):
            t0 = time.perf_counter()
            for _ in range(200):
                fn()
            per.append((time.perf_counter() - t0) / 200)
        rows.append((label, statistics.median(per)))
    print("\nfixed cost of one call (10 samples), median of 7 x 200 calls")
    for label, t in rows:
        print(f"  {label:44s} {t * 1e6:9.1f} us")


def main():
    plant = axis()
    ctrl = snapff.pd_lowpass(plant, 80.0, TS)
    cl, (b_s, a_s), (b_sp, a_sp) = peer_loops(plant, ctrl)
    print(f"machine: {platform.machine()}, {cpu_name()}, {os.cpu_count()} cores; numpy {np.__version__}, "
          f"scipy {scipy.__version__}, control {control.__version__}")
    print(f"reference axis: rigid body + 3 modes, PD+lead+low-pass (2 sections), ts = {TS * 1e3} ms")
    print("[python] = called from Python through the binding; peers run in the same process")
    for n in (10_000, 100_000, 1_000_000, 10_000_000):
        r, f = signals(n)
        reps = {10_000: 21, 100_000: 11, 1_000_000: 7, 10_000_000: 3}[n]
        out = {"error": np.empty(n)}
        out_all = {name: np.empty(n) for name in SIGNALS}
        t_all, res = timed(lambda: snapff.simulate(plant, ctrl, r, f), reps)
        t_all_out, _ = timed(lambda: snapff.simulate(plant, ctrl, r, f, out=out_all), reps)
        t_err, _ = timed(lambda: snapff.simulate(plant, ctrl, r, f, signals=("error",)), reps)
        t_out, _ = timed(lambda: snapff.simulate(plant, ctrl, r, f, signals=("error",), out=out), reps)
        t_lf, lf = timed(lambda: scipy.signal.lfilter(b_s, a_s, r) - scipy.signal.lfilter(b_sp, a_sp, f), reps)
        rows = [("snapff simulate, all 5 signals [python]", t_all, res.error),
                ("snapff simulate, all 5 into out= [python]", t_all_out, out_all["error"]),
                ("snapff simulate, error only [python]", t_err, None),
                ("snapff simulate, error into out= [python]", t_out, out["error"]),
                ("scipy lfilter (transfer functions)", t_lf, lf)]
        e_ref = res.error
        if n <= 1_000_000:
            peer_reps = 3 if n <= 100_000 else 1
            t_pc, pc = timed(lambda: control.forced_response(cl, np.arange(n) * TS, np.vstack([r, f])), peer_reps)
            dl = scipy.signal.dlti(cl.A, cl.B, cl.C, cl.D, dt=TS)
            t_dl, dls = timed(lambda: scipy.signal.dlsim(dl, np.column_stack([r, f])), peer_reps)
            e_ref = pc.outputs.ravel()
            rows += [("python-control forced_response", t_pc, e_ref), ("scipy dlsim (state space)", t_dl, dls[1].ravel())]
        peak = np.max(np.abs(e_ref))
        print(f"\nN = {n:.0e} samples (peak servo error {peak * 1e9:.1f} nm; median of {reps})")
        print(f"  {'':44s} {'samples/s':>10s} {'vs lfilter':>10s} {'max |diff| / peak':>18s}")
        for name, t, e in rows:
            diff = "" if e is None else f"{np.max(np.abs(e - e_ref)) / peak:18.1e}"
            print(f"  {name:44s} {n / t:10.3g} {t_lf / t:9.2f}x {diff}")
    fixed_cost(plant, ctrl, cl)
    r, f = signals(1_000_000)
    lanes = 64
    rb = np.tile(r[: 1_000_000 // 16], (lanes, 1))
    fb = np.tile(f[: 1_000_000 // 16], (lanes, 1))
    total = rb.size
    print(f"\nsimulate_batch, {lanes} loops x {rb.shape[1]} samples on one core [python], median of 7")
    out = {"error": np.empty_like(rb)}
    for label, kw in (("all signals", {}), ("error only", {"signals": ("error",)}),
                      ("error only, into out=", {"signals": ("error",), "out": out})):
        t_b, _ = timed(lambda: snapff.simulate_batch(plant, ctrl, rb, fb, **kw), 7)
        print(f"  {label:44s} {total / t_b:10.3g} samples/s")


def accuracy(n=20_000):
    """Each simulator's error against an extended-precision run of the same loop."""
    from snapff._reference import longdouble_error

    plant = axis()
    ctrl = snapff.pd_lowpass(plant, 80.0, TS)
    cl, _, _ = peer_loops(plant, ctrl)
    r, f = signals(n)
    ref = longdouble_error(plant.discretize(TS), ctrl, r, f)
    peak = float(np.max(np.abs(ref)))
    t = np.arange(n) * TS
    got = {
        "snapff simulate": snapff.simulate(plant, ctrl, r, f).error,
        "python-control forced_response": control.forced_response(cl, t, np.vstack([r, f])).outputs.ravel(),
        "scipy dlsim": scipy.signal.dlsim(scipy.signal.dlti(cl.A, cl.B, cl.C, cl.D, dt=TS),
                                          np.column_stack([r, f]))[1].ravel(),
    }
    print(f"\naccuracy against long double arithmetic ({n} samples), max |e - e_ref| / peak:")
    for name, e in got.items():
        print(f"  {name:34s} {float(np.max(np.abs(e - ref))) / peak:10.1e}")


if __name__ == "__main__":
    main()
    accuracy()
