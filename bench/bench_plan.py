"""Planner speed from Python, side by side with Ruckig on the same 3rd-order moves.

Ruckig's calculate(input, trajectory) works in place on preallocated objects; snapff's
Profile.compute(...) is the in-place counterpart, snapff.plan(...) the one that returns a
new Profile. Medians over repeats; the same moves for every planner.

Plans from a state (issue 21): snapff.plan_from (to a target) and snapff.stop from the states
at random samples of random running 3rd- and 4th-order plans, against Ruckig from the same
state at 3rd order with the same bounds (to the target at rest; a stop through its velocity
interface to velocity and acceleration 0), the input set and calculate() per call.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

import snapff

TS = 0.25e-3
N_MOVES = 2000
N_FROM = 2000


def per_call(stmt, moves, namespace, repeats=7, loop="x, v, a, j"):
    """Median time [us] of `stmt` per move, run in a plain loop over the moves (as timeit
    does: no wrapper function between the loop and the call); `loop` names a move's fields."""
    code = compile(f"def run(moves):\n    for {loop} in moves:\n        {stmt}\n", "<bench>", "exec")
    scope = dict(namespace)
    exec(code, scope)
    run = scope["run"]
    ts = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run(moves)
        ts.append((time.perf_counter() - t0) / len(moves))
    return statistics.median(ts) * 1e6


def from_states(rng, n, order):
    """n (start, target, v, a, j, d) from random samples of random running plans of `order`
    (3 or 4; d = None at 3rd order): bounds over one to two decades around the paper's,
    targets within twice the move's distance. Also the number of states that snapff refused
    (SnapffError: left out; a state on a running plan should never be)."""
    out, refused = [], 0
    while len(out) < n:
        x = 10 ** rng.uniform(-3, -0.5) * rng.choice([-1.0, 1.0])
        v, a, j = 10 ** rng.uniform(-1.3, 0), 10 ** rng.uniform(0, 1.7), 10 ** rng.uniform(2, 4)
        d = 10 ** rng.uniform(4, 8) if order == 4 else None
        run = snapff.plan(x, v, a, j, d, ts=TS)
        start = run.state(int(rng.integers(0, run.total_samples)))
        target = float(start[0] + x * rng.uniform(-2, 2))
        try:
            snapff.plan_from(start, target, v, a, j, d, ts=TS)
            snapff.stop(start, v, a, j, d, ts=TS)
        except snapff.SnapffError:
            refused += 1
            continue
        out.append((start, target, v, a, j, d))
    return out, refused


def from_state_rows():
    """Median us per call of snapff.plan_from / snapff.stop (3rd and 4th order) and of Ruckig
    from the same 3rd-order states, over N_FROM states each; and the refused states."""
    rng = np.random.default_rng(21)
    third, refused3 = from_states(rng, N_FROM, 3)
    fourth, refused4 = from_states(rng, N_FROM, 4)
    ns = {"plan_from": snapff.plan_from, "stop": snapff.stop, "TS": TS}
    fields = "s, t, v, a, j, d"
    rows = {
        "plan_from, 3rd order": per_call("plan_from(s, t, v, a, j, ts=TS)", third, ns, loop=fields),
        "stop,      3rd order": per_call("stop(s, v, a, j, ts=TS)", third, ns, loop=fields),
        "plan_from, 4th order": per_call("plan_from(s, t, v, a, j, d, ts=TS)", fourth, ns, loop=fields),
        "stop,      4th order": per_call("stop(s, v, a, j, d, ts=TS)", fourth, ns, loop=fields),
    }
    peers = {}
    try:
        import ruckig

        otg = ruckig.Ruckig(1)
        inp = ruckig.InputParameter(1)
        traj = ruckig.Trajectory(1)
        inp.target_velocity, inp.target_acceleration = [0.0], [0.0]
        rk = {"inp": inp, "traj": traj, "calculate": otg.calculate}
        set_state = ("inp.current_position = [s[0]]; inp.current_velocity = [s[1]]; "
                     "inp.current_acceleration = [s[2]]; inp.max_velocity = [v]; "
                     "inp.max_acceleration = [a]; inp.max_jerk = [j]; ")
        inp.control_interface = ruckig.ControlInterface.Position
        peers["plan_from, 3rd order"] = per_call(set_state + "inp.target_position = [t]; calculate(inp, traj)",
                                                 third, rk, loop=fields)
        inp.control_interface = ruckig.ControlInterface.Velocity
        peers["stop,      3rd order"] = per_call(set_state + "calculate(inp, traj)", third, rk, loop=fields)
    except ImportError:
        pass
    return rows, peers, (refused3, refused4)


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
    rows, peers, refused = from_state_rows()
    print(f"\nplans from a state from Python [python], us per call (median of 7 over {N_FROM} states of "
          "random running plans)")
    print(f"  {'':22s} {'snapff':>10s} {'Ruckig':>8s} {'ratio':>6s}")
    for label, t in rows.items():
        peer = peers.get(label)
        rk = f"{peer:8.3f} {peer / t:6.3f}" if peer else ("  (ruckig not installed)" if "3rd" in label else "")
        print(f"  {label:22s} {t:10.3f} {rk}")
    print("  Ruckig: from the same state at 3rd order, the same v/a/j bounds, the input set and calculate()")
    print("  per call (a stop: its velocity interface to v = a = 0); ratio: Ruckig / snapff (> 1: snapff faster)")
    print(f"  states refused by snapff (left out; should be none): {refused[0]} at 3rd order, {refused[1]} at 4th")
    p = snapff.plan(0.08, 0.5, 10.0, 2000.0, 1e6, ts=TS)
    t0 = time.perf_counter()
    for _ in range(20):
        p.sample(pre=100_000, post=100_000)
    dt = (time.perf_counter() - t0) / 20
    print(f"sampler from Python: {dt / (200_869) * 1e9:.2f} ns per sample (5 signals, 2e5 samples)")


if __name__ == "__main__":
    main()
