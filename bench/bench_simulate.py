"""Closed-loop simulation speed on the reference axis, against the peers in the same run.

snapff.simulate (one loop, C core) and snapff.simulate_batch (many loops, one core) versus
python-control forced_response and scipy dlsim on the same discrete closed loop (state
space), plus scipy lfilter on the closed loop's transfer functions (fast, but see its error).
Medians of repeats; ratios are against python-control measured here.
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

warnings.simplefilter("ignore")  # python-control's notes on its numerics
from snapff.simulate import SIGNALS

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


def main():
    plant = axis()
    ctrl = snapff.pd_lowpass(plant, 80.0, TS)
    cl, (b_s, a_s), (b_sp, a_sp) = peer_loops(plant, ctrl)
    print(f"machine: {platform.machine()}, {cpu_name()}, {os.cpu_count()} cores; numpy {np.__version__}, "
          f"scipy {scipy.__version__}, control {control.__version__}")
    print(f"reference axis: rigid body + 3 modes, PD+lead+low-pass (2 sections), ts = {TS * 1e3} ms")
    for n in (100_000, 1_000_000):
        r, f = signals(n)
        reps = 7 if n <= 100_000 else 5
        t_sf, res = timed(lambda: snapff.simulate(plant, ctrl, r, f), reps)
        peer_reps = 3 if n <= 100_000 else 1
        t_pc, pc = timed(lambda: control.forced_response(cl, np.arange(n) * TS, np.vstack([r, f])), peer_reps)
        dl = scipy.signal.dlti(cl.A, cl.B, cl.C, cl.D, dt=TS)
        t_dl, dls = timed(lambda: scipy.signal.dlsim(dl, np.column_stack([r, f])), peer_reps)
        t_lf, lf = timed(lambda: scipy.signal.lfilter(b_s, a_s, r) - scipy.signal.lfilter(b_sp, a_sp, f), reps)
        e_pc = pc.outputs.ravel()
        peak = np.max(np.abs(e_pc))
        err = lambda e: np.max(np.abs(e - e_pc)) / peak  # noqa: E731
        print(f"\nN = {n:.0e} samples (peak servo error {peak * 1e9:.1f} nm)")
        print(f"  {'':34s} {'samples/s':>10s} {'vs python-control':>18s} {'max rel. diff':>14s}")
        rows = [("snapff simulate (C core)", t_sf, err(res.error)),
                ("python-control forced_response", t_pc, 0.0),
                ("scipy dlsim (state space)", t_dl, err(dls[1].ravel())),
                ("scipy lfilter (transfer functions)", t_lf, err(lf))]
        for name, t, e in rows:
            print(f"  {name:34s} {n / t:10.3g} {t_pc / t:17.1f}x {e:14.1e}")
        lanes = 64
        rb = np.tile(r[: n // 16], (lanes, 1))
        fb = np.tile(f[: n // 16], (lanes, 1))
        total = lanes * (n // 16)
        for label, sig in (("all signals", SIGNALS), ("error only", ("error",))):
            t_b, _ = timed(lambda: snapff.simulate_batch(plant, ctrl, rb, fb, signals=sig), reps)
            print(f"  {'snapff simulate_batch, 64, ' + label:34s} {total / t_b:10.3g} "
                  f"{t_pc / n * total / t_b:17.1f}x {'(1 core)':>14s}")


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
