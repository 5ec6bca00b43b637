"""The servo error through a mid-cruise retarget on the reference axis (issue 21): how many of
N random retargets keep the peak servo error during motion within 1.5x of the rest-to-rest
move's, with snap feedforward.

The move is the reference axis's own (Table I's bounds, 0.1 m); each retarget is at a random
sample of its cruise (240-630) to a random target from -0.02 to 0.12 m (ahead, near the
stopping point, behind), planned by ``Profile.retarget`` and run through the closed loop with
the axis's feedforward (``AxisConfig.run``). Prints the share within 1.5x and the worst cases
with the new plan's phases and, for each, the least peak error any profile of as many samples
from the same state could have (a linear program over the snap sequence: the error is linear
in it; its optimum chatters, the snap alternating sample by sample, which a plan of at most
32 phases cannot). Seeded: the same cases every run. Takes about a minute.
``python bench/bench_retarget_servo.py [N]``.
"""

from __future__ import annotations

import sys
import warnings

import numpy as np
from scipy.optimize import linprog

import snapff
from snapff.feedforward import SnapFeedforward, feedforward_gains
from snapff.simulate import simulate


def least_peak(cfg, move, k: int, target: float, bounds: tuple) -> tuple[float, float]:
    """(the planner's, the least possible) peak servo error from the switch on [m], the latter
    over every profile of the planner's own length from the same state (snap constant per
    sample, |v|, |a|, |j|, |s| within their bounds at the samples, at rest at the target): a
    linear program, as the error is linear in the snap where the loop is (no noise, friction,
    saturation, measurement delay or friction feedforward: the reference axis): e = e0 + G s,
    min t with |e| <= t from the switch to the plan's end and over the settling after it (so
    that the least does not move error past the move). The bounds hold at the samples only
    (the planner's also between them), so the least is a little lower than a plan's could be."""
    ff_spec, sim = cfg.feedforward, cfg.simulation.options()
    if (ff_spec.kind != "snap" or ff_spec.snap_source != "difference" or ff_spec.viscous or ff_spec.coulomb
            or ff_spec.jerk_gain or ff_spec.offset or cfg.machine.friction() is not None or sim["delay"]
            or sim["noise_std"] or sim["quantization"] or sim["force_limit"] is not None):
        raise ValueError("least_peak models a linear loop with the Fig. 8 filter of m and delta only")
    sw = move.retarget(k, target, *bounds)
    pre, post, ts = cfg.setpoint.pre_samples, cfg.setpoint.post_samples, cfg.ts
    settle = min(post, 400)                   # samples after the plan's end held too
    smp = sw.sample(pre=pre, post=post)
    i0, n = smp.move_start + k, sw.new.total_samples
    a_mat = np.array([[1, ts, ts ** 2 / 2, ts ** 3 / 6], [0, 1, ts, ts ** 2 / 2], [0, 0, 1, ts], [0, 0, 0, 1]])
    b_vec = np.array([ts ** 4 / 24, ts ** 3 / 6, ts ** 2 / 2, ts])
    x0 = np.array([smp.position[i0], smp.velocity[i0], smp.acceleration[i0], smp.jerk[i0]])
    m, delta = feedforward_gains(cfg.plant, cfg.feedforward.mass, cfg.feedforward.snap_gain)
    ctrl, machine = cfg.controller(), cfg.machine.plant(cfg.plant)

    def error(snap):                  # the loop's error for the new plan's snaps (cfg.run's pipeline)
        acc = np.zeros(i0 + n + post)
        acc[:i0 + 1] = smp.acceleration[:i0 + 1]
        x = x0.copy()
        for q in range(n):
            x = a_mat @ x + b_vec * snap[q]
            acc[i0 + q + 1] = x[2]
        ff = SnapFeedforward(m, delta, ts, snap_source=cfg.feedforward.snap_source)
        force, ref, _ = ff.process(acc)
        res = simulate(machine, ctrl, ref, force, **cfg.simulation.options())
        return res.aligned_errors(cfg.simulation.delay)[0][i0 + ff.lag:i0 + n + ff.lag + settle]

    d_max = bounds[3]
    e_plan = error(smp.snap[i0:i0 + n])[:n]
    e0 = error(np.zeros(n))
    g = np.column_stack([error(np.eye(n)[q] * d_max) - e0 for q in range(n)])  # per unit s / d_max
    # the states at each sample, affine in s / d_max: x_q = free_q + phi_q s
    phi, free = np.zeros((n, 4, n)), np.zeros((n, 4))
    mq, x = np.zeros((4, n)), x0.copy()
    for q in range(n):
        mq = a_mat @ mq
        mq[:, q] += b_vec * d_max
        x = a_mat @ x
        phi[q], free[q] = mq, x
    scale = np.array([1.0, *bounds[:3]])
    ub_rows, ub = [], []
    for i in (1, 2, 3):
        for sign in (1, -1):
            ub_rows.append(np.c_[sign * phi[:, i, :] / scale[i], np.zeros(n)])
            ub.append(1 - sign * free[:, i] / scale[i])
    nm = 1e9                          # the error rows in nm
    for sign in (1, -1):
        ub_rows.append(np.c_[sign * nm * g, -np.ones(len(e0))])
        ub.append(-sign * nm * e0)
    end = np.r_[max(abs(target - x0[0]), 1e-9), scale[1:]]
    eq = np.c_[phi[-1] / end[:, None], np.zeros((4, 1))]
    res = linprog(np.r_[np.zeros(n), 1.0], A_ub=np.vstack(ub_rows), b_ub=np.concatenate(ub), A_eq=eq,
                  b_eq=(np.array([target, 0.0, 0.0, 0.0]) - free[-1]) / end,
                  bounds=[(-1, 1)] * n + [(0, None)], method="highs")
    least = res.x[-1] / nm if res.status == 0 else float("nan")
    return float(np.max(np.abs(e_plan))), least


