"""Planner speed from Python, side by side with Ruckig on the same 3rd-order moves.

Ruckig's calculate(input, trajectory) works in place on preallocated objects; snapff's
Profile.compute(...) is the in-place counterpart, snapff.plan(...) the one that returns a
new Profile. Medians over repeats; the same moves for every planner.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

import snapff

TS = 0.25e-3
N_MOVES = 2000


def per_call(stmt, moves, namespace, repeats=7):
    """Median time [us] of `stmt` per move, run in a plain loop over the moves (as timeit
    does: no wrapper function between the loop and the call)."""
    code = compile(f"def run(moves):\n    for x, v, a, j in moves:\n        {stmt}\n", "<bench>", "exec")
    scope = dict(namespace)
    exec(code, scope)
    run = scope["run"]
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run(moves)
        ts.append((time.perf_counter() - t0) / len(moves))
    return statistics.median(ts) * 1e6


def main():
    rng = np.random.default_rng(11)
    moves = [(1e-4 * 3000 ** rng.uniform(), 0.5, 10 * 4 ** (rng.uniform() - 0.5), 2000 * 4 ** (rng.uniform() - 0.5))
             for _ in range(N_MOVES)]
    paper = [(0.08, 0.5, 10.0, 2000.0)] * N_MOVES
    prof = snapff.plan(0.08, 0.5, 10.0, 2000.0, ts=TS)
    rows = []
    for label, ms in (("paper move (Table I)", paper), ("2000 random moves", moves)):
        ns = {"plan": snapff.plan, "prof": prof, "TS": TS}  # names bound once, as for Ruckig's
        t_new3 = per_call("plan(x, v, a, j, ts=TS)", ms, ns)
        t_in3 = per_call("prof.compute(x, v, a, j, ts=TS)", ms, ns)
        t_in4 = per_call("prof.compute(x, v, a, j, 1e6, ts=TS)", ms, ns)
        t_new4 = per_call("plan(x, v, a, j, 1e6, ts=TS)", ms, ns)
        t_rk = None
        try:
            import ruckig

            otg = ruckig.Ruckig(1)
            inp = ruckig.InputParameter(1)
            traj = ruckig.Trajectory(1)
            inp.current_position = [0.0]

            set_and_calculate = ("inp.target_position = [x]; inp.max_velocity = [v]; "
                                 "inp.max_acceleration = [a]; inp.max_jerk = [j]; calculate(inp, traj)")
            rk = {"inp": inp, "traj": traj, "calculate": otg.calculate}
            t_rk = per_call(set_and_calculate, ms, rk)
            t_rk_fixed = per_call("calculate(inp, traj)", ms, rk)  # on the last move's input
        except ImportError:
            pass
        rows.append((label, t_in3, t_new3, t_in4, t_new4, t_rk, t_rk_fixed if t_rk else None))
    print("\nplanner from Python [python], us per call (median of 7 over the moves)")
    print(f"  {'':22s} {'3rd in place':>12s} {'3rd new':>8s} {'4th in place':>12s} {'4th new':>8s} "
          f"{'Ruckig':>8s} {'Ruckig*':>8s} {'ratio':>6s}")
    for label, a, b, c, d, e, f in rows:
        rk = f"{e:8.3f} {f:8.3f} {e / a:6.2f}" if e else "  (ruckig not installed)"
        print(f"  {label:22s} {a:12.3f} {b:8.3f} {c:12.3f} {d:8.3f} {rk}")
    print("  Ruckig: input set and calculate() per move; Ruckig*: calculate() alone on a fixed input;")
    print("  ratio: Ruckig / snapff 3rd-order in place (> 1: snapff faster)")
    p = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    t0 = time.perf_counter()
    for _ in range(20):
        p.sample(pre=100_000, post=100_000)
    dt = (time.perf_counter() - t0) / 20
    print(f"sampler from Python: {dt / (200_869) * 1e9:.2f} ns per sample (5 signals, 2e5 samples)")


if __name__ == "__main__":
    main()