def main(n: int = 1000) -> None:
    warnings.simplefilter("ignore")
    cfg = snapff.reference_axis()
    sp = cfg.setpoint
    bounds = (sp.v_max, sp.a_max, sp.j_max, sp.d_max)
    move = sp.profile(cfg.ts)
    rest_to_rest = cfg.run().summary().peak_servo_error_during_motion
    rng = np.random.default_rng(21)
    rows = []
    for _ in range(n):
        k = int(rng.integers(240, 630))
        target = float(rng.uniform(-0.02, 0.12))
        switched = move.retarget(k, target, *bounds)
        peak = cfg.run(profile=switched).summary().peak_servo_error_during_motion
        rows.append((peak / rest_to_rest, k, target, switched.new.phase_samples))
    ratio = np.array([r[0] for r in rows])
    over = int(np.sum(ratio > 1.5))
    print(f"mid-cruise retargets on the reference axis ({n}, snap feedforward; rest-to-rest "
          f"{rest_to_rest * 1e9:.2f} nm): {n - over} within 1.5x, {over} over; ratio median "
          f"{np.median(ratio):.3f}, p99 {np.percentile(ratio, 99):.3f}, max {ratio.max():.3f}")
    print("  the worst, with the least peak from the switch on over every profile of the plan's own length "
          "(an LP over the snap per sample; its profiles chatter, sample by sample: docs/online-planning.md):")
    for r in sorted(rows, reverse=True)[:max(over, 3)]:
        after, least = least_peak(cfg, move, r[1], r[2], bounds)
        print(f"  {r[0]:.3f}x  sample {r[1]}, target {r[2]:.5f} m: phases {r[3]}; from the switch on "
              f"{after / rest_to_rest:.3f}x, least possible in {sum(r[3])} samples {least / rest_to_rest:.3f}x")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
